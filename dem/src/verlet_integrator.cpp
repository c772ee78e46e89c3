// SPDX-License-Identifier: GPL-3.0-or-later
// Velocity Verlet; see verlet_integrator.hpp for the scheme and its limits.
#include "ringfrag/dem/verlet_integrator.hpp"

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "integrator_checks.hpp"

namespace ringfrag::dem {

namespace {

constexpr std::ptrdiff_t parallel_threshold = detail::integrator_parallel_threshold;

}  // namespace

double verlet_time_step(double omega_max, double safety) {
  return detail::scheme_time_step("verlet_time_step", verlet_max_stable_omega_dt, omega_max,
                                  safety);
}

VelocityVerlet::VelocityVerlet(std::size_t n_dofs, double dt) : n_dofs_(n_dofs) {
  detail::check_integrator_time_step("Verlet", dt);
  dt_ = dt;
  position_.assign(n_dofs, 0.0);
  velocity_.assign(n_dofs, 0.0);
  acceleration_.assign(n_dofs, 0.0);
  force_velocity_.assign(n_dofs, 0.0);
}

void VelocityVerlet::initialize(const double* position, const double* velocity,
                                const double* acceleration) {
  for (std::size_t i = 0; i < n_dofs_; ++i) {
    position_[i] = position[i];
    velocity_[i] = velocity[i];
    acceleration_[i] = acceleration != nullptr ? acceleration[i] : 0.0;
    force_velocity_[i] = velocity[i];
  }
}

void VelocityVerlet::predict() {
  const auto n = static_cast<std::ptrdiff_t>(n_dofs_);
  double* q = position_.data();
  double* v = velocity_.data();
  double* v_force = force_velocity_.data();
  const double* a = acceleration_.data();
  const double dt = dt_, half_dt = 0.5 * dt_;
#pragma omp parallel for simd schedule(static) if (n >= parallel_threshold)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double kick = half_dt * a[i];
    v[i] += kick;
    q[i] += dt * v[i];
    v_force[i] = v[i] + kick;
  }
}

void VelocityVerlet::correct(const double* acceleration) {
  const auto n = static_cast<std::ptrdiff_t>(n_dofs_);
  double* v = velocity_.data();
  double* a = acceleration_.data();
  const double half_dt = 0.5 * dt_;
#pragma omp parallel for simd schedule(static) if (n >= parallel_threshold)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    a[i] = acceleration[i];
    v[i] += half_dt * a[i];
  }
}

void VelocityVerlet::set_uniform_motion(std::size_t dof, double position, double velocity) {
  position_[dof] = position;
  velocity_[dof] = velocity;
  acceleration_[dof] = 0.0;
  force_velocity_[dof] = velocity;
}

void VelocityVerlet::archive(StateArchive archive) {
  archive.field("position", position_);
  archive.field("velocity", velocity_);
  archive.field("acceleration", acceleration_);
  archive.field("force_velocity", force_velocity_);
  for (const auto* v : {&position_, &velocity_, &acceleration_, &force_velocity_})
    if (v->size() != n_dofs_)
      throw std::runtime_error("the checkpoint's Verlet state has another number of dofs");
}

}  // namespace ringfrag::dem
