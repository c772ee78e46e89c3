// SPDX-License-Identifier: GPL-3.0-or-later
// The DEM model against theory: energy and momentum conservation, contact restitution, the
// measured wave speed against the static modulus and the breathing period, NaN detection and
// thread-count independence.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <set>
#include <utility>

#include "ringfrag/common/material_probe.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/dem/beam_law.hpp"
#include "ringfrag/dem/dem_material.hpp"
#include "ringfrag/dem/dem_model.hpp"
#include "ringfrag/dem/wave_speed.hpp"

using namespace ringfrag;
using namespace ringfrag::dem;

namespace {

MeshParameters ring(double R, double thickness, std::uint64_t seed = 1) {
  MeshParameters p;
  p.outer_radius = R;
  p.thickness = thickness;
  p.seed = seed;
  return p;
}

/// Unbreakable beams, no contacts; the integrator is named by the tests whose tolerances are a
/// scheme's.
ModelParameters unbreakable(TimeIntegrator integrator = TimeIntegrator::gear6) {
  ModelParameters m;
  m.integrator = integrator;
  m.beam.eps_th = 1e30;
  m.beam.theta_th = 1e30;
  m.beam.damping = 0.0;  // conservative: the energy tests need it
  m.contact_enabled = false;
  return m;
}

double mechanical_energy(DemModel& model) {
  return model.kinetic_energy() + model.elastic_energy();
}

/// The ring (outer radius `R`, ΔR/R = 0.2: mid-line 0.9 R) kicked radially at 1e-3 l0/t and run
/// for `periods` breathing periods 2π·0.9R/v_e (v_e ≈ 0.925, which only sets the run length),
/// `chunk` steps at a time: the largest relative error of its mechanical energy between chunks.
double worst_energy_error(DemModel& model, double R, double periods, std::size_t chunk) {
  model.set_radial_velocity_uniform(1e-3);
  const double e0 = mechanical_energy(model);
  const double period = 2 * M_PI * (R - 0.1 * R) / 0.925;
  double worst = 0;
  while (model.time() < periods * period) {
    model.advance(chunk);
    worst = std::max(worst, std::abs(mechanical_energy(model) - e0) / e0);
  }
  return worst;
}

/// Mean radial displacement of the bodies from their initial radii [l0].
double mean_radius(const DemModel& model) {
  double sum = 0;
  for (std::size_t b = 0; b < model.n_bodies(); ++b) sum += std::hypot(model.x(b), model.y(b));
  return sum / static_cast<double>(model.n_bodies());
}

/// Two unit squares side by side on the x axis, `gap` apart, no link between them.
RingMesh two_squares(double gap) {
  RingMesh m;
  m.vertex_offset = {0};
  for (int c = 0; c < 2; ++c) {
    const double x0 = c * (1.0 + gap) - 0.5;
    for (Vec2 v : {Vec2{x0, -0.5}, Vec2{x0 + 1, -0.5}, Vec2{x0 + 1, 0.5}, Vec2{x0, 0.5}})
      m.vertices.push_back(v);
    m.vertex_offset.push_back(m.vertices.size());
    const auto moments = polygon_moments(m.vertices.data() + 4 * c, 4);
    m.area.push_back(moments.area);
    m.centroid.push_back(moments.centroid);
    m.polar_moment.push_back(moments.polar_moment);
    m.on_inner_surface.push_back(0);
    m.on_outer_surface.push_back(0);
    m.generator.push_back(moments.centroid);
  }
  return m;
}

/// two_squares(0) (centroids at x = 0 and 1) joined by one beam across their shared edge
/// x = 0.5: L0 = 1, w = 1, masses 1, moments of inertia 1/6.
RingMesh two_bonded_squares() {
  RingMesh m = two_squares(0.0);
  Link link;
  link.cell_a = 0;
  link.cell_b = 1;
  link.edge_begin = {0.5, -0.5};
  link.edge_end = {0.5, 0.5};
  link.length = 1.0;
  m.links.push_back(link);
  return m;
}

/// A damped oscillator q̈ + 2ζω q̇ + ω² q = 0 started at q = 0, q̇ = rate0, with its energy
/// ½q̇² + ½ω²q² (per unit of the mode's mass).
struct DampedOscillator {
  double omega, zeta, rate0;
  double omega_d() const { return omega * std::sqrt(1 - zeta * zeta); }
  double q(double t) const {
    return rate0 / omega_d() * std::exp(-zeta * omega * t) * std::sin(omega_d() * t);
  }
  double q_rate(double t) const {
    const double decay = std::exp(-zeta * omega * t);
    return rate0 / omega_d() * decay *
           (omega_d() * std::cos(omega_d() * t) - zeta * omega * std::sin(omega_d() * t));
  }
  double energy(double t) const {
    return 0.5 * q_rate(t) * q_rate(t) + 0.5 * omega * omega * q(t) * q(t);
  }
  /// Logarithmic decrement between successive maxima.
  double log_decrement() const { return 2 * M_PI * zeta / std::sqrt(1 - zeta * zeta); }
};

/// Successive maxima of a sampled signal, each refined by the parabola through its three
/// samples (value only).
std::vector<double> maxima(const std::vector<double>& v) {
  std::vector<double> peaks;
  for (std::size_t k = 1; k + 1 < v.size(); ++k) {
    if (v[k] > v[k - 1] && v[k] >= v[k + 1]) {
      const double a = 0.5 * (v[k - 1] + v[k + 1]) - v[k], b = 0.5 * (v[k + 1] - v[k - 1]);
      peaks.push_back(v[k] - b * b / (4 * a));
    }
  }
  return peaks;
}

}  // namespace

TEST(DemPhysics, UnbreakableRingConservesEnergyOverTenBreathingPeriods) {
  // Kicked radially, contacts and damping off: the Gear scheme is not symplectic, but at
  // ω_max·dt ≈ 0.1 its energy error per breathing period (ω·dt ≈ 10⁻³ for that mode) is far
  // below 10⁻⁵, so a drift above 1e-4 over ten periods would mean a force that is not the
  // gradient of the energy.
  const RingMesh mesh = build_ring_mesh(ring(15, 0.2));
  DemModel model(mesh, unbreakable());
  const double worst = worst_energy_error(model, 15, 10, 200);
  std::cout << "relative energy drift over ten periods: " << worst << "\n";
  EXPECT_LT(worst, 1e-4);
  EXPECT_EQ(model.n_links_broken(), 0u);
}

/// Axial strain of every beam of the model at its current state, the radius of its midpoint and
/// sin² of the angle between the beam and that radius.
struct BeamStrains {
  std::vector<double> strain, radius, sin2;
};
BeamStrains beam_strains(const DemModel& model) {
  const BeamSet& beams = model.beams();
  BeamStrains out;
  for (std::size_t b = 0; b < beams.size(); ++b) {
    const auto i = static_cast<std::size_t>(beams.body_i[b]);
    const auto j = static_cast<std::size_t>(beams.body_j[b]);
    const double dx = model.x(j) - model.x(i), dy = model.y(j) - model.y(i);
    const double mx = 0.5 * (model.x(i) + model.x(j)), my = 0.5 * (model.y(i) + model.y(j));
    const double cosine = (dx * mx + dy * my) / (std::hypot(dx, dy) * std::hypot(mx, my));
    out.strain.push_back(std::hypot(dx, dy) / beams.rest_length[b] - 1.0);
    out.radius.push_back(std::hypot(mx, my));
    out.sin2.push_back(1.0 - cosine * cosine);
  }
  return out;
}

TEST(DemLoading, HomogeneousExpansionStretchesEveryBeamAtTheStrainRate) {
  // load.profile = homogeneous sets v = ε̇·r: every body's velocity is ε̇ times its position, the
  // kinetic energy is ½ε̇² Σ m r², and any pair separates at ε̇ times its separation, so after one
  // step from the rest state (no force yet: a = 0 in the first drift) every beam has the strain
  // ε̇·dt, whatever its direction — to round-off (1e-9 of ε̇·dt: coordinates of order 10 l0,
  // strains of order 1e-6; measured 5e-10). The uniform kick v = v0·e_r has the velocity gradient
  // (v0/r) e_θ e_θ: a beam at the angle θ to the radius at its midpoint's radius r is stretched
  // at (v0/r) sin²θ — a radial beam not at all, to first order in its length over r (what keeps
  // radial pairs together at high rates, docs/reproduction.md). The beams are about 1 l0 long at
  // r = 7–12, so the second-order terms are ~(L/2r)² of v0·dt/r: measured 0.5 %, bound 5 %.
  const RingMesh mesh = build_ring_mesh(ring(12, 0.4));
  const double rate = 1e-4, R = 12.0;
  ModelParameters m = unbreakable(TimeIntegrator::verlet);
  DemModel homogeneous(mesh, m);
  homogeneous.set_radial_velocity_homogeneous(rate);
  double kinetic = 0.0;
  for (std::size_t b = 0; b < homogeneous.n_bodies(); ++b) {
    const double x = homogeneous.x(b), y = homogeneous.y(b);
    EXPECT_DOUBLE_EQ(homogeneous.vx(b), rate * x);
    EXPECT_DOUBLE_EQ(homogeneous.vy(b), rate * y);
    EXPECT_EQ(homogeneous.omega(b), 0.0);
    kinetic += 0.5 * homogeneous.mass()[b] * rate * rate * (x * x + y * y);
  }
  EXPECT_NEAR(homogeneous.kinetic_energy(), kinetic, 1e-12 * kinetic);
  homogeneous.step();
  const double expected = rate * homogeneous.time_step();
  const BeamStrains h = beam_strains(homogeneous);
  double worst = 0.0;
  for (double e : h.strain) worst = std::max(worst, std::abs(e - expected) / expected);
  std::cout << "homogeneous: strain " << expected << " expected, worst relative deviation " << worst
            << "\n";
  EXPECT_LT(worst, 1e-9);

  DemModel uniform(mesh, m);
  const double v0 = rate * R;
  uniform.set_radial_velocity_uniform(v0);
  uniform.step();
  const BeamStrains u = beam_strains(uniform);
  worst = 0.0;
  for (std::size_t b = 0; b < u.strain.size(); ++b) {
    const double scale = v0 * uniform.time_step() / u.radius[b];
    worst = std::max(worst, std::abs(u.strain[b] - scale * u.sin2[b]) / scale);
  }
  std::cout << "uniform: worst deviation from (v0 dt/r) sin^2(theta), relative to v0 dt/r: "
            << worst << "\n";
  EXPECT_LT(worst, 0.05);
}

TEST(DemPhysics, UnbreakableRingConservesEnergyWithVerlet) {
  // The same ring with the symplectic velocity Verlet at its default step (ω_max·dt ≈ 0.67, 6.5×
  // the Gear step). Its energy error does not accumulate: it oscillates with relative amplitude
  // ~(ω·dt)²/4 of the modes that carry the energy. The radial kick puts it in the breathing mode
  // (ω·dt ≈ 7·10⁻³: ~10⁻⁵) and in the lattice modes near ω_max that the disordered cells excite
  // with a small share of the energy; measured 3.0e-6. Bound 1e-4 as for Gear (a force that is
  // not the gradient of the energy would drift past it), and
  // the error over the last period must be no larger than over the first few (no drift).
  const RingMesh mesh = build_ring_mesh(ring(15, 0.2));
  ModelParameters m = unbreakable();
  m.integrator = TimeIntegrator::verlet;
  DemModel model(mesh, m);
  ModelParameters gear = unbreakable();
  EXPECT_NEAR(model.time_step() / DemModel(mesh, gear).time_step(), 2.0 / 0.31, 1e-12);
  model.set_radial_velocity_uniform(1e-3);
  const double e0 = mechanical_energy(model);
  const double v_e = 0.925;  // approximate; only sets the run length
  const double period = 2 * M_PI * (15 - 1.5) / v_e;
  double worst = 0, worst_early = 0, worst_late = 0;
  while (model.time() < 10 * period) {
    model.advance(31);
    const double error = std::abs(mechanical_energy(model) - e0) / e0;
    worst = std::max(worst, error);
    if (model.time() < 2 * period) worst_early = std::max(worst_early, error);
    if (model.time() > 8 * period) worst_late = std::max(worst_late, error);
  }
  std::cout << "Verlet: relative energy error over ten periods: " << worst << " (first two "
            << worst_early << ", last two " << worst_late << "), " << model.n_steps() << " steps\n";
  EXPECT_LT(worst, 1e-4);
  EXPECT_LT(worst_late, 1.5 * worst_early);
  EXPECT_EQ(model.n_links_broken(), 0u);
}

TEST(DemPhysics, MomentumIsConservedWhileTheRingBreaksWithContacts) {
  // Beam and contact forces come in equal and opposite pairs acting at the same point, so the
  // total force and torque vanish at every evaluation. Linear momentum is then conserved by the
  // (linear) Gear corrector to round-off; angular momentum, quadratic in the state, only to the
  // integrator's truncation error, which is far below the 1e-10 asserted here.
  const RingMesh mesh = build_ring_mesh(ring(20, 0.2, 3));
  ModelParameters m;
  m.integrator = TimeIntegrator::gear6;
  m.contact.damping = 0.3;
  m.contact.friction = 0.5;
  DemModel model(mesh, m);
  std::vector<double> vx(model.n_bodies()), vy(model.n_bodies()), w(model.n_bodies());
  double scale_p = 0, scale_l = 0;
  for (std::size_t b = 0; b < model.n_bodies(); ++b) {
    const double r = std::hypot(model.x(b), model.y(b));
    vx[b] = 0.05 * model.x(b) / r + 0.01;  // radial burst plus a drift
    vy[b] = 0.05 * model.y(b) / r - 0.02;
    w[b] = 0.01 * std::sin(static_cast<double>(b));
    scale_p += model.mass()[b] * std::hypot(vx[b], vy[b]);
    scale_l += model.mass()[b] * r * std::hypot(vx[b], vy[b]) + model.inertia()[b] * std::abs(w[b]);
  }
  model.set_velocity(vx, vy, w);
  const Vec2 p0 = model.linear_momentum();
  const double l0 = model.angular_momentum();
  model.advance(6000);
  EXPECT_GT(model.n_links_broken(), 50u);  // it did break
  EXPECT_GT(model.contacts().n_rebuilds(), 1u);
  const Vec2 p1 = model.linear_momentum();
  std::cout << "momentum error " << std::hypot(p1.x - p0.x, p1.y - p0.y) / scale_p << ", angular "
            << std::abs(model.angular_momentum() - l0) / scale_l << " (relative)\n";
  EXPECT_NEAR(p1.x, p0.x, 1e-12 * scale_p);
  EXPECT_NEAR(p1.y, p0.y, 1e-12 * scale_p);
  EXPECT_NEAR(model.angular_momentum(), l0, 1e-10 * scale_l);
}

TEST(DemPhysics, UndampedHeadOnCollisionReturnsTheKineticEnergy) {
  // Two unit squares meet face to face: the overlap grows linearly with depth, the force is
  // along the axis and elastic, so all kinetic energy must come back. 1 % allows the Gear
  // scheme's error over the short, stiff contact (about 150 steps).
  const RingMesh mesh = two_squares(0.2);
  ModelParameters m;
  m.integrator = TimeIntegrator::gear6;
  DemModel model(mesh, m);
  model.set_velocity({0.05, -0.05}, {0.0, 0.0}, {0.0, 0.0});
  const double e0 = model.kinetic_energy();
  double e_min = e0;
  while (model.time() < 20.0) {
    model.step();
    e_min = std::min(e_min, model.kinetic_energy());
  }
  std::cout << "kinetic energy returned: " << model.kinetic_energy() / e0 << "\n";
  EXPECT_LT(e_min, 0.5 * e0);  // they did collide
  EXPECT_NEAR(model.kinetic_energy(), e0, 0.01 * e0);
  EXPECT_LT(model.vx(0), 0.0);  // and bounced back
  EXPECT_GT(model.vx(1), 0.0);
  EXPECT_NEAR(model.vy(0), 0.0, 1e-12);  // symmetric: no sideways motion, no spin
  EXPECT_NEAR(model.omega(0), 0.0, 1e-10);
}

TEST(DemPhysics, EveryOverlappingPairIsInContactWhileTheRingBreaks) {
  // The contact search skips pairs it can prove apart (intact beam, gaps kept from earlier
  // steps, bounding circles). A skip that is not safe would miss a contact: at every step the
  // number of pairs in contact must equal a brute-force count over all pairs without an intact
  // beam whose polygons overlap (Verlet: the forces are evaluated at the stepped positions).
  const RingMesh mesh = build_ring_mesh(ring(12, 0.3, 5));
  ModelParameters m;
  m.integrator = TimeIntegrator::verlet;
  DemModel model(mesh, m);
  std::vector<double> vx(model.n_bodies()), vy(model.n_bodies()), w(model.n_bodies());
  for (std::size_t b = 0; b < model.n_bodies(); ++b) {
    const double r = std::hypot(model.x(b), model.y(b));
    vx[b] = 0.02 * model.x(b) / r;  // a radial burst with random spins: cracks open and close
    vy[b] = 0.02 * model.y(b) / r;
    w[b] = 0.02 * std::sin(3.7 * static_cast<double>(b));
  }
  model.set_velocity(vx, vy, w);
  std::set<std::pair<std::size_t, std::size_t>> bonded;
  const std::size_t n = model.n_bodies();
  std::vector<std::vector<Vec2>> polygon(n);
  std::vector<double> radius(n);
  std::size_t most = 0, steps_with_contacts = 0;
  for (int step = 0; step < 500; ++step) {
    // The forces of a step see the beams as they were before it (breaking comes last).
    const std::vector<std::uint8_t> intact = model.link_intact();
    model.step();
    bonded.clear();
    for (std::size_t k = 0; k < mesh.links.size(); ++k) {
      if (intact[k])
        bonded.insert({static_cast<std::size_t>(mesh.links[k].cell_a),
                       static_cast<std::size_t>(mesh.links[k].cell_b)});
    }
    for (std::size_t b = 0; b < n; ++b) {
      model.world_polygon(b, polygon[b]);
      radius[b] = 0.0;  // of the circle about the centroid holding the polygon
      for (const Vec2& v : polygon[b])
        radius[b] = std::max(radius[b], std::hypot(v.x - model.x(b), v.y - model.y(b)));
    }
    std::size_t overlapping = 0;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        if (std::hypot(model.x(j) - model.x(i), model.y(j) - model.y(i)) >
            (radius[i] + radius[j]) * (1 + 1e-12))
          continue;
        if (bonded.count({i, j})) continue;
        PolygonOverlap o;
        if (convex_overlap(polygon[i].data(), polygon[i].size(), {model.x(i), model.y(i)},
                           polygon[j].data(), polygon[j].size(), {model.x(j), model.y(j)}, o))
          ++overlapping;
      }
    }
    ASSERT_EQ(model.contacts().n_active(), overlapping) << "step " << step + 1;
    most = std::max(most, overlapping);
    if (overlapping > 0) ++steps_with_contacts;
  }
  std::cout << model.n_links_broken() << " beams broken, up to " << most << " contacts, "
            << steps_with_contacts << " steps with contacts\n";
  EXPECT_GT(model.n_links_broken(), 30u);  // it did break
  EXPECT_GT(steps_with_contacts, 100u);    // and its pieces touched
}

TEST(DemPhysics, RelativeRebuildKeepsEveryContactWithFewerRebuilds) {
  // contact.rebuild = relative takes the common translation and expansion of all bodies out of
  // each body's motion before the Verlet criterion: a ring expanding as v = rate·X moves no pair
  // closer (docs/dem.md, "Contact search"), so the list is rebuilt only when bodies move against
  // each other. The list still holds every pair that can touch, and pairs are visited and summed
  // in (i, j) order whatever else it holds, so the run must be the same as with the absolute
  // criterion bit for bit (positions, velocities, beams, contacts), with fewer rebuilds. The
  // breaking ring at a normalised rate of 0.1 (every boundary's neighbourhood: segments, then
  // pieces touching as they separate) for 3 R/v_e.
  const RingMesh mesh = build_ring_mesh(ring(20, 0.2, 3));
  const double R = 20.0, v_e = 0.925;  // approximate; only sets the rate and the run length
  struct Outcome {
    std::vector<double> state;
    std::size_t broken = 0, contacts = 0, most_contacts = 0;
    std::uint64_t rebuilds = 0;
  };
  auto run = [&](ContactRebuild criterion) {
    ModelParameters m;  // the defaults: velocity Verlet, breakable beams, damping, contacts
    m.contact_rebuild = criterion;
    DemModel model(mesh, m);
    model.set_radial_velocity_homogeneous(0.1 * v_e / R);
    Outcome out;
    while (model.time() < 3 * R / v_e) {
      model.step();
      out.most_contacts = std::max(out.most_contacts, model.contacts().n_active());
    }
    for (std::size_t b = 0; b < model.n_bodies(); ++b)
      for (double v :
           {model.x(b), model.y(b), model.phi(b), model.vx(b), model.vy(b), model.omega(b)})
        out.state.push_back(v);
    out.broken = model.n_links_broken();
    out.contacts = model.contacts().n_active();
    out.rebuilds = model.contacts().n_rebuilds();
    return out;
  };
  const Outcome absolute = run(ContactRebuild::absolute);
  const Outcome relative = run(ContactRebuild::relative);
  std::cout << "rebuilds: absolute " << absolute.rebuilds << ", relative " << relative.rebuilds
            << "; " << absolute.broken << " beams broken, up to " << absolute.most_contacts
            << " contacts\n";
  EXPECT_GT(absolute.broken, 50u);        // it broke
  EXPECT_GT(absolute.most_contacts, 0u);  // and its pieces touched
  EXPECT_EQ(relative.broken, absolute.broken);
  EXPECT_EQ(relative.contacts, absolute.contacts);
  EXPECT_EQ(relative.most_contacts, absolute.most_contacts);
  ASSERT_EQ(relative.state.size(), absolute.state.size());
  std::size_t differ = 0;
  for (std::size_t k = 0; k < absolute.state.size(); ++k)
    differ += relative.state[k] != absolute.state[k] ? 1 : 0;  // bitwise, no tolerance
  EXPECT_EQ(differ, 0u) << "of " << absolute.state.size() << " state values";
  // Measured 4 against 40: the ring's outward motion (ε̇R·t, past half the 0.3 l0 skin every
  // 0.075 R/v_e at this rate: 40 in 3 R/v_e) no longer counts; a third is the margin.
  EXPECT_LT(3 * relative.rebuilds, absolute.rebuilds);
}

TEST(DemPhysics, MeasuredWaveSpeedMatchesTheStaticModulus) {
  // A bar's longitudinal waves travel at √(Y/ρ) in the long-wave limit; the piston front's
  // half-amplitude point does so too. 5 % covers the lattice's dispersion and the
  // realisation-to-realisation scatter of Y (≈ 1 % between strips).
  const MeshParameters lattice;
  const ModelParameters material;
  const double v_e = measure_wave_speed(material, lattice);
  MaterialProbe probe;  // three strips of the wave probe's size
  probe.width = 10, probe.aspect = 6, probe.samples = 3, probe.first_seed = 1001;
  const ElasticMeasurement elastic = measure_elastic(
      probe, lattice, dem_material_model(material).elastic, Communicator::self, false);
  const double static_speed = elastic.bar_wave_speed();
  std::cout << "v_e = " << v_e << ", sqrt(Y/rho) = " << static_speed << "\n";
  EXPECT_NEAR(v_e, static_speed, 0.05 * static_speed);
  // Scaling: doubling E and quadrupling ρ halves nothing but the speed by √2 · ½ = 1/√2.
  ModelParameters stiff = material;
  stiff.beam.young_modulus = 2.0;
  stiff.density = 4.0;
  EXPECT_NEAR(measure_wave_speed(stiff, lattice), v_e / std::sqrt(2.0), 1e-6 * v_e);
}

TEST(DemPhysics, VerletDrivesThePistonToTheSameWaveSpeed) {
  // The probe's piston dofs with velocity Verlet: the front must travel at the speed the Gear
  // scheme measures. Both resolve the front (a few hundred steps per l0/v_e at either dt); the
  // schemes' different dispersion at the lattice scale moves the half-amplitude arrival by
  // less than 1 %.
  const MeshParameters lattice;
  ModelParameters verlet;
  verlet.integrator = TimeIntegrator::verlet;
  const double v_gear = measure_wave_speed(ModelParameters{}, lattice);
  const double v_verlet = measure_wave_speed(verlet, lattice);
  std::cout << "wave speed: gear6 " << v_gear << ", verlet " << v_verlet << "\n";
  EXPECT_NEAR(v_verlet, v_gear, 0.01 * v_gear);
}

TEST(DemPhysics, ThinRingBreathesAtTheMeasuredWaveSpeed) {
  // A thin ring's radial breathing mode has ω = v_e / R_m (R_m the mean radius). The lattice
  // surfaces and the finite thickness (ΔR/R = 0.1) shift it by a few per cent: 5 %.
  const MeshParameters p = ring(30, 0.1);
  const double v_e = measure_wave_speed(ModelParameters{}, p);
  const RingMesh mesh = build_ring_mesh(p);
  DemModel model(mesh, unbreakable());
  model.set_radial_velocity_uniform(1e-4);
  const double r0 = mean_radius(model);
  // Zero crossings of the radial displacement, downward and upward: half periods.
  std::vector<double> crossings;
  double previous = 0.0;
  while (crossings.size() < 5 && model.time() < 2000) {
    model.step();
    const double u = mean_radius(model) - r0;
    if (model.n_steps() > 10 && (previous > 0) != (u > 0)) crossings.push_back(model.time());
    previous = u;
  }
  ASSERT_GE(crossings.size(), 5u);
  const double period = 0.5 * (crossings[4] - crossings[0]);
  const double expected = 2 * M_PI * (30 - 1.5) / v_e;
  std::cout << "breathing period " << period << ", 2 pi R_m / v_e = " << expected << "\n";
  EXPECT_NEAR(period, expected, 0.05 * expected);
}

TEST(DemPhysics, TrajectoryConvergesWithTheTimeStep) {
  // Time-step convergence: the same unbreakable ring to the same time with dt, dt/2,
  // dt/4. With r2 and r3 started from the initial accelerations and jerk (DemModel::
  // set_velocity) and r4 = r5 = 0, the start-up limits the global order to 3 at worst; the
  // corrector itself is of order 5 (test_gear). A slope below 2.7 would mean an inconsistent
  // start (order 2) or forces that are not smooth in the state.
  MeshParameters p = ring(10, 0.3);
  const RingMesh mesh = build_ring_mesh(p);
  std::vector<std::vector<double>> states;
  std::size_t n0 = 0;
  for (int level = 0; level < 3; ++level) {
    ModelParameters m = unbreakable();
    m.dt_safety = (1.0 / 3.0) / (1 << level);  // dt ∝ safety: exactly halved
    DemModel model(mesh, m);
    model.set_radial_velocity_uniform(0.01);
    if (level == 0) n0 = static_cast<std::size_t>(std::lround(5.0 / model.time_step()));
    model.advance(n0 << level);
    std::vector<double> state;
    for (std::size_t b = 0; b < model.n_bodies(); ++b)
      state.insert(state.end(), {model.x(b), model.y(b), model.phi(b)});
    states.push_back(state);
  }
  double e1 = 0, e2 = 0;
  for (std::size_t k = 0; k < states[0].size(); ++k) {
    e1 = std::max(e1, std::abs(states[0][k] - states[1][k]));
    e2 = std::max(e2, std::abs(states[1][k] - states[2][k]));
  }
  const double order = std::log2(e1 / e2);
  std::cout << "observed order " << order << " (differences " << e1 << ", " << e2 << ")\n";
  EXPECT_GT(order, 2.7);
  EXPECT_LT(e1, 1e-8);  // and the default step is already accurate: 10⁻⁸ l0 after 580 steps
}

TEST(DemPhysics, NanIsDetectedWithTheStep) {
  const RingMesh mesh = build_ring_mesh(ring(10, 0.3));
  DemModel model(mesh, ModelParameters{});
  std::vector<double> vx(model.n_bodies(), 0.0), vy(model.n_bodies(), 0.0),
      w(model.n_bodies(), 0.0);
  vx[7] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(model.set_velocity(vx, vy, w), std::invalid_argument);  // caught at the input
  // A NaN that appears during the run (injected through the piston constraint of body 7) stops
  // it with the step and the body named.
  model.prescribe_x_velocity({7}, std::numeric_limits<double>::quiet_NaN());
  try {
    model.advance(10);
    FAIL() << "expected an InstabilityError";
  } catch (const InstabilityError& e) {
    const std::string what = e.what();
    std::cout << what << "\n";
    EXPECT_NE(what.find("step 2 "), std::string::npos) << what;  // set after step 1, seen by step 2
    EXPECT_NE(what.find("body 7 "), std::string::npos) << what;
  }
}

/// The first time after t_from at which s crosses zero upward (linear interpolation between
/// the steps), or −1.
double upward_zero(const std::vector<double>& t, const std::vector<double>& s, double t_from) {
  for (std::size_t k = 1; k < s.size(); ++k)
    if (t[k - 1] >= t_from && s[k - 1] < 0.0 && s[k] >= 0.0)
      return t[k - 1] + (t[k] - t[k - 1]) * (-s[k - 1]) / (s[k] - s[k - 1]);
  return -1.0;
}

// --- selective mass scaling (run.mass_scaling, docs/dem.md "Mass scaling") ----------------------

// A body's own frequency with its neighbours held, against the Euler–Bernoulli element: for
// body 0 of two bonded unit squares (e = x), the block is k_a on x and, on (y, φ), the 2×2
// [[12EI/L³, 6EI/L²], [6EI/L², 4EI/L]] over the mass and the moment of inertia. Exact to
// round-off (a 3×3 eigen-solve).
TEST(DemMassScaling, ABodysOwnFrequencyIsItsBlockOfTheElementStiffness) {
  const RingMesh mesh = two_bonded_squares();
  DemModel model(mesh, unbreakable());
  const BeamSet& beams = model.beams();
  const double m = model.mass()[0], j = model.inertia()[0];
  const double l = beams.rest_length[0], k = beams.bending_stiffness[0];  // k = EI/L
  const double axial = beams.axial_stiffness[0] / l / m;
  const double a = 12.0 * k / (l * l) / m, c = 6.0 * k / l / std::sqrt(m * j), d = 4.0 * k / j;
  const double bending = 0.5 * (a + d) + std::sqrt(0.25 * (a - d) * (a - d) + c * c);
  const std::vector<double> own =
      beam_body_frequency(beams, model.mass().data(), model.inertia().data());
  const double expected = std::sqrt(std::max(axial, bending));
  EXPECT_NEAR(own[0], expected, 1e-12 * expected);
  EXPECT_NEAR(own[1], expected, 1e-12 * expected);  // the mirror image
  // The pair's own mode lies above each body's held frequency (both move): the global ω_max
  // estimate is the larger.
  EXPECT_GT(model.omega_max_beams(), own[0]);
}

// The step grows by the factor asked for, from mass added to few cells, and what the run
// reports as masses (the fragments') stays physical. R = 30, ΔR/R = 0.1, contacts off so that
// the beams alone set the step: measured 25 of 687 cells and 0.85 % added mass at 1.5; the
// bounds below are twice that. The loop stops within 2 % of the target (DemModel::scale_masses).
TEST(DemMassScaling, TheStepGrowsByTheFactorFromAFewCellsAndMassesStayPhysical) {
  const RingMesh mesh = build_ring_mesh(ring(30, 0.1));
  ModelParameters plain = unbreakable(TimeIntegrator::verlet);
  ModelParameters scaled = plain;
  scaled.mass_scaling = 1.5;
  DemModel a(mesh, plain), b(mesh, scaled);
  EXPECT_EQ(a.added_mass_fraction(), 0.0);
  EXPECT_EQ(a.n_mass_scaled_cells(), 0u);
  EXPECT_GT(b.time_step() / a.time_step(), 1.5 / 1.02);
  EXPECT_LE(b.time_step() / a.time_step(), 1.5 * 1.001);
  EXPECT_GT(b.added_mass_fraction(), 0.0);
  EXPECT_LT(b.added_mass_fraction(), 0.02);
  EXPECT_LT(b.n_mass_scaled_cells(), mesh.n_cells() / 10);
  for (std::size_t c = 0; c < mesh.n_cells(); ++c) {
    EXPECT_EQ(b.mass()[c], plain.density * mesh.area[c]);  // physical, bit for bit
    EXPECT_EQ(b.inertia()[c], plain.density * mesh.polar_moment[c]);
  }
}

// The scaled model is a mechanical system of its own: kicked radially, undamped, unbreakable, it
// conserves its energy as the unscaled one does (Verlet's energy error stays bounded, 1.1e-5
// measured over three breathing periods; a force that is not the gradient of the energy, or a
// mass the integrator and the energy disagree on, would drift past 1e-4).
TEST(DemMassScaling, AScaledRingConservesItsEnergy) {
  const RingMesh mesh = build_ring_mesh(ring(15, 0.2));
  ModelParameters p = unbreakable(TimeIntegrator::verlet);
  p.mass_scaling = 2.0;
  DemModel model(mesh, p);
  ASSERT_GT(model.n_mass_scaled_cells(), 0u);
  const double worst = worst_energy_error(model, 15, 3, 100);
  std::cout << "relative energy error over three periods, mass scaling 2: " << worst << "\n";
  EXPECT_LT(worst, 1e-4);
}

TEST(DemBondedOverlap, BondedSquaresAreStifferInCompressionByTheContactSpring) {
  // Two bonded unit squares whose centroids approach: their faces press into each other over
  // the whole shared edge (w = 1), the overlap is w·δ, so with contact.bonded_overlap the
  // contact adds k_c = E_c·w/l_c = E_c·2/r (1/l_c = 2/r, r = 1/√π) to the beam's EA/L0 = 1 in
  // compression, and nothing in tension (the faces part). The relative coordinate s = L − L0 is
  // a bilinear oscillator of reduced mass ½: the compressed half-period is π/ω_c with
  // ω_c = √(2(1 + 2√π)), the stretched one π/√2. Without bonded overlap both halves are π/√2.
  // The contact "energy" F²/(2k_n) is exact for a flat face (contact_law.hpp), so K + U_beam +
  // U_contact is conserved. Gear at dt_safety 1/3 resolves each half-period by tens of steps;
  // the zero crossings, interpolated linearly between steps, agree with theory to 1e-5
  // (measured); bound 5e-3. Energy: the stiffness jumps where the faces start to touch (s = 0),
  // which the Gear scheme crosses to first order only: measured 1.1e-3 of E0 after three
  // crossings (2.3e-4 at a 3.3× smaller step: the kink's error, not the law's; 2e-7 without
  // bonded overlap, no kink); bound 3e-3.
  const RingMesh mesh = two_bonded_squares();
  const double k_contact = 2.0 * std::sqrt(M_PI);
  const double half_compressed = M_PI / std::sqrt(2.0 * (1.0 + k_contact));
  const double half_stretched = M_PI / std::sqrt(2.0);
  for (const bool bonded : {true, false}) {
    ModelParameters m = unbreakable();
    m.contact_enabled = true;
    m.bonded_overlap = bonded;
    DemModel model(mesh, m);
    const double v = 1e-3;
    model.set_velocity({v, -v}, {0.0, 0.0}, {0.0, 0.0});  // approaching: compression first
    const double e0 = model.kinetic_energy();
    std::vector<double> t{0.0}, s{0.0};
    double balance = 0.0;
    while (model.time() < 3.0 * (half_compressed + half_stretched)) {
      model.step();
      t.push_back(model.time());
      s.push_back(model.x(1) - model.x(0) - 1.0);
      balance = std::max(balance, std::abs(model.kinetic_energy() + model.elastic_energy() +
                                           model.contacts().energy() - e0) /
                                      e0);
    }
    const double first_up = upward_zero(t, s, 0.0);  // end of the first compressed half
    const double second_up = upward_zero(t, s, first_up + 1e-9);
    ASSERT_GT(first_up, 0.0);
    ASSERT_GT(second_up, first_up);
    const double compressed = bonded ? half_compressed : half_stretched;
    std::cout << (bonded ? "bonded overlap" : "no bonded overlap") << ": compressed half "
              << first_up << " (theory " << compressed << "), period " << second_up - first_up
              << " (theory " << compressed + half_stretched << "), energy balance " << balance
              << "\n";
    EXPECT_NEAR(first_up, compressed, 5e-3 * compressed);
    EXPECT_NEAR(second_up - first_up, compressed + half_stretched,
                5e-3 * (compressed + half_stretched));
    EXPECT_LT(balance, 3e-3);
    EXPECT_EQ(model.n_links_broken(), 0u);
  }
}

TEST(DemDamping, AxialTwoBodyOscillatorDecaysAndDissipatesAsTheory) {
  // Two bonded unit squares pulled apart along their beam: the relative coordinate
  // s = L − L0 is a damped oscillator with reduced mass ½, k = EA/L0 = 1, ω = √2 and, by the
  // definition of beam.damping, ratio ζ. The Gear scheme at ω·dt ≈ 0.05 follows the
  // trajectory to ~1e-5 of its amplitude over these periods (5th order; the damping forces see
  // its predicted velocity), and the dissipated energy is integrated by the trapezoidal rule
  // (error O((ω·dt)²)·ζ of the energy). Measured: decrement within 3e-6 relative, dissipated
  // energy within 5e-5 E0 of theory, balance K + U + D − E0 within 1.1e-4 E0 at every step.
  // Bounds (about ten times the measured): 1e-4 of the decrement, 5e-4 E0, 1e-3 E0, and 1e-3 of
  // the amplitude for the trajectory.
  const RingMesh mesh = two_bonded_squares();
  for (const double zeta : {0.05, 0.2}) {
    ModelParameters m = unbreakable();
    m.beam.damping = zeta;
    DemModel model(mesh, m);
    const double v = 1e-3;
    model.set_velocity({-v, v}, {0.0, 0.0}, {0.0, 0.0});
    const DampedOscillator theory{std::sqrt(2.0), zeta, 2 * v};
    const double e0 = model.kinetic_energy();
    std::vector<double> s;
    double worst = 0, balance = 0;
    while (model.time() < 6 * 2 * M_PI / theory.omega) {
      model.step();
      s.push_back(model.x(1) - model.x(0) - 1.0);
      worst = std::max(worst, std::abs(s.back() - theory.q(model.time())));
      // The energy balance closes with the damping term at every step.
      balance = std::max(balance, std::abs(model.kinetic_energy() + model.elastic_energy() +
                                           model.dissipated_energy() - e0) /
                                      e0);
    }
    const std::vector<double> peaks = maxima(s);
    ASSERT_GE(peaks.size(), 4u);
    const double decrement = std::log(peaks[1] / peaks[2]);
    const double dissipated_theory = e0 - 0.5 * theory.energy(model.time());  // mode mass ½
    std::cout << "axial, zeta " << zeta << ": decrement " << decrement << " (theory "
              << theory.log_decrement() << "), dissipated " << model.dissipated_by_damping()
              << " (theory " << dissipated_theory << "), worst |s - theory| " << worst
              << ", omega dt " << theory.omega * model.time_step() << ", balance " << balance
              << "\n";
    EXPECT_NEAR(decrement, theory.log_decrement(), 1e-4 * theory.log_decrement());
    EXPECT_NEAR(model.dissipated_by_damping(), dissipated_theory, 5e-4 * e0);
    EXPECT_LT(balance, 1e-3);
    EXPECT_LT(worst, 1e-3 * 2 * v / theory.omega);
    EXPECT_NEAR(model.y(0), 0.0, 1e-15);  // the motion stays on the axis: no shear, no spin
    EXPECT_NEAR(model.omega(0), 0.0, 1e-15);
  }
}

TEST(DemDamping, VerletFollowsTheDampedOscillatorToSecondOrder) {
  // The axial oscillator above with velocity Verlet, the default integrator. The damping forces
  // see the predicted velocity v* = v + dt·a (docs/dem.md, "Velocity-dependent forces with
  // Verlet"), an O(dt²) error, so the scheme stays second order: halving dt must cut the worst
  // deviation from the analytic trajectory by 4 (asserted 3.2–4.8, i.e. an observed order
  // 1.7–2.3), and at the finest step the decrement must match theory to 1e-3. Measured at
  // ω·dt = 0.073, 0.036, 0.018: worst deviations 6.2e-4, 1.5e-4, 3.8e-5 of the amplitude
  // (ratios 4.05, 4.02), decrement 1.5e-4 from theory at the finest.
  const RingMesh mesh = two_bonded_squares();
  const double zeta = 0.2, v = 1e-3;
  const DampedOscillator theory{std::sqrt(2.0), zeta, 2 * v};
  std::vector<double> worst, decrement;
  for (const double safety : {1.0 / 12, 1.0 / 24, 1.0 / 48}) {
    ModelParameters m = unbreakable(TimeIntegrator::verlet);
    m.beam.damping = zeta;
    m.dt_safety = safety;
    DemModel model(mesh, m);
    model.set_velocity({-v, v}, {0.0, 0.0}, {0.0, 0.0});
    std::vector<double> s;
    double w = 0;
    while (model.time() < 6 * 2 * M_PI / theory.omega) {
      model.step();
      s.push_back(model.x(1) - model.x(0) - 1.0);
      w = std::max(w, std::abs(s.back() - theory.q(model.time())));
    }
    const std::vector<double> peaks = maxima(s);
    ASSERT_GE(peaks.size(), 4u);
    worst.push_back(w);
    decrement.push_back(std::log(peaks[1] / peaks[2]));
    std::cout << "verlet, omega dt " << theory.omega * model.time_step() << ": worst |s - theory| "
              << w / (2 * v / theory.omega) << " of the amplitude, decrement " << decrement.back()
              << " (theory " << theory.log_decrement() << ")\n";
  }
  for (std::size_t k = 0; k + 1 < worst.size(); ++k) {
    EXPECT_GT(worst[k] / worst[k + 1], 3.2) << "level " << k;
    EXPECT_LT(worst[k] / worst[k + 1], 4.8) << "level " << k;
  }
  EXPECT_NEAR(decrement.back(), theory.log_decrement(), 1e-3 * theory.log_decrement());
}

TEST(DemDamping, RotationalTwoBodyOscillatorIsDampedWithTheSameRelaxationTime) {
  // The same pair spun in opposite senses (ω = ±w): Θi = −Θj = φ, no shear and no stretch,
  // J φ̈ = −2(EI/L0)(φ + τ φ̇) with J = 1/6, EI/L0 = 1/12: ω_rot = 1 and, with the beam's
  // τ = 2ζ/ω_axial (ω_axial = √2), the ratio ζ_rot = τ ω_rot/2 = ζ/√2. Tolerances as above
  // (measured: decrement within 1e-6, dissipated within 2e-5 E0, balance within 4e-5 E0).
  const RingMesh mesh = two_bonded_squares();
  const double zeta = 0.2;
  ModelParameters m = unbreakable();
  m.beam.damping = zeta;
  DemModel model(mesh, m);
  const double w = 1e-3;
  model.set_velocity({0.0, 0.0}, {0.0, 0.0}, {w, -w});
  const DampedOscillator theory{1.0, zeta / std::sqrt(2.0), w};
  const double e0 = model.kinetic_energy();
  std::vector<double> phi;
  double balance = 0;
  while (model.time() < 5 * 2 * M_PI) {
    model.step();
    phi.push_back(model.phi(0));
    balance = std::max(balance, std::abs(model.kinetic_energy() + model.elastic_energy() +
                                         model.dissipated_energy() - e0) /
                                    e0);
  }
  const std::vector<double> peaks = maxima(phi);
  ASSERT_GE(peaks.size(), 3u);
  const double decrement = std::log(peaks[0] / peaks[1]);
  const double dissipated_theory = e0 - 2 * (1.0 / 6.0) * theory.energy(model.time());
  std::cout << "rotation: decrement " << decrement << " (theory " << theory.log_decrement()
            << "), dissipated " << model.dissipated_by_damping() << " (theory " << dissipated_theory
            << "), balance " << balance << ", omega dt " << model.time_step() << "\n";
  EXPECT_NEAR(decrement, theory.log_decrement(), 1e-4 * theory.log_decrement());
  EXPECT_NEAR(model.dissipated_by_damping(), dissipated_theory, 5e-4 * e0);
  EXPECT_LT(balance, 1e-3);
  EXPECT_NEAR(model.x(0), 0.0, 1e-12);  // the centres stay put
  EXPECT_NEAR(model.x(1), 1.0, 1e-12);
}

TEST(DemDamping, EnergyBalanceClosesInABreakingRing) {
  // A ring that breaks, with contacts and damped beams: K + U + C + D stays E0 (no external
  // work). Without damping the balance of such runs is ~1e-4 (docs/dem.md); the damping term is
  // integrated like the contact dissipation (P·dt), so the same order is expected: bound 2e-3.
  const RingMesh mesh = build_ring_mesh(ring(20, 0.2, 3));
  ModelParameters m;
  m.beam.damping = 0.1;
  DemModel model(mesh, m);
  model.set_radial_velocity_uniform(0.03);
  const double e0 = model.kinetic_energy();
  double worst = 0;
  for (int k = 0; k < 40; ++k) {
    model.advance(200);
    const double total = model.kinetic_energy() + model.elastic_energy() +
                         model.contacts().energy() + model.dissipated_energy();
    worst = std::max(worst, std::abs(total - e0) / e0);
  }
  std::cout << "damped breaking ring: " << model.n_links_broken() << " beams broken, damping took "
            << model.dissipated_by_damping() / e0 << " of E0, worst balance error " << worst
            << "\n";
  EXPECT_GT(model.n_links_broken(), 50u);
  EXPECT_GT(model.dissipated_by_damping(), 0.0);
  EXPECT_LT(worst, 2e-3);
  EXPECT_LT(model.damping_step_factor(), 1.0);
}

class DemThreads : public ::testing::TestWithParam<TimeIntegrator> {};

TEST_P(DemThreads, ResultsAreBitIdenticalForOneAndTwoThreads) {
  const RingMesh mesh = build_ring_mesh(ring(20, 0.2, 5));
  ModelParameters parameters;
  parameters.integrator = GetParam();
  parameters.contact.damping = 0.3;  // the velocity-dependent forces too
  parameters.contact.friction = 0.5;
  parameters.beam.damping = 0.05;
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    DemModel model(mesh, parameters);
    model.set_radial_velocity_uniform(0.02);
    model.advance(3000);
    std::vector<double> state;
    for (std::size_t b = 0; b < model.n_bodies(); ++b)
      state.insert(state.end(), {model.x(b), model.y(b), model.phi(b), model.vx(b)});
    return std::make_pair(state, model.n_links_broken());
  };
  const auto one = run(1);
  const auto two = run(2);
  EXPECT_GT(one.second, 0u);
  EXPECT_EQ(one.second, two.second);
  ASSERT_EQ(one.first.size(), two.first.size());
  for (std::size_t k = 0; k < one.first.size(); ++k) ASSERT_EQ(one.first[k], two.first[k]) << k;
}

INSTANTIATE_TEST_SUITE_P(DemPhysics, DemThreads,
                         ::testing::Values(TimeIntegrator::gear6, TimeIntegrator::verlet),
                         [](const ::testing::TestParamInfo<TimeIntegrator>& param) {
                           return param.param == TimeIntegrator::gear6 ? "gear6" : "verlet";
                         });
