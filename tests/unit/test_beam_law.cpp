// SPDX-License-Identifier: GPL-3.0-or-later
// The Euler–Bernoulli beam law of the DEM against beam theory, its own energy (finite
// differences), the conservation laws, the breaking rule, the time-step bound and thread-count
// determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/polygon.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/dem/beam_kernel.hpp"
#include "ringfrag/dem/beam_law.hpp"
#include "ringfrag/dem/breaking_rule_registry.hpp"
#include "ringfrag/dem/gear_integrator.hpp"
#include "support/same_bits.hpp"

namespace {

using ringfrag::Vec2;
using ringfrag::dem::BeamParameters;
using ringfrag::dem::BeamSet;

constexpr double pi = 3.14159265358979323846;

using ringfrag::testing::same_bits;

/// The model's beam parameters with every beam at ε_th (beam.threshold_spread = 0): the tests of
/// the breaking rule's exact thresholds and of bit-identical per-beam results need them (the
/// default draws per-beam Weibull thresholds).
BeamParameters constant_thresholds() {
  BeamParameters p;
  p.threshold_spread = 0.0;
  return p;
}

/// Body state, one value per body.
struct State {
  std::vector<double> x, y, phi;
};

/// One beam between body 0 at the origin and body 1 at distance rest_length in direction
/// `direction` [rad], width w.
BeamSet single_beam(double rest_length, double direction, double width,
                    const BeamParameters& parameters = {}) {
  const int body_i = 0, body_j = 1;
  const double x0[2] = {0.0, rest_length * std::cos(direction)};
  const double y0[2] = {0.0, rest_length * std::sin(direction)};
  const double phi0[2] = {0.0, 0.0};
  return ringfrag::dem::build_beam_set(2, 1, &body_i, &body_j, &width, x0, y0, phi0, parameters);
}

/// The reference state of a two-body beam built by single_beam.
State reference_pair(double rest_length, double direction) {
  return {{0.0, rest_length * std::cos(direction)},
          {0.0, rest_length * std::sin(direction)},
          {0.0, 0.0}};
}

void compute(BeamSet& beams, const State& s) {
  ringfrag::dem::compute_beam_forces(beams, s.x.data(), s.y.data(), s.phi.data());
}

struct BodyForces {
  std::vector<double> fx, fy, torque;
};

BodyForces gather(const BeamSet& beams) {
  BodyForces f{std::vector<double>(beams.n_bodies), std::vector<double>(beams.n_bodies),
               std::vector<double>(beams.n_bodies)};
  ringfrag::dem::gather_beam_forces(beams, f.fx.data(), f.fy.data(), f.torque.data());
  return f;
}

double beam_energy(BeamSet& beams, const State& s) {
  compute(beams, s);
  return ringfrag::dem::total_beam_energy(beams);
}

/// A hand-made ring mesh: n_rings × n_sectors quadrilateral cells with straight edges between
/// radii r_in and r_out, cell index ring·n_sectors + sector; links across every shared edge.
ringfrag::RingMesh sector_mesh(int n_rings, int n_sectors, double r_in, double r_out) {
  ringfrag::RingMesh mesh;
  mesh.outer_radius = r_out;
  mesh.inner_radius = r_in;
  const double dr = (r_out - r_in) / n_rings;
  const double dtheta = 2.0 * pi / n_sectors;
  auto point = [&](int ring, int sector) {
    const double r = r_in + ring * dr;
    const double t = sector * dtheta;
    return Vec2{r * std::cos(t), r * std::sin(t)};
  };
  mesh.vertex_offset.push_back(0);
  for (int ring = 0; ring < n_rings; ++ring) {
    for (int sector = 0; sector < n_sectors; ++sector) {
      const Vec2 v[4] = {point(ring, sector), point(ring + 1, sector), point(ring + 1, sector + 1),
                         point(ring, sector + 1)};  // counter-clockwise
      mesh.vertices.insert(mesh.vertices.end(), v, v + 4);
      mesh.vertex_offset.push_back(mesh.vertices.size());
      const auto m = ringfrag::polygon_moments(v, 4);
      mesh.area.push_back(m.area);
      mesh.centroid.push_back(m.centroid);
      mesh.polar_moment.push_back(m.polar_moment);
      mesh.on_inner_surface.push_back(ring == 0);
      mesh.on_outer_surface.push_back(ring == n_rings - 1);
      mesh.generator.push_back(m.centroid);
    }
  }
  auto id = [&](int ring, int sector) { return ring * n_sectors + (sector % n_sectors); };
  auto add_link = [&](int a, int b, Vec2 p, Vec2 q) {
    ringfrag::Link link;
    link.cell_a = std::min(a, b);
    link.cell_b = std::max(a, b);
    link.edge_begin = p;
    link.edge_end = q;
    link.length = ringfrag::norm(q - p);
    mesh.links.push_back(link);
  };
  for (int ring = 0; ring < n_rings; ++ring) {
    for (int sector = 0; sector < n_sectors; ++sector) {
      add_link(id(ring, sector), id(ring, sector + 1), point(ring, sector + 1),
               point(ring + 1, sector + 1));
      if (ring + 1 < n_rings) {
        add_link(id(ring, sector), id(ring + 1, sector), point(ring + 1, sector),
                 point(ring + 1, sector + 1));
      }
    }
  }
  return mesh;
}

/// Reference state of a mesh: centroids, φ = 0.
State mesh_reference(const ringfrag::RingMesh& mesh) {
  State s;
  for (const Vec2& c : mesh.centroid) {
    s.x.push_back(c.x);
    s.y.push_back(c.y);
    s.phi.push_back(0.0);
  }
  return s;
}

/// The reference state, rigidly rotated by `angle` about `pivot` and shifted by `shift`, with
/// random deformations of size `position_noise` [l0] and `angle_noise` [rad] added.
State moved(const State& reference, double angle, Vec2 pivot, Vec2 shift, double position_noise,
            double angle_noise, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  State s = reference;
  const double c = std::cos(angle), sn = std::sin(angle);
  for (std::size_t k = 0; k < s.x.size(); ++k) {
    const double dx = reference.x[k] - pivot.x, dy = reference.y[k] - pivot.y;
    s.x[k] = pivot.x + shift.x + c * dx - sn * dy + position_noise * unit(engine);
    s.y[k] = pivot.y + shift.y + sn * dx + c * dy + position_noise * unit(engine);
    s.phi[k] = reference.phi[k] + angle + angle_noise * unit(engine);
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// The branch-free atan2 the kernel uses.

TEST(Atan2Branchless, MatchesStdAtan2ToAFewUlp) {
  // The reduction (one division, a rounded tan(π/8) offset) and the Horner sum each round a few
  // times; 4 ulp of the result (relative to max(|angle|, 2^-1022)) is the stated accuracy.
  std::mt19937_64 engine(3);
  std::uniform_real_distribution<double> angle(-pi, pi);
  std::uniform_real_distribution<double> log_radius(-30.0, 30.0);
  double worst_ulp = 0.0;
  auto check = [&](double y, double x) {
    const double expected = std::atan2(y, x);
    const double got = ringfrag::dem::atan2_branchless(y, x);
    const double ulp = std::max(std::abs(expected), std::numeric_limits<double>::min()) *
                       std::numeric_limits<double>::epsilon();
    worst_ulp = std::max(worst_ulp, std::abs(got - expected) / ulp);
  };
  for (int k = 0; k < 200000; ++k) {
    const double t = angle(engine);
    const double r = std::exp(log_radius(engine));
    check(r * std::sin(t), r * std::cos(t));
  }
  // Tiny angles (the common case in the kernel) and the reduction's seams and quadrant edges.
  for (double t = 1e-300; t < 1.0; t *= 1.37) {
    check(t, 1.0);
    check(-t, 1.0);
    check(t, -1.0);
    check(1.0, t);
  }
  for (const double t : {pi / 16, 3 * pi / 16, pi / 4, pi / 2, 3 * pi / 4, pi}) {
    for (const double eps : {-1e-15, 0.0, 1e-15}) check(std::sin(t + eps), std::cos(t + eps));
  }
  EXPECT_LE(worst_ulp, 4.0);
  EXPECT_EQ(ringfrag::dem::atan2_branchless(0.0, 0.0), 0.0);
  EXPECT_EQ(ringfrag::dem::atan2_branchless(0.0, -1.0), pi);
  EXPECT_EQ(ringfrag::dem::atan2_branchless(-0.0, -1.0), -pi);
  EXPECT_EQ(ringfrag::dem::atan2_branchless(1.0, 0.0), 0.5 * pi);
  std::printf("atan2_branchless: worst error %.2f ulp\n", worst_ulp);
}

// ---------------------------------------------------------------------------------------------
// A single beam against Euler–Bernoulli theory.

TEST(BeamLaw, BuilderSetsTheBeamProperties) {
  const double rest_length = 1.1, width = 0.7;
  const BeamSet beams = single_beam(rest_length, 0.4, width);
  ASSERT_EQ(beams.size(), 1u);
  EXPECT_NEAR(beams.rest_length[0], rest_length, 1e-15);  // one hypot of rounded coordinates
  EXPECT_DOUBLE_EQ(beams.area[0], width);
  EXPECT_DOUBLE_EQ(beams.second_moment[0], width * width * width / 12.0);
  EXPECT_DOUBLE_EQ(beams.axial_stiffness[0], width);
  EXPECT_NEAR(beams.bending_stiffness[0], width * width * width / 12.0 / rest_length, 1e-16);
  EXPECT_EQ(beams.n_intact, 1u);
  EXPECT_EQ(beams.adjacency_offset, (std::vector<std::size_t>{0, 1, 2}));
}

TEST(BeamLaw, PureAxialStretchGivesAxialForceOnly) {
  // A beam along 0.4 rad stretched (and compressed) along its axis: F_j = −EAε e, no moment.
  const double rest_length = 1.1, direction = 0.4, width = 0.7;
  const double ea = width;
  for (const double strain : {1e-3, -2e-3}) {
    BeamSet beams = single_beam(rest_length, direction, width);
    State s = reference_pair(rest_length, direction);
    s.x[1] *= 1.0 + strain;
    s.y[1] *= 1.0 + strain;
    compute(beams, s);
    const double ex = std::cos(direction), ey = std::sin(direction);
    const double force = ea * strain;
    // Round-off: ε = (L − L0)/L0 from rounded coordinates carries an absolute error ~1e-16, i.e.
    // ~1e-13 relative to ε = 1e-3; 1e-11 relative leaves room.
    EXPECT_NEAR(beams.force_x_j[0], -force * ex, 1e-11 * std::abs(force));
    EXPECT_NEAR(beams.force_y_j[0], -force * ey, 1e-11 * std::abs(force));
    // The beam line does not turn: β is round-off (~1e-16 rad), so the moments are ~EI/L0·1e-16.
    EXPECT_NEAR(beams.torque_i[0], 0.0, 1e-15);
    EXPECT_NEAR(beams.torque_j[0], 0.0, 1e-15);
    const double energy = 0.5 * ea * rest_length * strain * strain;
    EXPECT_NEAR(beams.energy[0], energy, 1e-10 * energy);  // ε² doubles the relative error
    const BodyForces f = gather(beams);
    EXPECT_EQ(f.fx[0], -beams.force_x_j[0]);  // exactly opposite by construction
    EXPECT_EQ(f.fy[0], -beams.force_y_j[0]);
    EXPECT_EQ(f.fx[1], beams.force_x_j[0]);
  }
}

TEST(BeamLaw, EndRotationsGiveBeamEndMomentsAndShear) {
  // Ends rotated by (Θi, Θj) with the centroids in place (β = 0):
  // Mi = (EI/L0)(4Θi + 2Θj), Mj = (EI/L0)(2Θi + 4Θj), shear (Mi + Mj)/L along n.
  const double rest_length = 0.9, direction = -2.0, width = 0.55;
  const double ei_over_l = width * width * width / 12.0 / rest_length;
  const double theta_i = 0.013, theta_j = -0.031;
  BeamSet beams = single_beam(rest_length, direction, width);
  State s = reference_pair(rest_length, direction);
  s.phi = {theta_i, theta_j};
  compute(beams, s);
  const double moment_i = ei_over_l * (4 * theta_i + 2 * theta_j);
  const double moment_j = ei_over_l * (2 * theta_i + 4 * theta_j);
  const double shear = (moment_i + moment_j) / rest_length;
  const double nx = -std::sin(direction), ny = std::cos(direction);
  // Round-off only (a few operations on O(1) numbers; β ~ 1e-16 next to Θ ~ 1e-2): 1e-12.
  EXPECT_NEAR(beams.torque_i[0], -moment_i, 1e-12 * std::abs(moment_i));
  EXPECT_NEAR(beams.torque_j[0], -moment_j, 1e-12 * std::abs(moment_j));
  EXPECT_NEAR(beams.force_x_j[0], shear * nx, 1e-12 * std::abs(shear));
  EXPECT_NEAR(beams.force_y_j[0], shear * ny, 1e-12 * std::abs(shear));
  const double energy = 2 * ei_over_l * (theta_i * theta_i + theta_i * theta_j + theta_j * theta_j);
  EXPECT_NEAR(beams.energy[0], energy, 1e-12 * energy);
}

TEST(BeamLaw, ClampedBeamRotatedAtOneEndGivesShear6EIThetaOverL2) {
  // Body i clamped, body j turned by θ in place: Θi = 0, Θj = θ → the shear on j is 6EIθ/L0²
  // (and Mi = 2EIθ/L0, Mj = 4EIθ/L0: the carry-over factor ½ of a fixed-end beam).
  const double rest_length = 1.2, width = 0.8, theta = 1e-3;
  const double ei = width * width * width / 12.0;
  BeamSet beams = single_beam(rest_length, 0.0, width);
  State s = reference_pair(rest_length, 0.0);
  s.phi[1] = theta;
  compute(beams, s);
  const double shear = 6 * ei * theta / (rest_length * rest_length);
  EXPECT_NEAR(beams.force_y_j[0], shear, 1e-12 * shear);  // round-off only
  EXPECT_NEAR(beams.force_x_j[0], 0.0, 1e-18);
  EXPECT_NEAR(beams.torque_i[0], -2 * ei * theta / rest_length, 1e-12 * shear);
  EXPECT_NEAR(beams.torque_j[0], -4 * ei * theta / rest_length, 1e-12 * shear);
}

TEST(BeamLaw, CantileverTipLoadDeflectionAndRotationMatchEulerBernoulli) {
  // A cantilever (i clamped) whose free end j is deflected by δ and left free to turn (zero end
  // moment) carries the tip load P = 3EIδ/L³ with the tip rotation θ = 3δ/(2L). In the model:
  // put j at angle β on the circle of radius L0 (no stretch, δ = L0 sin β) and φj = 3β/2.
  const double rest_length = 1.3, width = 0.6, beta = 2e-4;
  const double ei = width * width * width / 12.0;
  BeamSet beams = single_beam(rest_length, 0.0, width);
  State s = reference_pair(rest_length, 0.0);
  s.x[1] = rest_length * std::cos(beta);
  s.y[1] = rest_length * std::sin(beta);
  s.phi[1] = 1.5 * beta;
  compute(beams, s);
  // The free end carries no moment (round-off relative to the clamp moment).
  const double clamp_moment = 3 * ei * beta / rest_length;
  EXPECT_NEAR(beams.torque_j[0], 0.0, 1e-12 * clamp_moment);
  EXPECT_NEAR(beams.torque_i[0], clamp_moment, 1e-12 * clamp_moment);  // Mi = −3EIβ/L0
  // Transverse force on j (restoring, along −n) against the linear cantilever formula: the
  // model is geometrically exact, linear theory differs by O(β²) = 4e-8 relative.
  const double deflection = rest_length * std::sin(beta);
  const double tip_load = 3 * ei * deflection / std::pow(rest_length, 3);
  const double nx = -std::sin(beta), ny = std::cos(beta);
  const double transverse = beams.force_x_j[0] * nx + beams.force_y_j[0] * ny;
  EXPECT_NEAR(transverse, -tip_load, 1e-7 * tip_load);
  const double axial = beams.force_x_j[0] * std::cos(beta) + beams.force_y_j[0] * std::sin(beta);
  EXPECT_NEAR(axial, 0.0, 1e-12 * tip_load);  // L = L0: no axial force

  // Guided end (φj = 0): the fixed–guided stiffness 12EI/L³.
  s.phi[1] = 0.0;
  compute(beams, s);
  const double guided = beams.force_x_j[0] * nx + beams.force_y_j[0] * ny;
  EXPECT_NEAR(guided, -12 * ei * deflection / std::pow(rest_length, 3), 1e-7 * 4 * tip_load);
}

// ---------------------------------------------------------------------------------------------
// Forces are the exact negative gradient of the energy.

TEST(BeamLaw, ForcesAreTheNegativeGradientOfTheEnergy) {
  // A ring of 3 × 10 cells (50 beams), rigidly turned by large angles (beyond π too, so the
  // Θ wrap is exercised) and deformed randomly (ε, Θ up to ~1e-2). Central differences with
  // step h = 1e-6: truncation ~h²·U''' / U' ~ 1e-12, round-off ~1e-16·U/h ~ 1e-12 relative to
  // the force scale; 1e-6 relative to the largest force component is a safe margin that still
  // catches any wrong term (a missing shear term or a wrong sign is O(1)).
  const ringfrag::RingMesh mesh = sector_mesh(3, 10, 4.0, 7.0);
  const State reference = mesh_reference(mesh);
  for (const double angle : {0.0, 1.3, -2.9, 4.0, 12.5}) {
    BeamSet beams = ringfrag::dem::build_beam_set(mesh, {});
    State s = moved(reference, angle, {0.5, -0.3}, {3.0, 1.0}, 5e-3, 1e-2, 17);
    compute(beams, s);
    const BodyForces f = gather(beams);
    double scale = 0.0;
    for (std::size_t k = 0; k < beams.n_bodies; ++k) {
      scale = std::max({scale, std::abs(f.fx[k]), std::abs(f.fy[k]), std::abs(f.torque[k])});
    }
    ASSERT_GT(scale, 0.0);
    const double h = 1e-6;
    for (std::size_t k = 0; k < beams.n_bodies; ++k) {
      for (int dof = 0; dof < 3; ++dof) {
        std::vector<double>& q = dof == 0 ? s.x : dof == 1 ? s.y : s.phi;
        const double saved = q[k];
        q[k] = saved + h;
        const double u_plus = beam_energy(beams, s);
        q[k] = saved - h;
        const double u_minus = beam_energy(beams, s);
        q[k] = saved;
        const double numeric = -(u_plus - u_minus) / (2 * h);
        const double analytic = dof == 0 ? f.fx[k] : dof == 1 ? f.fy[k] : f.torque[k];
        EXPECT_NEAR(analytic, numeric, 1e-6 * scale)
            << "angle " << angle << " body " << k << " dof " << dof;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Objectivity and the conservation laws.

TEST(BeamLaw, RigidMotionGivesNoForceAndNoEnergy) {
  // The undeformed ring turned by any angle (beyond ±π too) and shifted: no strain, Θ = 0.
  // Round-off: the moved coordinates (|x| ≲ 13) and angles (|φ| ≤ 100) carry errors of a few
  // ulp, δ ≈ 4·10⁻¹⁵ l0 and rad, which the stiffest beam turns into forces k_max·δ with
  // k_max = max(EA/L0 + 12EI/L0³) (the outer chords of this mesh are wide: k_max ≈ 80). Bound:
  // 10·ε_mach·13·k_max for forces, its square over k_max for energies.
  const ringfrag::RingMesh mesh = sector_mesh(3, 10, 4.0, 7.0);
  const State reference = mesh_reference(mesh);
  for (const double angle : {0.0, 0.7, 2.9, -3.1, 3.3, 10.0, -100.0}) {
    BeamSet beams = ringfrag::dem::build_beam_set(mesh, {});
    double k_max = 0.0;
    for (std::size_t b = 0; b < beams.size(); ++b) {
      const double inv_l = beams.inv_rest_length[b];
      k_max = std::max(k_max, beams.axial_stiffness[b] * inv_l +
                                  12 * beams.bending_stiffness[b] * inv_l * inv_l);
    }
    const double tolerance = 10 * std::numeric_limits<double>::epsilon() * 13.0 * k_max;
    compute(beams, moved(reference, angle, {1.0, 2.0}, {-4.0, 0.5}, 0.0, 0.0, 1));
    const BodyForces f = gather(beams);
    for (std::size_t k = 0; k < beams.n_bodies; ++k) {
      EXPECT_NEAR(f.fx[k], 0.0, tolerance) << "angle " << angle;
      EXPECT_NEAR(f.fy[k], 0.0, tolerance) << "angle " << angle;
      EXPECT_NEAR(f.torque[k], 0.0, tolerance) << "angle " << angle;
    }
    EXPECT_LT(ringfrag::dem::total_beam_energy(beams),
              static_cast<double>(beams.size()) * tolerance * tolerance / k_max)
        << "angle " << angle;
    EXPECT_LT(*std::max_element(beams.breaking_measure.begin(), beams.breaking_measure.end()),
              1e-10)
        << "angle " << angle;
    EXPECT_EQ(beams.n_over_threshold, 0u);
    double dissipated = 0.0;
    EXPECT_EQ(ringfrag::dem::apply_breaking(beams, dissipated, nullptr), 0u);
    EXPECT_EQ(dissipated, 0.0);
  }
}

TEST(BeamLaw, DeformedStateTurnedRigidlyGivesRotatedForcesSameEnergy) {
  // Objectivity beyond the rest state: rotating a deformed state by α rotates every force by α
  // and leaves torques and energy unchanged. Round-off only, relative to the force scale: the
  // rotated coordinates differ at 1e-15, against deformations of 1e-3 → 1e-10 relative.
  const ringfrag::RingMesh mesh = sector_mesh(3, 10, 4.0, 7.0);
  const State reference = mesh_reference(mesh);
  const State deformed = moved(reference, 0.0, {0, 0}, {0, 0}, 2e-3, 5e-3, 5);
  BeamSet beams = ringfrag::dem::build_beam_set(mesh, {});
  compute(beams, deformed);
  const BodyForces f0 = gather(beams);
  const double u0 = ringfrag::dem::total_beam_energy(beams);
  double scale = 0.0;
  for (std::size_t k = 0; k < beams.n_bodies; ++k) {
    scale = std::max({scale, std::abs(f0.fx[k]), std::abs(f0.fy[k]), std::abs(f0.torque[k])});
  }
  for (const double alpha : {0.5, -2.5, 3.5}) {
    State turned = deformed;
    const double c = std::cos(alpha), sn = std::sin(alpha);
    for (std::size_t k = 0; k < beams.n_bodies; ++k) {
      turned.x[k] = c * deformed.x[k] - sn * deformed.y[k];
      turned.y[k] = sn * deformed.x[k] + c * deformed.y[k];
      turned.phi[k] = deformed.phi[k] + alpha;
    }
    compute(beams, turned);
    const BodyForces f = gather(beams);
    for (std::size_t k = 0; k < beams.n_bodies; ++k) {
      EXPECT_NEAR(f.fx[k], c * f0.fx[k] - sn * f0.fy[k], 1e-9 * scale);
      EXPECT_NEAR(f.fy[k], sn * f0.fx[k] + c * f0.fy[k], 1e-9 * scale);
      EXPECT_NEAR(f.torque[k], f0.torque[k], 1e-9 * scale);
    }
    EXPECT_NEAR(ringfrag::dem::total_beam_energy(beams), u0, 1e-9 * u0);
  }
}

TEST(BeamLaw, NewtonsThirdLawAndZeroTotalTorqueAboutTheOrigin) {
  // Linear and angular momentum: Σ F = 0 and Σ (x × F + τ) = 0 over all bodies. Per beam F_i =
  // −F_j exactly; d × F_j + τi + τj = 0 holds to round-off of products of |x| ≲ 12 and |F|, so
  // the bounds are 1e-13 of Σ|F| and of Σ(|x||F| + |τ|).
  const ringfrag::RingMesh mesh = sector_mesh(3, 10, 4.0, 7.0);
  const State reference = mesh_reference(mesh);
  BeamSet beams = ringfrag::dem::build_beam_set(mesh, {});
  const State s = moved(reference, 2.0, {0.0, 0.0}, {2.0, 3.0}, 5e-3, 1e-2, 23);
  compute(beams, s);
  const BodyForces f = gather(beams);
  double sum_fx = 0, sum_fy = 0, sum_abs_f = 0, angular = 0, sum_abs_angular = 0;
  for (std::size_t k = 0; k < beams.n_bodies; ++k) {
    sum_fx += f.fx[k];
    sum_fy += f.fy[k];
    sum_abs_f += std::abs(f.fx[k]) + std::abs(f.fy[k]);
    const double about_origin = s.x[k] * f.fy[k] - s.y[k] * f.fx[k] + f.torque[k];
    angular += about_origin;
    sum_abs_angular +=
        std::abs(s.x[k] * f.fy[k]) + std::abs(s.y[k] * f.fx[k]) + std::abs(f.torque[k]);
  }
  ASSERT_GT(sum_abs_f, 0.0);
  EXPECT_NEAR(sum_fx, 0.0, 1e-13 * sum_abs_f);
  EXPECT_NEAR(sum_fy, 0.0, 1e-13 * sum_abs_f);
  EXPECT_NEAR(angular, 0.0, 1e-13 * sum_abs_angular);
}

// ---------------------------------------------------------------------------------------------
// Breaking.

/// A single beam (L0 = 1, along x) with strain ε and end rotations (Θi, Θj) imposed directly.
State strained_pair(double strain, double theta_i, double theta_j) {
  return {{0.0, 1.0 + strain}, {0.0, 0.0}, {theta_i, theta_j}};
}

TEST(BeamBreaking, BreaksExactlyWhenTheRuleExceedsOne) {
  // Combined rule (ε/ε_th)² + max(|Θi|,|Θj|)/Θ_th: with ε = 0.6 ε_th the strain term is 0.36, so
  // the beam breaks when max|Θ| passes 0.64 Θ_th. Margins ±1e-9 relative are far above the
  // round-off of the measure (~1e-13: ε from L − L0 with L0 = 1) and far below anything physical.
  const BeamParameters p = constant_thresholds();  // ε_th = 0.003, Θ_th = 0.05
  for (const double side : {-1.0, 1.0}) {
    for (const double margin : {1.0 - 1e-9, 1.0 + 1e-9}) {
      BeamSet beams = single_beam(1.0, 0.0, 0.5, p);
      const double theta = side * 0.64 * p.theta_th * margin;
      compute(beams, strained_pair(0.6 * p.eps_th, 0.3 * theta, theta));
      EXPECT_NEAR(beams.breaking_measure[0], 0.36 + 0.64 * margin, 1e-12);
      double dissipated = 0.0;
      std::vector<int> broken;
      const double energy = beams.energy[0];
      const std::size_t n = ringfrag::dem::apply_breaking(beams, dissipated, &broken);
      if (margin < 1.0) {
        EXPECT_EQ(n, 0u);
        EXPECT_EQ(beams.intact[0], 1);
        EXPECT_EQ(dissipated, 0.0);
        EXPECT_TRUE(broken.empty());
      } else {
        EXPECT_EQ(n, 1u);
        EXPECT_EQ(beams.intact[0], 0);
        EXPECT_EQ(beams.n_intact, 0u);
        EXPECT_EQ(broken, std::vector<int>{0});
        EXPECT_EQ(dissipated, energy);  // exactly the energy it held
        EXPECT_GT(energy, 0.0);
        EXPECT_EQ(ringfrag::dem::total_beam_energy(beams), 0.0);
      }
    }
  }
}

TEST(BeamBreaking, PureStrainAndPureRotationThresholds) {
  const BeamParameters p = constant_thresholds();
  struct Case {
    double strain, theta_i, theta_j;
    bool breaks;
  };
  const Case cases[] = {
      {p.eps_th * (1 - 1e-9), 0, 0, false},   {p.eps_th * (1 + 1e-9), 0, 0, true},
      {-p.eps_th * (1 - 1e-9), 0, 0, false},  {-p.eps_th * (1 + 1e-9), 0, 0, true},
      {0, p.theta_th * (1 - 1e-9), 0, false}, {0, 0, -p.theta_th * (1 + 1e-9), true},
  };
  for (const Case& c : cases) {
    BeamSet beams = single_beam(1.0, 0.0, 0.5, p);
    compute(beams, strained_pair(c.strain, c.theta_i, c.theta_j));
    double dissipated = 0.0;
    EXPECT_EQ(ringfrag::dem::apply_breaking(beams, dissipated) == 1, c.breaks)
        << c.strain << " " << c.theta_i << " " << c.theta_j;
  }
}

TEST(BeamBreaking, TensionOnlyIgnoresCompression) {
  BeamParameters p = constant_thresholds();
  p.tension_only = true;
  // Compression at 3 ε_th: (−3)² = 9 > 1 would break it, but only tension counts.
  BeamSet beams = single_beam(1.0, 0.0, 0.5, p);
  compute(beams, strained_pair(-3 * p.eps_th, 0.0, 0.0));
  EXPECT_EQ(beams.breaking_measure[0], 0.0);
  EXPECT_GT(beams.energy[0], 0.0);  // the energy still counts the compression
  double dissipated = 0.0;
  EXPECT_EQ(ringfrag::dem::apply_breaking(beams, dissipated), 0u);
  // Compression plus rotation: only the rotation term counts.
  compute(beams, strained_pair(-3 * p.eps_th, 0.0, 0.5 * p.theta_th));
  EXPECT_NEAR(beams.breaking_measure[0], 0.5, 1e-12);  // round-off of Θ/Θ_th
  // Tension still breaks.
  compute(beams, strained_pair(1.01 * p.eps_th, 0.0, 0.0));
  EXPECT_EQ(ringfrag::dem::apply_breaking(beams, dissipated), 1u);
  // Without the option the same compression breaks the beam.
  BeamSet plain = single_beam(1.0, 0.0, 0.5);
  compute(plain, strained_pair(-3 * p.eps_th, 0.0, 0.0));
  EXPECT_EQ(ringfrag::dem::apply_breaking(plain, dissipated), 1u);
}

TEST(BeamBreaking, BrokenBeamsStayBrokenAndContributeNothing) {
  // Break a third of the ring's beams by hand, deform, and compare with a network built
  // without them: per-body forces and energy must agree exactly (the broken beams add +0.0).
  const ringfrag::RingMesh mesh = sector_mesh(3, 10, 4.0, 7.0);
  ringfrag::RingMesh reduced = mesh;
  reduced.links.clear();
  BeamSet beams = ringfrag::dem::build_beam_set(mesh, {});
  for (std::size_t b = 0; b < mesh.n_links(); ++b) {
    if (b % 3 == 0) {
      ringfrag::dem::set_beam_intact(beams, b, false);
    } else {
      reduced.links.push_back(mesh.links[b]);
    }
  }
  EXPECT_EQ(beams.n_intact, reduced.n_links());
  BeamSet reference_beams = ringfrag::dem::build_beam_set(reduced, {});
  // Deformation that would break everything (ε ~ 0.1) if it were counted.
  const State s = moved(mesh_reference(mesh), 0.3, {0, 0}, {0, 0}, 0.3, 0.2, 9);
  compute(beams, s);
  compute(reference_beams, s);
  const BodyForces f = gather(beams), g = gather(reference_beams);
  for (std::size_t k = 0; k < beams.n_bodies; ++k) {
    EXPECT_DOUBLE_EQ(f.fx[k], g.fx[k]);  // same beams summed in the same order
    EXPECT_DOUBLE_EQ(f.fy[k], g.fy[k]);
    EXPECT_DOUBLE_EQ(f.torque[k], g.torque[k]);
  }
  for (std::size_t b = 0; b < mesh.n_links(); b += 3) {
    EXPECT_EQ(beams.force_x_j[b], 0.0);
    EXPECT_EQ(beams.energy[b], 0.0);
    EXPECT_EQ(beams.breaking_measure[b], 0.0);
  }
  EXPECT_DOUBLE_EQ(ringfrag::dem::total_beam_energy(beams),
                   ringfrag::dem::total_beam_energy(reference_beams));
  // Breaking is for good: everything over the threshold breaks, and a return to the rest
  // state brings none of it back.
  double dissipated = 0.0;
  std::vector<int> broken;
  const double held = ringfrag::dem::total_beam_energy(beams);
  const std::size_t n = ringfrag::dem::apply_breaking(beams, dissipated, &broken);
  EXPECT_EQ(n, reduced.n_links());
  EXPECT_TRUE(std::is_sorted(broken.begin(), broken.end()));
  EXPECT_NEAR(dissipated, held, 1e-12 * held);  // the same sum in the same order, round-off
  compute(beams, mesh_reference(mesh));
  EXPECT_EQ(beams.n_intact, 0u);
  EXPECT_EQ(ringfrag::dem::total_beam_energy(beams), 0.0);
}

TEST(BeamBreaking, PerBeamThresholdsFollowTheDocumentedLaws) {
  const ringfrag::RingMesh mesh = sector_mesh(20, 400, 100.0, 120.0);  // 15 600 beams
  BeamParameters p = constant_thresholds();
  // Off: every beam has ε_th.
  const BeamSet off = ringfrag::dem::build_beam_set(mesh, p);
  for (const double t : off.eps_th) ASSERT_EQ(t, p.eps_th);
  // Weibull with s = 1/m = 0.2: mean ε_th, CV² = Γ(1+2s)/Γ(1+s)² − 1. With n = 15 600 draws the
  // standard error of the mean is CV/√n ≈ 0.19 %, of the CV ≈ 0.6 % of it: 4 σ bounds.
  p.threshold_spread = 0.2;
  p.threshold_seed = 42;
  const BeamSet weibull = ringfrag::dem::build_beam_set(mesh, p);
  const double n = static_cast<double>(weibull.size());
  double mean = 0.0, square = 0.0;
  for (const double t : weibull.eps_th) {
    ASSERT_GT(t, 0.0);
    mean += t / n;
    square += t * t / n;
  }
  const double s = p.threshold_spread;
  const double cv = std::sqrt(std::tgamma(1 + 2 * s) / std::pow(std::tgamma(1 + s), 2) - 1);
  const double measured_cv = std::sqrt(square - mean * mean) / mean;
  EXPECT_NEAR(mean, p.eps_th, 4 * cv / std::sqrt(n) * p.eps_th);
  EXPECT_NEAR(measured_cv, cv, 4 * 0.6e-2 * cv);
  for (std::size_t b = 0; b < weibull.size(); ++b) {
    EXPECT_DOUBLE_EQ(weibull.inv_eps_th[b], 1.0 / weibull.eps_th[b]);
  }
  // Same seed → same thresholds; another seed → others.
  EXPECT_EQ(ringfrag::dem::build_beam_set(mesh, p).eps_th, weibull.eps_th);
  p.threshold_seed = 43;
  EXPECT_NE(ringfrag::dem::build_beam_set(mesh, p).eps_th, weibull.eps_th);
  // Uniform with half-width 0.3: inside [0.7, 1.3] ε_th, mean ε_th (σ = 0.3/√3 ε_th, 4 σ/√n).
  p.threshold_distribution = ringfrag::dem::ThresholdDistribution::uniform;
  p.threshold_spread = 0.3;
  const BeamSet uniform = ringfrag::dem::build_beam_set(mesh, p);
  mean = 0.0;
  for (const double t : uniform.eps_th) {
    ASSERT_GE(t, 0.7 * p.eps_th);
    ASSERT_LE(t, 1.3 * p.eps_th);
    mean += t / n;
  }
  EXPECT_NEAR(mean, p.eps_th, 4 * 0.3 / std::sqrt(3.0) / std::sqrt(n) * p.eps_th);
  // The per-beam threshold is the one the rule uses: a beam just below its own ε_th survives,
  // just above it breaks (±1e-6 relative: above round-off, below the spread of the thresholds).
  for (const double margin : {1.0 - 1e-6, 1.0 + 1e-6}) {
    BeamSet beam = single_beam(1.0, 0.0, 0.5, p);
    ASSERT_NE(beam.eps_th[0], p.eps_th);
    compute(beam, strained_pair(beam.eps_th[0] * margin, 0.0, 0.0));
    double dissipated = 0.0;
    EXPECT_EQ(ringfrag::dem::apply_breaking(beam, dissipated), margin > 1.0 ? 1u : 0u);
  }
}

/// A toy breaking rule defined here, not in dem/: a beam breaks when ε > limit, whatever its
/// end rotations. It plugs into the kernel through the template compute_beam_forces.
struct StrainAboveLimit {
  double limit;
  double measure(std::ptrdiff_t, double strain, double, double) const { return strain / limit; }
};

/// A straight chain of n_beams + 1 bodies along x, spacing 1, width 1, beam b joining b and b+1.
BeamSet straight_chain(std::size_t n_beams) {
  std::vector<int> body_i(n_beams), body_j(n_beams);
  std::vector<double> width(n_beams, 1.0), x0(n_beams + 1), y0(n_beams + 1, 0.0),
      phi0(n_beams + 1, 0.0);
  for (std::size_t b = 0; b < n_beams; ++b) {
    body_i[b] = static_cast<int>(b);
    body_j[b] = static_cast<int>(b + 1);
  }
  for (std::size_t k = 0; k <= n_beams; ++k) x0[k] = static_cast<double>(k);
  return ringfrag::dem::build_beam_set(n_beams + 1, n_beams, body_i.data(), body_j.data(),
                                       width.data(), x0.data(), y0.data(), phi0.data(),
                                       constant_thresholds());
}

TEST(BeamBreaking, AToyBreakingRulePlugsIntoTheKernel) {
  // Five beams with strains 0.001, 0.004, −0.02, 0.0021, 0.0019 and the last body turned by
  // 0.2 rad. The toy rule (ε > 0.002) must break exactly beams 1 and 3; the model's rule
  // (ε_th = 0.003, Θ_th = 0.05, compression counts) breaks 1 (strain), 2 (compression) and 4
  // (rotation) instead. Every strain is at least 5 % away from a threshold, far beyond
  // round-off. Forces, torques and energies do not depend on the rule: compared to 1e-12
  // relative, not bit for bit, because this translation unit may be compiled with FMA
  // contraction while the registered kernel is not.
  const std::vector<double> strain = {0.001, 0.004, -0.02, 0.0021, 0.0019};
  State s{std::vector<double>(6, 0.0), std::vector<double>(6, 0.0), std::vector<double>(6, 0.0)};
  for (std::size_t b = 0; b < strain.size(); ++b) s.x[b + 1] = s.x[b] + 1.0 + strain[b];
  s.phi[5] = 0.2;

  BeamSet toy = straight_chain(strain.size());
  BeamSet model = straight_chain(strain.size());
  const StrainAboveLimit rule{0.002};
  ringfrag::dem::compute_beam_forces(toy, s.x.data(), s.y.data(), s.phi.data(), rule);
  compute(model, s);
  EXPECT_EQ(toy.n_over_threshold, 2u);
  for (std::size_t b = 0; b < strain.size(); ++b) {
    EXPECT_NEAR(toy.breaking_measure[b], strain[b] / 0.002, 1e-9) << "beam " << b;
    const double scale = std::abs(model.force_x_j[b]) + std::abs(model.torque_i[b]) + 1e-300;
    EXPECT_NEAR(toy.force_x_j[b], model.force_x_j[b], 1e-12 * scale) << "beam " << b;
    EXPECT_NEAR(toy.force_y_j[b], model.force_y_j[b], 1e-12 * scale) << "beam " << b;
    EXPECT_NEAR(toy.torque_i[b], model.torque_i[b], 1e-12 * scale) << "beam " << b;
    EXPECT_NEAR(toy.torque_j[b], model.torque_j[b], 1e-12 * scale) << "beam " << b;
    EXPECT_NEAR(toy.energy[b], model.energy[b], 1e-12 * model.energy[b]) << "beam " << b;
  }

  double dissipated_toy = 0.0, dissipated_model = 0.0;
  const double held = toy.energy[1] + toy.energy[3];
  std::vector<int> broken_toy, broken_model;
  EXPECT_EQ(ringfrag::dem::apply_breaking(toy, dissipated_toy, &broken_toy), 2u);
  EXPECT_EQ(broken_toy, (std::vector<int>{1, 3}));
  EXPECT_EQ(dissipated_toy, held);
  EXPECT_EQ(toy.n_intact, 3u);
  EXPECT_EQ(ringfrag::dem::apply_breaking(model, dissipated_model, &broken_model), 3u);
  EXPECT_EQ(broken_model, (std::vector<int>{1, 2, 4}));

  // Broken stays broken under the toy rule too: nothing more breaks at the same state.
  ringfrag::dem::compute_beam_forces(toy, s.x.data(), s.y.data(), s.phi.data(), rule);
  EXPECT_EQ(toy.n_over_threshold, 0u);
  EXPECT_EQ(toy.breaking_measure[1], 0.0);
  EXPECT_EQ(ringfrag::dem::apply_breaking(toy, dissipated_toy), 0u);
}

}  // namespace

// A registered toy rule, defined here as a variant of the model would be in its own file: the
// policy, its kernel instance and its registration — the whole cost of a new breaking rule.
// Its factory reads the set's ε_th (BeamSet::eps_th of beam 0, the same for all beams here).
namespace {
StrainAboveLimit strain_above_threshold(const ringfrag::dem::BeamSet& beams) {
  return {beams.eps_th.empty() ? 1.0 : beams.eps_th[0]};
}
}  // namespace
RINGFRAG_DEFINE_BEAM_FORCES(toy_strain_above_threshold_forces, StrainAboveLimit,
                            strain_above_threshold)

namespace {

TEST(BeamBreaking, ARegisteredRuleIsChosenByItsKey) {
  // The toy rule (ε > ε_th, rotations ignored) registered under a name and chosen through
  // BeamParameters::breaking_rule (beam.breaking_rule): with ε_th = 0.002 it breaks beams 1 and
  // 3 of the chain of AToyBreakingRulePlugsIntoTheKernel, where the default rule breaks 1, 2
  // and 4 (strains ≥ 5 % from the threshold, see there).
  ringfrag::dem::register_breaking_rule(
      {"toy_strain_above_threshold", "eps > eps_th", &toy_strain_above_threshold_forces});
  const std::vector<std::string> names = ringfrag::dem::breaking_rule_names();
  EXPECT_EQ(names.front(), "strain_rotation");  // the built-in default comes first
  EXPECT_NE(std::find(names.begin(), names.end(), "toy_strain_above_threshold"), names.end());
  EXPECT_THROW(ringfrag::dem::register_breaking_rule(
                   {"toy_strain_above_threshold", "again", &toy_strain_above_threshold_forces}),
               std::invalid_argument);

  const std::vector<double> strain = {0.001, 0.004, -0.02, 0.0021, 0.0019};
  State s{std::vector<double>(6, 0.0), std::vector<double>(6, 0.0), std::vector<double>(6, 0.0)};
  for (std::size_t b = 0; b < strain.size(); ++b) s.x[b + 1] = s.x[b] + 1.0 + strain[b];
  s.phi[5] = 0.2;
  std::vector<int> body_i(5), body_j(5);
  std::vector<double> width(5, 1.0), x0(6), y0(6, 0.0), phi0(6, 0.0);
  for (int b = 0; b < 5; ++b) {
    body_i[static_cast<std::size_t>(b)] = b;
    body_j[static_cast<std::size_t>(b)] = b + 1;
  }
  for (std::size_t k = 0; k < 6; ++k) x0[k] = static_cast<double>(k);
  BeamParameters p = constant_thresholds();
  p.eps_th = 0.002;
  p.breaking_rule = "toy_strain_above_threshold";
  BeamSet beams = ringfrag::dem::build_beam_set(6, 5, body_i.data(), body_j.data(), width.data(),
                                                x0.data(), y0.data(), phi0.data(), p);
  ringfrag::dem::compute_beam_forces(beams, s.x.data(), s.y.data(), s.phi.data());
  // The strains come back from the positions to ~1e-13 (as in AToyBreakingRulePlugsIntoTheKernel).
  for (std::size_t b = 0; b < strain.size(); ++b)
    EXPECT_NEAR(beams.breaking_measure[b], strain[b] / 0.002, 1e-9) << "beam " << b;
  double dissipated = 0.0;
  std::vector<int> broken;
  EXPECT_EQ(ringfrag::dem::apply_breaking(beams, dissipated, &broken), 2u);
  EXPECT_EQ(broken, (std::vector<int>{1, 3}));
}

TEST(BeamBreaking, AnUnknownRuleIsRefusedNamingTheKey) {
  BeamParameters p;
  p.breaking_rule = "strain_rotaton";
  try {
    p.validate();
    FAIL() << "an unknown rule was accepted";
  } catch (const ringfrag::ConfigError& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.key(), "beam.breaking_rule") << message;
    EXPECT_NE(message.find("strain_rotaton"), std::string::npos) << message;
    EXPECT_NE(message.find("strain_rotation"), std::string::npos) << message;  // the choices
  }
}

TEST(BeamLaw, EnergyAtAStateMatchesTheKernelAndLeavesTheSetAlone) {
  // total_beam_energy(beams, x, y, phi) is the observer's energy (DemModel::elastic_energy): it
  // must give the very bits of compute_beam_forces + total_beam_energy (same arithmetic, same
  // order, both in beam_law.cpp) and must not touch the set's per-beam results.
  const ringfrag::RingMesh mesh = sector_mesh(6, 60, 20.0, 26.0);
  const State predicted = moved(mesh_reference(mesh), 0.3, {0, 0}, {1, 1}, 3e-3, 1e-2, 5);
  const State corrected = moved(mesh_reference(mesh), 0.4, {0, 0}, {1, 1}, 3e-3, 1e-2, 6);
  BeamSet beams = ringfrag::dem::build_beam_set(mesh, {});
  for (std::size_t b = 0; b < beams.size(); b += 5) ringfrag::dem::set_beam_intact(beams, b, false);
  compute(beams, predicted);
  const std::vector<double> energy_before = beams.energy;
  const std::vector<double> measure_before = beams.breaking_measure;
  const std::size_t over_before = beams.n_over_threshold;
  const double observed = ringfrag::dem::total_beam_energy(
      beams, corrected.x.data(), corrected.y.data(), corrected.phi.data());
  EXPECT_TRUE(same_bits(beams.energy, energy_before));
  EXPECT_TRUE(same_bits(beams.breaking_measure, measure_before));
  EXPECT_EQ(beams.n_over_threshold, over_before);
  EXPECT_TRUE(same_bits({observed}, {beam_energy(beams, corrected)}));
  EXPECT_GT(observed, 0.0);
}

TEST(BeamParametersTest, RejectsOutOfRangeValuesNamingTheParameter) {
  // The key of the refused value (ConfigError), empty when the parameters are valid.
  auto key_of = [](const BeamParameters& p) {
    try {
      p.validate();
    } catch (const ringfrag::ConfigError& e) {
      return e.key();
    }
    return std::string();
  };
  BeamParameters p;
  EXPECT_EQ(key_of(p), "");
  p.eps_th = -1;
  EXPECT_EQ(key_of(p), "beam.eps_th");
  p = {};
  p.theta_th = 0;
  EXPECT_EQ(key_of(p), "beam.theta_th");
  p = {};
  p.young_modulus = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(key_of(p), "beam.young_modulus");
  p = {};
  p.threshold_distribution = ringfrag::dem::ThresholdDistribution::uniform;
  p.threshold_spread = 1.0;
  EXPECT_EQ(key_of(p), "beam.threshold_spread");
  // beam.damping: the range bind() declares, [0, 2], and the same check in set_beam_damping.
  p = {};
  p.damping = 2.5;
  EXPECT_EQ(key_of(p), "beam.damping");
  p.damping = -0.1;
  EXPECT_EQ(key_of(p), "beam.damping");
  p.damping = 2.0;
  EXPECT_EQ(key_of(p), "");
  const int i = 0, j = 0;
  const double w = 1, x[1] = {0}, y[1] = {0}, phi[1] = {0};
  EXPECT_THROW(ringfrag::dem::build_beam_set(1, 1, &i, &j, &w, x, y, phi, {}),
               std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Time-step bound.

/// Largest eigenvalue of M^{-1/2} K M^{-1/2} for the beam network linearised about the rest
/// state: K by central differences of the kernel's forces, then power iteration (the matrix is
/// symmetric positive semi-definite, so the Rayleigh quotient is a lower bound of λ_max that
/// converges to it).
double largest_eigenvalue(BeamSet& beams, const State& reference, const std::vector<double>& mass,
                          const std::vector<double>& inertia) {
  const std::size_t n = beams.n_bodies, dofs = 3 * n;
  std::vector<double> a(dofs * dofs, 0.0);
  auto scale = [&](std::size_t dof) {
    return 1.0 / std::sqrt(dof < 2 * n ? mass[dof % n] : inertia[dof - 2 * n]);
  };
  const double h = 1e-7;  // linear regime: the forces are linear to O(h) relative
  for (std::size_t col = 0; col < dofs; ++col) {
    State plus = reference, minus = reference;
    std::vector<double>& qp = col < n ? plus.x : col < 2 * n ? plus.y : plus.phi;
    std::vector<double>& qm = col < n ? minus.x : col < 2 * n ? minus.y : minus.phi;
    qp[col % n] += h;
    qm[col % n] -= h;
    compute(beams, plus);
    const BodyForces fp = gather(beams);
    compute(beams, minus);
    const BodyForces fm = gather(beams);
    for (std::size_t row = 0; row < dofs; ++row) {
      const std::vector<double>& gp = row < n ? fp.fx : row < 2 * n ? fp.fy : fp.torque;
      const std::vector<double>& gm = row < n ? fm.fx : row < 2 * n ? fm.fy : fm.torque;
      const double k = -(gp[row % n] - gm[row % n]) / (2 * h);
      a[row * dofs + col] = scale(row) * k * scale(col);
    }
  }
  std::vector<double> v(dofs), w(dofs);
  std::mt19937_64 engine(1);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (double& e : v) e = unit(engine);
  double rayleigh = 0.0;
  for (int it = 0; it < 3000; ++it) {
    double norm2 = 0.0;
    for (const double e : v) norm2 += e * e;
    const double inv = 1.0 / std::sqrt(norm2);
    for (double& e : v) e *= inv;
    for (std::size_t r = 0; r < dofs; ++r) {
      double sum = 0.0;
      for (std::size_t c = 0; c < dofs; ++c) sum += a[r * dofs + c] * v[c];
      w[r] = sum;
    }
    rayleigh = 0.0;
    for (std::size_t r = 0; r < dofs; ++r) rayleigh += v[r] * w[r];
    v.swap(w);
  }
  return rayleigh;
}

TEST(BeamOmegaMax, IsARigorousAndUsefulUpperBound) {
  // The Gershgorin bound must lie above the true highest frequency and not be uselessly far
  // above it (it costs time steps): the measured ratio is printed; ≤ 2.5 is asserted.
  for (const auto& [n_rings, n_sectors, r_in, r_out] :
       {std::tuple{3, 12, 3.0, 6.0}, std::tuple{2, 20, 8.0, 9.5}}) {
    const ringfrag::RingMesh mesh = sector_mesh(n_rings, n_sectors, r_in, r_out);
    BeamSet beams = ringfrag::dem::build_beam_set(mesh, {});
    const std::vector<double>& mass = mesh.area;             // ρ = 1
    const std::vector<double>& inertia = mesh.polar_moment;  // ρ = 1
    const double bound = ringfrag::dem::beam_omega_max(beams, mass.data(), inertia.data());
    const double omega = std::sqrt(largest_eigenvalue(beams, mesh_reference(mesh), mass, inertia));
    std::printf("omega_max: Gershgorin bound %.6f, highest mode %.6f, ratio %.3f\n", bound, omega,
                bound / omega);
    EXPECT_GE(bound, omega * (1 - 1e-6));  // FD Jacobian carries ~1e-8 relative error
    EXPECT_LE(bound, 2.5 * omega);
  }
  // A Voronoi ring from the shared mesh generator (slivers down to a_min = 0.1 l0² included:
  // they carry the stiffest modes).
  {
    ringfrag::MeshParameters mp;
    mp.outer_radius = 8.0;
    mp.thickness = 0.5;
    mp.seed = 3;
    const ringfrag::RingMesh mesh = ringfrag::build_ring_mesh(mp);
    BeamSet beams = ringfrag::dem::build_beam_set(mesh, {});
    const double bound =
        ringfrag::dem::beam_omega_max(beams, mesh.area.data(), mesh.polar_moment.data());
    const double omega =
        std::sqrt(largest_eigenvalue(beams, mesh_reference(mesh), mesh.area, mesh.polar_moment));
    std::printf(
        "omega_max (Voronoi ring, %zu cells): Gershgorin bound %.6f, highest mode %.6f, "
        "ratio %.3f\n",
        mesh.n_cells(), bound, omega, bound / omega);
    EXPECT_GE(bound, omega * (1 - 1e-6));
    EXPECT_LE(bound, 2.5 * omega);
  }
  // Two unit masses on a beam (w = 0.5, L0 = 1) along x: the highest mode is the axial one,
  // ω² = 2EA/(L0 m) = 1, and its Gershgorin row (x) holds exactly that; the y row (2·12EI/L0³ +
  // coupling through 1/√(m J), small for stiff rotations) and the φ rows stay below it.
  const int i = 0, j = 1;
  const double w = 0.5, x[2] = {0.0, 1.0}, y[2] = {0.0, 0.0}, phi[2] = {0.0, 0.0};
  BeamSet pair = ringfrag::dem::build_beam_set(2, 1, &i, &j, &w, x, y, phi, {});
  const double mass[2] = {1.0, 1.0}, inertia[2] = {1e4, 1e4};
  const double bound = ringfrag::dem::beam_omega_max(pair, mass, inertia);
  EXPECT_NEAR(bound * bound, 2 * w, 1e-15);  // round-off of one sum
}

// ---------------------------------------------------------------------------------------------
// The beam law under the Gear integrator: energy and momentum conservation (docs/architecture.md).

TEST(BeamNetworkDynamics, ConservesEnergyAndMomentaWithoutBreaking) {
  // A Voronoi ring (R = 8, ΔR/R = 0.5, 183 cells) with random velocities of 1e-3 (strains
  // ~1e-3), unbreakable beams, integrated over 4000 steps at the recommended time step (≈ 60
  // periods of the fastest mode). Forces are the exact gradient of U, so E = K + U is conserved
  // up to the integrator: Gear's weak damping of the fastest modes (1 − |λ| ≈ 1e-8 per step at
  // ω·dt ≤ 0.1) and its start-up error (r3 = 0 while the jerk is not) — both ≲ 1e-5 relative;
  // bound 1e-4. Linear momentum: the corrector is linear in the accelerations and Σ m a = 0 up
  // to the round-off of the per-body sums, so it holds to ~1e-15 of Σ|m v|; bound 1e-12. Angular
  // momentum: conserved by the forces, by the integrator only to its accuracy (O(dt⁵) local);
  // bound 1e-8 of Σ(|m x × v| + |J ω|).
  ringfrag::MeshParameters mp;
  mp.outer_radius = 8.0;
  mp.thickness = 0.5;
  mp.seed = 5;
  const ringfrag::RingMesh mesh = ringfrag::build_ring_mesh(mp);
  BeamParameters p;
  p.eps_th = 1e9;
  p.theta_th = 1e9;
  BeamSet beams = ringfrag::dem::build_beam_set(mesh, p);
  const std::size_t n = mesh.n_cells();
  const std::vector<double>& mass = mesh.area;
  const std::vector<double>& inertia = mesh.polar_moment;
  const double dt = ringfrag::dem::gear6_time_step(
      ringfrag::dem::beam_omega_max(beams, mass.data(), inertia.data()));
  ringfrag::dem::GearIntegrator6 gear(3 * n, dt);
  std::vector<double> q(3 * n), v(3 * n), a(3 * n, 0.0);
  std::mt19937_64 engine(8);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (std::size_t k = 0; k < n; ++k) {
    q[k] = mesh.centroid[k].x;
    q[n + k] = mesh.centroid[k].y;
    q[2 * n + k] = 0.0;
    v[k] = 1e-3 * unit(engine);
    v[n + k] = 1e-3 * unit(engine);
    v[2 * n + k] = 1e-3 * unit(engine);
  }
  gear.initialize(q.data(), v.data(), a.data());  // a = 0: the beams start at rest length
  std::vector<double> fx(n), fy(n), torque(n), vel(3 * n);
  struct Invariants {
    double energy, px, py, angular, momentum_scale, angular_scale;
  };
  auto invariants = [&]() {
    const double* r = gear.position();
    gear.copy_velocity(vel.data());
    compute_beam_forces(beams, r, r + n, r + 2 * n);
    Invariants inv{ringfrag::dem::total_beam_energy(beams), 0, 0, 0, 0, 0};
    for (std::size_t k = 0; k < n; ++k) {
      const double vx = vel[k], vy = vel[n + k], w = vel[2 * n + k];
      inv.energy += 0.5 * (mass[k] * (vx * vx + vy * vy) + inertia[k] * w * w);
      inv.px += mass[k] * vx;
      inv.py += mass[k] * vy;
      inv.momentum_scale += mass[k] * (std::abs(vx) + std::abs(vy));
      const double lz = mass[k] * (r[k] * vy - r[n + k] * vx);
      inv.angular += lz + inertia[k] * w;
      inv.angular_scale += std::abs(lz) + std::abs(inertia[k] * w);
    }
    return inv;
  };
  const Invariants start = invariants();
  double worst_energy = 0.0;
  for (int step = 1; step <= 4000; ++step) {
    gear.predict();
    const double* r = gear.position();
    compute_beam_forces(beams, r, r + n, r + 2 * n);
    gather_beam_forces(beams, fx.data(), fy.data(), torque.data());
    for (std::size_t k = 0; k < n; ++k) {
      a[k] = fx[k] / mass[k];
      a[n + k] = fy[k] / mass[k];
      a[2 * n + k] = torque[k] / inertia[k];
    }
    gear.correct(a.data());
    if (step % 100 == 0) {
      const Invariants now = invariants();
      worst_energy = std::max(worst_energy, std::abs(now.energy / start.energy - 1));
      EXPECT_NEAR(now.px, start.px, 1e-12 * start.momentum_scale) << "step " << step;
      EXPECT_NEAR(now.py, start.py, 1e-12 * start.momentum_scale) << "step " << step;
      EXPECT_NEAR(now.angular, start.angular, 1e-8 * start.angular_scale) << "step " << step;
    }
  }
  const Invariants end = invariants();
  std::printf(
      "beam network + Gear6: dt = %.4g, %zu beams, worst |E/E0 - 1| = %.2e, elastic share "
      "at the end %.2f\n",
      dt, beams.size(), worst_energy, ringfrag::dem::total_beam_energy(beams) / end.energy);
  EXPECT_LT(worst_energy, 1e-4);
  EXPECT_EQ(beams.n_intact, beams.size());
}

// ---------------------------------------------------------------------------------------------
// Damping (Kelvin–Voigt beams, beam_law.hpp "Damping").

TEST(BeamDamping, DissipatesTheReportedPowerConservesMomentaAndSparesRigidMotion) {
  // A deformed Voronoi ring with random velocities. The damping forces (damped minus undamped
  // kernel at the same state) must (1) do the work −P reported per beam, Σ P_b = −Σ(F·v + τω),
  // exactly up to round-off (1e-12 relative: a few hundred terms of similar size), (2) sum to
  // zero force and zero torque about the origin (round-off, 1e-13 of the force scale), (3)
  // give P_b ≥ 0 for every beam, and (4) vanish for a rigid motion of the bodies (translation
  // plus rotation about any pivot: the rates ε̇, Θ̇ are zero to round-off, 1e-12 of the
  // forces of the random velocities).
  ringfrag::MeshParameters mp;
  mp.outer_radius = 8.0;
  mp.thickness = 0.5;
  mp.seed = 3;
  const ringfrag::RingMesh mesh = ringfrag::build_ring_mesh(mp);
  BeamParameters p;
  p.eps_th = 1e9;
  p.theta_th = 1e9;
  BeamSet beams = ringfrag::dem::build_beam_set(mesh, p);
  ringfrag::dem::set_beam_damping(beams, 0.3, mesh.area.data());
  ASSERT_TRUE(beams.damped);
  const std::size_t n = mesh.n_cells();
  const State state = moved(mesh_reference(mesh), 0.4, {1.0, 2.0}, {0.3, -0.2}, 2e-3, 2e-3, 11);
  std::mt19937_64 engine(12);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<double> vx(n), vy(n), w(n);
  for (std::size_t k = 0; k < n; ++k)
    vx[k] = unit(engine), vy[k] = unit(engine), w[k] = unit(engine);
  const ringfrag::dem::BeamVelocities velocities{vx.data(), vy.data(), w.data(), 1e-3};

  compute(beams, state);
  const BodyForces elastic = gather(beams);
  ringfrag::dem::compute_beam_forces(beams, state.x.data(), state.y.data(), state.phi.data(),
                                     velocities);
  const BodyForces total = gather(beams);
  double work_rate = 0, fx_sum = 0, fy_sum = 0, torque_sum = 0, scale = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double dfx = total.fx[k] - elastic.fx[k], dfy = total.fy[k] - elastic.fy[k];
    const double dt = total.torque[k] - elastic.torque[k];
    work_rate += 1e-3 * (dfx * vx[k] + dfy * vy[k] + dt * w[k]);
    fx_sum += dfx;
    fy_sum += dfy;
    torque_sum += state.x[k] * dfy - state.y[k] * dfx + dt;
    scale += std::abs(dfx) + std::abs(dfy);
  }
  const double power = ringfrag::dem::total_beam_dissipation_rate(beams);
  EXPECT_GT(power, 0.0);
  EXPECT_NEAR(power, -work_rate, 1e-12 * power);
  EXPECT_NEAR(fx_sum, 0.0, 1e-13 * scale);
  EXPECT_NEAR(fy_sum, 0.0, 1e-13 * scale);
  EXPECT_NEAR(torque_sum, 0.0, 1e-12 * scale * 10.0);  // lever arms up to ~10 l0
  for (std::size_t b = 0; b < beams.size(); ++b) EXPECT_GE(beams.dissipation_rate[b], 0.0) << b;

  // Rigid motion: v = V + Ω × (x − pivot), ω = Ω.
  const double omega = 0.7;
  for (std::size_t k = 0; k < n; ++k) {
    vx[k] = 0.2 - omega * (state.y[k] - 2.0);
    vy[k] = -0.1 + omega * (state.x[k] - 1.0);
    w[k] = omega;
  }
  ringfrag::dem::compute_beam_forces(beams, state.x.data(), state.y.data(), state.phi.data(),
                                     velocities);
  const BodyForces rigid = gather(beams);
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_NEAR(rigid.fx[k], elastic.fx[k], 1e-12 * scale) << k;
    EXPECT_NEAR(rigid.fy[k], elastic.fy[k], 1e-12 * scale) << k;
    EXPECT_NEAR(rigid.torque[k], elastic.torque[k], 1e-12 * scale) << k;
  }
  EXPECT_LT(ringfrag::dem::total_beam_dissipation_rate(beams), 1e-20 * power + 1e-300);
}

TEST(BeamDamping, RelaxationTimeGivesTheAxialDampingRatio) {
  // τ_b = 2ζ/ω_b with ω_b² = (EA/L0)(1/m_i + 1/m_j): here EA/L0 = 0.5/2, masses 1 and 3.
  BeamSet beams = single_beam(2.0, 0.3, 0.5);
  const double mass[2] = {1.0, 3.0};
  ringfrag::dem::set_beam_damping(beams, 0.2, mass);
  const double omega_b = std::sqrt(0.25 * (1.0 + 1.0 / 3.0));
  EXPECT_NEAR(beams.damping_time[0], 0.4 / omega_b, 1e-15);
  ringfrag::dem::set_beam_damping(beams, 0.0, mass);
  EXPECT_FALSE(beams.damped);
  EXPECT_THROW(ringfrag::dem::set_beam_damping(beams, -0.1, mass), ringfrag::ConfigError);
}

// ---------------------------------------------------------------------------------------------
// Determinism.

TEST(BeamLaw, PerBodyForcesBitIdenticalForAnyThreadCount) {
#ifndef _OPENMP
  GTEST_SKIP() << "built without OpenMP";
#else
  // A ring of 10 × 401 cells (7 619 beams, above the kernels' serial cut-offs) in a deformed
  // state with some beams broken: the per-beam kernel and the CSR gather must give the very
  // same bits with 1, 2 and 3 threads, undamped and damped (random body velocities).
  const ringfrag::RingMesh mesh = sector_mesh(10, 401, 60.0, 70.0);
  const State s = moved(mesh_reference(mesh), 0.8, {0, 0}, {1, 1}, 3e-3, 1e-2, 31);
  const std::size_t n = mesh.n_cells();
  std::mt19937_64 engine(32);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<double> vx(n), vy(n), w(n);
  for (std::size_t k = 0; k < n; ++k)
    vx[k] = unit(engine), vy[k] = unit(engine), w[k] = unit(engine);
  std::vector<BodyForces> results, damped;
  std::vector<double> energies, powers;
  const int saved_threads = omp_get_max_threads();
  for (const int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    BeamSet beams = ringfrag::dem::build_beam_set(mesh, {});
    for (std::size_t b = 0; b < beams.size(); b += 7)
      ringfrag::dem::set_beam_intact(beams, b, false);
    compute(beams, s);
    results.push_back(gather(beams));
    energies.push_back(ringfrag::dem::total_beam_energy(beams));
    ringfrag::dem::set_beam_damping(beams, 0.1, mesh.area.data());
    ringfrag::dem::compute_beam_forces(beams, s.x.data(), s.y.data(), s.phi.data(),
                                       {vx.data(), vy.data(), w.data(), 1e-3});
    damped.push_back(gather(beams));
    powers.push_back(ringfrag::dem::total_beam_dissipation_rate(beams));
  }
  omp_set_num_threads(saved_threads);
  EXPECT_GT(powers[0], 0.0);
  for (std::size_t r = 1; r < results.size(); ++r) {
    EXPECT_TRUE(same_bits(results[0].fx, results[r].fx));
    EXPECT_TRUE(same_bits(results[0].fy, results[r].fy));
    EXPECT_TRUE(same_bits(results[0].torque, results[r].torque));
    EXPECT_TRUE(same_bits({energies[0]}, {energies[r]}));
    EXPECT_TRUE(same_bits(damped[0].fx, damped[r].fx));
    EXPECT_TRUE(same_bits(damped[0].fy, damped[r].fy));
    EXPECT_TRUE(same_bits(damped[0].torque, damped[r].torque));
    EXPECT_TRUE(same_bits({powers[0]}, {powers[r]}));
  }
#endif
}

TEST(BeamLaw, PerBeamResultsDoNotDependOnTheLoopPath) {
  // The kernel is vectorised (and compiled for several instruction sets); a beam computed in
  // the vector body of a long loop and the same beam alone (remainder path) must give the same
  // bits, which is what makes the results independent of how the loop is cut into chunks.
  const ringfrag::RingMesh mesh = sector_mesh(4, 50, 10.0, 14.0);
  const State s = moved(mesh_reference(mesh), 1.1, {0, 0}, {0, 0}, 3e-3, 1e-2, 37);
  const State ref = mesh_reference(mesh);
  BeamSet all = ringfrag::dem::build_beam_set(mesh, constant_thresholds());
  compute(all, s);
  for (std::size_t b = 0; b < all.size(); b += 13) {
    const int i = all.body_i[b], j = all.body_j[b];
    const int local_i = 0, local_j = 1;
    const double w = mesh.links[b].length;
    const double x0[2] = {ref.x[static_cast<std::size_t>(i)], ref.x[static_cast<std::size_t>(j)]};
    const double y0[2] = {ref.y[static_cast<std::size_t>(i)], ref.y[static_cast<std::size_t>(j)]};
    const double phi0[2] = {0.0, 0.0};
    BeamSet one = ringfrag::dem::build_beam_set(2, 1, &local_i, &local_j, &w, x0, y0, phi0,
                                                constant_thresholds());
    const State pair{{s.x[static_cast<std::size_t>(i)], s.x[static_cast<std::size_t>(j)]},
                     {s.y[static_cast<std::size_t>(i)], s.y[static_cast<std::size_t>(j)]},
                     {s.phi[static_cast<std::size_t>(i)], s.phi[static_cast<std::size_t>(j)]}};
    compute(one, pair);
    EXPECT_EQ(one.force_x_j[0], all.force_x_j[b]) << "beam " << b;
    EXPECT_EQ(one.force_y_j[0], all.force_y_j[b]) << "beam " << b;
    EXPECT_EQ(one.torque_i[0], all.torque_i[b]) << "beam " << b;
    EXPECT_EQ(one.torque_j[0], all.torque_j[b]) << "beam " << b;
    EXPECT_EQ(one.energy[0], all.energy[b]) << "beam " << b;
    EXPECT_EQ(one.breaking_measure[0], all.breaking_measure[b]) << "beam " << b;
  }
}

TEST(BeamLaw, BlocksOfBrokenBeamsAreSkippedWithTheSameResults) {
  // The kernel and the gather skip the blocks of broken beams (BeamSet::live_blocks and the live
  // adjacency). Every per-beam result must be the bits of the same beam in an intact set (a
  // beam's result depends on its own bodies only) or +0 when broken, and the per-body forces and
  // the sums those of a visit of every beam, damped — after beams were broken by hand (a
  // refresh due), after a few more broke (no refresh due yet: broken beams inside visited
  // blocks), and after a beam of a skipped block was made intact again (visited at once).
  const ringfrag::RingMesh mesh = sector_mesh(4, 60, 20.0, 24.0);
  const State s = moved(mesh_reference(mesh), 0.4, {0, 0}, {0, 0}, 3e-3, 1e-2, 41);
  const std::vector<double> vx(mesh.n_cells(), 0.01), vy(mesh.n_cells(), -0.02),
      w(mesh.n_cells(), 0.003);
  const ringfrag::dem::BeamVelocities v{vx.data(), vy.data(), w.data(), 1.0};
  BeamSet beams = ringfrag::dem::build_beam_set(mesh, {});
  ringfrag::dem::set_beam_damping(beams, 0.05, mesh.area.data());
  BeamSet intact = beams;
  ringfrag::dem::compute_beam_forces(intact, s.x.data(), s.y.data(), s.phi.data(), v);
  const auto per_beam = [&](const std::vector<double>& of_intact) {
    std::vector<double> expected(of_intact.size(), 0.0);
    for (std::size_t b = 0; b < expected.size(); ++b)
      if (beams.intact[b] != 0) expected[b] = of_intact[b];
    return expected;
  };
  const auto check = [&](const char* stage) {
    ringfrag::dem::compute_beam_forces(beams, s.x.data(), s.y.data(), s.phi.data(), v);
    EXPECT_TRUE(same_bits(beams.force_x_j, per_beam(intact.force_x_j))) << stage;
    EXPECT_TRUE(same_bits(beams.force_y_j, per_beam(intact.force_y_j))) << stage;
    EXPECT_TRUE(same_bits(beams.torque_i, per_beam(intact.torque_i))) << stage;
    EXPECT_TRUE(same_bits(beams.torque_j, per_beam(intact.torque_j))) << stage;
    EXPECT_TRUE(same_bits(beams.energy, per_beam(intact.energy))) << stage;
    EXPECT_TRUE(same_bits(beams.dissipation_rate, per_beam(intact.dissipation_rate))) << stage;
    BeamSet every = beams;
    every.live_current = false;  // the full adjacency, the sums over every beam
    const BodyForces a = gather(beams), b = gather(every);
    EXPECT_TRUE(same_bits(a.fx, b.fx)) << stage;
    EXPECT_TRUE(same_bits(a.fy, b.fy)) << stage;
    EXPECT_TRUE(same_bits(a.torque, b.torque)) << stage;
    EXPECT_TRUE(same_bits({ringfrag::dem::total_beam_energy(beams)},
                          {ringfrag::dem::total_beam_energy(every)}))
        << stage;
    EXPECT_TRUE(same_bits({ringfrag::dem::total_beam_dissipation_rate(beams)},
                          {ringfrag::dem::total_beam_dissipation_rate(every)}))
        << stage;
  };
  check("intact");
  const std::size_t n_beams = beams.size();
  for (std::size_t b = 0; b < 2 * n_beams / 5; ++b) ringfrag::dem::set_beam_intact(beams, b, false);
  check("the first 40 % broken");
  const std::size_t n_blocks =
      (n_beams + ringfrag::dem::kBeamBlock - 1) / ringfrag::dem::kBeamBlock;
  EXPECT_LT(beams.live_blocks.size(), 2 * n_blocks / 3);  // their blocks are skipped
  for (std::size_t b = n_beams - 9; b < n_beams; b += 2)
    ringfrag::dem::set_beam_intact(beams, b, false);
  check("a few more broken");
  ringfrag::dem::set_beam_intact(beams, 3, true);  // in a skipped block
  check("beam 3 intact again");
  EXPECT_NE(beams.energy[3], 0.0);
}

TEST(BeamLaw, GatherAccumulateAddsToExistingForces) {
  const ringfrag::RingMesh mesh = sector_mesh(2, 8, 3.0, 5.0);
  BeamSet beams = ringfrag::dem::build_beam_set(mesh, {});
  compute(beams, moved(mesh_reference(mesh), 0.0, {0, 0}, {0, 0}, 1e-3, 1e-3, 2));
  const BodyForces f = gather(beams);
  std::vector<double> fx(beams.n_bodies, 1.0), fy(beams.n_bodies, 2.0), t(beams.n_bodies, 3.0);
  ringfrag::dem::gather_beam_forces(beams, fx.data(), fy.data(), t.data(), true);
  for (std::size_t k = 0; k < beams.n_bodies; ++k) {
    EXPECT_NEAR(fx[k], 1.0 + f.fx[k], 1e-15);  // one extra rounding of an O(1) sum
    EXPECT_NEAR(fy[k], 2.0 + f.fy[k], 1e-15);
    EXPECT_NEAR(t[k], 3.0 + f.torque[k], 1e-15);
  }
}

}  // namespace
