// SPDX-License-Identifier: GPL-3.0-or-later
// 6-value Gear predictor–corrector; see gear_integrator.hpp for the scheme and its limits.
#include "ringfrag/dem/gear_integrator.hpp"

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "integrator_checks.hpp"

namespace ringfrag::dem {

namespace {

constexpr std::ptrdiff_t parallel_threshold = detail::integrator_parallel_threshold;

void check_time_step(double dt) {
  detail::check_integrator_time_step("Gear", dt);
}

}  // namespace

double gear6_time_step(double omega_max, double safety) {
  return detail::scheme_time_step("gear6_time_step", gear6_max_stable_omega_dt, omega_max, safety);
}

GearIntegrator6::GearIntegrator6(std::size_t n_dofs, double dt) : n_dofs_(n_dofs) {
  check_time_step(dt);
  dt_ = dt;
  inv_dt_ = 1.0 / dt;
  for (auto& r : value_) r.assign(n_dofs, 0.0);
}

void GearIntegrator6::set_time_step(double dt) {
  check_time_step(dt);
  const double ratio = dt / dt_;
  double scale = 1.0;
  for (std::size_t k = 1; k < value_.size(); ++k) {
    scale *= ratio;
    for (double& r : value_[k]) r *= scale;
  }
  dt_ = dt;
  inv_dt_ = 1.0 / dt;
}

void GearIntegrator6::initialize(const double* position, const double* velocity,
                                 const double* acceleration) {
  const double half_dt2 = 0.5 * dt_ * dt_;
  for (std::size_t i = 0; i < n_dofs_; ++i) {
    value_[0][i] = position[i];
    value_[1][i] = dt_ * velocity[i];
    value_[2][i] = acceleration != nullptr ? half_dt2 * acceleration[i] : 0.0;
    value_[3][i] = 0.0;
    value_[4][i] = 0.0;
    value_[5][i] = 0.0;
  }
}

void GearIntegrator6::set_derivative(int k, const double* values) {
  if (k < 0 || k >= n_values) {
    throw std::invalid_argument("GearIntegrator6::set_derivative: order " + std::to_string(k) +
                                " is outside 0..5");
  }
  double scale = 1.0;  // dt^k / k!
  for (int m = 1; m <= k; ++m) scale *= dt_ / m;
  auto& r = value_[static_cast<std::size_t>(k)];
  for (std::size_t i = 0; i < n_dofs_; ++i) r[i] = scale * values[i];
}

void GearIntegrator6::predict() {
  const auto n = static_cast<std::ptrdiff_t>(n_dofs_);
  double* r0 = value_[0].data();
  double* r1 = value_[1].data();
  double* r2 = value_[2].data();
  double* r3 = value_[3].data();
  double* r4 = value_[4].data();
  const double* r5 = value_[5].data();
  // r_k ← Σ_{l ≥ k} C(l, k) r_l, written out; each line only reads higher, not yet updated r_l.
#pragma omp parallel for simd schedule(static) if (n >= parallel_threshold)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double a1 = r1[i], a2 = r2[i], a3 = r3[i], a4 = r4[i], a5 = r5[i];
    r0[i] += a1 + a2 + a3 + a4 + a5;
    r1[i] = a1 + 2.0 * a2 + 3.0 * a3 + 4.0 * a4 + 5.0 * a5;
    r2[i] = a2 + 3.0 * a3 + 6.0 * a4 + 10.0 * a5;
    r3[i] = a3 + 4.0 * a4 + 10.0 * a5;
    r4[i] = a4 + 5.0 * a5;
  }
}

void GearIntegrator6::correct(const double* acceleration) {
  const auto n = static_cast<std::ptrdiff_t>(n_dofs_);
  double* r0 = value_[0].data();
  double* r1 = value_[1].data();
  double* r2 = value_[2].data();
  double* r3 = value_[3].data();
  double* r4 = value_[4].data();
  double* r5 = value_[5].data();
  const double half_dt2 = 0.5 * dt_ * dt_;
  constexpr double c0 = corrector[0], c1 = corrector[1], c2 = corrector[2];
  constexpr double c3 = corrector[3], c4 = corrector[4], c5 = corrector[5];
#pragma omp parallel for simd schedule(static) if (n >= parallel_threshold)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double delta = half_dt2 * acceleration[i] - r2[i];
    r0[i] += c0 * delta;
    r1[i] += c1 * delta;
    r2[i] += c2 * delta;
    r3[i] += c3 * delta;
    r4[i] += c4 * delta;
    r5[i] += c5 * delta;
  }
}

void GearIntegrator6::set_uniform_motion(std::size_t dof, double position, double velocity) {
  value_[0][dof] = position;
  value_[1][dof] = velocity * dt_;
  for (std::size_t k = 2; k < value_.size(); ++k) value_[k][dof] = 0.0;
}

void GearIntegrator6::copy_velocity(double* out) const {
  const auto n = static_cast<std::ptrdiff_t>(n_dofs_);
  const double* r1 = value_[1].data();
  const double inv_dt = inv_dt_;
#pragma omp parallel for simd schedule(static) if (n >= parallel_threshold)
  for (std::ptrdiff_t i = 0; i < n; ++i) out[i] = r1[i] * inv_dt;
}

void GearIntegrator6::archive(StateArchive archive) {
  for (std::size_t k = 0; k < value_.size(); ++k) {
    archive.field("r" + std::to_string(k), value_[k]);
    if (value_[k].size() != n_dofs_)
      throw std::runtime_error("the checkpoint's Gear state has another number of dofs");
  }
}

}  // namespace ringfrag::dem
