// SPDX-License-Identifier: GPL-3.0-or-later
// The FEM where fragments collide and are crushed (issue: late blow-up of a fragmenting ring):
// the bulk law under strong compression, the report of an inverted element, contact between
// two fragments, and the R = 60 ring that used to blow up long after its breakup.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/parameters.hpp"
#include "ringfrag/common/polygon.hpp"
#include "ringfrag/fem/fem_method.hpp"
#include "ringfrag/fem/fem_model.hpp"
#include "support/chain_mesh.hpp"

using namespace ringfrag;
using namespace ringfrag::fem;

namespace {

/// Strain energy density [E] of the law under the uniaxial stretch F = diag(1, s).
double uniaxial_energy(BulkLaw law, const ElasticParameters& e, double s) {
  const double H[4] = {0.0, 0.0, 0.0, s - 1.0};
  double P[4], w;
  first_piola(law, e.lambda(), e.mu(), H, P, w);
  return w;
}

struct Compression {
  double min_jacobian = 1.0;
  double energy_error = 0.0;  ///< largest |E(t) − E₀| / E₀
};

/// One linear triangle (0,0), (1,0), (0,1) whose apex (mass m) is thrown at the fixed base with
/// the kinetic energy that the law needs to reach J = 1/10 — velocity Verlet with the element's
/// own P (the kernel of FemModel), until the apex has come back up.
Compression throw_apex(BulkLaw law, double kinetic) {
  ElasticParameters e;
  const double area = 0.5, m = 0.1;
  // Shape gradients of the apex node: ∂N/∂X = 0, ∂N/∂Y = 1; its force f = −A P (0, 1)ᵀ.
  double x = 0.0, y = 1.0, vx = 0.0, vy = -std::sqrt(2.0 * kinetic / m);
  const auto force = [&](double px, double py, double& fx, double& fy, double& w) {
    const double H[4] = {0.0, px, 0.0, py - 1.0};
    double P[4];
    first_piola(law, e.lambda(), e.mu(), H, P, w);
    fx = -area * P[1], fy = -area * P[3];
  };
  double fx, fy, w;
  force(x, y, fx, fy, w);
  const double e0 = kinetic + area * w;
  Compression c;
  const double dt = 1e-4;
  for (int step = 0; step < 200000 && !(vy > 0 && y > 1.0); ++step) {
    vx += 0.5 * dt * fx / m, vy += 0.5 * dt * fy / m;
    x += dt * vx, y += dt * vy;
    c.min_jacobian = std::min(c.min_jacobian, y);  // J = det F = y for this triangle
    if (!(y > 0.0)) break;  // inverted: the neo-Hookean law is undefined there
    force(x, y, fx, fy, w);
    vx += 0.5 * dt * fx / m, vy += 0.5 * dt * fy / m;
    const double total = 0.5 * m * (vx * vx + vy * vy) + area * w;
    c.energy_error = std::max(c.energy_error, std::abs(total - e0) / e0);
  }
  return c;
}

}  // namespace

// A single element compressed to 1/10 of its area: the neo-Hookean law resists with an energy
// that grows without bound as J → 0, so the apex thrown with exactly the energy W(J = 0.1)·A
// turns back at J = 0.1 (±1 %, the step's error) and the element never inverts; energy is
// conserved to 1e-4 (velocity Verlet, dt = 1e-4 against a period of order 0.1). St.
// Venant–Kirchhoff, given the same energy, inverts: its uniaxial energy is bounded by
// (λ/2 + μ)/4 at J = 0 — the reason for the neo-Hookean default.
TEST(FemBulk, ElementCompressedToATenthOfItsAreaKeepsAPositiveJacobian) {
  ElasticParameters e;
  const double kinetic = 0.5 * uniaxial_energy(BulkLaw::neo_hookean, e, 0.1);
  const Compression nh = throw_apex(BulkLaw::neo_hookean, kinetic);
  std::printf("neo-Hookean apex: min J %.4f (target 0.1), energy error %.2e\n", nh.min_jacobian,
              nh.energy_error);
  EXPECT_GT(nh.min_jacobian, 0.0);
  EXPECT_NEAR(nh.min_jacobian, 0.1, 1e-3);
  EXPECT_LT(nh.energy_error, 1e-4);

  const double svk_barrier = 0.5 * uniaxial_energy(BulkLaw::saint_venant_kirchhoff, e, 0.0);
  ASSERT_LT(svk_barrier, kinetic);
  const Compression svk = throw_apex(BulkLaw::saint_venant_kirchhoff, kinetic);
  std::printf("St. Venant-Kirchhoff apex: min J %.4f (barrier %.3f < kinetic %.3f)\n",
              svk.min_jacobian, svk_barrier, kinetic);
  EXPECT_LT(svk.min_jacobian, 0.0);
}

// An element turned inside out (one node mirrored across the opposite edge) is reported by the
// step, with the element, its cell and J < 0, and the state no longer counts as finite — for
// both finite-strain laws (the run driver then stops with that message).
TEST(FemBulk, InvertedElementIsReported) {
  MeshParameters mp;
  mp.outer_radius = 8.0;
  mp.thickness = 0.3;
  const RingMesh ring = build_ring_mesh(mp);
  for (const BulkLaw law : {BulkLaw::neo_hookean, BulkLaw::saint_venant_kirchhoff}) {
    FemParameters p;
    p.elastic.law = law;
    FemModel model(ring, p, MPI_COMM_SELF);
    const FemMesh& fm = model.fem_mesh();
    const auto node = [&](int a) { return static_cast<std::size_t>(fm.triangle_nodes[a]); };
    const std::size_t i = node(0), j = node(1), k = node(2);
    // Mirror image of node k across the line through i and j.
    const double ex = fm.node_x[j] - fm.node_x[i], ey = fm.node_y[j] - fm.node_y[i];
    const double rx = fm.node_x[k] - fm.node_x[i], ry = fm.node_y[k] - fm.node_y[i];
    const double t = (rx * ex + ry * ey) / (ex * ex + ey * ey);
    const double mx = fm.node_x[i] + 2 * t * ex - rx, my = fm.node_y[i] + 2 * t * ey - ry;
    const double ux = mx - fm.node_x[k], uy = my - fm.node_y[k];
    std::size_t n = 0;
    model.set_state([&](double, double, double* u, double* v) {
      u[0] = n == k ? ux : 0.0, u[1] = n == k ? uy : 0.0;
      v[0] = v[1] = 0.0;
      ++n;
    });
    model.step();
    EXPECT_FALSE(model.state_finite()) << to_string(law);
    EXPECT_TRUE(model.element_inverted()) << to_string(law);
    const FemModel::InvertedElement bad = model.first_inverted_element();
    EXPECT_EQ(bad.element, 0) << to_string(law);
    EXPECT_EQ(bad.cell, fm.triangle_cell[0]) << to_string(law);
    EXPECT_LT(bad.jacobian, 0.0) << to_string(law);
    std::printf("%s: element %ld of cell %ld inverted, J = %.3f\n", to_string(law), bad.element,
                bad.cell, bad.jacobian);
  }
}

// A head-on collision of two fragments, contact only: two unit squares whose interface is
// first opened past full separation (δ = 0.01 > δc, so no cohesion is left and G_c·L is booked
// once), then thrown at each other at ±0.1 (relative speed 0.2 in units of the P-wave speed
// ≈ 1: several times the relative speed of neighbouring cells at the highest campaign rate,
// ε̇R/v_e = 1.8 at R = 30, which is 0.06). They meet, the contact penalty K_p stops them, they
// rebound and part. Kinetic + elastic + contact energy is conserved within 1 % of the kinetic
// energy, during the impact and after it: velocity Verlet keeps a smooth energy to
// O((ω dt)²), but the contact force has a kink at δn = 0 and each switching costs O(ω_c dt)
// of the contact energy. Measured 5e-3 at the default step with the default K_p = 5 E/l0
// (with K_p = 50, an impact of the lightest face nodes lasted ~2 steps and the same
// collision gained 10 %: why K_p is softer than K, docs/fem.md). The faces must not pass
// through each other: the fragments rebound.
TEST(FemContact, HeadOnCollisionOfTwoFragmentsConservesEnergy) {
  const RingMesh pair = ringfrag::testing::chain_mesh(2, 0.0, 1);  // [0,1]² and [1,2]×[0,1]
  FemParameters p;
  FemModel model(pair, p, MPI_COMM_SELF);
  const double gap = 0.01, v = 0.1;
  ASSERT_GT(gap, CohesiveLaw(p.cohesive).delta_c());
  // Copies of the interface nodes share x = 1: tell the sides apart by the cell of the node.
  const FemMesh& fm = model.fem_mesh();
  std::size_t n = 0;
  model.set_state([&](double, double, double* u, double* vel) {
    const bool left = fm.node_cell[n++] == 0;
    u[0] = left ? -0.5 * gap : 0.5 * gap, u[1] = 0.0;
    vel[0] = left ? v : -v, vel[1] = 0.0;
  });
  ASSERT_EQ(model.dissipated_energy(), p.cohesive.G_c * 1.0);
  const auto energy = [&] {
    return model.kinetic_energy() + model.elastic_energy() + model.cohesive_reversible_energy();
  };
  const double e0 = energy(), k0 = model.kinetic_energy();
  double worst = 0, contact_max = 0;
  std::vector<double> mass;
  std::vector<Vec2> position, velocity;
  bool parted = false;
  while (model.time() < 20.0 && !parted) {
    model.step();
    ASSERT_TRUE(model.state_finite());
    worst = std::max(worst, std::abs(energy() - e0));
    contact_max = std::max(contact_max, model.contact_energy());
    model.cell_kinematics(mass, position, velocity);
    parted = velocity[0].x < 0.0 && velocity[1].x > 0.0 && model.contact_energy() == 0.0 &&
             position[1].x - position[0].x > 1.0 + gap;
  }
  model.cell_kinematics(mass, position, velocity);
  std::printf(
      "head-on collision at +-%.2f: rebound velocities %.4f, %.4f; peak contact energy %.2e of "
      "%.2e; energy error %.2e of the kinetic energy\n",
      v, velocity[0].x, velocity[1].x, contact_max, k0, worst / k0);
  EXPECT_TRUE(parted) << "the fragments did not rebound";
  EXPECT_GT(contact_max, 0.01 * k0);  // the contact did the work
  EXPECT_LT(worst, 1e-2 * k0);
  EXPECT_LT(std::abs(energy() - e0), 1e-2 * k0);               // after the fragments have parted
  EXPECT_EQ(model.dissipated_energy(), p.cohesive.G_c * 1.0);  // nothing more dissipated
}

// The run of the issue that blew up at t ≈ 15.7 R/v_e (fragments colliding long after the
// breakup: the frame of a broken pair whose faces had turned by 180° on each other collapsed,
// and its contact force ∝ 1/|s| exploded). It must finish, and its energy balance close to
// 1e-3 (the bar; measured 4.9e-7).
TEST(FemRobustness, FragmentingRingOfRadius60FinishesWithItsEnergyBalanced) {
  ParameterRegistry registry;
  declare_mesh_parameters(registry);
  declare_run_parameters(registry);
  const Method method = fem_method();
  method.declare_parameters(registry);
  const Config config =
      load_config(registry, std::nullopt,
                  {"ring.R=60", "ring.thickness=0.1", "load.strain_rate=0.1", "run.snapshots=0"});
  RunControl control;
  control.keep_outputs = false;
  control.communicator = Communicator::self;
  const RunSummary s = method.run(config, control).summary;
  std::printf(
      "R = 60, rate 0.1: ended by %s at %.2f R/v_e, %zu of %zu links broken, %zu "
      "fragments, balance error %.2e\n",
      s.end_reason.c_str(), s.t_end_normalized, s.n_links_broken, s.n_links, s.fragments.total,
      s.energy.balance_error);
  EXPECT_LT(s.energy.balance_error, 1e-3);
  EXPECT_GT(s.n_links_broken, 0u);
}
