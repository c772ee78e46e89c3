// SPDX-License-Identifier: GPL-3.0-or-later
// The window of the τ fit chosen by the data (docs/campaigns.md), after Clauset, Shalizi and Newman
// (SIAM Review 51, 661 (2009), "CSN"): the lower end xmin by the Kolmogorov–Smirnov criterion,
// the upper end by the exponential cutoff fitted above xmin (fit_power_law_cutoff), the
// goodness of fit of the power law (KS distance, p-value by CSN's semi-parametric bootstrap),
// and likelihood-ratio tests of the pure power law against the truncated one (nested) and of
// either against a log-normal (non-nested, Vuong), so that "power law" is a tested statement.
//
// Pure computation: no I/O, no global state, deterministic (fixed seed, portable random
// numbers); every function may be called from several threads at once. Arguments a caller can
// get wrong throw std::invalid_argument naming the argument; data too few to fit come back with
// `valid == false` and NaN estimates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "ringfrag/common/statistics/fits.hpp"

namespace ringfrag {

/// What the values are: real numbers (the continuous power law p(x) = (τ−1)/xmin (x/xmin)^−τ,
/// x ≥ xmin), or integers ≥ 1 (the discrete one, P(k) = k^−τ / ζ(τ, xmin), k ≥ xmin, with
/// ζ the Hurwitz zeta function).
enum class PowerLawSupport { continuous, discrete };

/// The outcome of the model comparison of a fitted window.
enum class PowerLawVerdict {
  power_law,  ///< no cutoff needed, the bootstrap does not reject it, no better log-normal
  truncated_power_law,  ///< the cutoff is needed and the log-normal is not better
  log_normal,           ///< the log-normal is significantly better than the preferred power law
  undecided             ///< none of these (say the pure power law is rejected by its p-value)
};

/// "power law", "truncated power law", "log-normal", "undecided".
const char* power_law_verdict_name(PowerLawVerdict verdict);

struct PowerLawWindowOptions {
  PowerLawSupport support = PowerLawSupport::continuous;
  /// The smallest candidate xmin: candidates are the distinct values ≥ xmin_floor [unit of x].
  double xmin_floor = 0.0;
  /// The fewest values ≥ xmin a candidate must leave (CSN: below ~50 the KS distance of the
  /// right xmin is hardly smaller than that of a wrong one).
  std::size_t min_tail = 50;
  /// At most this many candidates: when there are more distinct values, every k-th of them in
  /// ascending order (k the smallest step that keeps within the cap), from the smallest on.
  /// 1 fixes the window at the smallest value ≥ xmin_floor.
  std::size_t max_candidates = 50;
  /// Synthetic data sets of the bootstrap p-value; 0 skips it (p-value NaN).
  std::size_t bootstrap = 50;
  std::uint64_t seed = 1;  ///< of the bootstrap
};

/// The pure power law fitted above one xmin.
struct PowerLawTail {
  bool valid = false;
  double xmin = 0.0;
  std::size_t n_tail = 0;             ///< values ≥ xmin
  double tau = 0.0, tau_error = 0.0;  ///< ML estimate, error from the Fisher information
  double ks_distance = 0.0;           ///< D of the fitted model against these values
};

/// A likelihood-ratio test of model A against model B.
struct LikelihoodRatioTest {
  /// Nested: 2(ℓ_A − ℓ_B) ≥ 0. Non-nested (Vuong): the normalised ratio
  /// Σ d_i / (√n · sd(d)), d_i = ℓ_A(x_i) − ℓ_B(x_i); positive favours A.
  double statistic = 0.0;
  double p_value = 0.0;  ///< of the null "no difference" (Vuong: two-sided)
};

/// Maximum-likelihood log-normal truncated to x ≥ lower: ln x ~ N(μ, σ²) conditioned on
/// x ≥ lower.
struct LogNormalTailFit {
  bool valid = false;
  double mu = 0.0, sigma = 0.0;  ///< of ln x [ln(unit of x)]
  double log_likelihood = 0.0;
};

struct PowerLawWindowFit {
  bool valid = false;  ///< a candidate xmin left min_tail values with two distinct ones
  PowerLawSupport support = PowerLawSupport::continuous;
  PowerLawTail tail;           ///< the pure power law at the chosen xmin (smallest D)
  std::size_t candidates = 0;  ///< xmin candidates scanned
  /// The share of bootstrap data sets whose own window has a D at least as large as tail's.
  double ks_p_value = 0.0;
  std::size_t bootstrap = 0;  ///< data sets drawn

  /// The comparisons are made in the continuous approximation above `comparison_lower`: xmin
  /// for continuous data, xmin − ½ for integers (CSN, appendix B: the integer k stands for
  /// [k − ½, k + ½)).
  double comparison_lower = 0.0;
  /// The power law with exponential cutoff fitted above comparison_lower: its m0 is the upper
  /// end of the power-law range; its pure_power_law flag is the nested test below at 5 %.
  PowerLawCutoffFit cutoff;
  LikelihoodRatioTest truncated_vs_pure;       ///< nested, χ²₁ p-value
  LogNormalTailFit lognormal;                  ///< above comparison_lower
  LikelihoodRatioTest pure_vs_lognormal;       ///< Vuong
  LikelihoodRatioTest truncated_vs_lognormal;  ///< Vuong
  PowerLawVerdict verdict = PowerLawVerdict::undecided;

  /// The τ to quote: the pure power law's (tail.tau) while the cutoff is not needed, else the
  /// truncated fit's (cutoff.tau). NaN when not valid.
  double tau() const;
  double tau_error() const;
};

/// ζ(s, q) = Σ_{k≥0} (q + k)^−s for s > 1, q > 0: the sum of the first terms and the
/// Euler–Maclaurin remainder (relative accuracy ~1e−15).
double hurwitz_zeta(double s, double q);

/// The pure power law above one xmin: ML τ (continuous: 1 + n / Σ ln(x/xmin), the c → 0 limit
/// of fit_power_law_cutoff's likelihood; discrete: the root of the score of the ζ likelihood,
/// by Brent's method over τ ∈ (1, 6)) and the KS distance D = max_j |P_fit(X < x_j) − j/n| over
/// the n values x_0 ≤ x_1 ≤ … ≥ xmin (for integers once per distinct value, j the number of
/// values below it) — the statistic of CSN's reference code and of libplfit. Not valid with
/// fewer than 2 values ≥ xmin or all of them equal. Throws std::invalid_argument for values
/// that are not positive and finite (integers ≥ 1 for the discrete support) or an xmin that is
/// not positive (an integer for the discrete support).
PowerLawTail fit_power_law_tail(const std::vector<double>& x, double xmin, PowerLawSupport support);

/// The xmin of smallest D among the candidates of `options` (no bootstrap, no comparison).
/// Not valid when no candidate leaves min_tail values with two distinct ones. `candidates`
/// (optional) receives the number of candidates scanned.
PowerLawTail select_power_law_xmin(const std::vector<double>& x,
                                   const PowerLawWindowOptions& options,
                                   std::size_t* candidates = nullptr);

/// The log-normal truncated to x ≥ lower, by maximum likelihood (the truncated normal of ln x
/// is an exponential family, so the profile over σ is unimodal: Brent's method in ln σ over the
/// best μ for each σ, also by Brent). Not valid with fewer than 3 values ≥ lower or all equal.
LogNormalTailFit fit_lognormal_tail(const std::vector<double>& x, double lower);

/// Window, goodness of fit and model comparison of the values `x` (positive and finite;
/// integers ≥ 1 for the discrete support).
///
/// Bootstrap (CSN §4.1): each synthetic data set has as many values as x; each value is, with
/// probability n_tail/n, drawn from the fitted power law above xmin, otherwise drawn uniformly
/// from the values of x below xmin; its window is chosen with the same options; the p-value is
/// the share of data sets with D ≥ the observed one. CSN take p < 0.1 as ruling the power law
/// out.
///
/// Verdict: the preferred power law is the truncated one when `cutoff.pure_power_law` is false
/// (the cutoff is needed), else the pure one. Then "log-normal" when the log-normal is better
/// than the preferred power law with Vuong's two-sided p < 0.1; else "truncated power law" for
/// the truncated one; else "power law" when the bootstrap p-value is ≥ 0.1 (or no bootstrap was
/// asked for), "undecided" when it is below.
PowerLawWindowFit fit_power_law_window(const std::vector<double>& x,
                                       const PowerLawWindowOptions& options = {});

}  // namespace ringfrag
