// SPDX-License-Identifier: GPL-3.0-or-later
// The material probe (common/material_probe.hpp) against theory: on a regular square lattice
// the DEM strip is a set of parallel axial beams (E_eff = E, ν = 0, strength E·ε_th, fracture
// energy ½E·ε_th²·L0 per unit length of broken beams) and the FEM strip a series of cells and
// interfaces (1/E_eff = 1/E_b + 1/K, ν_eff = ν_b·E_eff/E_b); on the Voronoi lattice the moduli
// converge with the strip width and the uniaxial-strain modulus is E/(1 − ν²). (1 and 2 MPI
// ranks: tests/mpi/test_material_probe_mpi.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "ringfrag/common/material_probe.hpp"
#include "ringfrag/dem/dem_material.hpp"
#ifdef RINGFRAG_HAVE_FEM
#include "ringfrag/fem/fem_material.hpp"
#endif

namespace {

using namespace ringfrag;

/// Square cells of side 1 whose edges meet the strip's outline: the vectorizable lattice with
/// (almost) no disorder.
MeshParameters square_lattice() {
  MeshParameters p;
  p.disorder = 1e-9;
  return p;
}

MaterialProbe small_probe() {
  MaterialProbe probe;
  probe.width = 8, probe.aspect = 2, probe.samples = 2;
  probe.convergence_widths = {};
  probe.pull_width = 6, probe.pull_aspect = 2, probe.pull_samples = 1;
  return probe;
}

TEST(MaterialProbe, SquareDemLatticeHasTheModulusOfItsBeams) {
  // Beams along x (A = 1 per unit width, L0 = 1) carry σ = Eε; the beams along y are not bent
  // by a uniform stretch, so nothing couples the directions. Exact up to the solver's 1e-10.
  const ElasticMeasurement e =
      measure_elastic(small_probe(), square_lattice(),
                      dem::dem_material_model(dem::ModelParameters{}).elastic, Communicator::self);
  EXPECT_NEAR(e.young.mean, 1.0, 1e-6);
  EXPECT_NEAR(e.poisson.mean, 0.0, 1e-6);
  EXPECT_NEAR(e.strain_modulus.mean, 1.0, 1e-6);
  EXPECT_NEAR(e.density.mean, 1.0, 1e-9);  // the disorder of 1e-9
}

TEST(MaterialProbe, SquareDemLatticeBreaksAtTheBeamThreshold) {
  // Every x-beam strains alike and breaks at ε_th (its rotation stays 0): the peak stress is
  // E·ε_th, reached when the strip between the rigid end cells (L − 1 of L) is at ε_th, and
  // each broken beam dissipates ½EA·L0·ε_th² over its width w = 1. 1 %: the force is averaged
  // over windows of 0.05 L/v_e, and the strip is not quite static (ε̇L/v_e = 2.5·10⁻⁴); 5 % on
  // the fracture energy: beams that break in the strip's snap-back carry other strains.
  dem::ModelParameters material;
  material.beam.threshold_spread = 0.0;  // every beam at ε_th (the default draws Weibull ones)
  const StrengthMeasurement s = measure_strength(
      small_probe(), square_lattice(), dem::dem_material_model(material).pull, 1.0, "dem");
  ASSERT_EQ(s.samples.size(), 1u);
  const double eps = material.beam.eps_th, L = 12.0;
  EXPECT_NEAR(s.strength.mean, eps, 0.01 * eps);
  EXPECT_NEAR(s.peak_strain.mean, eps * (L - 1) / L, 0.01 * eps);
  EXPECT_NEAR(s.fracture_energy.mean, 0.5 * eps * eps, 0.05 * 0.5 * eps * eps);
  EXPECT_TRUE(s.samples[0].separated);
}

TEST(MaterialProbe, VoronoiModuliConvergeAndAreConsistent) {
  // Two widths, three lattices each: E and ν of the 10 l0 and 20 l0 strips agree within 3 % /
  // 0.02 (the ends' boundary layers and the free sides' cells shrink with the width), and the
  // uniaxial-strain modulus is E/(1 − ν²) of an isotropic plane-stress solid within 1 %.
  MaterialProbe probe = small_probe();
  probe.width = 20, probe.convergence_widths = {10}, probe.samples = 3;
  const ElasticMeasurement e =
      measure_elastic(probe, MeshParameters{},
                      dem::dem_material_model(dem::ModelParameters{}).elastic, Communicator::self);
  ASSERT_EQ(e.convergence.size(), 2u);
  for (const auto& w : e.convergence)
    std::cout << "W = " << w.width << ": E = " << w.young.mean << " ± " << w.young.error
              << ", nu = " << w.poisson.mean << " ± " << w.poisson.error
              << ", M = " << w.strain_modulus.mean << "\n";
  EXPECT_NEAR(e.convergence[0].young.mean, e.young.mean, 0.03 * e.young.mean);
  EXPECT_NEAR(e.convergence[0].poisson.mean, e.poisson.mean, 0.02);
  const double nu = e.poisson.mean;
  EXPECT_NEAR(e.strain_modulus.mean, e.young.mean / (1 - nu * nu), 0.01 * e.young.mean);
  EXPECT_GT(e.young.mean, 0.5);  // a connected lattice of E = 1 beams
  EXPECT_LT(e.young.mean, 1.0);
}

#ifdef RINGFRAG_HAVE_FEM
TEST(MaterialProbe, SquareFemLatticeIsCellsAndInterfacesInSeries) {
  // Along x each unit cell and one interface are in series: ε = σ/E_b + σ/K; the cells
  // contract freely by νσ/E_b (the interfaces along x carry no traction). 0.1 % on E and 0.5 %
  // on ν: the rigid end cells' boundary layer reaches into the middle half of an 8 l0 strip.
  const fem::FemParameters p;
  const ElasticMeasurement e =
      measure_elastic(small_probe(), square_lattice(),
                      fem::fem_material_model(p, MPI_COMM_SELF).elastic, Communicator::self);
  const double Eb = p.elastic.young_modulus, K = p.cohesive.stiffness;
  const double E = 1.0 / (1.0 / Eb + 1.0 / K), nu = p.elastic.poisson_ratio * E / Eb;
  EXPECT_NEAR(e.young.mean, E, 1e-3 * E);
  EXPECT_NEAR(e.poisson.mean, nu, 5e-3 * nu);
  EXPECT_NEAR(e.density.mean, p.density, 1e-9);  // the disorder of 1e-9
}
#endif

}  // namespace
