// SPDX-License-Identifier: GPL-3.0-or-later
// Velocity Verlet on the harmonic oscillator q'' = −ω²q: its order of accuracy, its bounded
// (symplectic) energy error, its stability limit ω·dt = 2, time reversibility and thread-count
// independence.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "ringfrag/dem/verlet_integrator.hpp"
#include "support/same_bits.hpp"

namespace {

using ringfrag::dem::VelocityVerlet;
using ringfrag::testing::same_bits;

constexpr double pi = 3.14159265358979323846;

/// n steps of q'' = −ω² q − 2ζω q' (one dof); the damping sees the integrator's v*.
void integrate_oscillator(VelocityVerlet& verlet, double omega, double zeta, long n_steps) {
  for (long s = 0; s < n_steps; ++s) {
    verlet.predict();
    const double a =
        -omega * omega * verlet.position(0) - 2.0 * zeta * omega * verlet.force_velocity()[0];
    verlet.correct(&a);
  }
}

/// Started consistently from q(0) = 1, q'(0) = 0.5 and a(0) of the ODE (ω = 1).
VelocityVerlet started_oscillator(double dt, double zeta) {
  VelocityVerlet verlet(1, dt);
  const double q0 = 1.0, v0 = 0.5, a0 = -q0 - 2.0 * zeta * v0;
  verlet.initialize(&q0, &v0, &a0);
  return verlet;
}

/// Global error √(Δq² + Δq'²) at t_end against the exact solution (ω = 1, damping ζ).
double oscillator_error(double dt, double t_end, double zeta) {
  const double wd = std::sqrt(1.0 - zeta * zeta);
  const double amp_a = 1.0, amp_b = (0.5 + zeta) / wd;
  VelocityVerlet verlet = started_oscillator(dt, zeta);
  const long n = std::lround(t_end / dt);
  integrate_oscillator(verlet, 1.0, zeta, n);
  const double t = static_cast<double>(n) * dt;
  const double e = std::exp(-zeta * t), c = std::cos(wd * t), s = std::sin(wd * t);
  const double q = e * (amp_a * c + amp_b * s);
  const double v = e * (-zeta * (amp_a * c + amp_b * s) + wd * (-amp_a * s + amp_b * c));
  return std::hypot(verlet.position(0) - q, verlet.velocity(0) - v);
}

double measured_order(double dt0, int halvings, double zeta) {
  const double first = oscillator_error(dt0, 10.0, zeta);
  const double last = oscillator_error(dt0 / std::pow(2.0, halvings), 10.0, zeta);
  return std::log2(first / last) / halvings;
}

/// Energy ½(q'² + q²) at full steps of the undamped oscillator (ω = 1) at ω·dt = h, relative to
/// the initial one: the largest deviation over the run and the means over the first and the
/// last 100 periods (or the whole run if shorter).
struct EnergyHistory {
  double max_deviation;
  double first_mean;
  double last_mean;
  double final_ratio;
};

EnergyHistory oscillator_energy(double h, double periods) {
  VelocityVerlet verlet(1, h);
  const double q0 = 1.0, v0 = 0.0, a0 = -1.0;
  verlet.initialize(&q0, &v0, &a0);
  const double e0 = 0.5;
  const long n = std::lround(periods * 2 * pi / h);
  const long window = std::min(n, std::max(1L, std::lround(std::min(periods, 100.0) * 2 * pi / h)));
  EnergyHistory history{0.0, 0.0, 0.0, 1.0};
  for (long s = 0; s < n; ++s) {
    verlet.predict();
    const double a = -verlet.position(0);
    verlet.correct(&a);
    const double q = verlet.position(0), v = verlet.velocity(0);
    const double ratio = 0.5 * (v * v + q * q) / e0;
    history.final_ratio = ratio;
    if (!std::isfinite(ratio)) return history;
    history.max_deviation = std::max(history.max_deviation, std::abs(ratio - 1.0));
    if (s < window) history.first_mean += ratio / static_cast<double>(window);
    if (s >= n - window) history.last_mean += ratio / static_cast<double>(window);
  }
  return history;
}

// ---------------------------------------------------------------------------------------------
// Order of accuracy: velocity Verlet is a 2nd-order method (local error O(dt³)); the slope of
// the global error at t = 10 over three dt halvings from dt = 1/8 must be 2 ± 0.1 (the error
// constant is the same at every dt to < 1 %: the leading term dominates, round-off ~1e-15 is
// far below the smallest error ~1e-5).

TEST(Verlet, GlobalErrorIsSecondOrder) {
  const double order = measured_order(1.0 / 8, 3, 0.0);
  std::printf("Verlet order, undamped oscillator: %.3f\n", order);
  EXPECT_NEAR(order, 2.0, 0.1);
}

TEST(Verlet, SecondOrderAlsoWithDampingThroughThePredictedVelocity) {
  // ζ = 0.1 with the damping evaluated at v* = v(t + dt/2) + (dt/2) a(t) = v(t) + dt a(t), an
  // explicit first-order prediction of v(t + dt): v* is off by O(dt²), which the half kick turns
  // into a local error O(dt³), so the method stays 2nd order (2 ± 0.1). Damping with the
  // half-step velocity v(t + dt/2) alone (off by O(dt)) gives slope 1 (measured 1.03).
  const double order = measured_order(1.0 / 8, 3, 0.1);
  std::printf("Verlet order, damped oscillator (explicit v*): %.3f\n", order);
  EXPECT_NEAR(order, 2.0, 0.1);
}

TEST(Verlet, ExactForConstantAcceleration) {
  // q = q0 + v0 t + g t²/2 is reproduced to round-off (1e-12 relative over 1000 steps).
  const double dt = 0.01, g = -9.81, q0 = 2.0, v0 = 3.0;
  VelocityVerlet verlet(1, dt);
  verlet.initialize(&q0, &v0, &g);
  for (int s = 0; s < 1000; ++s) {
    verlet.predict();
    verlet.correct(&g);
  }
  const double t = 1000 * dt;
  EXPECT_NEAR(verlet.position(0), q0 + v0 * t + 0.5 * g * t * t, 1e-12 * std::abs(0.5 * g * t * t));
  EXPECT_NEAR(verlet.velocity(0), v0 + g * t, 1e-12 * std::abs(g * t));
}

// ---------------------------------------------------------------------------------------------
// Energy and stability. Velocity Verlet conserves the modified energy
// ½(q'² + ω²(1 − h²/4) q²) exactly on the oscillator (h = ω·dt), so the true energy at full steps
// oscillates between (1 − h²/4) and 1 times the initial one and never drifts.

TEST(Verlet, EnergyErrorIsBoundedAndDoesNotDriftOver1000Periods) {
  const double h = 0.5;
  const EnergyHistory history = oscillator_energy(h, 1000);
  std::printf(
      "Verlet energy over 1000 periods at omega dt = %.2f: max |deviation| = %.4e (h^2/4 = "
      "%.4e), mean over the first / last 100 periods = %.7f / %.7f\n",
      h, history.max_deviation, h * h / 4, history.first_mean, history.last_mean);
  // The deviation reaches h²/4 = 0.0625 (to the sampling of the phase, 1 %) and no more.
  EXPECT_LT(history.max_deviation, 1.01 * h * h / 4);
  EXPECT_GT(history.max_deviation, 0.95 * h * h / 4);
  // No drift: the means over the first and the last 100 periods (1257 steps each) agree to 2e-4
  // of the energy, which allows for the sampling of an oscillating error whose period is not a
  // whole number of steps (~amplitude/steps ≈ 3e-5); a drift of 1e-6 per period would show 9e-4.
  EXPECT_NEAR(history.last_mean, history.first_mean, 2e-4);
  // O(h²): halving h quarters the amplitude (within 2 %).
  const EnergyHistory half = oscillator_energy(h / 2, 1000);
  EXPECT_NEAR(history.max_deviation / half.max_deviation, 4.0, 0.08);
}

TEST(Verlet, StableJustBelowOmegaDtTwoAndUnstableAbove) {
  // At h = 1.99, started from rest at q = 1, the energy ratio swings through [1 − h²/4, 1] =
  // [0.01, 1] (the modified energy is conserved) but stays there over 1000 periods; at h = 2.01
  // the one-step matrix has |λ| ≈ 1.22 and the amplitude explodes.
  const double below = 1.99;
  const EnergyHistory stable = oscillator_energy(below, 1000);
  std::printf("Verlet at omega dt = %.2f: max |energy ratio - 1| %.4f (h^2/4 = %.4f)\n", below,
              stable.max_deviation, below * below / 4);
  EXPECT_TRUE(std::isfinite(stable.final_ratio));
  EXPECT_LE(stable.max_deviation, below * below / 4 + 1e-9);
  const EnergyHistory unstable = oscillator_energy(2.01, 100);
  std::printf("Verlet at omega dt = 2.01: energy ratio after 100 periods %.4g\n",
              unstable.final_ratio);
  EXPECT_TRUE(!std::isfinite(unstable.final_ratio) || unstable.final_ratio > 1e10);
  EXPECT_EQ(ringfrag::dem::verlet_max_stable_omega_dt, 2.0);
}

TEST(Verlet, TimeReversible) {
  // n steps forward, velocity reversed, n steps: back at the start to round-off (1e-12 after
  // 2×10⁴ steps of O(1) values). Gear is not reversible; a kick with the wrong acceleration
  // (e.g. a(t) instead of a(t + dt)) would miss by O(dt).
  const double dt = 0.1, q0 = 1.0, v0 = 0.5, a0 = -q0;
  VelocityVerlet verlet(1, dt);
  verlet.initialize(&q0, &v0, &a0);
  integrate_oscillator(verlet, 1.0, 0.0, 10000);
  const double q1 = verlet.position(0), v1 = -verlet.velocity(0), a1 = -q1;
  verlet.initialize(&q1, &v1, &a1);
  integrate_oscillator(verlet, 1.0, 0.0, 10000);
  std::printf("Verlet reversibility: |dq| = %.3e, |dv| = %.3e\n", std::abs(verlet.position(0) - q0),
              std::abs(verlet.velocity(0) + v0));
  EXPECT_NEAR(verlet.position(0), q0, 1e-12);
  EXPECT_NEAR(verlet.velocity(0), -v0, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Interface.

TEST(Verlet, InitializeUniformMotionAndBadInput) {
  const double dt = 0.25;
  VelocityVerlet verlet(3, dt);
  const double q[3] = {1, 2, 3}, v[3] = {-1, 0.5, 4}, a[3] = {2, 0, -8};
  verlet.initialize(q, v, a);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(verlet.position(i), q[i]);
    EXPECT_EQ(verlet.velocity(i), v[i]);
    EXPECT_EQ(verlet.force_velocity()[i], v[i]);
  }
  verlet.predict();
  // q + dt v + dt²/2 a, and v* = v + dt a.
  EXPECT_DOUBLE_EQ(verlet.position(0), 1 - 0.25 + 0.5 * 0.0625 * 2);
  EXPECT_DOUBLE_EQ(verlet.force_velocity()[2], 4 - 0.25 * 8);
  verlet.set_uniform_motion(1, 7.0, 0.5);
  const double a_next[3] = {0, 0, 0};
  verlet.correct(a_next);
  verlet.predict();
  EXPECT_DOUBLE_EQ(verlet.position(1), 7.0 + 0.25 * 0.5);  // no leftover acceleration
  EXPECT_THROW(VelocityVerlet(3, 0.0), std::invalid_argument);
  EXPECT_THROW(ringfrag::dem::verlet_time_step(-1.0), std::invalid_argument);
  EXPECT_THROW(ringfrag::dem::verlet_time_step(1.0, 1.5), std::invalid_argument);
  EXPECT_DOUBLE_EQ(ringfrag::dem::verlet_time_step(4.0), (1.0 / 3.0) * 2.0 / 4.0);
}

TEST(Verlet, BitIdenticalForAnyThreadCount) {
#ifndef _OPENMP
  GTEST_SKIP() << "built without OpenMP";
#else
  // Elementwise updates: every dof sees the same operations whatever thread runs it.
  const std::size_t n = 30000;  // above the serial cut-off
  std::vector<std::vector<double> > results;
  const int saved = omp_get_max_threads();
  for (const int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    VelocityVerlet verlet(n, 0.05);
    std::vector<double> q(n), v(n, 0.0), a(n);
    for (std::size_t i = 0; i < n; ++i) {
      q[i] = std::sin(0.001 * static_cast<double>(i));
      a[i] = -(1.0 + 1e-4 * static_cast<double>(i)) * q[i];
    }
    verlet.initialize(q.data(), v.data(), a.data());
    for (int s = 0; s < 50; ++s) {
      verlet.predict();
      for (std::size_t i = 0; i < n; ++i)
        a[i] = -(1.0 + 1e-4 * static_cast<double>(i)) * verlet.position(i);
      verlet.correct(a.data());
    }
    std::vector<double> state(verlet.position(), verlet.position() + n);
    for (std::size_t i = 0; i < n; ++i) state.push_back(verlet.velocity(i));
    results.push_back(state);
  }
  omp_set_num_threads(saved);
  EXPECT_TRUE(same_bits(results[0], results[1]));
  EXPECT_TRUE(same_bits(results[0], results[2]));
#endif
}

}  // namespace
