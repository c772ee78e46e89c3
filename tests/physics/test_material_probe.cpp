// SPDX-License-Identifier: GPL-3.0-or-later
// The material probe (common/material_probe.hpp) against theory: on a regular square lattice
// the DEM strip is a set of parallel axial beams (E_eff = E, ν = 0, strength E·ε_th, fracture
// energy ½E·ε_th²·L0 per unit length of broken beams) and the FEM strip a series of cells and
// interfaces (1/E_eff = 1/E_b + 1/K, ν_eff = ν_b·E_eff/E_b); on the Voronoi lattice the moduli
// converge with the strip width and the uniaxial-strain modulus is E/(1 − ν²). (1 and 2 MPI
// ranks: tests/mpi/test_material_probe_mpi.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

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
  // E·ε_th, reached when the mean strain ε̇t is ε_th (the end cells move with the homogeneous
  // field, so every beam, those to the ends included, strains at ε̇), and each broken beam
  // dissipates ½EA·L0·ε_th² over its width w = 1. 1 %: the force is averaged
  // over windows of 0.05 L/v_e, and the strip is not quite static (ε̇L/v_e = 2.5·10⁻⁴); 5 % on
  // the fracture energy: beams that break in the strip's snap-back carry other strains.
  dem::ModelParameters material;
  material.beam.threshold_spread = 0.0;  // every beam at ε_th (the default draws Weibull ones)
  const StrengthMeasurement s = measure_strength(
      small_probe(), square_lattice(), dem::dem_material_model(material).pull, 1.0, "dem");
  ASSERT_EQ(s.samples.size(), 1u);
  const double eps = material.beam.eps_th;
  EXPECT_NEAR(s.strength.mean, eps, 0.01 * eps);
  EXPECT_NEAR(s.peak_strain.mean, eps, 0.01 * eps);
  EXPECT_NEAR(s.fracture_energy.mean, 0.5 * eps * eps, 0.05 * 0.5 * eps * eps);
  EXPECT_TRUE(s.samples[0].separated);
}

/// One step of a pull: its start and end times and the mean end stress over it.
struct PullStep {
  double t0 = 0, t1 = 0, stress = 0;
};

/// The steps of `sample` until `t_end`.
std::vector<PullStep> pull_steps(PullSample& sample, double width, double t_end) {
  std::vector<PullStep> steps;
  sample.mean_end_force();
  while (sample.time() < t_end) {
    PullStep s;
    s.t0 = sample.time();
    sample.step();
    s.t1 = sample.time();
    s.stress = sample.mean_end_force() / width;
    steps.push_back(s);
  }
  return steps;
}

/// The largest |stress / (E·strain) − 1| over the steps whose strain lies in [0.2, 0.8]·ε_max,
/// the strain of a step taken at `at` (0: its start, 1: its end) of it.
double largest_deviation(const std::vector<PullStep>& steps, double rate, double E, double eps_max,
                         double at) {
  double worst = 0;
  for (const PullStep& s : steps) {
    const double strain = rate * ((1 - at) * s.t0 + at * s.t1);
    if (strain < 0.2 * eps_max || strain > 0.8 * eps_max) continue;
    worst = std::max(worst, std::abs(s.stress / (E * strain) - 1));
  }
  return worst;
}

// A fast pull (ε̇L/v_e = 0.01: breaking within 1.2 L/v_e, before the ends' waves have crossed
// the strip once) of the square lattice: the strip starts in the homogeneous field and its end
// cells keep moving with it, so the homogeneous stretch is the exact solution — no start-up
// wave. (Driven at ∓ε̇L/2 instead, the end cells' centres would jump by ε̇·½ l0 at t = 0: a
// start-up wave of ρ·v_e·Δv ≈ 0.14 E·ε_th.) The DEM: before the first break the stress of every
// step is E·ε̇t at its end (the beam forces after the step; 1 %: the lattice's 1e-9 disorder
// and the Verlet step), and the strip breaks at ε_th to within one step's strain increment.
TEST(MaterialProbe, FastPullHasNoStartUpWave) {
  dem::ModelParameters material;
  material.beam.threshold_spread = 0.0;
  MaterialProbe probe = small_probe();
  probe.pull_rate = 0.01;
  const MeshParameters lattice = square_lattice();
  const double L = probe.pull_aspect * probe.pull_width, rate = probe.pull_rate / L;  // v_e = 1
  const RingMesh strip = build_strip_mesh(lattice, L, probe.pull_width);
  const StripBoundary ends = strip_boundary(strip);
  const double eps = material.beam.eps_th, E = material.beam.young_modulus;
  const auto dem_pull = dem::dem_material_model(material).pull;
  const std::vector<PullStep> steps =
      pull_steps(*dem_pull(strip, ends, rate), ends.width, 0.9 * eps / rate);
  ASSERT_GT(steps.size(), 10u);
  EXPECT_LT(largest_deviation(steps, rate, E, eps, 1.0), 0.01);
  const StrengthMeasurement s = measure_strength(probe, lattice, dem_pull, 1.0, "dem");
  const double per_step = rate * (steps[0].t1 - steps[0].t0);
  EXPECT_NEAR(s.strength.mean, E * eps, E * per_step);
  EXPECT_NEAR(s.peak_strain.mean, eps, per_step);
#ifdef RINGFRAG_HAVE_FEM
  // The FEM's square lattice, cells and interfaces in series (E_eff), pulled alike: its nodes
  // start in the field and the end cells' nodes keep moving with it. The stress of a step is
  // the mean reaction over it (trapezoidal): E_eff·ε̇t at the step's middle. 5 %: the nodes'
  // homogeneous field puts the whole strain rate into the cells and none into the interfaces,
  // so the mode of the cells on their interfaces rings with a few per cent of the stress, and
  // the cells' lateral contraction starts from rest (stiffer, towards E/(1 − ν²), until the free
  // sides release it). Driven at ∓ε̇L/2, the end cells' interfaces would open at ε̇·l0 from
  // t = 0: three times the stress at 0.3 ε_c.
  const fem::FemParameters p;
  const double Eb = p.elastic.young_modulus, K = p.cohesive.stiffness;
  const double E_eff = 1.0 / (1.0 / Eb + 1.0 / K);
  const double eps_c = p.cohesive.sigma_c / E_eff;
  const std::vector<PullStep> fem_steps =
      pull_steps(*fem::fem_material_model(p, MPI_COMM_SELF).pull(strip, ends, rate), ends.width,
                 0.9 * eps_c / rate);
  EXPECT_LT(largest_deviation(fem_steps, rate, E_eff, eps_c, 0.5), 0.05);
#endif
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
