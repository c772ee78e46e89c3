// SPDX-License-Identifier: GPL-3.0-or-later
// The 6-value Gear predictor–corrector on problems with known solutions: its order of
// accuracy, its energy behaviour and its stability limit on a harmonic oscillator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "ringfrag/dem/gear_integrator.hpp"
#include "support/same_bits.hpp"

namespace {

using ringfrag::dem::GearIntegrator6;

constexpr double pi = 3.14159265358979323846;

using ringfrag::testing::same_bits;

/// q'' = −ω² q − 2ζω q' (one dof), integrated with n steps of dt.
void integrate_oscillator(GearIntegrator6& gear, double omega, double zeta, long n_steps) {
  double a = 0.0;
  for (long s = 0; s < n_steps; ++s) {
    gear.predict();
    a = -omega * omega * gear.position(0) - 2.0 * zeta * omega * gear.velocity(0);
    gear.correct(&a);
  }
}

/// How the integrator is started.
enum class Start {
  all_derivatives,   ///< q, q', q'', …, q⁽⁵⁾ of the exact solution
  acceleration,      ///< q, q', q'' (r3 = r4 = r5 = 0)
  position_velocity  ///< q, q' only
};

/// Global error √(Δq² + (Δq'/ω)²) at time t_end of the oscillator with ω = 1, damping ζ,
/// q(t) = Re(c e^{st}), s = −ζ + i√(1−ζ²), c chosen so that q(0) = 1, q'(0) = 0.5.
double oscillator_error(double dt, double t_end, double zeta, Start start) {
  const double wd = std::sqrt(1.0 - zeta * zeta);
  // q = e^{−ζt}(A cos ωd t + B sin ωd t), A = 1, B = (0.5 + ζ)/ωd.
  const double amp_a = 1.0, amp_b = (0.5 + zeta) / wd;
  auto exact = [&](double t, double& q, double& v) {
    const double e = std::exp(-zeta * t), c = std::cos(wd * t), s = std::sin(wd * t);
    q = e * (amp_a * c + amp_b * s);
    v = e * (-zeta * (amp_a * c + amp_b * s) + wd * (-amp_a * s + amp_b * c));
  };
  GearIntegrator6 gear(1, dt);
  // Derivatives at t = 0 from the ODE itself: q⁽ᵏ⁺²⁾ = −q⁽ᵏ⁾ − 2ζ q⁽ᵏ⁺¹⁾.
  double derivative[6] = {1.0, 0.5, 0, 0, 0, 0};
  for (int k = 2; k < 6; ++k) derivative[k] = -derivative[k - 2] - 2 * zeta * derivative[k - 1];
  gear.initialize(&derivative[0], &derivative[1],
                  start == Start::position_velocity ? nullptr : &derivative[2]);
  if (start == Start::all_derivatives) {
    for (int k = 3; k < 6; ++k) gear.set_derivative(k, &derivative[k]);
  }
  const long n = std::lround(t_end / dt);
  integrate_oscillator(gear, 1.0, zeta, n);
  double q = 0, v = 0;
  exact(static_cast<double>(n) * dt, q, v);
  return std::hypot(gear.position(0) - q, gear.velocity(0) - v);
}

/// Mean slope of log2(error) over the dt halvings dt0, dt0/2, …, dt0/2^halvings.
double measured_order(double dt0, int halvings, double zeta, Start start) {
  const double first = oscillator_error(dt0, 10.0, zeta, start);
  const double last = oscillator_error(dt0 / std::pow(2.0, halvings), 10.0, zeta, start);
  return std::log2(first / last) / halvings;
}

// ---------------------------------------------------------------------------------------------
// Order of accuracy.
//
// The Nordsieck vector holds a 5th-degree Taylor polynomial and each step matches it to the
// ODE once (predictor + one corrector, c = 3/16, 251/360, 1, 11/18, 1/6, 1/60): the local error
// is O(dt⁶), the global error at a fixed time O(dt⁵) — a 5th-order method. (One step of the
// linear oscillator is a 6×6 matrix whose physical eigenvalues differ from e^{±iωdt} by
// O(dt⁶).) That holds when the start is consistent: an error of order dt^k in the scaled
// r_k at t = 0 — e.g. r3 = 0 when the jerk q''' is not — leaves a global error O(dt^(k−1)),
// so starting from q, q', q'' alone gives 2nd order and from q, q' alone 1st order. These are
// measured below, each slope over three dt halvings, ±0.3 (the error constants still shift a
// little between dt = 1/8 and 1/64; round-off, ~1e-15, stays far below the smallest error,
// ~1e-10).

TEST(Gear6, GlobalErrorIsFifthOrderWithAConsistentStart) {
  const double order = measured_order(1.0 / 8, 3, 0.0, Start::all_derivatives);
  std::printf("Gear6 order, undamped oscillator, consistent start: %.3f\n", order);
  EXPECT_NEAR(order, 5.0, 0.3);
}

TEST(Gear6, FifthOrderAlsoWithVelocityDependentForces) {
  // Damped oscillator (ζ = 0.1): the acceleration uses the predicted velocity r1/dt, as contact
  // damping does; Gear's c0 = 3/16 is the value for this case.
  const double order = measured_order(1.0 / 8, 3, 0.1, Start::all_derivatives);
  std::printf("Gear6 order, damped oscillator, consistent start: %.3f\n", order);
  EXPECT_NEAR(order, 5.0, 0.3);
}

TEST(Gear6, StartFromAccelerationOnlyLimitsTheOrderToTwo) {
  const double order = measured_order(1.0 / 16, 3, 0.0, Start::acceleration);
  std::printf("Gear6 order, start from q, q', q'' only: %.3f\n", order);
  EXPECT_NEAR(order, 2.0, 0.3);
  const double order_qv = measured_order(1.0 / 16, 3, 0.0, Start::position_velocity);
  std::printf("Gear6 order, start from q, q' only: %.3f\n", order_qv);
  EXPECT_NEAR(order_qv, 1.0, 0.3);
}

TEST(Gear6, ExactForPolynomialMotion) {
  // Constant acceleration g: the prediction is exact, Δ = 0, so q = q0 + v0 t + g t²/2 to
  // round-off (1e-12 relative over 1000 steps of O(1) values).
  const double dt = 0.01, g = -9.81, q0 = 2.0, v0 = 3.0;
  GearIntegrator6 gear(1, dt);
  gear.initialize(&q0, &v0, &g);
  double a = g;
  for (int s = 0; s < 1000; ++s) {
    gear.predict();
    gear.correct(&a);
  }
  const double t = 1000 * dt;
  EXPECT_NEAR(gear.position(0), q0 + v0 * t + 0.5 * g * t * t, 1e-12 * std::abs(0.5 * g * t * t));
  EXPECT_NEAR(gear.velocity(0), v0 + g * t, 1e-12 * std::abs(g * t));
}

// ---------------------------------------------------------------------------------------------
// Energy and stability.

/// Energy ½(q'² + ω²q²) of the oscillator ω = 1 after `periods` periods at ω·dt = h, relative
/// to the initial one; also the largest relative deviation seen on the way.
struct EnergyHistory {
  double final_ratio;
  double max_deviation;
};

EnergyHistory oscillator_energy(double h, double periods) {
  GearIntegrator6 gear(1, h);
  const double q0 = 1.0, v0 = 0.0, a0 = -1.0, jerk0 = 0.0, snap0 = 1.0;
  gear.initialize(&q0, &v0, &a0);
  gear.set_derivative(3, &jerk0);
  gear.set_derivative(4, &snap0);
  const double e0 = 0.5;
  const long n = std::lround(periods * 2 * pi / h);
  double max_deviation = 0.0, e = e0;
  double a = 0.0;
  for (long s = 0; s < n; ++s) {
    gear.predict();
    a = -gear.position(0);
    gear.correct(&a);
    const double q = gear.position(0), v = gear.velocity(0);
    e = 0.5 * (v * v + q * q);
    if (!std::isfinite(e)) return {e, e};
    max_deviation = std::max(max_deviation, std::abs(e / e0 - 1.0));
  }
  return {e / e0, max_deviation};
}

TEST(Gear6, EnergyStaysBoundedOver1000PeriodsAtTheRecommendedStep) {
  // At the recommended ω·dt = 0.31/3 ≈ 0.103 the scheme is weakly dissipative: the physical
  // roots have 1 − |λ| ≈ 8e-3·h⁶ ≈ 1e-8 per step, i.e. the energy falls by ≈ 0.12 % over 1000
  // periods (61 000 steps). Bound 0.3 %, and it must not grow.
  const double h = ringfrag::dem::gear6_time_step(1.0);
  EXPECT_NEAR(h, 0.31 / 3, 1e-15);
  const EnergyHistory history = oscillator_energy(h, 1000);
  std::printf(
      "Gear6 energy over 1000 periods at omega dt = %.4f: final/initial - 1 = %.3e, "
      "max |deviation| = %.3e\n",
      h, history.final_ratio - 1, history.max_deviation);
  EXPECT_LT(history.max_deviation, 3e-3);
  EXPECT_LE(history.final_ratio, 1.0);
}

TEST(Gear6, StabilityLimitInOmegaDt) {
  // The largest ω·dt at which the energy has not grown after 1000 periods, by bisection. The
  // linear analysis (spectral radius of the one-step matrix) puts the onset of growth at
  // h = 0.3130; the finite run adds a little start-up transient, so ±0.02 around 0.313.
  double stable = 0.2, unstable = 0.5;
  ASSERT_LE(oscillator_energy(stable, 1000).final_ratio, 1.0);
  ASSERT_GT(oscillator_energy(unstable, 1000).final_ratio, 1.0);
  for (int it = 0; it < 14; ++it) {
    const double mid = 0.5 * (stable + unstable);
    (oscillator_energy(mid, 1000).final_ratio <= 1.0 ? stable : unstable) = mid;
  }
  std::printf("Gear6 stability limit: omega dt = %.4f (no energy growth over 1000 periods)\n",
              stable);
  EXPECT_NEAR(stable, 0.313, 0.02);
  EXPECT_LE(ringfrag::dem::gear6_max_stable_omega_dt, stable);
  // Above the limit the growth is real and fast: ×2 within 100 periods at h = 0.6, and a
  // spurious root runs away near h ≈ 0.85 (×10⁶ within 100 periods at h = 0.9).
  EXPECT_GT(oscillator_energy(0.6, 100).final_ratio, 2.0);
  const double blown = oscillator_energy(0.9, 100).final_ratio;
  EXPECT_TRUE(!std::isfinite(blown) || blown > 1e6);
}

// ---------------------------------------------------------------------------------------------
// Interface.

TEST(Gear6, TimeStepChangeKeepsTheDerivatives) {
  // Half the run at dt, half at dt/2 (r_k rescaled by 2^-k): the derivatives survive the
  // switch, so the error at the end is no larger than that of the whole run at dt (a switch
  // that lost them would restart at 1st or 2nd order: errors ~1e-3 instead of ~1e-8).
  const double dt = 1.0 / 16;
  const double d[6] = {1.0, 0.0, -1.0, 0.0, 1.0, 0.0};
  auto start = [&](GearIntegrator6& gear) {
    gear.initialize(&d[0], &d[1], &d[2]);
    for (int k = 3; k < 6; ++k) gear.set_derivative(k, &d[k]);
  };
  GearIntegrator6 coarse(1, dt), switched(1, dt);
  start(coarse);
  start(switched);
  integrate_oscillator(coarse, 1.0, 0.0, 80);    // t = 5
  integrate_oscillator(switched, 1.0, 0.0, 40);  // t = 2.5
  const double v_before = switched.velocity(0);
  switched.set_time_step(dt / 2);
  EXPECT_NEAR(switched.velocity(0), v_before, 1e-16);  // only the scaling changed
  EXPECT_EQ(switched.time_step(), dt / 2);
  integrate_oscillator(switched, 1.0, 0.0, 80);  // t = 5
  auto error = [](const GearIntegrator6& gear) {
    return std::hypot(gear.position(0) - std::cos(5.0), gear.velocity(0) + std::sin(5.0));
  };
  std::printf("Gear6 error at t = 5: dt = 1/16 throughout %.3e, switched to 1/32 at t = 2.5 %.3e\n",
              error(coarse), error(switched));
  EXPECT_LT(error(coarse), 1e-7);
  EXPECT_LE(error(switched), error(coarse));
}

TEST(Gear6, CopyVelocityAndScaledDerivatives) {
  const double dt = 0.25;
  GearIntegrator6 gear(3, dt);
  const double q[3] = {1, 2, 3}, v[3] = {-1, 0.5, 4}, a[3] = {2, 0, -8};
  gear.initialize(q, v, a);
  std::vector<double> out(3);
  gear.copy_velocity(out.data());
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(out[static_cast<std::size_t>(i)], v[i]);
    EXPECT_DOUBLE_EQ(gear.scaled_derivative(1)[i], dt * v[i]);
    EXPECT_DOUBLE_EQ(gear.scaled_derivative(2)[i], 0.5 * dt * dt * a[i]);
    EXPECT_EQ(gear.scaled_derivative(3)[i], 0.0);
  }
  const double snap[3] = {24, 48, 72};
  gear.set_derivative(4, snap);
  EXPECT_DOUBLE_EQ(gear.scaled_derivative(4)[1], std::pow(dt, 4) / 24 * 48);
  EXPECT_THROW(gear.set_derivative(6, snap), std::invalid_argument);
  EXPECT_THROW(GearIntegrator6(3, 0.0), std::invalid_argument);
  EXPECT_THROW(ringfrag::dem::gear6_time_step(-1.0), std::invalid_argument);
}

TEST(Gear6, BitIdenticalForAnyThreadCount) {
#ifndef _OPENMP
  GTEST_SKIP() << "built without OpenMP";
#else
  // Elementwise updates: every dof sees the same operations whatever thread runs it.
  const std::size_t n = 30000;  // above the serial cut-off
  using Positions = std::vector<double>;
  std::vector<Positions> results;
  const int saved = omp_get_max_threads();
  for (const int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    GearIntegrator6 gear(n, 0.05);
    std::vector<double> q(n), v(n, 0.0), a(n);
    for (std::size_t i = 0; i < n; ++i) q[i] = std::sin(0.001 * static_cast<double>(i));
    gear.initialize(q.data(), v.data());
    for (int s = 0; s < 50; ++s) {
      gear.predict();
      for (std::size_t i = 0; i < n; ++i)
        a[i] = -(1.0 + 1e-4 * static_cast<double>(i)) * gear.position(i);
      gear.correct(a.data());
    }
    results.emplace_back(gear.position(), gear.position() + n);
  }
  omp_set_num_threads(saved);
  EXPECT_TRUE(same_bits(results[0], results[1]));
  EXPECT_TRUE(same_bits(results[0], results[2]));
#endif
}

}  // namespace
