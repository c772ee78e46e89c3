// SPDX-License-Identifier: GPL-3.0-or-later
// The static tests of the calibration's material probe (common/material_probe.hpp) at a given
// strip width: one strip (seed 2001), its cells and DoFs, the PETSc CG + GAMG iterations and
// the wall time of the two solves (uniaxial stress and strain) with their assembly, and the
// moduli. Run it on 1 and on 2 ranks:
//   build/bench/bench_material_probe dem|fem [width]
//   mpirun --oversubscribe -np 2 build/bench/bench_material_probe dem|fem [width]
// (default width 40; 160 is a strip of ~51 000 cells, the size of the reference disc).
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "ringfrag/common/material_probe.hpp"
#include "ringfrag/dem/dem_material.hpp"
#ifdef RINGFRAG_HAVE_FEM
#include "ringfrag/fem/fem_material.hpp"
#endif

using namespace ringfrag;

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  const std::string method = argc > 1 ? argv[1] : "dem";
  MaterialProbe probe;
  probe.width = argc > 2 ? std::atof(argv[2]) : 40.0;
  probe.samples = 1;
  probe.convergence_widths = {};
  MakeElasticSample make;
  if (method == "dem") {
    make = dem::dem_material_model(dem::ModelParameters{}).elastic;
  } else {
#ifdef RINGFRAG_HAVE_FEM
    make = fem::fem_material_model(fem::FemParameters{}, MPI_COMM_WORLD).elastic;
#else
    if (rank == 0) std::fprintf(stderr, "bench_material_probe: this build has no FEM\n");
    MPI_Finalize();
    return 2;
#endif
  }
  const ElasticMeasurement e = measure_elastic(probe, MeshParameters{}, make, Communicator::world);
  if (rank == 0) {
    const ElasticSampleResult& s = e.samples.front();
    std::printf(
        "material probe, %s: strip %g x %g l0, %zu cells, %zu DoFs, %d ranks: %d CG iterations, "
        "%.2f s for both solves (with meshing and assembly); E = %.5f, nu = %.4f, M = %.5f; %s\n",
        method.c_str(), s.length, s.width, s.cells, s.dofs, ranks, s.iterations, s.seconds, s.young,
        s.poisson, s.strain_modulus, s.solver.c_str());
  }
  MPI_Finalize();
  return 0;
}
