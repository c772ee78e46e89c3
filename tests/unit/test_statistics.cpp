// SPDX-License-Identifier: GPL-3.0-or-later
// Unit tests of the ensemble statistics and fits (docs/campaigns.md). Every fit is checked on
// synthetic data drawn, by exact methods and from fixed seeds, from a distribution with known
// parameters; the tolerances are statistical (multiples of the reported or of the expected standard
// error) and each says where it comes from. Draws use std::mt19937_64 (fully specified by the
// standard) with our own conversion to doubles, so the numbers are the same with every standard
// library.
#include <gtest/gtest.h>

#include <boost/math/special_functions/expint.hpp>
#include <boost/math/special_functions/gamma.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include "ringfrag/common/statistics/characteristic_rates.hpp"
#include "ringfrag/common/statistics/ensemble_statistics.hpp"
#include "ringfrag/common/statistics/fits.hpp"
#include "ringfrag/common/statistics/two_sample_tests.hpp"

namespace {

using ringfrag::CollapseCurve;
using ringfrag::EnsembleStatistics;
using ringfrag::FragmentSummary;
using ringfrag::MeanError;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kRepeats = 100;  // independent draws for the bias and error-vs-scatter checks

// --- Exact samplers ---------------------------------------------------------------------------

double uniform01(std::mt19937_64& rng) {  // in (0, 1)
  return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
}

double normal01(std::mt19937_64& rng) {  // Box–Muller
  const double u1 = uniform01(rng), u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

/// p(m) ∝ m^-τ e^{−m/m0} on m ≥ m_min, τ > 1: rejection from the pure power law (drawn by
/// inversion), accepting with probability e^{−(m − m_min)/m0} ≤ 1 — exact. m0 = ∞ gives the
/// pure power law.
std::vector<double> sample_power_law_cutoff(std::size_t n, double tau, double m0, double m_min,
                                            std::mt19937_64& rng) {
  std::vector<double> out;
  out.reserve(n);
  while (out.size() < n) {
    const double m = m_min * std::pow(uniform01(rng), -1.0 / (tau - 1.0));
    if (uniform01(rng) < std::exp(-(m - m_min) / m0)) out.push_back(m);
  }
  return out;
}

/// Same density for any τ ≥ 0 (used for τ < 1): rejection from the exponential e^{−m/m0} on
/// m ≥ m_min, accepting with probability (m/m_min)^−τ ≤ 1.
std::vector<double> sample_power_law_cutoff_by_exponential(std::size_t n, double tau, double m0,
                                                           double m_min, std::mt19937_64& rng) {
  std::vector<double> out;
  out.reserve(n);
  while (out.size() < n) {
    const double m = m_min - m0 * std::log(uniform01(rng));
    if (uniform01(rng) < std::pow(m / m_min, -tau)) out.push_back(m);
  }
  return out;
}

std::vector<double> sample_weibull(std::size_t n, double shape, double scale,
                                   std::mt19937_64& rng) {
  std::vector<double> out(n);
  for (double& x : out) x = scale * std::pow(-std::log(uniform01(rng)), 1.0 / shape);
  return out;
}

double mean_of(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double sd_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double s = 0.0;
  for (const double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

double milliseconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// --- Means ------------------------------------------------------------------------------------

TEST(MeanAndError, HandExample) {
  // {1, 2, 3, 4}: mean 2.5, sample variance 5/3, standard error √(5/3 / 4) = √(5/12).
  const MeanError m = ringfrag::mean_and_error({1.0, 2.0, 3.0, 4.0});
  EXPECT_EQ(m.n, 4u);
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  EXPECT_NEAR(m.standard_error, std::sqrt(5.0 / 12.0), 1e-15);  // rounding only

  const MeanError one = ringfrag::mean_and_error({7.0});
  EXPECT_EQ(one.n, 1u);
  EXPECT_EQ(one.mean, 7.0);
  EXPECT_EQ(one.standard_error, 0.0);  // documented choice for n = 1

  const MeanError none = ringfrag::mean_and_error({});
  EXPECT_EQ(none.n, 0u);
  EXPECT_TRUE(std::isnan(none.mean));
  EXPECT_TRUE(std::isnan(none.standard_error));
}

// --- Ensemble statistics ----------------------------------------------------------------------

/// Three hand-made realizations: an intact ring (A), a ring in four pieces with one powder
/// grain (B) and a ring without spanning pieces (C). Total mass 100 each.
std::vector<FragmentSummary> hand_summaries() {
  FragmentSummary a;
  a.total = 1;
  a.spanning = 1;
  a.mass_total = a.mass_spanning = 100.0;
  a.fraction_spanning = 1.0;
  a.shattering_degree = 0.0;
  a.S = 1.0;

  FragmentSummary b;  // spanning 25 + 35, bulk powder grain 10, outer 30
  b.total = 4;
  b.spanning = 2;
  b.bulk = 1;
  b.outer_surface = 1;
  b.powder = 1;
  b.mass_total = 100.0;
  b.mass_spanning = 60.0;
  b.mass_bulk = 10.0;
  b.mass_outer_surface = 30.0;
  b.mass_powder = 10.0;
  b.fraction_spanning = 0.6;
  b.fraction_bulk = 0.1;
  b.fraction_outer_surface = 0.3;
  b.fraction_powder = 0.1;
  b.shattering_degree = 0.1;
  b.S = 0.9;

  FragmentSummary c;  // bulk 5 (powder) + 15, inner 20 + 20, outer 20 + 20
  c.total = 6;
  c.bulk = 2;
  c.inner_surface = 2;
  c.outer_surface = 2;
  c.powder = 1;
  c.mass_total = 100.0;
  c.mass_bulk = 20.0;
  c.mass_inner_surface = 40.0;
  c.mass_outer_surface = 40.0;
  c.mass_powder = 5.0;
  c.fraction_bulk = 0.2;
  c.fraction_inner_surface = 0.4;
  c.fraction_outer_surface = 0.4;
  c.fraction_powder = 0.05;
  c.shattering_degree = 0.05;
  c.S = 0.95;
  return {a, b, c};
}

TEST(EnsembleStatistics, HandExample) {
  const std::vector<FragmentSummary> runs = hand_summaries();
  const std::vector<ringfrag::RealizationMasses> masses = {
      {{100.0}, {}}, {{25.0, 35.0}, {10.0, 30.0}}, {{}, {5.0, 15.0, 20.0, 20.0, 20.0, 20.0}}};
  ringfrag::EnsembleOptions options;
  options.unit_mass = {1.0, 2.0, 4.0};  // one unit per realization
  const EnsembleStatistics e = ringfrag::ensemble_statistics(runs, &masses, options);

  constexpr double tol = 1e-13;  // all hand values are exact up to rounding
  EXPECT_EQ(e.realizations, 3u);
  // N_t = {1, 4, 6}: mean 11/3, squared deviations sum 38/3 → SE = √(38/3 / 2 / 3) = √19 / 3.
  EXPECT_NEAR(e.total.mean, 11.0 / 3.0, tol);
  EXPECT_NEAR(e.total.standard_error, std::sqrt(19.0) / 3.0, tol);
  EXPECT_NEAR(e.spanning.mean, 1.0, tol);
  EXPECT_NEAR(e.non_spanning.mean, 8.0 / 3.0, tol);
  EXPECT_NEAR(e.bulk.mean, 1.0, tol);
  EXPECT_NEAR(e.inner_surface.mean, 2.0 / 3.0, tol);
  EXPECT_NEAR(e.outer_surface.mean, 1.0, tol);
  EXPECT_NEAR(e.powder.mean, 2.0 / 3.0, tol);
  // Indicator N_t ≥ 2 = {0, 1, 1}: mean 2/3, SE = √((4/9 + 1/9 + 1/9) / 2 / 3) = 1/3.
  EXPECT_NEAR(e.fraction_broken.mean, 2.0 / 3.0, tol);
  EXPECT_NEAR(e.fraction_broken.standard_error, 1.0 / 3.0, tol);
  EXPECT_NEAR(e.fraction_spanning.mean, 1.6 / 3.0, tol);
  EXPECT_NEAR(e.fraction_non_spanning.mean, 1.4 / 3.0, tol);  // {0, 0.4, 1}
  EXPECT_NEAR(e.fraction_inner_surface.mean, 0.4 / 3.0, tol);
  EXPECT_NEAR(e.fraction_powder.mean, 0.05, tol);
  // Number fractions N_type / N_t: A {1 spanning}, B {2/4 spanning, 1/4 bulk, 1/4 outer, 1/4
  // powder}, C {2/6 bulk, 2/6 inner, 2/6 outer, 1/6 powder}.
  EXPECT_EQ(e.number_fraction_spanning.n, 3u);
  EXPECT_NEAR(e.number_fraction_spanning.mean, 0.5, tol);  // {1, 1/2, 0}
  EXPECT_NEAR(e.number_fraction_spanning.standard_error, std::sqrt(1.0 / 12.0), tol);
  EXPECT_NEAR(e.number_fraction_bulk.mean, 7.0 / 36.0, tol);           // {0, 1/4, 1/3}
  EXPECT_NEAR(e.number_fraction_inner_surface.mean, 1.0 / 9.0, tol);   // {0, 0, 1/3}
  EXPECT_NEAR(e.number_fraction_outer_surface.mean, 7.0 / 36.0, tol);  // {0, 1/4, 1/3}
  EXPECT_NEAR(e.number_fraction_powder.mean, 5.0 / 36.0, tol);         // {0, 1/4, 1/6}
  // Powder grains keep their type: the four types alone sum to 1.
  EXPECT_NEAR(e.number_fraction_spanning.mean + e.number_fraction_bulk.mean +
                  e.number_fraction_inner_surface.mean + e.number_fraction_outer_surface.mean,
              1.0, tol);
  // S = {1, 0.9, 0.95}: mean 0.95, SE = √(0.005 / 2 / 3).
  EXPECT_NEAR(e.S.mean, 0.95, tol);
  EXPECT_NEAR(e.S.standard_error, std::sqrt(0.005 / 6.0), tol);
  EXPECT_NEAR(e.shattering_degree.mean, 0.05, tol);
  // Mean fragment masses in each realization's unit: all = {100, 12.5, 25/6}.
  EXPECT_EQ(e.mean_mass.n, 3u);
  EXPECT_NEAR(e.mean_mass.mean, (100.0 + 12.5 + 25.0 / 6.0) / 3.0, tol);
  EXPECT_EQ(e.mean_mass_spanning.n, 2u);  // C has no spanning fragment
  EXPECT_NEAR(e.mean_mass_spanning.mean, (100.0 + 15.0) / 2.0, tol);
  EXPECT_EQ(e.mean_mass_powder.n, 2u);
  EXPECT_NEAR(e.mean_mass_powder.mean, (5.0 + 1.25) / 2.0, tol);
  EXPECT_EQ(e.mean_mass_inner_surface.n, 1u);
  EXPECT_NEAR(e.mean_mass_inner_surface.mean, 5.0, tol);
  EXPECT_EQ(e.mean_mass_inner_surface.standard_error, 0.0);
  // Pooled masses and histograms.
  EXPECT_EQ(e.masses_spanning, (std::vector<double>{100.0, 12.5, 17.5}));
  EXPECT_EQ(e.masses_non_spanning,
            (std::vector<double>{5.0, 15.0, 1.25, 3.75, 5.0, 5.0, 5.0, 5.0}));
  EXPECT_EQ(e.histogram_spanning.n, 3u);
  EXPECT_EQ(e.histogram_non_spanning.n, 8u);
  // Per-realization densities on the pooled edges (5 per decade): spanning {100} | {12.5, 17.5}
  // | {} fill the bins [10^(k/5), 10^((k+1)/5)), k = 5 … 10. Bin k = 5 holds 12.5 of B alone:
  // densities {0, 1/w, 0}, mean 1/(3w), SE √((4/9 + 1/9 + 1/9) / 2 / 3) / w = 1/(3w).
  ASSERT_EQ(e.density_per_realization_spanning.size(), 6u);
  const double w5 = e.histogram_spanning.widths[0];
  EXPECT_NEAR(e.histogram_spanning.edges[0], 10.0, tol);
  EXPECT_EQ(e.density_per_realization_spanning[0].n, 3u);
  EXPECT_NEAR(e.density_per_realization_spanning[0].mean, 1.0 / (3.0 * w5), tol);
  EXPECT_NEAR(e.density_per_realization_spanning[0].standard_error, 1.0 / (3.0 * w5), tol);
  ASSERT_EQ(e.density_per_realization_non_spanning.size(), e.histogram_non_spanning.counts.size());
  for (std::size_t i = 0; i < e.histogram_non_spanning.counts.size(); ++i)
    EXPECT_NEAR(e.density_per_realization_non_spanning[i].mean *
                    static_cast<double>(e.realizations) * e.histogram_non_spanning.widths[i],
                static_cast<double>(e.histogram_non_spanning.counts[i]), 1e-12)
        << "bin " << i;

  // Misaligned masses are refused.
  std::vector<ringfrag::RealizationMasses> wrong = masses;
  wrong[1].spanning.pop_back();
  EXPECT_THROW(ringfrag::ensemble_statistics(runs, &wrong, options), std::invalid_argument);
  options.unit_mass = {1.0, 2.0};
  EXPECT_THROW(ringfrag::ensemble_statistics(runs, nullptr, options), std::invalid_argument);

  const EnsembleStatistics empty = ringfrag::ensemble_statistics({});
  EXPECT_EQ(empty.realizations, 0u);
  EXPECT_TRUE(std::isnan(empty.S.mean));
}

// --- Histograms -------------------------------------------------------------------------------

TEST(LogHistogram, SmallExampleAndDecadeEdges) {
  // One bin per decade, unit 2: scaled masses {1, 1.5, 10} → bins [1, 10) and [10, 100).
  const auto h = ringfrag::log_histogram({2.0, 3.0, 20.0}, 2.0, 1.0);
  ASSERT_EQ(h.edges.size(), 3u);
  EXPECT_DOUBLE_EQ(h.edges[0], 1.0);
  EXPECT_DOUBLE_EQ(h.edges[1], 10.0);
  EXPECT_DOUBLE_EQ(h.edges[2], 100.0);
  EXPECT_EQ(h.counts, (std::vector<std::size_t>{2, 1}));
  EXPECT_DOUBLE_EQ(h.centers[1], std::sqrt(1000.0));
  EXPECT_DOUBLE_EQ(h.density[0], 2.0 / (3.0 * 9.0));

  const auto empty = ringfrag::log_histogram({}, 1.0);
  EXPECT_EQ(empty.n, 0u);
  EXPECT_TRUE(empty.edges.empty() && empty.counts.empty() && empty.density.empty());
  EXPECT_THROW(ringfrag::log_histogram({1.0, -1.0}, 1.0), std::invalid_argument);
  EXPECT_THROW(ringfrag::log_histogram({1.0}, 0.0), std::invalid_argument);
}

TEST(LogHistogram, NormalisedAndComplete) {
  std::mt19937_64 rng(11);
  const std::vector<double> masses = sample_power_law_cutoff(20000, 1.7, 300.0, 0.7, rng);
  const double unit = 0.35;
  const auto h = ringfrag::log_histogram(masses, unit, 5.0);
  std::size_t count_sum = 0;
  double integral = 0.0;
  for (std::size_t i = 0; i < h.counts.size(); ++i) {
    count_sum += h.counts[i];
    integral += h.density[i] * h.widths[i];
    // Edges on the grid 10^(k/5): k integral to rounding.
    const double k = 5.0 * std::log10(h.edges[i]);
    EXPECT_NEAR(k, std::round(k), 1e-9);
  }
  EXPECT_EQ(count_sum, masses.size());
  EXPECT_NEAR(integral, 1.0, 1e-12);  // Σ p·w = Σ counts / n, exact up to rounding
  // Every mass lies in the histogram's range.
  for (const double m : masses) {
    EXPECT_GE(m / unit, h.edges.front());
    EXPECT_LT(m / unit, h.edges.back());
  }
}

// --- Power law with cutoff --------------------------------------------------------------------

TEST(PowerLawCutoff, NormalisationMatchesIncompleteGamma) {
  // With one mass x: ln Z = −ℓ − τ ln x − x/m0. Reference: Z = m0^{1−τ} Γ(1−τ, m_min/m0) for
  // τ < 1 (Boost tgamma), E1 for τ = 1, and the recurrence Γ(s, x) = (Γ(s+1, x) − x^s e^−x)/s
  // for τ > 1 (no cancellation at these arguments). 1e-11 relative: the quadrature targets
  // 1e-13, the logs and references add a few ulps.
  const double m_min = 2.0, x = 5.0;
  auto log_z = [&](double tau, double m0) {
    return -ringfrag::power_law_cutoff_log_likelihood({x}, m_min, tau, m0) - tau * std::log(x) -
           x / m0;
  };
  for (const double m0 : {3.0, 50.0, 1e5}) {
    const double c = m_min / m0;
    for (const double tau : {0.2, 0.7, 0.999999}) {
      const double ref = (1.0 - tau) * std::log(m0) + std::log(boost::math::tgamma(1.0 - tau, c));
      EXPECT_NEAR(log_z(tau, m0), ref, 1e-11 * std::max(1.0, std::abs(ref))) << tau << " " << m0;
    }
    EXPECT_NEAR(log_z(1.0, m0), std::log(boost::math::expint(1, c)), 1e-11);
    const double g_half = boost::math::tgamma(0.5, c);
    const double g_minus_half = (g_half - std::pow(c, -0.5) * std::exp(-c)) / -0.5;
    const double g_minus_1p5 = (g_minus_half - std::pow(c, -1.5) * std::exp(-c)) / -1.5;
    const double ref = (1.0 - 2.5) * std::log(m0) + std::log(g_minus_1p5);
    EXPECT_NEAR(log_z(2.5, m0), ref, 1e-11 * std::max(1.0, std::abs(ref))) << m0;
  }
}

TEST(PowerLawCutoff, RecoversTauAndM0) {
  const double tau = 1.5, m0 = 200.0, m_min = 2.0;
  std::mt19937_64 rng(20240601);
  const std::vector<double> masses = sample_power_law_cutoff(5000, tau, m0, m_min, rng);
  const auto start = std::chrono::steady_clock::now();
  const auto fit = ringfrag::fit_power_law_cutoff(masses, m_min);
  const double ms = milliseconds_since(start);
  std::cout << "[ tau fit  ] n = 5000: tau = " << fit.tau << " ± " << fit.tau_error
            << ", m0 = " << fit.m0 << " ± " << fit.m0_error << ", " << ms << " ms\n";
  ASSERT_TRUE(fit.valid);
  EXPECT_EQ(fit.n, 5000u);
  EXPECT_FALSE(fit.m0_at_upper_bound || fit.m0_at_lower_bound || fit.tau_at_bound);
  EXPECT_FALSE(fit.pure_power_law);  // a cutoff at 200 with masses up to ~10⁴ is resolved
  EXPECT_NEAR(fit.tau, tau, 3.0 * fit.tau_error);  // 3σ: fails by chance with p ≈ 0.003
  EXPECT_NEAR(fit.m0, m0, 3.0 * fit.m0_error);
  EXPECT_LT(fit.tau_error, 0.05);  // the fit is informative at n = 5000
  // A larger cutoff is traded for a steeper τ (both keep the mean mass): positive covariance.
  EXPECT_GT(fit.covariance_tau_m0, 0.0);
  std::cout << "fit took " << ms << " ms (printed, not asserted: timings are not tests)\n";
}

TEST(PowerLawCutoff, FisherInformationMatchesNumericalHessian) {
  // The errors come from the exact model covariance; a central-difference Hessian of ℓ at the
  // optimum must agree. 1 %: truncation (h² ~ 1e-6) and rounding (ℓ ~ 1e4 over h² ~ 1e-6 →
  // 1e-6 relative) are far below it.
  std::mt19937_64 rng(7);
  const double m_min = 2.0;
  const std::vector<double> masses = sample_power_law_cutoff(5000, 1.5, 200.0, m_min, rng);
  const auto fit = ringfrag::fit_power_law_cutoff(masses, m_min);
  ASSERT_TRUE(fit.valid);
  const double ht = 1e-3, hm = 1e-3 * fit.m0;
  auto ll = [&](double t, double m) {
    return ringfrag::power_law_cutoff_log_likelihood(masses, m_min, t, m);
  };
  const double l0 = ll(fit.tau, fit.m0);
  const double h_tt = (ll(fit.tau + ht, fit.m0) - 2 * l0 + ll(fit.tau - ht, fit.m0)) / (ht * ht);
  const double h_mm = (ll(fit.tau, fit.m0 + hm) - 2 * l0 + ll(fit.tau, fit.m0 - hm)) / (hm * hm);
  const double h_tm = (ll(fit.tau + ht, fit.m0 + hm) - ll(fit.tau + ht, fit.m0 - hm) -
                       ll(fit.tau - ht, fit.m0 + hm) + ll(fit.tau - ht, fit.m0 - hm)) /
                      (4 * ht * hm);
  const double det = h_tt * h_mm - h_tm * h_tm;
  EXPECT_NEAR(std::sqrt(-h_mm / det), fit.tau_error, 0.01 * fit.tau_error);
  EXPECT_NEAR(std::sqrt(-h_tt / det), fit.m0_error, 0.01 * fit.m0_error);
  EXPECT_NEAR(h_tm / det, fit.covariance_tau_m0, 0.01 * std::abs(fit.covariance_tau_m0));
  // And it is a maximum: every neighbour is lower.
  EXPECT_LT(ll(fit.tau + ht, fit.m0), l0);
  EXPECT_LT(ll(fit.tau, fit.m0 * 1.01), l0);
}

TEST(PowerLawCutoff, UnbiasedAndErrorMatchesScatter) {
  // kRepeats independent draws of n = 5000. Bias: |mean τ − 1.5| < 0.03, fifteen times the
  // expected standard error of the mean (~0.02/√100); the MLE bias itself is O(1/n). Error vs
  // scatter: the sample standard deviation of 100 values is itself uncertain by 1/√198 ≈ 7 %,
  // so 30 % is ≈ 4 of its standard errors.
  const double tau = 1.5, m0 = 200.0, m_min = 2.0;
  std::mt19937_64 rng(99);
  std::vector<double> taus, tau_errors, m0s, m0_errors;
  double total_ms = 0.0;
  for (int draw = 0; draw < kRepeats; ++draw) {
    const std::vector<double> masses = sample_power_law_cutoff(5000, tau, m0, m_min, rng);
    const auto start = std::chrono::steady_clock::now();
    const auto fit = ringfrag::fit_power_law_cutoff(masses, m_min);
    total_ms += milliseconds_since(start);
    ASSERT_TRUE(fit.valid);
    taus.push_back(fit.tau);
    tau_errors.push_back(fit.tau_error);
    m0s.push_back(fit.m0);
    m0_errors.push_back(fit.m0_error);
  }
  const double bias = mean_of(taus) - tau;
  const double scatter = sd_of(taus), reported = mean_of(tau_errors);
  std::cout << "[ tau fit  ] " << kRepeats << " draws: bias " << bias << ", scatter " << scatter
            << ", mean reported error " << reported << "; m0: mean " << mean_of(m0s) << ", scatter "
            << sd_of(m0s) << ", mean reported " << mean_of(m0_errors) << "; " << total_ms / kRepeats
            << " ms per fit\n";
  EXPECT_LT(std::abs(bias), 0.03);
  EXPECT_NEAR(reported / scatter, 1.0, 0.3);
  // m0 is a scale with a skewed sampling distribution; its mean bias is checked against 3
  // standard errors of the mean and its error against the scatter within 40 % (the
  // linearised error is less accurate for m0 than for τ).
  EXPECT_LT(std::abs(mean_of(m0s) - m0), 3.0 * sd_of(m0s) / std::sqrt(kRepeats));
  EXPECT_NEAR(mean_of(m0_errors) / sd_of(m0s), 1.0, 0.4);
}

TEST(PowerLawCutoff, PurePowerLawIsFlagged) {
  // τ = 2.2 without cutoff: the likelihood-ratio test must not find a cutoff (it may, with
  // probability 5 % by construction, so one fixed seed is used), and the pure fit recovers τ
  // within 3σ, σ ≈ (τ − 1)/√n ≈ 0.017.
  const double m_min = 2.0;
  std::mt19937_64 rng(3);
  const std::vector<double> masses = sample_power_law_cutoff(5000, 2.2, kInf, m_min, rng);
  const auto fit = ringfrag::fit_power_law_cutoff(masses, m_min);
  std::cout << "[ tau fit  ] pure 2.2: tau = " << fit.tau << ", m0 = " << fit.m0
            << (fit.m0_at_upper_bound ? " (upper bound)" : "") << ", tau_pure = " << fit.tau_pure
            << " ± " << fit.tau_pure_error
            << ", 2Δℓ = " << 2 * (fit.log_likelihood - fit.log_likelihood_pure) << "\n";
  ASSERT_TRUE(fit.valid);
  EXPECT_TRUE(fit.pure_power_law);
  EXPECT_NEAR(fit.tau_pure, 2.2, 3.0 * fit.tau_pure_error);
  EXPECT_NEAR(fit.tau_pure_error, 1.2 / std::sqrt(5000.0), 0.05 * 1.2 / std::sqrt(5000.0));
  EXPECT_GE(fit.log_likelihood, fit.log_likelihood_pure - 1e-6);  // the pure fit is nested

  // Over several seeds the flag is up in most draws (95 % expected; ≥ 8 of 10 fails by
  // chance with p ≈ 0.01).
  int flagged = 0, at_bound = 0;
  for (int draw = 0; draw < 10; ++draw) {
    const auto f =
        ringfrag::fit_power_law_cutoff(sample_power_law_cutoff(5000, 2.2, kInf, m_min, rng), m_min);
    flagged += f.pure_power_law ? 1 : 0;
    at_bound += f.m0_at_upper_bound ? 1 : 0;
    if (f.m0_at_upper_bound) {
      EXPECT_TRUE(std::isnan(f.m0_error));
    }
  }
  std::cout << "[ tau fit  ] pure 2.2, 10 draws: flagged " << flagged << ", m0 at bound "
            << at_bound << "\n";
  EXPECT_GE(flagged, 8);
}

TEST(PowerLawCutoff, TauBelowOneAndEdgeCases) {
  // τ = 0.7 < 1 (the normalisation then needs the cutoff): n = 5000, within 3σ.
  const double m_min = 2.0;
  std::mt19937_64 rng(5);
  const std::vector<double> masses =
      sample_power_law_cutoff_by_exponential(5000, 0.7, 50.0, m_min, rng);
  const auto fit = ringfrag::fit_power_law_cutoff(masses, m_min);
  ASSERT_TRUE(fit.valid);
  EXPECT_FALSE(fit.pure_power_law);
  EXPECT_NEAR(fit.tau, 0.7, 3.0 * fit.tau_error);
  EXPECT_NEAR(fit.m0, 50.0, 3.0 * fit.m0_error);

  // Masses below m_min are ignored; fewer than 3 left is not an error, just no fit.
  const auto few = ringfrag::fit_power_law_cutoff({1.0, 1.5, 3.0, 4.0}, m_min);
  EXPECT_FALSE(few.valid);
  EXPECT_EQ(few.n, 2u);
  EXPECT_TRUE(std::isnan(few.tau));
  EXPECT_THROW(ringfrag::fit_power_law_cutoff({1.0, kNaN}, m_min), std::invalid_argument);
  EXPECT_THROW(ringfrag::fit_power_law_cutoff({1.0, 2.0}, 0.0), std::invalid_argument);
}

// --- Weibull ----------------------------------------------------------------------------------

TEST(Weibull, RecoversShapeAndScale) {
  const double shape = 2.5, scale = 40.0;
  std::mt19937_64 rng(17);
  const auto start = std::chrono::steady_clock::now();
  const auto fit = ringfrag::fit_weibull(sample_weibull(2000, shape, scale, rng));
  const double ms = milliseconds_since(start);
  std::cout << "[ weibull  ] n = 2000: mu = " << fit.shape << " ± " << fit.shape_error
            << ", lambda = " << fit.scale << " ± " << fit.scale_error << ", " << ms << " ms\n";
  ASSERT_TRUE(fit.valid);
  EXPECT_NEAR(fit.shape, shape, 3.0 * fit.shape_error);  // 3σ
  EXPECT_NEAR(fit.scale, scale, 3.0 * fit.scale_error);
  // Expected information: σ_μ = μ √(6/π²)/√n ≈ 0.78 μ/√n; observed agrees within 10 %
  // (its own sampling scatter at n = 2000 is a few per cent).
  EXPECT_NEAR(fit.shape_error, 0.7797 * shape / std::sqrt(2000.0), 0.1 * fit.shape_error);

  // kRepeats draws: bias within 3 standard errors of the mean, error vs scatter within 30 %
  // (see the τ test for why 30 %).
  std::vector<double> shapes, scales, shape_errors, scale_errors;
  for (int draw = 0; draw < kRepeats; ++draw) {
    const auto f = ringfrag::fit_weibull(sample_weibull(2000, shape, scale, rng));
    shapes.push_back(f.shape);
    scales.push_back(f.scale);
    shape_errors.push_back(f.shape_error);
    scale_errors.push_back(f.scale_error);
  }
  std::cout << "[ weibull  ] " << kRepeats << " draws: mu bias " << mean_of(shapes) - shape
            << ", scatter " << sd_of(shapes) << " vs " << mean_of(shape_errors) << "; lambda bias "
            << mean_of(scales) - scale << ", scatter " << sd_of(scales) << " vs "
            << mean_of(scale_errors) << "\n";
  EXPECT_LT(std::abs(mean_of(shapes) - shape), 3.0 * sd_of(shapes) / std::sqrt(kRepeats));
  EXPECT_LT(std::abs(mean_of(scales) - scale), 3.0 * sd_of(scales) / std::sqrt(kRepeats));
  EXPECT_NEAR(mean_of(shape_errors) / sd_of(shapes), 1.0, 0.3);
  EXPECT_NEAR(mean_of(scale_errors) / sd_of(scales), 1.0, 0.3);

  EXPECT_FALSE(ringfrag::fit_weibull({3.0}).valid);
  EXPECT_FALSE(ringfrag::fit_weibull({3.0, 3.0, 3.0}).valid);
  EXPECT_THROW(ringfrag::fit_weibull({1.0, 0.0}), std::invalid_argument);
}

TEST(Weibull, CollapseRescaling) {
  std::mt19937_64 rng(23);
  const std::vector<double> x = sample_weibull(500, 1.3, 7.0, rng);
  const std::vector<double> r = ringfrag::rescale_for_collapse(x);
  ASSERT_EQ(r.size(), x.size());
  EXPECT_NEAR(mean_of(r), 0.0, 1e-13);  // rounding only
  EXPECT_NEAR(sd_of(r), 1.0, 1e-13);
  EXPECT_THROW(ringfrag::rescale_for_collapse({1.0}), std::invalid_argument);
  EXPECT_THROW(ringfrag::rescale_for_collapse({2.0, 2.0}), std::invalid_argument);
}

// --- Power laws by least squares --------------------------------------------------------------

TEST(PowerFit, ExactAndNoisy) {
  std::vector<double> x, y;
  for (int i = 0; i < 15; ++i) {
    x.push_back(std::pow(10.0, 3.0 * i / 14.0));
    y.push_back(3.0 * std::pow(x.back(), -0.7));
  }
  const auto exact = ringfrag::fit_power(x, y);
  EXPECT_NEAR(exact.exponent, -0.7, 1e-12);  // rounding only
  EXPECT_NEAR(exact.prefactor, 3.0, 1e-11);
  EXPECT_NEAR(exact.exponent_error, 0.0, 1e-12);

  // 2 % multiplicative noise: a within 3σ, with and without the errors.
  std::mt19937_64 rng(31);
  std::vector<double> noisy(y.size()), errors(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    noisy[i] = y[i] * (1.0 + 0.02 * normal01(rng));
    errors[i] = 0.02 * y[i];
  }
  const auto unweighted = ringfrag::fit_power(x, noisy);
  const auto weighted = ringfrag::fit_power(x, noisy, &errors);
  std::cout << "[ power    ] a = " << unweighted.exponent << " ± " << unweighted.exponent_error
            << " (scaled), " << weighted.exponent << " ± " << weighted.exponent_error
            << " (errors given), A = " << weighted.prefactor << " ± " << weighted.prefactor_error
            << "\n";
  EXPECT_NEAR(unweighted.exponent, -0.7, 3.0 * unweighted.exponent_error);
  EXPECT_NEAR(weighted.exponent, -0.7, 3.0 * weighted.exponent_error);
  EXPECT_NEAR(weighted.prefactor, 3.0, 3.0 * weighted.prefactor_error);
  EXPECT_EQ(weighted.dof, 13u);

  // The reported error with true errors matches the scatter over 400 draws within 15 % (the
  // scatter of 400 is itself uncertain by 3.5 %; the relative errors are a first-order
  // approximation of the error of ln y, good to ~0.02²).
  std::vector<double> exponents;
  for (int draw = 0; draw < 400; ++draw) {
    for (std::size_t i = 0; i < y.size(); ++i) noisy[i] = y[i] * (1.0 + 0.02 * normal01(rng));
    exponents.push_back(ringfrag::fit_power(x, noisy, &errors).exponent);
  }
  EXPECT_NEAR(sd_of(exponents) / weighted.exponent_error, 1.0, 0.15);
  EXPECT_NEAR(mean_of(exponents), -0.7, 3.0 * sd_of(exponents) / std::sqrt(400.0));

  EXPECT_THROW(ringfrag::fit_power({1.0}, {1.0}), std::invalid_argument);
  EXPECT_THROW(ringfrag::fit_power({1.0, 1.0}, {1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(ringfrag::fit_power({1.0, 2.0}, {1.0, -2.0}), std::invalid_argument);
  EXPECT_TRUE(std::isnan(ringfrag::fit_power({1.0, 2.0}, {1.0, 2.0}).exponent_error));
}

// --- Collapse ---------------------------------------------------------------------------------

/// S = f(ε̇ ΔR^ν) with f(z) = 1/(1 + (z/z0)²), z0 = 3, for four thicknesses; each curve has 14
/// rates spanning z from z0/20 to 20 z0, shifted by a different fraction of a sample spacing so
/// that the curves' points do not coincide after the collapse.
std::vector<CollapseCurve> synthetic_collapse(double nu, double noise, std::mt19937_64* rng) {
  const double z0 = 3.0;
  const std::vector<double> thicknesses = {0.05, 0.1, 0.2, 0.4};
  std::vector<CollapseCurve> curves;
  for (std::size_t k = 0; k < thicknesses.size(); ++k) {
    CollapseCurve c;
    c.thickness = thicknesses[k];
    for (int i = 0; i < 14; ++i) {
      const double log10_z =
          std::log10(z0) - 1.3 + 2.6 * (i + 0.25 * static_cast<double>(k)) / 13.0;
      const double z = std::pow(10.0, log10_z);
      c.rates.push_back(z * std::pow(c.thickness, -nu));
      double s = 1.0 / (1.0 + (z / z0) * (z / z0));
      if (rng) s += noise * normal01(*rng);
      c.values.push_back(s);
      if (rng) c.errors.push_back(noise);
    }
    curves.push_back(c);
  }
  return curves;
}

TEST(Collapse, RecoversNu) {
  // Noise-free: only the piecewise-linear interpolation biases ν; 0.01 is ample for 14 points
  // over 2.6 decades.
  const auto clean = ringfrag::fit_collapse_exponent(synthetic_collapse(0.6, 0.0, nullptr));
  ASSERT_TRUE(clean.valid);
  EXPECT_FALSE(clean.bootstrap);
  EXPECT_NEAR(clean.nu, 0.6, 0.01);
  EXPECT_FALSE(clean.at_range_edge);
  EXPECT_GT(ringfrag::collapse_quality(synthetic_collapse(0.6, 0.0, nullptr), 0.9),
            10.0 * clean.quality);  // a wrong ν collapses visibly worse

  // 1 % noise with errors: within 3 bootstrap σ and within 0.05.
  std::mt19937_64 rng(41);
  const auto noisy_curves = synthetic_collapse(0.6, 0.01, &rng);
  const auto start = std::chrono::steady_clock::now();
  const auto noisy = ringfrag::fit_collapse_exponent(noisy_curves);
  const double ms = milliseconds_since(start);
  std::cout << "[ collapse ] clean nu = " << clean.nu << " [" << clean.nu_low << ", "
            << clean.nu_high << "]; noisy nu = " << noisy.nu << " ± " << noisy.nu_error
            << " (bootstrap), doubling [" << noisy.nu_low << ", " << noisy.nu_high << "], " << ms
            << " ms\n";
  ASSERT_TRUE(noisy.valid);
  EXPECT_TRUE(noisy.bootstrap);
  EXPECT_NEAR(noisy.nu, 0.6, 3.0 * noisy.nu_error);
  EXPECT_NEAR(noisy.nu, 0.6, 0.05);
  EXPECT_GT(noisy.nu_error, 0.0);
  EXPECT_LT(noisy.nu_low, noisy.nu);
  EXPECT_GT(noisy.nu_high, noisy.nu);

  // The same data without errors: the doubling interval contains the true ν.
  std::vector<CollapseCurve> no_errors = noisy_curves;
  for (auto& c : no_errors) c.errors.clear();
  const auto doubling = ringfrag::fit_collapse_exponent(no_errors);
  EXPECT_FALSE(doubling.bootstrap);
  EXPECT_LT(doubling.nu_low, 0.6);
  EXPECT_GT(doubling.nu_high, 0.6);

  // The bootstrap error is the scatter of ν over independent data sets: check over 30 draws
  // within 40 % (the scatter of 30 is uncertain by 13 %; the bootstrap adds its own 5 %).
  std::vector<double> nus, errors;
  ringfrag::CollapseOptions fast;
  fast.bootstrap_samples = 50;
  for (int draw = 0; draw < 30; ++draw) {
    const auto f = ringfrag::fit_collapse_exponent(synthetic_collapse(0.6, 0.01, &rng), fast);
    nus.push_back(f.nu);
    errors.push_back(f.nu_error);
  }
  std::cout << "[ collapse ] 30 draws: nu bias " << mean_of(nus) - 0.6 << ", scatter " << sd_of(nus)
            << ", mean bootstrap error " << mean_of(errors) << "\n";
  EXPECT_NEAR(mean_of(errors) / sd_of(nus), 1.0, 0.4);

  std::vector<CollapseCurve> mixed = noisy_curves;
  mixed[0].errors.clear();
  EXPECT_THROW(ringfrag::fit_collapse_exponent(mixed), std::invalid_argument);
  EXPECT_THROW(ringfrag::fit_collapse_exponent({noisy_curves[0]}), std::invalid_argument);
}

TEST(Collapse, DirectFitOfShatteringRate) {
  // ε̇_s per thickness from S = 1/2, then ε̇_s ∝ ΔR^−ν: the exponent is −ν. Exact curves: the
  // crossing is interpolated in ln ε̇ near the logistic's inflection point, where the linear
  // interpolation error is third order; 0.01 covers it.
  std::vector<double> thickness, rate_s;
  for (const auto& c : synthetic_collapse(0.6, 0.0, nullptr)) {
    const auto r = ringfrag::first_crossing(c.rates, c.values, 0.5, false);
    ASSERT_TRUE(r.has_value());
    thickness.push_back(c.thickness);
    rate_s.push_back(*r);
  }
  const auto fit = ringfrag::fit_power(thickness, rate_s);
  std::cout << "[ collapse ] direct nu (exact curves) = " << -fit.exponent << "\n";
  EXPECT_NEAR(-fit.exponent, 0.6, 0.01);

  // Noisy curves (σ_S = 0.01): within 3σ and within 0.05. With four points the residual
  // scatter (2 degrees of freedom) is a poor error estimate, so the fit is given the true
  // error of ln ε̇_s: σ_S / |dS/d ln ε̇| = 0.01 / 0.5 at the crossing of f(z) = 1/(1 + z²).
  std::mt19937_64 rng(43);
  thickness.clear();
  rate_s.clear();
  std::vector<double> rate_s_error;
  for (const auto& c : synthetic_collapse(0.6, 0.01, &rng)) {
    thickness.push_back(c.thickness);
    rate_s.push_back(*ringfrag::first_crossing(c.rates, c.values, 0.5, false));
    rate_s_error.push_back(0.02 * rate_s.back());
  }
  const auto noisy = ringfrag::fit_power(thickness, rate_s, &rate_s_error);
  std::cout << "[ collapse ] direct nu = " << -noisy.exponent << " ± " << noisy.exponent_error
            << "\n";
  EXPECT_NEAR(-noisy.exponent, 0.6, 3.0 * noisy.exponent_error);
  EXPECT_NEAR(-noisy.exponent, 0.6, 0.05);
}

// --- Characteristic rates ---------------------------------------------------------------------

TEST(FirstCrossing, LogInterpolatedAndBracketed) {
  const std::vector<double> rates = {1.0, 2.0, 4.0, 8.0};
  // Rising through 0.5 between 2 and 4, (0.5 − 0.2)/(0.8 − 0.2) = 1/2 of the way in ln ε̇:
  // 2^1.5.
  auto r = ringfrag::first_crossing(rates, {0.0, 0.2, 0.8, 1.0}, 0.5, true);
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(*r, std::pow(2.0, 1.5), 1e-14 * *r);
  // A quarter of the way: (0.35 − 0.2)/0.6 = 1/4 → 2^1.25.
  r = ringfrag::first_crossing(rates, {0.0, 0.2, 0.8, 1.0}, 0.35, true);
  EXPECT_NEAR(*r, std::pow(2.0, 1.25), 1e-14 * *r);
  // Falling, hitting the level exactly at a sample: that sample's rate.
  r = ringfrag::first_crossing(rates, {1.0, 0.9, 0.5, 0.1}, 0.5, false);
  EXPECT_NEAR(*r, 4.0, 1e-14);
  // Not bracketed: already past the level at the lowest rate, or never reaching it.
  EXPECT_FALSE(ringfrag::first_crossing(rates, {0.6, 0.7, 0.8, 0.9}, 0.5, true).has_value());
  EXPECT_FALSE(ringfrag::first_crossing(rates, {0.1, 0.2, 0.3, 0.4}, 0.5, true).has_value());
  EXPECT_FALSE(ringfrag::first_crossing(rates, {0.9, 0.8, 0.7, 0.6}, 0.5, false).has_value());
  // Validation.
  EXPECT_THROW(ringfrag::first_crossing({1.0, 3.0, 2.0}, {0, 0, 1}, 0.5, true),
               std::invalid_argument);
  EXPECT_THROW(ringfrag::first_crossing({1.0, 1.0}, {0, 1}, 0.5, true), std::invalid_argument);
  EXPECT_THROW(ringfrag::first_crossing({0.0, 1.0}, {0, 1}, 0.5, true), std::invalid_argument);
  EXPECT_THROW(ringfrag::first_crossing({1.0, 2.0}, {0.0}, 0.5, true), std::invalid_argument);
  EXPECT_THROW(ringfrag::first_crossing({1.0, 2.0}, {0.0, kNaN}, 0.5, true), std::invalid_argument);
}

TEST(FirstCrossing, BracketSaysWhereTheCrossingLies) {
  const std::vector<double> rates = {1.0, 2.0, 4.0, 8.0};
  const double inf = std::numeric_limits<double>::infinity();
  // Bracketed: the two samples around it.
  ringfrag::Crossing c = ringfrag::locate_crossing(rates, {0.0, 0.2, 0.8, 1.0}, 0.5, true);
  ASSERT_TRUE(c.rate.has_value());
  EXPECT_EQ(c.bracket.lower, 2.0);
  EXPECT_EQ(c.bracket.upper, 4.0);
  EXPECT_FALSE(c.bracket.below_grid() || c.bracket.above_grid());
  // Exactly at a sample: the interval ends there.
  c = ringfrag::locate_crossing(rates, {1.0, 0.9, 0.5, 0.1}, 0.5, false);
  EXPECT_EQ(c.bracket.lower, 2.0);
  EXPECT_EQ(c.bracket.upper, 4.0);
  // Already reached at the lowest rate: below the grid, (0, 1].
  c = ringfrag::locate_crossing(rates, {0.6, 0.7, 0.8, 0.9}, 0.5, true);
  EXPECT_FALSE(c.rate.has_value());
  EXPECT_EQ(c.bracket.lower, 0.0);
  EXPECT_EQ(c.bracket.upper, 1.0);
  EXPECT_TRUE(c.bracket.below_grid());
  // Never reached: above the grid, [8, ∞).
  c = ringfrag::locate_crossing(rates, {0.9, 0.8, 0.7, 0.6}, 0.5, false);
  EXPECT_FALSE(c.rate.has_value());
  EXPECT_EQ(c.bracket.lower, 8.0);
  EXPECT_EQ(c.bracket.upper, inf);
  EXPECT_TRUE(c.bracket.above_grid());
  // The same value as first_crossing, always.
  EXPECT_EQ(*ringfrag::locate_crossing(rates, {0.0, 0.2, 0.8, 1.0}, 0.35, true).rate,
            *ringfrag::first_crossing(rates, {0.0, 0.2, 0.8, 1.0}, 0.35, true));
}

TEST(CharacteristicRates, EachRule) {
  // Six rates 1, 10, …, 10⁵ with the four indicators crossing at known places.
  const std::vector<double> rates = {1.0, 10.0, 100.0, 1e3, 1e4, 1e5};
  const std::vector<double> broken = {0.0, 0.25, 0.75, 1.0, 1.0, 1.0};      // 1/2 → 10^1.5
  const std::vector<double> non_spanning = {0.0, 0.1, 0.2, 0.8, 1.0, 1.0};  // 1/2 → 10^2.5
  const std::vector<double> spanning = {1.0, 3.0, 6.0, 2.0, 0.0, 0.0};      // 1/2 → 10^3.75
  const std::vector<double> big_s = {1.0, 1.0, 1.0, 0.9, 0.8, 0.6};         // never below 1/2
  std::vector<EnsembleStatistics> points(rates.size());
  for (std::size_t i = 0; i < rates.size(); ++i) {
    points[i].fraction_broken.mean = broken[i];
    points[i].fraction_non_spanning.mean = non_spanning[i];
    points[i].spanning.mean = spanning[i];
    points[i].S.mean = big_s[i];
  }
  auto c = ringfrag::characteristic_rates(rates, points);
  ASSERT_TRUE(c.breakup && c.crossover_start && c.crossover_end);
  EXPECT_NEAR(*c.breakup, std::pow(10.0, 1.5), 1e-13 * *c.breakup);
  EXPECT_NEAR(*c.crossover_start, std::pow(10.0, 2.5), 1e-13 * *c.crossover_start);
  // N_s first rises (1 → 6) and then falls: (0.5 − 2)/(0 − 2) = 3/4 of the way from 10³ to 10⁴.
  EXPECT_NEAR(*c.crossover_end, std::pow(10.0, 3.75), 1e-13 * *c.crossover_end);
  EXPECT_FALSE(c.shattering.has_value());  // S never reaches 1/2: not bracketed

  points.back().S.mean = 0.4;  // (0.5 − 0.8)/(0.4 − 0.8) = 3/4 of the way from 10⁴ to 10⁵
  c = ringfrag::characteristic_rates(rates, points);
  ASSERT_TRUE(c.shattering.has_value());
  EXPECT_NEAR(*c.shattering, std::pow(10.0, 4.75), 1e-13 * *c.shattering);

  // The brackets of the four rates.
  EXPECT_EQ(c.breakup_bracket.lower, 10.0);
  EXPECT_EQ(c.breakup_bracket.upper, 100.0);
  EXPECT_EQ(c.crossover_end_bracket.lower, 1e3);
  EXPECT_EQ(c.shattering_bracket.upper, 1e5);

  points.pop_back();
  EXPECT_THROW(ringfrag::characteristic_rates(rates, points), std::invalid_argument);
}

// --- Two-sample tests ---------------------------------------------------------------------------

TEST(Kolmogorov, SurvivalFunctionAtTabulatedPoints) {
  // The critical values of the Kolmogorov distribution (e.g. Smirnov's table, or Numerical
  // Recipes §14.3): P(K > 1.2238) = 0.10, P(K > 1.3581) = 0.05, P(K > 1.6276) = 0.01; to the 4
  // digits the critical values are given with (a change of 1e−4 in λ moves Q by ≈ 3e−5).
  EXPECT_NEAR(ringfrag::kolmogorov_survival(1.2238), 0.10, 1e-4);
  EXPECT_NEAR(ringfrag::kolmogorov_survival(1.3581), 0.05, 1e-4);
  EXPECT_NEAR(ringfrag::kolmogorov_survival(1.6276), 0.01, 1e-4);
  // Both series forms meet at λ = 1.18 (the switch): Q is continuous there to round-off.
  EXPECT_NEAR(ringfrag::kolmogorov_survival(std::nextafter(1.18, 0.0)),
              ringfrag::kolmogorov_survival(1.18), 1e-14);
  // Q(0.5) = 0.963945 (the theta form far from where the alternating series is usable).
  EXPECT_NEAR(ringfrag::kolmogorov_survival(0.5), 0.9639452436648751, 1e-12);
  EXPECT_EQ(ringfrag::kolmogorov_survival(0.0), 1.0);
  EXPECT_LT(ringfrag::kolmogorov_survival(5.0), 1e-20);
  EXPECT_THROW(ringfrag::kolmogorov_survival(kNaN), std::invalid_argument);
}

TEST(KolmogorovSmirnov, IdenticalDisjointAndAWorkedExample) {
  // Identical samples (ties included): D = 0, p = 1.
  const std::vector<double> a = {3.0, 1.0, 2.0, 2.0, 5.0};
  auto t = ringfrag::kolmogorov_smirnov(a, a);
  ASSERT_TRUE(t.valid);
  EXPECT_EQ(t.distance, 0.0);
  EXPECT_EQ(t.p_value, 1.0);
  // Disjoint: D = 1; with n_a = n_b = 50, λ = (5 + 0.12 + 0.022)·1 and p ≈ 2 e^{−2λ²} ≈ 2e−23.
  std::vector<double> low(50), high(50);
  for (int i = 0; i < 50; ++i) low[i] = i, high[i] = 100 + i;
  t = ringfrag::kolmogorov_smirnov(low, high);
  EXPECT_EQ(t.distance, 1.0);
  EXPECT_LT(t.p_value, 1e-20);
  EXPECT_EQ(t.n_a, 50u);
  // By hand: a = {1, 2, 3, 4, 5}, b = {3.5, 4.5, 5.5, 6.5, 7.5}. F_a − F_b is 0.6 at x = 3
  // (3/5 − 0), 4 (4/5 − 1/5) and 5 (1 − 2/5), less elsewhere: D = 0.6. n_e = 2.5, λ =
  // (√2.5 + 0.12 + 0.11/√2.5)·0.6 = 1.0624 and Q(1.0624) = 0.2090 (the alternating series,
  // 2(e^{−2.2574} − e^{−9.0300} + e^{−20.3} …): two terms leave 3e−9).
  t = ringfrag::kolmogorov_smirnov({1, 2, 3, 4, 5}, {3.5, 4.5, 5.5, 6.5, 7.5});
  EXPECT_NEAR(t.distance, 0.6, 1e-15);
  const double lambda = (std::sqrt(2.5) + 0.12 + 0.11 / std::sqrt(2.5)) * 0.6;
  EXPECT_NEAR(t.p_value, 2.0 * (std::exp(-2 * lambda * lambda) - std::exp(-8 * lambda * lambda)),
              1e-8);
  EXPECT_NEAR(t.p_value, 0.2090, 1e-4);
  // Symmetric in the samples, and ties across samples move both distributions at once: {1, 2}
  // against {2, 3}: after x = 1 the difference is 1/2, after x = 2 it is 1 − 1/2 = 1/2.
  EXPECT_EQ(ringfrag::kolmogorov_smirnov({3.5, 4.5, 5.5, 6.5, 7.5}, {1, 2, 3, 4, 5}).distance,
            t.distance);
  EXPECT_EQ(ringfrag::kolmogorov_smirnov({1, 2}, {2, 3}).distance, 0.5);
  // An empty sample is no test; a NaN is an error.
  EXPECT_FALSE(ringfrag::kolmogorov_smirnov({}, {1.0}).valid);
  EXPECT_THROW(ringfrag::kolmogorov_smirnov({1.0, kNaN}, {1.0}), std::invalid_argument);
}

}  // namespace
