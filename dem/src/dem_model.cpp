// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/dem/dem_model.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <variant>

namespace ringfrag::dem {

namespace {}  // namespace

int DemModel::beam_between(std::size_t i, std::size_t j) const {
  const std::size_t lo = std::min(i, j), hi = std::max(i, j);
  for (std::uint32_t k = beams_at_offset_[lo]; k < beams_at_offset_[lo + 1]; ++k)
    if (beams_at_[k].other == hi) return beams_at_[k].beam;
  return -1;
}

DemModel::DemModel(const RingMesh& mesh, const ModelParameters& parameters)
    : mesh_(mesh), parameters_(parameters), n_(mesh.n_cells()) {
  if (!(parameters.density > 0)) throw std::invalid_argument("material.density must be > 0");
  if (!(parameters.dt_safety > 0 && parameters.dt_safety <= 1))
    throw std::invalid_argument("run.dt_safety must be in (0, 1]");
  mass_.resize(n_);
  inv_mass_.resize(n_);
  inertia_.resize(n_);
  inv_inertia_.resize(n_);
  area_ = mesh.area;
  bounding_radius_.resize(n_);
  local_x_.resize(mesh.vertices.size());
  local_y_.resize(mesh.vertices.size());
  world_.resize(mesh.vertices.size());
  body_stamp_.assign(mesh.n_cells(), 0);
  std::vector<double> x0(n_), y0(n_), phi0(n_, 0.0);
  for (std::size_t b = 0; b < n_; ++b) {
    mass_[b] = parameters.density * mesh.area[b];
    inertia_[b] = parameters.density * mesh.polar_moment[b];
    inv_mass_[b] = 1.0 / mass_[b];
    inv_inertia_[b] = 1.0 / inertia_[b];
    x0[b] = mesh.centroid[b].x;
    y0[b] = mesh.centroid[b].y;
    double r = 0;
    for (std::size_t k = mesh.vertex_offset[b]; k < mesh.vertex_offset[b + 1]; ++k) {
      local_x_[k] = mesh.vertices[k].x - x0[b];
      local_y_[k] = mesh.vertices[k].y - y0[b];
      r = std::max(r, std::hypot(local_x_[k], local_y_[k]));
    }
    bounding_radius_[b] = r;
    if (mesh.vertex_count(b) > kMaxContactPolygonVertices)
      throw std::invalid_argument(fmt::format("cell {} has {} vertices; contacts handle at most {}",
                                              b, mesh.vertex_count(b), kMaxContactPolygonVertices));
  }
  beams_ = build_beam_set(mesh, parameters.beam);
  set_beam_damping(beams_, parameters.beam.damping, mass_.data());
  break_time_.assign(beams_.size(), -1.0);
  // The beams of each body, listed at the lower of its two bodies (CSR): a candidate pair finds
  // its beam among a handful of entries, where a hash map cost most of a contact rebuild.
  beams_at_offset_.assign(n_ + 1, 0);
  for (std::size_t k = 0; k < beams_.size(); ++k)
    ++beams_at_offset_[static_cast<std::size_t>(std::min(beams_.body_i[k], beams_.body_j[k])) + 1];
  for (std::size_t b = 0; b < n_; ++b) beams_at_offset_[b + 1] += beams_at_offset_[b];
  beams_at_.resize(beams_.size());
  {
    std::vector<std::uint32_t> fill(beams_at_offset_.begin(), beams_at_offset_.end() - 1);
    for (std::size_t k = 0; k < beams_.size(); ++k) {
      const int lo = std::min(beams_.body_i[k], beams_.body_j[k]);
      const int hi = std::max(beams_.body_i[k], beams_.body_j[k]);
      beams_at_[fill[static_cast<std::size_t>(lo)]++] = {static_cast<std::uint32_t>(hi),
                                                         static_cast<int>(k)};
    }
  }

  // Time step from the stiffest mode (see docs/dem.md): the highest natural frequency of the
  // linearised beam network, and of the contact springs that the most likely contacts form
  // (every bonded neighbour pressed back across its shared edge of width w at once, with the
  // contact law's stiffness bound for that width, contact_stiffness_bound, along the centroid
  // line), each estimated by power iteration and capped by the rigorous Gershgorin bound.
  omega_max_beams_ = estimate_beam_omega_max(x0, y0);
  omega_max_ = omega_max_beams_;
  if (parameters.contact_enabled) {
    omega_max_contact_ = estimate_contact_omega_max(x0, y0);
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
  reference_x_.assign(n_, 0.0);
  reference_y_.assign(n_, 0.0);
  reference_phi_.assign(n_, 0.0);
  residual_overlap_.assign(beams_.size(), 0.0);
  displacement_.assign(n_, 0.0);
  search_radius_.assign(n_, 0.0);
}

namespace {

/// Largest eigenvalue of M^{-1/2} K M^{-1/2} by power iteration (a Rayleigh quotient, so it
/// approaches λ_max from below). `apply` computes f = K u. Deterministic start vector.
template <class ApplyK>
double power_iteration(std::size_t n_dofs, const std::vector<double>& inv_sqrt_mass, ApplyK apply) {
  std::vector<double> v(n_dofs), u(n_dofs), f(n_dofs);
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  for (double& x : v) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    x = static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5;
  }
  double lambda = 0;
  for (int iteration = 0; iteration < 150; ++iteration) {
    double norm2 = 0;
    for (double x : v) norm2 += x * x;
    if (!(norm2 > 0)) return 0.0;  // K v = 0: no stiffness in the start vector's span
    const double scale = 1.0 / std::sqrt(norm2);
    for (std::size_t k = 0; k < n_dofs; ++k) u[k] = v[k] * scale * inv_sqrt_mass[k];
    apply(u, f);
    double rayleigh = 0;
    for (std::size_t k = 0; k < n_dofs; ++k) {
      v[k] = f[k] * inv_sqrt_mass[k];
      rayleigh += v[k] * (u[k] / inv_sqrt_mass[k]);
    }
    lambda = rayleigh;  // v_normalised · A v_normalised
  }
  return std::sqrt(std::max(lambda, 0.0));
}

}  // namespace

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
  const double estimate = power_iteration(3 * n_, inv_sqrt_mass, apply);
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
  const double root = power_iteration(3 * n_, inv_sqrt_mass, apply);
  return 1.1 * root * root;
}

double DemModel::estimate_contact_omega_max(const std::vector<double>& x0,
                                            const std::vector<double>& y0) {
  const std::size_t n_springs = beams_.size();
  std::vector<double> stiffness(n_springs), ex(n_springs), ey(n_springs), row_sum(n_, 0.0);
  for (std::size_t k = 0; k < n_springs; ++k) {
    const auto i = static_cast<std::size_t>(beams_.body_i[k]),
               j = static_cast<std::size_t>(beams_.body_j[k]);
    // The pair pressed back across its shared edge of width w (the beam's A = w).
    stiffness[k] = contact_stiffness_bound(parameters_.contact, area_[i], area_[j], beams_.area[k]);
    const double dx = x0[j] - x0[i], dy = y0[j] - y0[i], l = std::hypot(dx, dy);
    ex[k] = dx / l;
    ey[k] = dy / l;
    const double cross_term = std::sqrt(inv_mass_[i] * inv_mass_[j]);
    row_sum[i] += stiffness[k] * (inv_mass_[i] + cross_term);
    row_sum[j] += stiffness[k] * (inv_mass_[j] + cross_term);
  }
  std::vector<double> inv_sqrt_mass(2 * n_);
  for (std::size_t b = 0; b < n_; ++b)
    inv_sqrt_mass[b] = inv_sqrt_mass[n_ + b] = std::sqrt(inv_mass_[b]);
  const auto apply = [&](const std::vector<double>& u, std::vector<double>& f) {
    std::fill(f.begin(), f.end(), 0.0);
    for (std::size_t k = 0; k < n_springs; ++k) {
      const auto i = static_cast<std::size_t>(beams_.body_i[k]),
                 j = static_cast<std::size_t>(beams_.body_j[k]);
      const double stretch = ex[k] * (u[j] - u[i]) + ey[k] * (u[n_ + j] - u[n_ + i]);
      const double t = stiffness[k] * stretch;
      f[j] += t * ex[k];
      f[n_ + j] += t * ey[k];
      f[i] -= t * ex[k];
      f[n_ + i] -= t * ey[k];
    }
  };
  double gershgorin = 0;
  for (double r : row_sum) gershgorin = std::max(gershgorin, std::sqrt(r));
  double estimate = n_springs > 0
                        ? std::min(1.1 * power_iteration(2 * n_, inv_sqrt_mass, apply), gershgorin)
                        : 0.0;
  // Floor for any body, bonded or not: the law's bound for any pair, against the reduced mass
  // m/2 of an equal partner.
  const double k_any_pair = contact_stiffness_bound(parameters_.contact);
  for (std::size_t b = 0; b < n_; ++b)
    estimate = std::max(estimate, std::sqrt(2.0 * k_any_pair * inv_mass_[b]));
  return estimate;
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
    rebuild_needed_ = true;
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
      rebuild_needed_ = true;
      compute_forces();
      for (std::size_t k = 0; k < 3 * n_; ++k) jerk[k] += sign * acceleration_[k] / (2 * h);
    }
  }
  gear.initialize(q.data(), v.data(), a0.data());
  gear.set_derivative(3, jerk.data());
  acceleration_ = a0;
  beam_dissipation_rate_ = beam_dissipation_rate0;  // the rate at this state, for the first step
  rebuild_needed_ = true;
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

void DemModel::rebuild_contact_list() {
  check_finite_positions();
  const double* q = positions();
  const double half_skin = 0.5 * parameters_.contact_skin;
  for (std::size_t b = 0; b < n_; ++b) {
    reference_x_[b] = q[b];
    reference_y_[b] = q[n_ + b];
    reference_phi_[b] = q[2 * n_ + b];
    search_radius_[b] = bounding_radius_[b] + half_skin;
  }
  update_reference_centre();
  cell_list_.update(reference_x_.data(), reference_y_.data(), search_radius_.data(), n_);
  cell_list_.candidate_pairs(candidates_);
  // Keep a pair only if it can touch before the next rebuild: it is bonded (its beam may break
  // at any step) or its polygons are less than the skin apart. Until the next rebuild no vertex
  // moves by more than half the skin (see the criterion in compute_contact_forces), so a pair
  // separated by more than the skin along any axis cannot overlap before then.
  const auto n_bodies = static_cast<std::ptrdiff_t>(n_);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t b = 0; b < n_bodies; ++b)
    transform_polygon(static_cast<std::size_t>(b), world_.data() + mesh_.vertex_offset[b]);
  std::size_t kept = 0;
  candidate_beam_.resize(candidates_.size());
  candidate_gap_.resize(candidates_.size());
  for (std::size_t p = 0; p < candidates_.size(); ++p) {
    const auto i = candidates_[p].i, j = candidates_[p].j;
    const int beam = beam_between(i, j);
    double gap = -1e300;
    if (beam < 0 || !beams_.intact[beam]) {
      const Vec2 ci{q[i], q[n_ + i]}, cj{q[j], q[n_ + j]};
      const Vec2 d = cj - ci;
      const double length = std::sqrt(dot(d, d));  // not norm: std::hypot is slow
      if (length > 0) {
        const Vec2 e = (1.0 / length) * d;
        double max_i = -1e300, min_j = 1e300;
        for (std::size_t k = mesh_.vertex_offset[i]; k < mesh_.vertex_offset[i + 1]; ++k)
          max_i = std::max(max_i, dot(world_[k] - ci, e));
        for (std::size_t k = mesh_.vertex_offset[j]; k < mesh_.vertex_offset[j + 1]; ++k)
          min_j = std::min(min_j, dot(world_[k] - ci, e));
        gap = min_j - max_i;
        if (gap > parameters_.contact_skin) continue;
      }
    }
    candidates_[kept] = candidates_[p];
    candidate_beam_[kept] = beam;
    candidate_gap_[kept] = gap;
    ++kept;
  }
  candidates_.resize(kept);
  candidate_beam_.resize(kept);
  candidate_gap_.resize(kept);
  std::fill(displacement_.begin(), displacement_.end(), 0.0);
  separation_.assign(kept, PairSeparation{});
  collect_live_pairs();
  rebuild_needed_ = false;
  ++n_rebuilds_;
}

void DemModel::update_reference_centre() {
  // In body order on one thread: the sums, and so the rebuild steps, do not depend on the
  // thread count.
  double sx = 0, sy = 0;
  for (std::size_t b = 0; b < n_; ++b) sx += reference_x_[b], sy += reference_y_[b];
  reference_centre_x_ = n_ > 0 ? sx / static_cast<double>(n_) : 0.0;
  reference_centre_y_ = n_ > 0 ? sy / static_cast<double>(n_) : 0.0;
  double spread = 0;
  for (std::size_t b = 0; b < n_; ++b) {
    const double rx = reference_x_[b] - reference_centre_x_,
                 ry = reference_y_[b] - reference_centre_y_;
    spread += rx * rx + ry * ry;
  }
  reference_spread_ = spread;
}

DemModel::CommonMotion DemModel::common_motion() const {
  // The translation t and expansion λ ≥ 0 about the reference centre that fit the bodies'
  // displacements u_b since the rebuild best (least squares): t = mean u, λ = Σ (u − t)·r /
  // Σ r², r = reference − centre, where Σ (u − t)·r = Σ u·r since Σ r = 0 (to rounding, which
  // only moves λ, and any λ ≥ 0 is safe). Moving every centroid by t + λ r moves no pair closer:
  // the distance of two centroids grows by the factor 1 + λ, so a separating axis of the pair at
  // the rebuild separates it by λ|d| more. What is left, u − t − λ r, bounds how far a pair can
  // approach. One pass in body order on one thread (see update_reference_centre).
  CommonMotion m;
  if (parameters_.contact_rebuild == ContactRebuild::absolute || n_ == 0) return m;
  const double* q = positions();
  double tx = 0, ty = 0, stretch = 0;
  for (std::size_t b = 0; b < n_; ++b) {
    const double ux = q[b] - reference_x_[b], uy = q[n_ + b] - reference_y_[b];
    tx += ux, ty += uy;
    stretch +=
        ux * (reference_x_[b] - reference_centre_x_) + uy * (reference_y_[b] - reference_centre_y_);
  }
  m.tx = tx / static_cast<double>(n_);
  m.ty = ty / static_cast<double>(n_);
  if (reference_spread_ > 0) m.expansion = std::max(0.0, stretch / reference_spread_);
  return m;
}

void DemModel::keep_separation(std::uint32_t p, Vec2 axis, Vec2 relative, double gap) {
  const double* q = positions();
  separation_[p] = {axis, relative, q[2 * n_ + candidates_[p].i], q[2 * n_ + candidates_[p].j],
                    gap};
}

void DemModel::collect_live_pairs() {
  pair_of_beam_.assign(beams_.size(), -1);
  live_pairs_.clear();
  for (std::size_t p = 0; p < candidates_.size(); ++p) {
    const int beam = candidate_beam_[p];
    if (beam >= 0) pair_of_beam_[beam] = static_cast<std::int32_t>(p);
    if (beam < 0 || !beams_.intact[beam] || parameters_.bonded_overlap)
      live_pairs_.push_back(static_cast<std::uint32_t>(p));
  }
}

void DemModel::add_live_pairs_of_broken_beams() {
  // Keep live_pairs_ in pair order (the order of the force sums).
  const std::size_t old_size = live_pairs_.size();
  for (int beam : newly_broken_) {
    const std::int32_t p = pair_of_beam_[beam];
    if (p >= 0) live_pairs_.push_back(static_cast<std::uint32_t>(p));
  }
  std::sort(live_pairs_.begin() + static_cast<std::ptrdiff_t>(old_size), live_pairs_.end());
  std::inplace_merge(live_pairs_.begin(),
                     live_pairs_.begin() + static_cast<std::ptrdiff_t>(old_size),
                     live_pairs_.end());
}

void DemModel::record_residual_overlaps() {
  // Bonded cells that rotate against each other interpenetrate; the beam carried that energy,
  // which apply_breaking booked as dissipated. Contact must not hand it back: remember the
  // overlap each newly broken pair has now (see contact_force's residual_overlap).
  Vec2 poly_i[kMaxContactPolygonVertices], poly_j[kMaxContactPolygonVertices];
  for (int beam : newly_broken_) {
    const auto i = static_cast<std::size_t>(beams_.body_i[beam]),
               j = static_cast<std::size_t>(beams_.body_j[beam]);
    transform_polygon(i, poly_i);
    transform_polygon(j, poly_j);
    PolygonOverlap overlap;
    const Vec2 ci{x(i), y(i)}, cj{x(j), y(j)};
    residual_overlap_[beam] = convex_overlap(poly_i, mesh_.vertex_count(i), ci, poly_j,
                                             mesh_.vertex_count(j), cj, overlap)
                                  ? overlap.area
                                  : 0.0;
  }
}

void DemModel::transform_polygon(std::size_t b, Vec2* out) const {
  const double* q = positions();
  const double s = std::sin(q[2 * n_ + b]), c = std::cos(q[2 * n_ + b]);
  const double cx = q[b], cy = q[n_ + b];
  const std::size_t k0 = mesh_.vertex_offset[b], nv = mesh_.vertex_offset[b + 1] - k0;
  for (std::size_t k = 0; k < nv; ++k)
    out[k] = {cx + c * local_x_[k0 + k] - s * local_y_[k0 + k],
              cy + s * local_x_[k0 + k] + c * local_y_[k0 + k]};
}

void DemModel::initialize_integrator(const double* q, const double* v, const double* a) {
  std::visit([&](auto& integrator) { integrator.initialize(q, v, a); }, integrator_);
}

DemModel::ForceVelocity DemModel::force_velocity() const {
  if (const auto* verlet = std::get_if<VelocityVerlet>(&integrator_))
    return {verlet->force_velocity(), 1.0};
  return {std::get<GearIntegrator6>(integrator_).scaled_derivative(1), 1.0 / dt_};
}

ContactBody DemModel::contact_body(std::size_t body, const Vec2* polygon, std::size_t n_vertices,
                                   Vec2 centroid, ForceVelocity velocity) const {
  const double* v = velocity.values;
  const double scale = velocity.scale;
  ContactBody c;
  c.vertices = polygon;
  c.n_vertices = n_vertices;
  c.centroid = centroid;
  c.velocity = {v[body] * scale, v[n_ + body] * scale};
  c.angular_velocity = v[2 * n_ + body] * scale;
  c.area = area_[body];
  c.mass = mass_[body];
  return c;
}

void DemModel::compute_contact_forces() {
  const double* q = positions();
  {
    ScopedSectionTimer timer(times_, Section::contact_search);
    if (!rebuild_needed_) {
      // Verlet criterion: rebuild once any vertex may have moved by half the skin since the last
      // rebuild: translation (less the common motion, contact.rebuild) plus rotation times the
      // bounding radius.
      const double limit = 0.5 * parameters_.contact_skin;
      const CommonMotion common = common_motion();
      bool moved = false;
      const auto n_bodies = static_cast<std::ptrdiff_t>(n_);
#pragma omp parallel for schedule(static) reduction(|| : moved)
      for (std::ptrdiff_t b = 0; b < n_bodies; ++b) {
        const double dx = q[b] - reference_x_[b] - common.tx -
                          common.expansion * (reference_x_[b] - reference_centre_x_),
                     dy = q[n_ + b] - reference_y_[b] - common.ty -
                          common.expansion * (reference_y_[b] - reference_centre_y_);
        const double turn = std::abs(q[2 * n_ + b] - reference_phi_[b]) * bounding_radius_[b];
        displacement_[b] = std::sqrt(dx * dx + dy * dy) + turn;
        moved = moved || displacement_[b] > limit;
      }
      rebuild_needed_ = moved;
    }
    if (rebuild_needed_) rebuild_contact_list();
  }

  ScopedSectionTimer timer(times_, Section::contact_forces);
  // 1. Every pair that cannot touch is found without polygon geometry: its beam is intact, its
  //    gap at the rebuild exceeds the motion since, a gap measured at an earlier step exceeds
  //    the pair's relative approach since (PairSeparation), or its bounding circles are apart.
  //    A broken pair found apart has no residual overlap left (see below).
  //    Only the pairs that can touch are visited (live_pairs_: without an intact beam, and the
  //    bonded ones too with contact.bonded_overlap).
  const auto n_live = static_cast<std::ptrdiff_t>(live_pairs_.size());
  pair_needs_geometry_.resize(live_pairs_.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < n_live; ++k) {
    pair_needs_geometry_[k] = 0;
    const std::uint32_t p = live_pairs_[k];
    const int beam = candidate_beam_[p];
    const std::uint32_t i = candidates_[p].i, j = candidates_[p].j;
    const Vec2 ci{q[i], q[n_ + i]}, cj{q[j], q[n_ + j]};
    const Vec2 d = cj - ci;
    bool apart = candidate_gap_[p] > displacement_[i] + displacement_[j];
    const PairSeparation& s = separation_[p];
    if (!apart && s.gap > 0.0) {
      const double turn = bounding_radius_[i] * std::abs(q[2 * n_ + i] - s.phi_i) +
                          bounding_radius_[j] * std::abs(q[2 * n_ + j] - s.phi_j);
      apart = s.gap + dot(s.axis, d - s.relative) - turn > kSeparationMargin;
    }
    if (!apart) {
      const double reach = bounding_radius_[i] + bounding_radius_[j];
      const double d2 = dot(d, d);
      if (d2 >= reach * reach) {
        const double length = std::sqrt(d2);
        keep_separation(p, (1.0 / length) * d, d, length - reach);
        apart = true;
      }
    }
    if (apart) {
      if (beam >= 0) residual_overlap_[beam] = 0.0;
      continue;
    }
    pair_needs_geometry_[k] = 1;
  }

  // 2. The pairs left, in pair order, and the polygons of their bodies in world coordinates,
  //    each transformed once.
  geometry_pairs_.clear();
  ++geometry_stamp_;
  for (std::size_t k = 0; k < live_pairs_.size(); ++k) {
    if (!pair_needs_geometry_[k]) continue;
    const std::uint32_t p = live_pairs_[k];
    geometry_pairs_.push_back(p);
    body_stamp_[candidates_[p].i] = geometry_stamp_;
    body_stamp_[candidates_[p].j] = geometry_stamp_;
  }
  const auto n_bodies = static_cast<std::ptrdiff_t>(n_);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t b = 0; b < n_bodies; ++b) {
    if (body_stamp_[b] == geometry_stamp_)
      transform_polygon(static_cast<std::size_t>(b), world_.data() + mesh_.vertex_offset[b]);
  }

  // 3. Their geometry and forces.
  const ForceVelocity velocity = force_velocity();
  const auto n_geometry = static_cast<std::ptrdiff_t>(geometry_pairs_.size());
  if (pair_force_.size() < geometry_pairs_.size()) {
    pair_force_.resize(geometry_pairs_.size());
    pair_active_.resize(geometry_pairs_.size());
  }
#pragma omp parallel for schedule(dynamic, 64)
  for (std::ptrdiff_t k = 0; k < n_geometry; ++k) {
    pair_active_[k] = 0;
    const std::uint32_t p = geometry_pairs_[k];
    const int beam = candidate_beam_[p];
    const std::uint32_t i = candidates_[p].i, j = candidates_[p].j;
    const Vec2 ci{q[i], q[n_ + i]}, cj{q[j], q[n_ + j]};
    const Vec2 d = cj - ci;
    const Vec2* poly_i = world_.data() + mesh_.vertex_offset[i];
    const Vec2* poly_j = world_.data() + mesh_.vertex_offset[j];
    const std::size_t ni = mesh_.vertex_offset[i + 1] - mesh_.vertex_offset[i];
    const std::size_t nj = mesh_.vertex_offset[j + 1] - mesh_.vertex_offset[j];
    // Separating-axis test along the centroid line: most unbonded neighbours within reach
    // (second neighbours across a third cell) and most pairs of a crack's faces are apart
    // along it. The gap it finds is kept for the next steps.
    double max_i = -1e300, min_j = 1e300;
    for (std::size_t v = 0; v < ni; ++v) max_i = std::max(max_i, dot(poly_i[v] - ci, d));
    for (std::size_t v = 0; v < nj; ++v) min_j = std::min(min_j, dot(poly_j[v] - ci, d));
    if (max_i <= min_j) {
      const double length = std::sqrt(dot(d, d));
      if (length > 0.0) keep_separation(p, (1.0 / length) * d, d, (min_j - max_i) / length);
      if (beam >= 0) residual_overlap_[beam] = 0.0;
      continue;
    }
    separation_[p].gap = 0.0;
    const ContactBody a = contact_body(i, poly_i, ni, ci, velocity);
    const ContactBody b = contact_body(j, poly_j, nj, cj, velocity);
    // A pair whose beam broke pushes back only beyond the overlap it had at the break, and that
    // residual shrinks as the pair separates (each beam belongs to one pair: no race).
    PolygonOverlap overlap;
    const bool touching = contact_force(a, b, parameters_.contact, pair_force_[k], overlap,
                                        beam >= 0 ? residual_overlap_[beam] : 0.0);
    if (touching) {
      pair_active_[k] = 1;
      if (beam >= 0) residual_overlap_[beam] = std::min(residual_overlap_[beam], overlap.area);
      continue;
    }
    if (beam >= 0) residual_overlap_[beam] = 0.0;
    // Apart, but not along the centroid line: keep the gap along the best edge normal.
    Vec2 axis;
    const double gap = separation_gap(poly_i, ni, poly_j, nj, axis);
    if (gap > 0.0) keep_separation(p, axis, d, gap);
  }

  // 4. Sequential gather in pair order: the sums do not depend on the thread count.
  double energy = 0, dissipation = 0;
  std::size_t active = 0;
  for (std::size_t k = 0; k < geometry_pairs_.size(); ++k) {
    if (!pair_active_[k]) continue;
    const ContactForce& f = pair_force_[k];
    const CandidatePair& pair = candidates_[geometry_pairs_[k]];
    force_x_[pair.j] += f.force_on_b.x;
    force_y_[pair.j] += f.force_on_b.y;
    force_x_[pair.i] -= f.force_on_b.x;
    force_y_[pair.i] -= f.force_on_b.y;
    torque_[pair.i] += f.torque_on_a;
    torque_[pair.j] += f.torque_on_b;
    energy += f.energy;
    dissipation += f.dissipation_rate;
    ++active;
  }
  contact_energy_ = energy;
  contact_dissipation_rate_ = dissipation;
  n_active_contacts_ = active;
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
  if (parameters_.contact_enabled) compute_contact_forces();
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
    dissipated_contact_ += contact_dissipation_rate_ * dt_;
    // The trapezoidal rule over the step: second order, where P·dt alone would lag by ½P·dt
    // (measured: 2 % of the energy of a strongly damped oscillator, DemDamping tests).
    dissipated_damping_ += 0.5 * (beam_dissipation_rate_before + beam_dissipation_rate_) * dt_;
  }

  ScopedSectionTimer timer(times_, Section::breaking);
  newly_broken_.clear();
  if (apply_breaking(beams_, dissipated_breaking_, &newly_broken_) > 0) {
    last_break_time_ = time_;
    for (const int beam : newly_broken_) break_time_[static_cast<std::size_t>(beam)] = time_;
    // With bonded overlap the pairs were live and pushed back while bonded: no residual overlap
    // to spare, no pair to add.
    if (parameters_.contact_enabled && !parameters_.bonded_overlap) {
      record_residual_overlaps();
      add_live_pairs_of_broken_beams();
    }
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

  StateArchive contacts = archive.group("contacts");
  std::vector<std::uint32_t> pair_i(candidates_.size()), pair_j(candidates_.size());
  for (std::size_t p = 0; p < candidates_.size(); ++p)
    pair_i[p] = candidates_[p].i, pair_j[p] = candidates_[p].j;
  contacts.field("pair_i", pair_i);
  contacts.field("pair_j", pair_j);
  contacts.field("pair_beam", candidate_beam_);
  contacts.field("pair_gap", candidate_gap_);
  contacts.field("displacement", displacement_);
  contacts.field("residual_overlap", residual_overlap_);
  contacts.field("reference_x", reference_x_);
  contacts.field("reference_y", reference_y_);
  contacts.field("reference_phi", reference_phi_);
  contacts.field("search_radius", search_radius_);
  std::uint64_t n_active = n_active_contacts_;
  contacts.field("n_active", n_active);
  contacts.field("n_rebuilds", n_rebuilds_);
  contacts.field("rebuild_needed", rebuild_needed_);
  contacts.field("energy", contact_energy_);
  contacts.field("dissipation_rate", contact_dissipation_rate_);
  if (archive.is_restoring()) {
    if (pair_j.size() != pair_i.size() || candidate_beam_.size() != pair_i.size() ||
        candidate_gap_.size() != pair_i.size() || displacement_.size() != n_ ||
        residual_overlap_.size() != beams_.size() || reference_x_.size() != n_)
      throw std::runtime_error("the checkpoint's contact list is not this model's");
    candidates_.resize(pair_i.size());
    for (std::size_t p = 0; p < candidates_.size(); ++p) candidates_[p] = {pair_i[p], pair_j[p]};
    n_active_contacts_ = static_cast<std::size_t>(n_active);
    // Per-step results and the separation cache are not state: the forces do not depend on them.
    separation_.assign(candidates_.size(), PairSeparation{});
    update_reference_centre();
    collect_live_pairs();
  }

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
  out.resize(mesh_.vertex_count(b));
  transform_polygon(b, out.data());
}

}  // namespace ringfrag::dem
