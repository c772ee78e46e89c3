// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/dem/dem_model.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <variant>

#include "power_iteration.hpp"
#include "ringfrag/common/errors.hpp"

namespace ringfrag::dem {

DemModel::DemModel(const RingMesh& mesh, const ModelParameters& parameters)
    : parameters_(parameters), n_(mesh.n_cells()) {
  if (!(parameters.density > 0)) throw ConfigError("material.density", "must be > 0");
  if (!(parameters.dt_safety > 0 && parameters.dt_safety <= 1))
    throw ConfigError("run.dt_safety", "must be in (0, 1]");
  mass_.resize(n_);
  inv_mass_.resize(n_);
  inertia_.resize(n_);
  inv_inertia_.resize(n_);
  std::vector<double> x0(n_), y0(n_), phi0(n_, 0.0);
  for (std::size_t b = 0; b < n_; ++b) {
    mass_[b] = parameters.density * mesh.area[b];
    inertia_[b] = parameters.density * mesh.polar_moment[b];
    inv_mass_[b] = 1.0 / mass_[b];
    inv_inertia_[b] = 1.0 / inertia_[b];
    x0[b] = mesh.centroid[b].x;
    y0[b] = mesh.centroid[b].y;
  }
  physical_mass_ = mass_;
  physical_inertia_ = inertia_;
  beams_ = build_beam_set(mesh, parameters.beam);
  // Time step from the stiffest mode (see docs/dem.md): the highest natural frequency of the
  // linearised beam network, and of the contact springs that the most likely contacts form
  // (every bonded neighbour pressed back across its shared edge of width w at once, with the
  // contact law's stiffness bound for that width, contact_stiffness_bound, along the centroid
  // line), each estimated by power iteration and capped by the rigorous Gershgorin bound. With
  // run.mass_scaling the few cells that set it get mass first (the damping, the contacts and
  // the step then see the scaled masses: one consistent dynamics).
  if (parameters.mass_scaling > 1.0)
    omega_max_beams_ = scale_masses(x0, y0, estimate_beam_omega_max(x0, y0));
  set_beam_damping(beams_, parameters.beam.damping, mass_.data());
  break_time_.assign(beams_.size(), -1.0);
  contacts_ = ContactSet(mesh, beams_, mass_, parameters.contact, parameters.contact_skin,
                         parameters.contact_rebuild, parameters.bonded_overlap);
  if (!(parameters.mass_scaling > 1.0)) omega_max_beams_ = estimate_beam_omega_max(x0, y0);
  omega_max_ = omega_max_beams_;
  if (parameters.contact_enabled) {
    omega_max_contact_ = contacts_.estimate_omega_max(beams_, inv_mass_);
    // Unbonded contacts replace the beam of their pair; bonded overlap adds the contact spring to
    // the intact beam, and λ_max(K_b + K_c) ≤ λ_max(K_b) + λ_max(K_c) (Weyl) bounds the sum.
    omega_max_ = parameters.bonded_overlap ? std::sqrt(omega_max_beams_ * omega_max_beams_ +
                                                       omega_max_contact_ * omega_max_contact_)
                                           : std::max(omega_max_, omega_max_contact_);
  }
  // Beam damping shrinks the stable step. Central differences on ẍ + c ẋ + ω² x = 0 are stable
  // while ω²dt²/4 + c·dt/2 ≤ 1, i.e. ω·dt ≤ 2(√(1 + ζ²) − ζ) with ζ = c/(2ω); for the whole
  // network uᵀ(K̃dt²/4 + C̃dt/2)u ≤ 1 for every unit u suffices (K̃, C̃ the mass-normalised
  // stiffness and damping matrices), which holds with ω = ω_max and c = c_max, the largest
  // eigenvalue of C̃. So the step takes the factor √(1 + ζ²) − ζ, ζ = c_max/(2ω_max), for
  // either integrator (docs/dem.md, "Time step").
  if (beams_.damped) {
    const double zeta = 0.5 * estimate_beam_damping_max(x0, y0) / omega_max_;
    damping_step_factor_ = std::sqrt(1.0 + zeta * zeta) - zeta;
  }
  // dt = run.dt_safety × (the integrator's stability limit in ω·dt) / ω_max.
  if (parameters.integrator == TimeIntegrator::gear6) {
    dt_ = gear6_time_step(omega_max_, parameters.dt_safety) * damping_step_factor_;
    integrator_ = GearIntegrator6(3 * n_, dt_);
  } else {
    dt_ = verlet_time_step(omega_max_, parameters.dt_safety) * damping_step_factor_;
    integrator_ = VelocityVerlet(3 * n_, dt_);
  }
  std::vector<double> q(3 * n_, 0.0), v(3 * n_, 0.0);
  std::copy(x0.begin(), x0.end(), q.begin());
  std::copy(y0.begin(), y0.end(), q.begin() + static_cast<std::ptrdiff_t>(n_));
  initialize_integrator(q.data(), v.data());  // at rest: the accelerations vanish
  force_x_.assign(n_, 0.0);
  force_y_.assign(n_, 0.0);
  torque_.assign(n_, 0.0);
  acceleration_.assign(3 * n_, 0.0);
}

double DemModel::scale_masses(const std::vector<double>& x0, const std::vector<double>& y0,
                              double omega_physical) {
  if (!(parameters_.mass_scaling >= 1.0 && parameters_.mass_scaling <= 10.0))
    throw ConfigError("run.mass_scaling", "must be in [1, 10]");
  // Selective mass scaling, as explicit codes do it for the elements that set their step: a
  // cell whose own frequency (neighbours held) lies above the target gets the mass that brings
  // it to the target. Two such cells side by side share a mode a little above their own
  // frequencies, so the network's ω_max is measured again and the cells' target lowered by what
  // is left, a few times (each a power iteration; docs/dem.md, "Mass scaling").
  const double target = omega_physical / parameters_.mass_scaling;
  const std::vector<double> own =
      beam_body_frequency(beams_, physical_mass_.data(), physical_inertia_.data());
  double cell_target = target, omega = omega_physical;
  for (int pass = 0; pass < 4; ++pass) {
    n_mass_scaled_ = 0;
    double added = 0, total = 0;
    for (std::size_t b = 0; b < n_; ++b) {
      const double ratio = own[b] / cell_target;
      const double factor = ratio > 1.0 ? ratio * ratio : 1.0;
      n_mass_scaled_ += factor > 1.0 ? 1 : 0;
      mass_[b] = physical_mass_[b] * factor;
      inertia_[b] = physical_inertia_[b] * factor;
      inv_mass_[b] = 1.0 / mass_[b];
      inv_inertia_[b] = 1.0 / inertia_[b];
      added += mass_[b] - physical_mass_[b];
      total += physical_mass_[b];
    }
    added_mass_fraction_ = added / total;
    omega = estimate_beam_omega_max(x0, y0);
    if (omega <= 1.02 * target) break;
    cell_target *= target / omega;
  }
  return omega;
}

double DemModel::estimate_beam_omega_max(const std::vector<double>& x0,
                                         const std::vector<double>& y0) {
  if (beams_.size() == 0) return 0.0;
  std::vector<double> inv_sqrt_mass(3 * n_);
  for (std::size_t b = 0; b < n_; ++b) {
    inv_sqrt_mass[b] = inv_sqrt_mass[n_ + b] = std::sqrt(inv_mass_[b]);
    inv_sqrt_mass[2 * n_ + b] = std::sqrt(inv_inertia_[b]);
  }
  // K u by a forward difference of the exact beam forces about the rest state (where they
  // vanish): K u ≈ −F(x0 + h u)/h, h small enough for the nonlinearity (O(h)) to be negligible.
  std::vector<double> x(n_), y(n_), phi(n_), fx(n_), fy(n_), tq(n_);
  const auto apply = [&](const std::vector<double>& u, std::vector<double>& f) {
    double umax = 0;
    for (double v : u) umax = std::max(umax, std::abs(v));
    const double h = 1e-7 / std::max(umax, 1e-300);
    for (std::size_t b = 0; b < n_; ++b) {
      x[b] = x0[b] + h * u[b];
      y[b] = y0[b] + h * u[n_ + b];
      phi[b] = h * u[2 * n_ + b];
    }
    compute_beam_forces(beams_, x.data(), y.data(), phi.data());
    gather_beam_forces(beams_, fx.data(), fy.data(), tq.data(), false);
    for (std::size_t b = 0; b < n_; ++b) {
      f[b] = -fx[b] / h;
      f[n_ + b] = -fy[b] / h;
      f[2 * n_ + b] = -tq[b] / h;
    }
  };
  const double estimate = detail::power_iteration(3 * n_, inv_sqrt_mass, apply);
  // 10 % margin on the estimate from below; never above the rigorous bound.
  return std::min(1.1 * estimate, beam_omega_max(beams_, mass_.data(), inertia_.data()));
}

double DemModel::estimate_beam_damping_max(const std::vector<double>& x0,
                                           const std::vector<double>& y0) {
  if (!beams_.damped) return 0.0;
  std::vector<double> inv_sqrt_mass(3 * n_);
  for (std::size_t b = 0; b < n_; ++b) {
    inv_sqrt_mass[b] = inv_sqrt_mass[n_ + b] = std::sqrt(inv_mass_[b]);
    inv_sqrt_mass[2 * n_ + b] = std::sqrt(inv_inertia_[b]);
  }
  // C u from the damped beam forces at the rest state (where the elastic ones vanish) with the
  // body velocities u: F = −C u, exact (the damping forces are linear in the velocities there).
  const std::vector<double> phi0(n_, 0.0);
  std::vector<double> fx(n_), fy(n_), tq(n_);
  const auto apply = [&](const std::vector<double>& u, std::vector<double>& f) {
    compute_beam_forces(beams_, x0.data(), y0.data(), phi0.data(),
                        BeamVelocities{u.data(), u.data() + n_, u.data() + 2 * n_, 1.0});
    gather_beam_forces(beams_, fx.data(), fy.data(), tq.data(), false);
    for (std::size_t b = 0; b < n_; ++b) {
      f[b] = -fx[b];
      f[n_ + b] = -fy[b];
      f[2 * n_ + b] = -tq[b];
    }
  };
  // power_iteration returns √λ; the 10 % margin on the estimate from below, as for ω_max.
  const double root = detail::power_iteration(3 * n_, inv_sqrt_mass, apply);
  return 1.1 * root * root;
}

void DemModel::set_velocity(const std::vector<double>& vx, const std::vector<double>& vy,
                            const std::vector<double>& omega) {
  if (vx.size() != n_ || vy.size() != n_ || omega.size() != n_)
    throw std::invalid_argument("set_velocity: one value per body expected");
  for (std::size_t b = 0; b < n_; ++b)
    if (!std::isfinite(vx[b]) || !std::isfinite(vy[b]) || !std::isfinite(omega[b]))
      throw std::invalid_argument(fmt::format("set_velocity: non-finite velocity of body {}", b));
  std::vector<double> q(positions(), positions() + 3 * n_), v(3 * n_);
  std::copy(vx.begin(), vx.end(), v.begin());
  std::copy(vy.begin(), vy.end(), v.begin() + static_cast<std::ptrdiff_t>(n_));
  std::copy(omega.begin(), omega.end(), v.begin() + static_cast<std::ptrdiff_t>(2 * n_));
  if (auto* verlet = std::get_if<VelocityVerlet>(&integrator_)) {
    // Verlet needs q, q' and the accelerations of this state, which its first kick uses.
    verlet->initialize(q.data(), v.data());
    compute_forces();
    verlet->initialize(q.data(), v.data(), acceleration_.data());
    contacts_.request_rebuild();
    return;
  }
  auto& gear = std::get<GearIntegrator6>(integrator_);
  // Consistent start (see gear_integrator.hpp: a missing r_k costs global order): r2 from the
  // accelerations of the current state, r3 from the jerk da/dt = (a(q + h v) − a(q − h v))/(2h),
  // a central difference along the initial motion with displacements of 1e-7 l0 (truncation
  // O(h²), round-off ~1e-9 relative). r4 = r5 = 0 then limit the start-up error to O(dt³).
  gear.initialize(q.data(), v.data());
  compute_forces();
  const std::vector<double> a0 = acceleration_;
  const double beam_dissipation_rate0 = beam_dissipation_rate_;
  double v_max = 0;
  for (double vk : v) v_max = std::max(v_max, std::abs(vk));
  std::vector<double> jerk(3 * n_, 0.0);
  if (v_max > 0) {
    const double h = 1e-7 / v_max;
    std::vector<double> shifted(3 * n_);
    for (double sign : {1.0, -1.0}) {
      for (std::size_t k = 0; k < 3 * n_; ++k) shifted[k] = q[k] + sign * h * v[k];
      gear.initialize(shifted.data(), v.data());
      contacts_.request_rebuild();
      compute_forces();
      for (std::size_t k = 0; k < 3 * n_; ++k) jerk[k] += sign * acceleration_[k] / (2 * h);
    }
  }
  gear.initialize(q.data(), v.data(), a0.data());
  gear.set_derivative(3, jerk.data());
  acceleration_ = a0;
  beam_dissipation_rate_ = beam_dissipation_rate0;  // the rate at this state, for the first step
  contacts_.request_rebuild();
}

void DemModel::set_radial_velocity_uniform(double speed) {
  std::vector<double> vx(n_), vy(n_), w(n_, 0.0);
  for (std::size_t b = 0; b < n_; ++b) {
    const double r = std::hypot(x(b), y(b));
    vx[b] = r > 0 ? speed * x(b) / r : 0.0;
    vy[b] = r > 0 ? speed * y(b) / r : 0.0;
  }
  set_velocity(vx, vy, w);
}

void DemModel::set_radial_velocity_homogeneous(double strain_rate) {
  std::vector<double> vx(n_), vy(n_), w(n_, 0.0);
  for (std::size_t b = 0; b < n_; ++b) {
    vx[b] = strain_rate * x(b);
    vy[b] = strain_rate * y(b);
  }
  set_velocity(vx, vy, w);
}

void DemModel::prescribe_x_velocity(const std::vector<int>& bodies, double speed) {
  prescribe_x_velocity(bodies, std::vector<double>(bodies.size(), speed));
}

void DemModel::prescribe_x_velocity(const std::vector<int>& bodies,
                                    const std::vector<double>& speeds) {
  if (speeds.size() != bodies.size())
    throw std::invalid_argument("prescribe_x_velocity: one speed per body");
  driven_ = bodies;
  driven_speed_ = speeds;
  driven_since_ = time_;
  driven_x0_.resize(bodies.size());
  for (std::size_t k = 0; k < bodies.size(); ++k)
    driven_x0_[k] = x(static_cast<std::size_t>(bodies[k]));
}

void DemModel::initialize_integrator(const double* q, const double* v, const double* a) {
  std::visit([&](auto& integrator) { integrator.initialize(q, v, a); }, integrator_);
}

ForceVelocity DemModel::force_velocity() const {
  if (const auto* verlet = std::get_if<VelocityVerlet>(&integrator_))
    return {verlet->force_velocity(), 1.0};
  return {std::get<GearIntegrator6>(integrator_).scaled_derivative(1), 1.0 / dt_};
}

void DemModel::compute_forces() {
  {
    ScopedSectionTimer timer(times_, Section::beam_forces);
    const double* q = positions();
    if (beams_.damped) {
      // Damped beams see the same velocities as the contacts (force_velocity).
      const ForceVelocity v = force_velocity();
      compute_beam_forces(beams_, q, q + n_, q + 2 * n_,
                          BeamVelocities{v.values, v.values + n_, v.values + 2 * n_, v.scale});
      beam_dissipation_rate_ = total_beam_dissipation_rate(beams_);
    } else {
      compute_beam_forces(beams_, q, q + n_, q + 2 * n_);
    }
    gather_beam_forces(beams_, force_x_.data(), force_y_.data(), torque_.data(), false);
  }
  if (parameters_.contact_enabled) {
    const double* q = positions();
    if (contacts_.needs_rebuild(q)) {
      // The cell list refuses a non-finite position: name the body and the step first.
      check_finite_positions();
      contacts_.rebuild(q, beams_);
    }
    contacts_.add_forces(q, force_velocity(), force_x_.data(), force_y_.data(), torque_.data());
  }
  ScopedSectionTimer timer(times_, Section::integration);
  double* a = acceleration_.data();
  const auto n = static_cast<std::ptrdiff_t>(n_);
#pragma omp parallel for simd schedule(static)
  for (std::ptrdiff_t b = 0; b < n; ++b) {
    a[b] = force_x_[b] * inv_mass_[b];
    a[n + b] = force_y_[b] * inv_mass_[b];
    a[2 * n + b] = torque_[b] * inv_inertia_[b];
  }
}

void DemModel::check_finite_positions() const {
  const double* q = positions();
  for (std::size_t b = 0; b < n_; ++b) {
    if (!std::isfinite(q[b]) || !std::isfinite(q[n_ + b]) || !std::isfinite(q[2 * n_ + b]))
      throw InstabilityError(
          fmt::format("NaN/instability at step {} (t = {:.6g}): body {} has a non-finite "
                      "position; reduce run.dt_safety or check the parameters",
                      steps_ + 1, time_ + dt_, b));
  }
}

void DemModel::check_finite() const {
  // NaN or ∞ anywhere in the accelerations propagates into the sum.
  const double* a = acceleration_.data();
  double sum = 0;
  const auto n3 = static_cast<std::ptrdiff_t>(3 * n_);
#pragma omp parallel for simd schedule(static) reduction(+ : sum)
  for (std::ptrdiff_t k = 0; k < n3; ++k) sum += a[k] * 0.0;
  if (std::isfinite(sum)) return;
  // Name the origin: a body whose position is already non-finite, else the first non-finite
  // acceleration.
  check_finite_positions();
  for (std::size_t k = 0; k < 3 * n_; ++k) {
    if (!std::isfinite(a[k])) {
      const std::size_t b = k % n_;
      throw InstabilityError(fmt::format(
          "NaN/instability at step {} (t = {:.6g}): body {} at ({:.4g}, {:.4g}) has a non-finite "
          "{} acceleration; reduce run.dt_safety or check the parameters",
          steps_ + 1, time_ + dt_, b, x(b), y(b), k < n_ ? "x" : (k < 2 * n_ ? "y" : "angular")));
    }
  }
}

void DemModel::step() {
  {
    ScopedSectionTimer timer(times_, Section::integration);
    std::visit([](auto& integrator) { integrator.predict(); }, integrator_);
  }

  const double beam_dissipation_rate_before = beam_dissipation_rate_;
  compute_forces();
  check_finite();

  {
    ScopedSectionTimer timer(times_, Section::integration);
    std::visit([&](auto& integrator) { integrator.correct(acceleration_.data()); }, integrator_);
    time_ += dt_;
    ++steps_;
    if (!driven_.empty()) {
      // Piston: overwrite the driven x dofs with the prescribed motion (no acceleration).
      std::visit(
          [&](auto& integrator) {
            for (std::size_t k = 0; k < driven_.size(); ++k)
              integrator.set_uniform_motion(
                  static_cast<std::size_t>(driven_[k]),
                  driven_x0_[k] + driven_speed_[k] * (time_ - driven_since_), driven_speed_[k]);
          },
          integrator_);
    }
    dissipated_contact_ += contacts_.dissipation_rate() * dt_;
    // The trapezoidal rule over the step: second order, where P·dt alone would lag by ½P·dt
    // (measured: 2 % of the energy of a strongly damped oscillator, DemDamping tests).
    dissipated_damping_ += 0.5 * (beam_dissipation_rate_before + beam_dissipation_rate_) * dt_;
  }

  ScopedSectionTimer timer(times_, Section::breaking);
  newly_broken_.clear();
  if (apply_breaking(beams_, dissipated_breaking_, &newly_broken_) > 0) {
    last_break_time_ = time_;
    for (const int beam : newly_broken_) break_time_[static_cast<std::size_t>(beam)] = time_;
    if (parameters_.contact_enabled) contacts_.add_broken_pairs(positions(), beams_, newly_broken_);
  }
}

void DemModel::archive(StateArchive archive) {
  std::visit([&](auto& integrator) { integrator.archive(archive.group("integrator")); },
             integrator_);
  StateArchive beams = archive.group("beams");
  beams.field("intact", beams_.intact);
  beams.field("intact_mask", beams_.intact_mask);
  std::uint64_t n_intact = beams_.n_intact;
  beams.field("n_intact", n_intact);
  beams_.n_intact = static_cast<std::size_t>(n_intact);
  if (beams_.intact.size() != beams_.size() || beams_.intact_mask.size() != beams_.size())
    throw std::runtime_error("the checkpoint's beams are not this model's");
  if (archive.is_restoring()) beam_state_restored(beams_);

  contacts_.archive(archive.group("contacts"), beams_);

  archive.field("acceleration", acceleration_);
  archive.field("time", time_);
  archive.field("steps", steps_);
  archive.field("dissipated_breaking", dissipated_breaking_);
  archive.field("dissipated_contact", dissipated_contact_);
  archive.field("dissipated_damping", dissipated_damping_);
  archive.field("beam_dissipation_rate", beam_dissipation_rate_);
  archive.field("last_break_time", last_break_time_);
  archive.field("break_time", break_time_);
  if (break_time_.size() != beams_.size())
    throw std::runtime_error("the checkpoint's break times are not this model's");
}

void DemModel::advance(std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) step();
}

double DemModel::kinetic_energy() const {
  double e = 0;
  for (std::size_t b = 0; b < n_; ++b) {
    const double u = vx(b), v = vy(b), w = omega(b);
    e += 0.5 * (mass_[b] * (u * u + v * v) + inertia_[b] * w * w);
  }
  return e;
}

double DemModel::elastic_energy() const {
  // Evaluated into nothing but the sum: observing leaves the per-beam results of the latest
  // force evaluation (the predicted state) in place.
  const double* q = positions();
  return total_beam_energy(beams_, q, q + n_, q + 2 * n_);
}

Vec2 DemModel::linear_momentum() const {
  Vec2 p;
  for (std::size_t b = 0; b < n_; ++b) p = p + mass_[b] * Vec2{vx(b), vy(b)};
  return p;
}

double DemModel::angular_momentum() const {
  double l = 0;
  for (std::size_t b = 0; b < n_; ++b)
    l += mass_[b] * (x(b) * vy(b) - y(b) * vx(b)) + inertia_[b] * omega(b);
  return l;
}

void DemModel::world_polygon(std::size_t b, std::vector<Vec2>& out) const {
  contacts_.world_polygon(positions(), b, out);
}

SectionTimes DemModel::section_times() const {
  const SectionTimes& contacts = contacts_.section_times();
  std::vector<std::string> names;
  for (std::size_t k = 0; k < times_.size(); ++k) names.push_back(times_.name(k));
  for (std::size_t k = 0; k < contacts.size(); ++k) names.push_back(contacts.name(k));
  SectionTimes all(std::move(names));
  for (std::size_t k = 0; k < times_.size(); ++k) all.add(k, times_.seconds(k));
  for (std::size_t k = 0; k < contacts.size(); ++k) all.add(times_.size() + k, contacts.seconds(k));
  return all;
}

}  // namespace ringfrag::dem
