// SPDX-License-Identifier: GPL-3.0-or-later
// Unit tests of the τ window (common/statistics/power_law_window.hpp): the Hurwitz zeta function
// against closed forms, the recovery of xmin and τ from synthetic samples that follow a power law
// above xmin and something else below, the verdicts on log-normal, truncated and pure samples, and
// agreement with libplfit (Debian's libplfit-dev, the C implementation of Clauset, Shalizi and
// Newman's method) on the same samples. Draws use std::mt19937_64 with our own conversion to
// doubles and fixed seeds, so the numbers are the same with every standard library.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>
#include <stdexcept>
#include <vector>

#include "ringfrag/common/statistics/power_law_window.hpp"

extern "C" {
#include <plfit.h>
#include <plfit_error.h>
}

namespace {

using ringfrag::PowerLawSupport;
using ringfrag::PowerLawVerdict;
using ringfrag::PowerLawWindowOptions;

constexpr double kPi = 3.14159265358979323846;

double uniform01(std::mt19937_64& rng) {  // in (0, 1)
  return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
}

double normal01(std::mt19937_64& rng) {  // Box–Muller
  const double u1 = uniform01(rng), u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

/// The integer k ≥ xmin with S(k) ≥ v > S(k + 1), S(k) = ζ(τ, k)/ζ(τ, xmin) = P(X ≥ k): an
/// exact draw of the discrete power law by bisection on the survival function (slow, but
/// independent of the guess-and-correct sampler of the bootstrap).
double discrete_power_law(double tau, double xmin, std::mt19937_64& rng) {
  const double v = uniform01(rng);
  const double z = ringfrag::hurwitz_zeta(tau, xmin);
  auto survival = [&](double k) { return ringfrag::hurwitz_zeta(tau, k) / z; };
  double lo = xmin, hi = 2.0 * xmin;  // S(lo) ≥ v; find hi with S(hi) < v
  while (survival(hi) >= v) lo = hi, hi *= 2.0;
  while (hi - lo > 1.0) {
    const double mid = std::floor(0.5 * (lo + hi));
    (survival(mid) >= v ? lo : hi) = mid;
  }
  return lo;
}

/// Integers: a power law with exponent tau above xmin (a share `above` of the n values), below
/// it uniform on ⌈xmin/2⌉ … xmin − 1 (`exponential_below` false) or a geometric distribution of
/// mean xmin/2 cut at xmin − 1.
std::vector<double> discrete_sample(double tau, double xmin, std::size_t n, double above,
                                    bool exponential_below, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> x;
  x.reserve(n);
  while (x.size() < n) {
    if (uniform01(rng) < above) {
      x.push_back(discrete_power_law(tau, xmin, rng));
    } else if (!exponential_below) {
      const double low = std::ceil(0.5 * xmin);
      x.push_back(low + std::floor(uniform01(rng) * (xmin - low)));
    } else {
      const double k = 1.0 + std::floor(-0.5 * xmin * std::log(uniform01(rng)));
      if (k < xmin) x.push_back(k);
    }
  }
  return x;
}

/// Reals: the continuous power law above xmin (share `above`), uniform on [xmin/2, xmin) below.
std::vector<double> continuous_sample(double tau, double xmin, std::size_t n, double above,
                                      std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> x(n);
  for (double& v : x)
    v = uniform01(rng) < above ? xmin * std::pow(uniform01(rng), -1.0 / (tau - 1.0))
                               : 0.5 * xmin * (1.0 + uniform01(rng));
  return x;
}

TEST(PowerLawWindow, HurwitzZetaAgainstClosedForms) {
  // ζ(2, 1) = π²/6, ζ(4, 1) = π⁴/90, ζ(2, 1/2) = π²/2, and ζ(s, q) − ζ(s, q + 1) = q^−s.
  EXPECT_NEAR(ringfrag::hurwitz_zeta(2.0, 1.0), kPi * kPi / 6.0, 1e-14);
  EXPECT_NEAR(ringfrag::hurwitz_zeta(4.0, 1.0), std::pow(kPi, 4) / 90.0, 1e-14);
  EXPECT_NEAR(ringfrag::hurwitz_zeta(2.0, 0.5), kPi * kPi / 2.0, 1e-13);
  for (const double s : {1.01, 1.5, 2.2, 5.5})
    for (const double q : {1.0, 7.0, 19.5, 1e3}) {  // (a − b)/a ~ 1/q: digits lost
      const double a = ringfrag::hurwitz_zeta(s, q), b = ringfrag::hurwitz_zeta(s, q + 1.0);
      EXPECT_NEAR((a - b) / std::pow(q, -s), 1.0, 1e-11) << "s = " << s << ", q = " << q;
    }
  EXPECT_THROW(ringfrag::hurwitz_zeta(1.0, 1.0), std::invalid_argument);
}

// The window selection recovers xmin and τ of samples that follow a power law above xmin and
// something else below (30 % of the values: uniform on [xmin/2, xmin), so the density jumps at
// xmin, or, for integers, exponential). Eight samples of 20000 values per case.
//
// xmin: below the true one the model is wrong for a share of the values of order 0.1 and more
// (KS distance ≳ 0.02 against ~0.005 of the noise at n ≈ 14000), so the minimum is not there;
// above it every candidate is right and the noise of D picks among them. For τ = 2.2 the tail
// thins fast, so the typical D (~0.9/√n_tail) grows with xmin and the true xmin mostly wins;
// for τ = 1.5 n_tail falls only as xmin^−1/2 and D is flat: on 16 samples of each case the
// estimate ran up to 12 times the true xmin, with the median within 1.5 times. Hence the range
// tested: never below xmin (reals: 3 % below, where the density changes by a factor of only
// 0.7–1.7 and a few values of the wrong law are not seen), at most 15 times xmin, and the
// median of the eight within 1.5 times xmin.
//
// τ: ML is unbiased to O(1/n) here, so 3 standard errors (the Fisher error of the chosen tail)
// fail by chance with p ≈ 0.003 per sample; the choice of xmin adds a little scatter (every
// tail above the true xmin is a sample of the same law, but the choice favours tails that look
// straight): over those 16 samples per case the RMS of (τ − τ_true)/σ was 0.9–1.1.
void check_recovery(PowerLawSupport support, bool exponential_below, std::uint64_t seed0) {
  for (const double tau : {1.5, 2.2})
    for (const double xmin : {5.0, 20.0}) {
      std::vector<double> chosen;
      const std::size_t samples = 8;
      for (std::size_t k = 0; k < samples; ++k) {
        const std::uint64_t seed = seed0 + 100 * k + static_cast<std::uint64_t>(tau * 10 + xmin);
        const std::vector<double> x =
            support == PowerLawSupport::discrete
                ? discrete_sample(tau, xmin, 20000, 0.7, exponential_below, seed)
                : continuous_sample(tau, xmin, 20000, 0.7, seed);
        PowerLawWindowOptions o;
        o.support = support;
        o.max_candidates = 1000;  // every distinct value for the integers, 1 in ~15 for reals
        o.bootstrap = 0;
        const ringfrag::PowerLawTail t = ringfrag::select_power_law_xmin(x, o);
        std::cout << "[ window   ] tau " << tau << ", xmin " << xmin << ": xmin " << t.xmin
                  << ", tau " << t.tau << " ± " << t.tau_error << ", D " << t.ks_distance << ", n "
                  << t.n_tail << "\n";
        ASSERT_TRUE(t.valid);
        const double below = support == PowerLawSupport::discrete ? 0.0 : 0.03 * xmin;
        EXPECT_GE(t.xmin, xmin - below);
        EXPECT_LE(t.xmin, 15.0 * xmin);
        EXPECT_NEAR(t.tau, tau, 3.0 * t.tau_error);
        chosen.push_back(t.xmin);
      }
      std::sort(chosen.begin(), chosen.end());
      EXPECT_LE(0.5 * (chosen[3] + chosen[4]), 1.5 * xmin) << "tau " << tau << ", xmin " << xmin;
    }
}

TEST(PowerLawWindow, RecoversXminAndTauOfDiscreteSamplesUniformBelow) {
  check_recovery(PowerLawSupport::discrete, false, 11);
}

TEST(PowerLawWindow, RecoversXminAndTauOfDiscreteSamplesExponentialBelow) {
  check_recovery(PowerLawSupport::discrete, true, 12);
}

TEST(PowerLawWindow, RecoversXminAndTauOfContinuousSamples) {
  check_recovery(PowerLawSupport::continuous, false, 13);
}

TEST(PowerLawWindow, PurePowerLawIsCalledAPowerLaw) {
  const std::vector<double> x = continuous_sample(2.2, 5.0, 5000, 0.8, 1);
  PowerLawWindowOptions o;
  o.bootstrap = 100;
  const ringfrag::PowerLawWindowFit f = ringfrag::fit_power_law_window(x, o);
  std::cout << "[ window   ] pure: xmin " << f.tail.xmin << ", tau " << f.tau() << ", p "
            << f.ks_p_value << ", LR cutoff " << f.truncated_vs_pure.statistic << ", Vuong LN "
            << f.pure_vs_lognormal.statistic << " -> "
            << ringfrag::power_law_verdict_name(f.verdict) << "\n";
  ASSERT_TRUE(f.valid);
  EXPECT_EQ(f.bootstrap, 100u);
  // Under the null the p-value is uniform: p ≥ 0.1 with probability 0.9 for this fixed seed's
  // draw, and the nested test keeps the cutoff out with probability 0.95. (On eight samples of
  // this kind, seeds 1–8, the p-values were 0.51, 0.01, 0.67, 0.48, 0.63, 0.14, 0.03, 0.99.)
  EXPECT_GE(f.ks_p_value, 0.1);
  EXPECT_EQ(f.verdict, PowerLawVerdict::power_law);
  EXPECT_NEAR(f.tau(), 2.2, 3.0 * f.tau_error());
}

TEST(PowerLawWindow, LogNormalIsNotCalledAPowerLaw) {
  // ln x ~ N(1, 1), 10⁵ values. The KS window goes to the far tail (the log-normal's local
  // slope there is what a power law can follow), where it is told from the truncated power law
  // only with many values: the verdict is not "power law" (on these samples it is "truncated
  // power law": the cutoff is needed and Vuong's test between the two does not decide, as CSN
  // found for most of their data sets).
  std::mt19937_64 rng(1);
  std::vector<double> x(100000);
  for (double& v : x) v = std::exp(1.0 + 1.0 * normal01(rng));
  PowerLawWindowOptions o;
  o.xmin_floor = 1.0;
  o.bootstrap = 20;
  const ringfrag::PowerLawWindowFit f = ringfrag::fit_power_law_window(x, o);
  std::cout << "[ window   ] log-normal: xmin " << f.tail.xmin << ", n " << f.tail.n_tail << ", p "
            << f.ks_p_value << ", LR cutoff " << f.truncated_vs_pure.statistic << ", Vuong PL/LN "
            << f.pure_vs_lognormal.statistic << " TPL/LN " << f.truncated_vs_lognormal.statistic
            << ", mu " << f.lognormal.mu << ", sigma " << f.lognormal.sigma << " -> "
            << ringfrag::power_law_verdict_name(f.verdict) << "\n";
  ASSERT_TRUE(f.valid);
  EXPECT_NE(f.verdict, PowerLawVerdict::power_law);
  // The pure power law is worse than the log-normal (Vuong's statistic negative).
  EXPECT_LT(f.pure_vs_lognormal.statistic, 0.0);
}

TEST(PowerLawWindow, LogNormalTailFitRecoversItsParameters) {
  // ln x ~ N(1, 0.8) truncated at x ≥ e^0.5 (0.6 σ below the mean: 73 % of 20000 values kept).
  // Over 100 such samples (seeds 1000–1099) the estimates had means 1.002 and 0.798 and
  // standard deviations 0.016 and 0.009: the tolerances are 4 of them.
  std::mt19937_64 rng(3);
  std::vector<double> x(20000);
  for (double& v : x) v = std::exp(1.0 + 0.8 * normal01(rng));
  const ringfrag::LogNormalTailFit f = ringfrag::fit_lognormal_tail(x, std::exp(0.5));
  ASSERT_TRUE(f.valid);
  EXPECT_NEAR(f.mu, 1.0, 4 * 0.016);
  EXPECT_NEAR(f.sigma, 0.8, 4 * 0.009);
}

TEST(PowerLawWindow, TruncatedPowerLawIsCalledTruncated) {
  // τ = 1.5 with m0 = 1000 above 5 (by rejection: the power law thinned by e^{−(x−5)/m0}),
  // uniform on [1, 5) below for 20 % of the values.
  std::mt19937_64 rng(1);
  std::vector<double> x;
  while (x.size() < 20000) {
    if (uniform01(rng) < 0.2) {
      x.push_back(1.0 + 4.0 * uniform01(rng));
      continue;
    }
    const double m = 5.0 * std::pow(uniform01(rng), -2.0);
    if (uniform01(rng) < std::exp(-(m - 5.0) / 1000.0)) x.push_back(m);
  }
  PowerLawWindowOptions o;
  o.bootstrap = 20;
  const ringfrag::PowerLawWindowFit f = ringfrag::fit_power_law_window(x, o);
  std::cout << "[ window   ] truncated: xmin " << f.tail.xmin << ", tau " << f.tau() << " ± "
            << f.tau_error() << ", m0 " << f.cutoff.m0 << ", LR " << f.truncated_vs_pure.statistic
            << " (p " << f.truncated_vs_pure.p_value << "), TPL/LN "
            << f.truncated_vs_lognormal.statistic << " -> "
            << ringfrag::power_law_verdict_name(f.verdict) << "\n";
  ASSERT_TRUE(f.valid);
  EXPECT_EQ(f.verdict, PowerLawVerdict::truncated_power_law);
  EXPECT_LT(f.truncated_vs_pure.p_value, 0.05);
  // The truncated power law beats the log-normal (true model, 15000 values).
  EXPECT_GT(f.truncated_vs_lognormal.statistic, 0.0);
  EXPECT_NEAR(f.tau(), 1.5, 3.0 * f.tau_error());  // 3σ, as above
  EXPECT_NEAR(f.cutoff.m0, 1000.0, 3.0 * f.cutoff.m0_error);
}

// libplfit scans every distinct value but the largest (continuous) with the same D, so on the
// same sample it must find the same xmin and, for reals, the same closed-form τ to rounding.
// For integers its default L-BFGS search of τ fails now and then (it returns its start value,
// and that candidate loses); its linear scan of τ in steps of 1e−4 does not, and leaves τ
// within half a step of the maximum: the tolerance (and D within the change of D over it).
TEST(PowerLawWindow, AgreesWithLibplfit) {
  PowerLawWindowOptions o;
  o.min_tail = 2;
  o.max_candidates = 1000000;
  o.bootstrap = 0;
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    std::vector<double> x = continuous_sample(seed == 2 ? 1.5 : 2.2, 5.0, 3000, 0.7, 100 + seed);
    o.support = PowerLawSupport::continuous;
    const ringfrag::PowerLawTail ours = ringfrag::select_power_law_xmin(x, o);
    plfit_continuous_options_t popt;
    plfit_continuous_options_init(&popt);
    popt.finite_size_correction = 0;
    popt.xmin_method = PLFIT_LINEAR_ONLY;
    popt.p_value_method = PLFIT_P_VALUE_SKIP;
    plfit_result_t theirs;
    ASSERT_EQ(plfit_continuous(x.data(), x.size(), &popt, &theirs), PLFIT_SUCCESS);
    std::cout << "[ plfit    ] continuous: ours xmin " << ours.xmin << " tau " << ours.tau << " D "
              << ours.ks_distance << "; plfit xmin " << theirs.xmin << " alpha " << theirs.alpha
              << " D " << theirs.D << "\n";
    EXPECT_EQ(ours.xmin, theirs.xmin);
    EXPECT_NEAR(ours.tau, theirs.alpha, 1e-10);
    EXPECT_NEAR(ours.ks_distance, theirs.D, 1e-10);

    x = discrete_sample(seed == 2 ? 1.5 : 2.2, seed == 3 ? 20.0 : 5.0, 3000, 0.7, seed == 1,
                        200 + seed);
    o.support = PowerLawSupport::discrete;
    const ringfrag::PowerLawTail ours_d = ringfrag::select_power_law_xmin(x, o);
    plfit_discrete_options_t dopt;
    plfit_discrete_options_init(&dopt);
    dopt.finite_size_correction = 0;
    dopt.p_value_method = PLFIT_P_VALUE_SKIP;
    dopt.alpha_method = PLFIT_LINEAR_SCAN;
    dopt.alpha.min = 1.01;
    dopt.alpha.max = 3.5;
    dopt.alpha.step = 1e-4;
    ASSERT_EQ(plfit_discrete(x.data(), x.size(), &dopt, &theirs), PLFIT_SUCCESS);
    std::cout << "[ plfit    ] discrete: ours xmin " << ours_d.xmin << " tau " << ours_d.tau
              << " D " << ours_d.ks_distance << "; plfit xmin " << theirs.xmin << " alpha "
              << theirs.alpha << " D " << theirs.D << "\n";
    EXPECT_EQ(ours_d.xmin, theirs.xmin);
    EXPECT_NEAR(ours_d.tau, theirs.alpha, 0.5e-4 + 1e-12);
    EXPECT_NEAR(ours_d.ks_distance, theirs.D, 1e-4);
  }
}

TEST(PowerLawWindow, TooFewValuesAreNotAnErrorAndBadInputIs) {
  const ringfrag::PowerLawWindowFit few = ringfrag::fit_power_law_window({1.0, 2.0, 3.0});
  EXPECT_FALSE(few.valid);
  EXPECT_TRUE(std::isnan(few.tau()));
  EXPECT_THROW(ringfrag::fit_power_law_window({1.0, -2.0}), std::invalid_argument);
  PowerLawWindowOptions o;
  o.support = PowerLawSupport::discrete;
  EXPECT_THROW(ringfrag::fit_power_law_window({1.0, 2.5}, o), std::invalid_argument);
}

}  // namespace
