// SPDX-License-Identifier: GPL-3.0-or-later
// The static tests of the material probe on every rank of MPI_COMM_WORLD (one PETSc solve
// spread over the ranks): prints the DEM's and the FEM's E, ν and M on rank 0, for
// test_material_probe to compare between 1 and 2 ranks.
#include <mpi.h>

#include <cstdio>

#include "ringfrag/common/material_probe.hpp"
#include "ringfrag/dem/dem_material.hpp"
#include "ringfrag/fem/fem_material.hpp"

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  using namespace ringfrag;
  MaterialProbe probe;
  probe.width = 16, probe.samples = 1, probe.convergence_widths = {};
  const MeshParameters lattice;
  const ElasticMeasurement dem = measure_elastic(
      probe, lattice, dem::dem_material_model(dem::ModelParameters{}).elastic, Communicator::world);
  const ElasticMeasurement fem = measure_elastic(
      probe, lattice, fem::fem_material_model(fem::FemParameters{}, MPI_COMM_WORLD).elastic,
      Communicator::world);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank == 0)
    std::printf("%.17g %.17g %.17g %.17g %.17g %.17g %s\n", dem.young.mean, dem.poisson.mean,
                dem.strain_modulus.mean, fem.young.mean, fem.poisson.mean, fem.strain_modulus.mean,
                fem.samples[0].solver.c_str());
  MPI_Finalize();
  return 0;
}
