// SPDX-License-Identifier: GPL-3.0-or-later
// 6-value (5th-order) Gear predictor–corrector for second-order ODEs q'' = a(q, q'), structure of
// arrays over N degrees of freedom (docs/dem.md). It only integrates: the driver computes the
// accelerations between predict() and correct().
//
// State: the scaled derivatives (Nordsieck vector) r_k = (dt^k / k!) d^k q/dt^k, k = 0..5.
//   predict():   r ← P r with the Pascal triangle P_kl = C(l, k) (a 5th-degree Taylor step);
//   correct(a):  Δ = (dt²/2) a(r0, r1/dt) − r2,   r_k += c_k Δ,
//                c = (3/16, 251/360, 1, 11/18, 1/6, 1/60)   (docs/dem.md; the test shows 5th order
//                with velocity-dependent forces, as with contact damping, too).
// One force evaluation per step.
//
// Accuracy (measured in tests/unit/test_gear.cpp on q'' = −ω²q − 2ζωq'): the global error at a
// fixed time falls as dt⁵ (measured slopes 5.09 undamped, 5.05 damped) when the higher
// derivatives are initialised consistently (set_derivative for k = 2..5). The start matters: an
// error O(dt^k) in r_k at t = 0 leaves a global error O(dt^(k−1)). Starting from q, q', q''
// (r3 = r4 = r5 = 0) gives 2nd order wherever the initial jerk q''' ≠ 0 (measured 2.00), from
// q, q' alone (r2 = 0) 1st order (measured 1.00). For time-step convergence studies set r3 from
// the jerk (e.g. da/dt by a finite difference of the accelerations along the initial velocity).
//
// Stability (on the oscillator; h = ω·dt): the scheme is not symplectic. For h ≤ 0.3130
// (spectral radius of the one-step matrix; the test measures 0.3130 by bisection on the energy
// after 1000 periods) the amplitude never grows: the physical roots have |λ| ≤ 1 and decay
// weakly, 1 − |λ| ≈ 8·10⁻³ h⁶ per step. Above it the amplitude grows slowly (|λ| − 1 = 2·10⁻⁵
// per step at h = 0.4: the energy doubles in ~1000 periods), and a spurious root runs away near
// h ≈ 0.85.
// So the usable limit is gear6_max_stable_omega_dt ≈ 0.31, not the leapfrog 2. Energy lost
// over 1000 periods: 0.1 % at h = 0.1, 0.7 % at h = 0.15, 2 % at h = 0.2.
// Recommended: dt = gear6_time_step(ω_max) = (1/3)·0.31/ω_max, i.e. ω_max·dt ≈ 0.10 with ω_max a
// rigorous upper bound such as beam_omega_max (the true stiffest mode then sits lower still).
// In the form dt = safety·(2/ω_max)·f_Gear: f_Gear = 0.31/2 ≈ 0.156 and safety = 1/3.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "ringfrag/common/checkpoint.hpp"

namespace ringfrag::dem {

/// Largest ω·dt at which the 6-value Gear scheme keeps a harmonic oscillator's amplitude from
/// growing (measured: 0.3130; see test_gear).
constexpr double gear6_max_stable_omega_dt = 0.31;
/// Recommended fraction of that limit for production runs (ω·dt ≈ 0.10 at ω_max).
constexpr double gear6_recommended_safety = 1.0 / 3.0;

/// Time step [t] for the stiffest angular frequency omega_max [1/t]:
/// safety · gear6_max_stable_omega_dt / omega_max.
double gear6_time_step(double omega_max, double safety = gear6_recommended_safety);

class GearIntegrator6 {
 public:
  static constexpr int n_values = 6;
  /// Corrector coefficients c_0..c_5.
  static constexpr std::array<double, n_values> corrector = {
      3.0 / 16.0, 251.0 / 360.0, 1.0, 11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0};

  GearIntegrator6() = default;
  /// n_dofs degrees of freedom, all derivatives zero, time step dt > 0 [t].
  GearIntegrator6(std::size_t n_dofs, double dt);

  std::size_t size() const { return n_dofs_; }
  double time_step() const { return dt_; }

  /// Changes the time step, rescaling r_k by (dt_new/dt_old)^k so the derivatives are kept.
  void set_time_step(double dt);

  /// Sets q and q' (arrays of size()); r2 = dt²/2·a from the acceleration when given (else 0),
  /// r3..r5 = 0. Use set_derivative afterwards for a fully consistent start (accuracy note).
  void initialize(const double* position, const double* velocity,
                  const double* acceleration = nullptr);

  /// Sets the k-th time derivative d^k q/dt^k (unscaled, k in 0..5) of every dof.
  void set_derivative(int k, const double* values);

  /// Taylor step of every r_k to t + dt. OpenMP over dofs.
  void predict();

  /// Corrects with the accelerations a (size()) evaluated at the predicted state. OpenMP.
  void correct(const double* acceleration);

  /// Puts one dof on the path of constant velocity: r0 = q, r1 = dt·q', r2..r5 = 0 (a driven
  /// dof).
  void set_uniform_motion(std::size_t dof, double position, double velocity);

  /// The scaled derivatives r0..r5, saved or restored (a checkpoint; sizes as constructed).
  void archive(StateArchive archive);

  /// q (predicted between predict and correct, corrected afterwards).
  const double* position() const { return value_[0].data(); }
  double position(std::size_t dof) const { return value_[0][dof]; }
  /// q' = r1/dt.
  double velocity(std::size_t dof) const { return value_[1][dof] * inv_dt_; }
  /// Writes q' = r1/dt of every dof to out (size()). OpenMP.
  void copy_velocity(double* out) const;
  /// The scaled derivative r_k (k in 0..5), e.g. r1 with velocity = r1 · (1/dt).
  const double* scaled_derivative(int k) const {
    return value_[static_cast<std::size_t>(k)].data();
  }
  /// Mutable r_k, for drivers that must move bodies (e.g. a remap); use with care.
  double* scaled_derivative(int k) { return value_[static_cast<std::size_t>(k)].data(); }

 private:
  std::size_t n_dofs_ = 0;
  double dt_ = 0.0;
  double inv_dt_ = 0.0;
  std::array<std::vector<double>, n_values> value_;
};

}  // namespace ringfrag::dem
