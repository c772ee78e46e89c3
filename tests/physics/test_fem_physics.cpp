// SPDX-License-Identifier: GPL-3.0-or-later
// The FEM against theory (docs/fem.md): patch test, objectivity, wave speed, energy
// conservation, cohesive dissipation = G_c × length, fragment bookkeeping in a stretched bar.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/polygon.hpp"
#include "ringfrag/fem/fem_model.hpp"
#include "ringfrag/fem/fem_run.hpp"
#include "support/chain_mesh.hpp"

using namespace ringfrag;
using namespace ringfrag::fem;
using ringfrag::testing::chain_mesh;

namespace {

RingMesh small_ring(double R = 12.0, double thickness = 0.3) {
  MeshParameters p;
  p.outer_radius = R;
  p.thickness = thickness;
  return build_ring_mesh(p);
}

/// Elastic constants of the default bulk.
ElasticParameters elastic(BulkLaw law = BulkLaw::neo_hookean) {
  ElasticParameters e;
  e.law = law;
  return e;
}

double total_energy(const FemModel& m) {
  return m.kinetic_energy() + m.elastic_energy() + m.cohesive_reversible_energy() +
         m.dissipated_energy();
}

}  // namespace

// Uniform strain u = H·X on every node (interfaces closed, since both copies of a node move
// alike): every element must carry exactly the stress of the law, and each node force must be
// the consistent load of that stress on the cell boundary, f_a = −Σ (P N) L/2 over the
// boundary edges at node a (zero inside a cell). Round-off only: tolerance 1e-12 relative.
TEST(FemPatch, UniformStrainGivesExactUniformStress) {
  const RingMesh ring = small_ring();
  for (const BulkLaw strain :
       {BulkLaw::small_strain, BulkLaw::saint_venant_kirchhoff, BulkLaw::neo_hookean}) {
    FemParameters p;
    p.elastic = elastic(strain);
    FemModel model(ring, p, MPI_COMM_SELF);
    const double H[4] = {2e-3, 5e-4, -3e-4, -1e-3};  // ∂u/∂X, row-major
    model.set_state([&](double x, double y, double* u, double* v) {
      u[0] = H[0] * x + H[1] * y, u[1] = H[2] * x + H[3] * y;
      v[0] = v[1] = 0.0;
    });
    double P[4], w;
    first_piola(strain, p.elastic.lambda(), p.elastic.mu(), H, P, w);
    // The exact Cauchy stress σ = P Fᵀ / J (for small strain σ = P).
    const double F[4] = {1 + H[0], H[1], H[2], 1 + H[3]};
    const double J = strain == BulkLaw::small_strain ? 1.0 : F[0] * F[3] - F[1] * F[2];
    const double sigma[4] = {
        strain == BulkLaw::small_strain ? P[0] : (P[0] * F[0] + P[1] * F[1]) / J,
        strain == BulkLaw::small_strain ? P[1] : (P[0] * F[2] + P[1] * F[3]) / J,
        strain == BulkLaw::small_strain ? P[2] : (P[2] * F[0] + P[3] * F[1]) / J,
        strain == BulkLaw::small_strain ? P[3] : (P[2] * F[2] + P[3] * F[3]) / J};
    const double scale = std::abs(sigma[0]) + std::abs(sigma[3]);
    double worst = 0;
    for (std::size_t e = 0; e < model.n_elements_local(); ++e) {
      const auto s = model.element_cauchy_stress(e);
      for (int k = 0; k < 4; ++k) worst = std::max(worst, std::abs(s[k] - sigma[k]) / scale);
    }
    EXPECT_LT(worst, 1e-12);

    // Consistent boundary loads, from the boundary edges of each cell's triangles.
    const FemMesh& fm = model.fem_mesh();
    std::vector<double> expected(2 * fm.n_nodes(), 0.0);
    for (std::size_t c = 0; c < fm.n_cells(); ++c) {
      std::map<std::pair<int, int>, int> uses;
      for (std::size_t t = fm.cell_triangle_offset[c]; t < fm.cell_triangle_offset[c + 1]; ++t)
        for (int a = 0; a < 3; ++a) {
          const int i = fm.triangle_nodes[3 * t + static_cast<std::size_t>(a)];
          const int j = fm.triangle_nodes[3 * t + static_cast<std::size_t>((a + 1) % 3)];
          uses[{std::min(i, j), std::max(i, j)}] += i < j ? 1 : -1;  // orientation kept in the sign
        }
      for (const auto& [edge, orientation] : uses) {
        if (orientation == 0) continue;  // interior edge: used by two triangles
        const auto [i0, j0] = edge;
        const int i = orientation > 0 ? i0 : j0,
                  j = orientation > 0 ? j0 : i0;  // counter-clockwise
        const double dx =
            fm.node_x[static_cast<std::size_t>(j)] - fm.node_x[static_cast<std::size_t>(i)];
        const double dy =
            fm.node_y[static_cast<std::size_t>(j)] - fm.node_y[static_cast<std::size_t>(i)];
        const double nLx = dy, nLy = -dx;  // outward normal × length
        for (int n : {i, j}) {
          expected[2 * static_cast<std::size_t>(n)] -= 0.5 * (P[0] * nLx + P[1] * nLy);
          expected[2 * static_cast<std::size_t>(n) + 1] -= 0.5 * (P[2] * nLx + P[3] * nLy);
        }
      }
    }
    double force_error = 0;
    for (std::size_t n = 0; n < fm.n_nodes(); ++n)
      for (int k = 0; k < 2; ++k)
        force_error = std::max(
            force_error,
            std::abs(model.nodal_force(n, k) - expected[2 * n + static_cast<std::size_t>(k)]));
    EXPECT_LT(force_error, 1e-12 * scale) << "node forces differ from the consistent boundary load";
    std::printf("patch test (%s): stress error %.2e, node force error %.2e (stress scale %.2e)\n",
                to_string(strain), worst, force_error, scale);
  }
}

// A rigid rotation by 40°: the default (neo-Hookean) law gives no stress and, since the
// interfaces rotate with the cells, no force anywhere (round-off: 1e-12 of E·ε for ε = 1).
// The small-strain option is not objective: it reports a stress of order E(1 − cos θ).
TEST(FemObjectivity, RigidRotationGivesNoStress) {
  const RingMesh ring = small_ring();
  const double theta = 40.0 * M_PI / 180.0, c = std::cos(theta), s = std::sin(theta);
  const auto rotate = [&](double x, double y, double* u, double* v) {
    u[0] = (c - 1) * x - s * y, u[1] = s * x + (c - 1) * y;
    v[0] = v[1] = 0.0;
  };
  FemParameters p;
  FemModel model(ring, p, MPI_COMM_SELF);
  model.set_state(rotate);
  double stress = 0, force = 0;
  for (std::size_t e = 0; e < model.n_elements_local(); ++e)
    for (double v : model.element_cauchy_stress(e)) stress = std::max(stress, std::abs(v));
  for (std::size_t n = 0; n < model.fem_mesh().n_nodes(); ++n)
    force = std::max({force, std::abs(model.nodal_force(n, 0)), std::abs(model.nodal_force(n, 1))});
  EXPECT_LT(stress, 1e-12);
  EXPECT_LT(force, 1e-12);
  // The neo-Hookean energy is linear in tr E − ln J, whose O(1) parts cancel exactly for a
  // rotation: round-off 1e-16 of μ per unit area (1e-14 × μ × area allows for the sum).
  double area = 0;
  for (double a : ring.area) area += a;
  EXPECT_LT(model.elastic_energy() + model.cohesive_reversible_energy(),
            1e-14 * p.elastic.mu() * area);

  FemParameters linear;
  linear.elastic = elastic(BulkLaw::small_strain);
  FemModel small(ring, linear, MPI_COMM_SELF);
  small.set_state(rotate);
  double spurious = 0;
  for (std::size_t e = 0; e < small.n_elements_local(); ++e)
    spurious = std::max(spurious, std::abs(small.element_cauchy_stress(e)[0]));
  EXPECT_GT(spurious, 0.1 * (1 - c));
  std::printf("rotation by 40 deg: neo-Hookean stress %.2e, force %.2e; small strain stress %.3f\n",
              stress, force, spurious);
}

// The piston front in a 60 × 10 strip against the bar speed √(E_eff/ρ) of the plane-stress
// bulk softened by the elastic interfaces in series (uniform-stress, Reuss, estimate from the
// actual interfaces: 1/E_eff = 1/E + Σ L (n_x⁴ + n_x² n_y²/β²) / (K · area)). Tolerance 2 %
// (the bar): the front of a finite strip is dispersive and the Reuss estimate is a
// bound, both of order 1 %.
TEST(FemWaveSpeed, MatchesBarSpeedWithInterfaceCompliance) {
  FemParameters p;
  MeshParameters lattice;
  const double measured = measure_fem_wave_speed(p, lattice, 1);
  lattice.seed = 1001;
  const RingMesh strip = build_strip_mesh(lattice, 60.0, 10.0);
  FemModel model(strip, p, MPI_COMM_SELF);
  const FemMesh& fm = model.fem_mesh();
  double compliance_sum = 0;
  for (std::size_t l = 0; l < strip.n_links(); ++l) {
    if (!fm.link_has_interface[l]) continue;
    const Link& link = strip.links[l];
    const Vec2 d = link.edge_end - link.edge_begin;
    const double L = norm(d), nx = d.y / L, ny = -d.x / L;
    const double b2 = p.cohesive.beta * p.cohesive.beta;
    compliance_sum += L * (std::pow(nx, 4) + nx * nx * ny * ny / b2) / p.cohesive.stiffness;
  }
  double area = 0;
  for (double a : strip.area) area += a;
  const double E = p.elastic.young_modulus;
  const double E_eff = 1.0 / (1.0 / E + compliance_sum / area);
  const double predicted = std::sqrt(E_eff / p.density);
  std::printf(
      "wave speed: measured %.5f, bar speed %.5f, with interface compliance %.5f (E_eff/E = "
      "%.4f)\n",
      measured, std::sqrt(E / p.density), predicted, E_eff / E);
  EXPECT_NEAR(measured / predicted, 1.0, 0.02);
}

// An unbreakable ring (σ_c and G_c far above anything reached: the interfaces stay on their
// elastic branch) kicked radially conserves its energy: velocity Verlet is symplectic, so the
// error oscillates at O((ω dt)²) of the slow modes and does not drift. Bound 1e-4 (the issue's).
TEST(FemEnergy, UnbreakableRingConservesEnergy) {
  const RingMesh ring = small_ring(12.0, 0.3);
  FemParameters p;
  p.cohesive.sigma_c = 1e3;
  p.cohesive.G_c = 1e5;
  FemModel model(ring, p, MPI_COMM_SELF);
  model.set_radial_velocity_uniform(0.003);
  const double e0 = total_energy(model);
  const double period = 2 * M_PI * ring.outer_radius / 1.0;  // breathing period at c ≈ 1
  double drift = 0, elastic_max = 0;
  while (model.time() < 2 * period) {
    model.step();
    if (model.n_steps() % 50 == 0) {
      drift = std::max(drift, std::abs(total_energy(model) - e0) / e0);
      elastic_max = std::max(elastic_max, model.elastic_energy());
    }
  }
  std::printf(
      "unbreakable ring: %llu steps over two breathing periods, relative energy error %.2e, "
      "peak elastic/initial %.3f\n",
      static_cast<unsigned long long>(model.n_steps()), drift, elastic_max / e0);
  EXPECT_GT(elastic_max, 0.3 * e0);  // the energy really went back and forth
  EXPECT_LT(drift, 1e-4);
  EXPECT_EQ(model.n_links_broken(), 0u);
}

// The uniform kick with fem.kick = cell: every node of a cell moves at v0 along the radius
// through the cell's centre (the DEM's rigid-cell kick), the kinetic energy is ½ M v0² as with
// the kick per node. On a disc at a rate far into shattering (v0 = 5.5 v_e, the reference grid's
// highest rate) the kick per node collapses the triangles at the centre within t = 3 l0/v_e
// (X/|X| turns by 180° across the origin: docs/fem.md; on the reference disc, R = 30, at
// t = 0.8–1.4 whatever the time step), the kick per cell does not.
TEST(FemLoading, KickPerCellMovesEveryCellRigidlyAndSparesTheDiscCentre) {
  const RingMesh disc = small_ring(8.0, 1.0);
  const double v0 = 5.5;  // v_e ≈ 1 for the default bulk
  FemParameters p;
  p.kick_per_cell = true;
  FemModel cell_kick(disc, p, MPI_COMM_SELF);
  cell_kick.set_radial_velocity_uniform(v0);
  double mass = 0;
  for (double a : disc.area) mass += p.density * a;
  // The same ½ M v0² as the kick per node (the same lumped masses, every node at speed v0);
  // M is the Voronoi cells' ρ·area but for the corners fem.min_edge merges (3·10⁻⁵ here).
  FemParameters per_node = p;
  per_node.kick_per_cell = false;
  FemModel node_kick(disc, per_node, MPI_COMM_SELF);
  node_kick.set_radial_velocity_uniform(v0);
  EXPECT_NEAR(cell_kick.kinetic_energy(), node_kick.kinetic_energy(),
              1e-12 * node_kick.kinetic_energy());
  EXPECT_NEAR(cell_kick.kinetic_energy(), 0.5 * mass * v0 * v0, 1e-4 * mass * v0 * v0);
  std::vector<double> u, v;
  cell_kick.gather_nodal_state(u, v);
  const FemMesh& fm = cell_kick.fem_mesh();
  std::size_t checked = 0;
  for (std::size_t c = 0; c < fm.n_cells(); ++c) {
    const Vec2 centre = disc.centroid[c];
    const double r = std::hypot(centre.x, centre.y);
    for (std::size_t n = fm.cell_node_offset[c]; n < fm.cell_node_offset[c + 1]; ++n) {
      // The same velocity for every node of the cell, exactly.
      EXPECT_EQ(v[2 * n], v[2 * fm.cell_node_offset[c]]);
      EXPECT_EQ(v[2 * n + 1], v[2 * fm.cell_node_offset[c] + 1]);
      EXPECT_NEAR(std::hypot(v[2 * n], v[2 * n + 1]), v0, 1e-12 * v0);
    }
    // Along the cell's centre: the meshed cell's lumped-mass centre is the polygon's centroid
    // but for the corners that fem.min_edge merges (moves of < 0.1 l0), so 0.05 rad at r > 2.
    if (r > 2) {
      const std::size_t n = fm.cell_node_offset[c];
      const double cross = (centre.x * v[2 * n + 1] - centre.y * v[2 * n]) / (r * v0);
      EXPECT_LT(std::abs(cross), 0.05) << "cell " << c;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100u);

  const auto inverts_within = [&](bool per_cell, double t_end) {
    FemParameters q;
    q.kick_per_cell = per_cell;
    FemModel model(disc, q, MPI_COMM_SELF);
    model.set_radial_velocity_uniform(v0);
    while (model.time() < t_end) {
      model.step();
      if (model.element_inverted()) return true;
    }
    return false;
  };
  const double t_end = 3.0;  // [l0/v_e]: the collapse depends on the cells near the origin, not R
  EXPECT_TRUE(inverts_within(false, t_end));
  EXPECT_FALSE(inverts_within(true, t_end));
}

// Two unit squares joined by one interface of length 1, pulled apart slowly (ends at ±v):
// once the interface is fully separated the law has dissipated G_c × 1 exactly, and the
// energy balance W_ext = ΔE_kin + E_elastic + E_cohesive,rev + D closes to 1 % of G_c — the
// dissipation is what the integration actually spent, not only what the law books.
TEST(FemCohesive, SeparatingOneInterfaceDissipatesGcTimesLength) {
  const RingMesh pair = chain_mesh(2, 0.0, 1);
  FemParameters p;
  FemModel model(pair, p, MPI_COMM_SELF);
  const double v = 1e-4;
  model.prescribe_velocity([](double x, double) { return x < 1e-9; }, 0, -v);
  model.prescribe_velocity([](double x, double) { return x > 2 - 1e-9; }, 0, v);
  const double e0 = model.kinetic_energy();
  const double length = pair.links[0].length;
  while (model.n_links_broken() == 0 && model.time() < 1e3) model.step();
  ASSERT_EQ(model.n_links_broken(), 1u);
  for (int k = 0; k < 200; ++k) model.step();
  const double gc_length = p.cohesive.G_c * length;
  const double dissipated = model.dissipated_energy();
  const double balance = model.external_work() - (model.kinetic_energy() - e0) -
                         model.elastic_energy() - model.cohesive_reversible_energy();
  std::printf("one interface: G_c L = %.4e, booked %.4e, from the energy balance %.4e (%.2f %%)\n",
              gc_length, dissipated, balance, 100 * (balance / gc_length - 1));
  EXPECT_NEAR(dissipated / gc_length, 1.0, 1e-12);
  EXPECT_NEAR(balance / gc_length, 1.0, 0.01);
  EXPECT_EQ(model.link_intact()[0], 0);
}

// A bar one cell wide (a chain: removing k links leaves k + 1 pieces), stretched uniformly
// fast enough to break several interfaces: fragments = broken links + 1, and the fragments'
// masses add up to the bar's mass ρ·area (exact but for round-off).
TEST(FemFragments, StretchedBarCountsAndMasses) {
  const RingMesh bar = chain_mesh(16, 0.25, 7);
  FemParameters p;
  FemModel model(bar, p, MPI_COMM_SELF);
  const double rate = 0.001, center = 8.0;
  model.set_state([&](double x, double, double* u, double* v) {
    u[0] = u[1] = 0.0;
    v[0] = rate * (x - center), v[1] = 0.0;
  });
  while (model.time() < 60.0) model.step();
  std::vector<double> mass;
  std::vector<Vec2> position, velocity;
  model.cell_kinematics(mass, position, velocity);
  const FragmentAnalysis f =
      identify_fragments(bar, mass, model.link_intact(), &position, &velocity);
  double fragment_mass = 0;
  for (const Fragment& fr : f.fragments) fragment_mass += fr.mass;
  std::printf("stretched bar: %zu of %zu links broken, %zu fragments, mass %.12f of %.12f\n",
              model.n_links_broken(), bar.n_links(), f.fragments.size(), fragment_mass,
              p.density * bar.area_kept);
  EXPECT_GE(model.n_links_broken(), 2u);
  EXPECT_LT(model.n_links_broken(), bar.n_links());  // some links hold: pieces of several cells
  EXPECT_EQ(f.fragments.size(), model.n_links_broken() + 1);
  EXPECT_NEAR(fragment_mass / (p.density * bar.area_kept), 1.0, 1e-12);
}

// The node forces are the exact negative gradient of the stored energy (bulk + interfaces at
// fixed δmax) — including the terms from the interface frame turning with the edge — which is
// what makes the scheme conserve energy when faces slide and turn. Checked by central
// differences on a ring rotated by 30° with random openings and closings below δ0 (the elastic
// branch, so nothing is damaged while probing). Tolerance 1e-6 of the largest force: the
// difference step 1e-9 l0 leaves a truncation error ~1e-10 and round-off ~1e-9 relative.
TEST(FemEnergy, ForcesAreTheExactGradientOfTheEnergy) {
  const RingMesh ring = small_ring(8.0, 0.4);
  // St. Venant–Kirchhoff on the rotated ring (its energy is quadratic in E, so a rotation costs
  // no round-off); the neo-Hookean energy is linear in tr E − ln J, whose O(1) parts cancel for
  // a rotation with a round-off of 1e-16 μ per element — 1e-8 after the 1e-9 difference step —,
  // so it is checked unrotated.
  for (const auto& [law, angle] :
       {std::pair{BulkLaw::saint_venant_kirchhoff, 30.0}, std::pair{BulkLaw::neo_hookean, 0.0}}) {
    FemParameters p;
    p.elastic.law = law;
    p.cohesive.stiffness = 20.0;
    p.cohesive.contact_stiffness = 35.0;  // K_p ≠ K and β ≠ 1: the frame terms do not cancel
    p.cohesive.beta = 0.7;
    FemModel model(ring, p, MPI_COMM_SELF);
    const double theta = angle * M_PI / 180.0, c = std::cos(theta), sn = std::sin(theta);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> noise(-1.0, 1.0);
    const double amplitude = 0.2 * p.cohesive.sigma_c / p.cohesive.stiffness;
    const std::size_t n = model.fem_mesh().n_nodes();
    std::vector<double> u0(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = model.fem_mesh().node_x[i], y = model.fem_mesh().node_y[i];
      u0[2 * i] = (c - 1) * x - sn * y + amplitude * noise(rng);
      u0[2 * i + 1] = sn * x + (c - 1) * y + amplitude * noise(rng);
    }
    const auto set = [&](const std::vector<double>& u) {
      std::size_t node = 0;
      model.set_state([&](double, double, double* du, double* dv) {
        du[0] = u[2 * node], du[1] = u[2 * node + 1];
        dv[0] = dv[1] = 0.0;
        ++node;
      });
    };
    const auto energy = [&](const std::vector<double>& u) {
      set(u);
      return model.elastic_energy() + model.cohesive_reversible_energy();
    };
    set(u0);
    std::vector<double> f(2 * n);
    double f_max = 0;
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 2; ++k) {
        f[2 * i + static_cast<std::size_t>(k)] = model.nodal_force(i, k);
        f_max = std::max(f_max, std::abs(model.nodal_force(i, k)));
      }
    const double h = 1e-9;
    double worst = 0;
    std::uniform_int_distribution<std::size_t> pick(0, 2 * n - 1);
    for (int trial = 0; trial < 40; ++trial) {
      const std::size_t i = pick(rng);
      std::vector<double> up = u0, down = u0;
      up[i] += h, down[i] -= h;
      const double derivative = (energy(up) - energy(down)) / (2 * h);
      worst = std::max(worst, std::abs(-derivative - f[i]));
    }
    std::printf(
        "forces vs -dE/du by central differences (%s, rotated %.0f deg, 40 DoFs): worst "
        "difference %.2e of max force %.2e\n",
        to_string(law), angle, worst, f_max);
    EXPECT_LT(worst, 1e-6 * f_max) << to_string(law);
  }
}

// A step beyond the stability limit is detected in the step where the velocities stop being
// finite or overflow (Σv² = ∞), on its own (every step, not only at the samples). dt = 3 × 2/ω_max
// is far beyond the limit of the stiffest mode, whatever the margin of the bound (at most a factor
// √2).
TEST(FemStability, StepBeyondTheLimitIsDetected) {
  const RingMesh ring = small_ring();
  FemParameters p;
  // Welded links: a runaway cannot end by breaking every interface (fully separated faces meet
  // only the soft contact penalty, which is stable at this step).
  p.cohesive_enabled = false;
  FemModel model(ring, p, MPI_COMM_SELF);
  model.set_radial_velocity_uniform(1e-3);
  model.set_dt(3.0 * 2.0 / model.omega_max());
  std::uint64_t steps = 0;
  while (model.state_finite() && steps < 5000) model.step(), ++steps;
  EXPECT_FALSE(model.state_finite());
  const auto [speed, node] = model.fastest_node();
  // Flagged as a non-finite or overflowing state, or (the finite-strain laws) as an element
  // turned inside out by the runaway.
  EXPECT_TRUE(model.first_non_finite_node() >= 0 || speed > 1e100 ||
              model.first_inverted_element().element >= 0);
  EXPECT_GE(node, 0);
  std::printf("dt = 3 x 2/omega_max: flagged after %llu steps (fastest node %ld at %.2g)\n",
              static_cast<unsigned long long>(steps), node, speed);
}
