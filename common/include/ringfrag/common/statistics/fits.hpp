// SPDX-License-Identifier: GPL-3.0-or-later
// Fits of fragment data (docs/campaigns.md), each with an uncertainty: maximum-likelihood power law
// with exponential cutoff (`fit_power_law_cutoff`, τ and m0), Weibull (`fit_weibull`, μ and λ) with
// the collapse rescaling, power laws y = A x^a by least squares (`fit_power`, for α and
// ν_direct), and the exponent ν of the data collapse of S(ε̇, ΔR) (`fit_collapse_exponent`).
// Pure computation: no I/O, no global state; every function may be called from several threads
// at once.
//
// Error handling: arguments a caller can get wrong (sizes that do not match, masses that are
// not positive and finite, rates that are not ascending) throw std::invalid_argument with a
// one-line message naming the argument. Data that are valid but too few to fit (say two
// fragments above the cutoff) are not an error: the fit comes back with `valid == false` and
// NaN estimates, so that a sweep can tabulate every grid point.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ringfrag {

// --- Power law with exponential cutoff --------------------------------------------------------

/// Maximum-likelihood fit of p(m) = m^-τ exp(−m/m0) / Z(τ, m0) on m ≥ m_min.
struct PowerLawCutoffFit {
  bool valid = false;  ///< false when fewer than 3 masses are ≥ m_min or all of them are equal
  double tau = 0.0, tau_error = 0.0;  ///< τ and its standard error [1]
  double m0 = 0.0, m0_error = 0.0;    ///< m0 and its standard error [mass unit of the input];
                                      ///< m0_error is NaN when m0 sits on a bound
  double covariance_tau_m0 = 0.0;     ///< Cov(τ, m0) (NaN when m0 sits on a bound)
  double m_min = 0.0;                 ///< the lower cutoff used
  std::size_t n = 0;                  ///< masses ≥ m_min that entered the fit
  double log_likelihood = 0.0;        ///< ℓ at (tau, m0)

  /// m0 ran to its upper bound 10⁶ · (largest mass): the likelihood grows all the way to the
  /// pure power law.
  bool m0_at_upper_bound = false;
  bool m0_at_lower_bound = false;  ///< m0 ran to m_min (data concentrated at the cutoff)
  bool tau_at_bound = false;       ///< τ ran to a bound of (0, 4)

  /// The cutoff is not resolved by the data: m0 at its upper bound, or the likelihood ratio
  /// 2(ℓ − ℓ_pure) below 3.8415, the 95 % point of χ²₁ — the pure power law is not rejected.
  /// (The null sits on the boundary of the parameter space, where the textbook limit is a
  /// 50:50 mixture of χ²₀ and χ²₁ with its 95 % point at 2.71; but for τ ≤ 3 the variance of m
  /// is infinite, the score is not asymptotically normal, and the approach to the limit is
  /// slow above as well: on pure power laws with τ = 1.5, 2.2, 2.8, 3.5, n = 5000, 200 draws
  /// each, 2.71 flagged 92–94 % of the draws, 3.84 flags 96–97 %.) m0_at_upper_bound alone is
  /// no test: on those samples the maximum sat at a finite m0, mostly beyond the largest mass,
  /// in 50–99 % of the draws. When set, quote `tau_pure` rather than `tau` (and no m0).
  bool pure_power_law = false;
  double tau_pure = 0.0, tau_pure_error = 0.0;  ///< τ of the fit with m0 fixed at its upper bound
  double log_likelihood_pure = 0.0;             ///< ℓ of that fit
};

/// Maximum-likelihood fit of τ and m0 to the `masses` ≥ `m_min` (masses below are ignored), in
/// the continuous approximation (docs/campaigns.md applies it to the non-spanning masses in units
/// of the mean cell mass, m_min = 2).
///
/// Likelihood: ℓ(τ, m0) = −τ Σ ln m_i − Σ m_i / m0 − n ln Z(τ, m0), with
/// Z = ∫_{m_min}^∞ m^-τ e^{−m/m0} dm = m_min^{1−τ} ∫_0^∞ exp((1−τ)u − (m_min/m0) e^u) du
/// (u = ln(m/m_min)). The u-integrand is log-concave and smooth for every τ, on either side of
/// 1; it is integrated by adaptive Gauss–Kronrod (Boost.Math) from 0 to where it has fallen by
/// e^−46 below its maximum, to a relative accuracy of 1e−13.
///
/// Maximisation: the model is an exponential family in (−τ, −1/m0), so ℓ is concave there and
/// its profile over τ is unimodal. For fixed τ the best m0 solves the score equation
/// E[m] = mean(m_i), monotone in 1/m0, by TOMS 748 in ln m0 (its sign at the bounds decides
/// exactly whether m0 sits on a bound); the profile ℓ(τ, m0(τ)) is maximised by Brent's
/// method over τ ∈ [0.001, 3.999]. Bounds: m0 ∈ [m_min, 10⁶ · largest mass].
///
/// Uncertainties: the inverse of the observed Fisher information (the negative Hessian of ℓ at
/// the maximum). For this exponential family the Hessian in the natural parameters is
/// −n Cov_model[(ln m, m)], which is evaluated by quadrature — exact, where a finite-difference
/// Hessian would lose half the digits — and carried to (τ, m0) by the Jacobian (the gradient
/// term vanishes at the maximum). When m0 sits on a bound, τ_error is 1/√(−∂²ℓ/∂τ²) with m0
/// held fixed and m0_error is NaN.
///
/// Cost: a few hundred one-dimensional integrals of a few µs each, independent of n after one
/// pass over the data (0.5 ms per fit measured at n = 5000, Release build). Throws
/// std::invalid_argument when m_min is not positive and finite or a mass is not positive and
/// finite.
PowerLawCutoffFit fit_power_law_cutoff(const std::vector<double>& masses, double m_min);

/// ℓ(τ, m0) of the masses ≥ m_min, as maximised by fit_power_law_cutoff (for likelihood-ratio
/// tests and checks). Same argument checks.
double power_law_cutoff_log_likelihood(const std::vector<double>& masses, double m_min, double tau,
                                       double m0);

// --- Weibull ----------------------------------------------------------------------------------

/// Maximum-likelihood fit of p(x) = (μ/λ)(x/λ)^{μ−1} exp(−(x/λ)^μ).
struct WeibullFit {
  bool valid = false;                     ///< false for fewer than 2 values or all values equal
  double shape = 0.0, shape_error = 0.0;  ///< μ and its standard error [1]
  double scale = 0.0, scale_error = 0.0;  ///< λ and its standard error [unit of x]
  double covariance_shape_scale = 0.0;    ///< Cov(μ, λ)
  std::size_t n = 0;
  double log_likelihood = 0.0;
};

/// Weibull fit of the positive values `x` (docs/campaigns.md: the spanning masses).
///
/// μ solves the profile equation Σ x^μ ln x / Σ x^μ − 1/μ − mean(ln x) = 0 (increasing in μ,
/// so its root is unique), found by TOMS 748 after bracketing in μ ∈ [10⁻³, 10³]; then
/// λ = (Σ x^μ / n)^{1/μ}. The powers are taken relative to the largest x, so nothing
/// overflows. Uncertainties: the inverse of the observed Fisher information, from the analytic
/// Hessian of ℓ at the maximum. Throws std::invalid_argument when a value is not positive and
/// finite.
WeibullFit fit_weibull(const std::vector<double>& x);

/// (x − mean) / std for the collapse of distributions of different points, with the sample
/// standard deviation (n − 1): the result has mean 0 and sample standard deviation 1. Throws
/// std::invalid_argument for fewer than 2 values or values that are all equal.
std::vector<double> rescale_for_collapse(const std::vector<double>& x);

// --- Power laws by least squares --------------------------------------------------------------

/// y = A x^a fitted as ln y = ln A + a ln x.
struct PowerFit {
  double exponent = 0.0, exponent_error = 0.0;            ///< a (with its sign)
  double prefactor = 0.0, prefactor_error = 0.0;          ///< A; error = A · σ(ln A)
  double log_prefactor = 0.0, log_prefactor_error = 0.0;  ///< ln A
  double covariance = 0.0;                                ///< Cov(a, ln A)
  double chi2 = 0.0;  ///< Σ w (ln y − fit)² (w = 1 without errors)
  std::size_t n = 0;
  std::size_t dof = 0;  ///< n − 2
  bool errors_given = false;
};

/// Weighted least squares of ln y against ln x.
///
/// With `y_error`: weights 1/σ² with σ = y_error/y (the relative error is the error of ln y),
/// and the covariance is (XᵀWX)⁻¹, not rescaled — the errors are taken as true. Without:
/// unit weights and the covariance scaled by the reduced χ² (χ²/(n−2)); with n = 2 the errors
/// are then NaN. Used for α in ⟨m⟩ ∝ ε̇^−α (this returns −α: the caller negates) and for
/// ν_direct in ε̇_s ∝ ΔR^−ν (returns −ν). Throws std::invalid_argument when sizes differ, fewer
/// than 2 points are given, an x, y or y_error is not positive and finite, or all x are equal.
PowerFit fit_power(const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>* y_error = nullptr);

// --- Data collapse of S(ε̇, ΔR) ----------------------------------------------------------------

/// One thickness of the collapse: S (or any other quantity) against the rate.
struct CollapseCurve {
  double thickness = 0.0;      ///< ΔR (or ΔR/R), positive
  std::vector<double> rates;   ///< ε̇_k, positive, strictly ascending
  std::vector<double> values;  ///< S_k
  std::vector<double> errors;  ///< standard errors of S_k; empty = none (then for every curve)
};

struct CollapseOptions {
  double nu_min = 0.0, nu_max = 2.0;    ///< the range searched for ν
  std::size_t grid_points = 201;        ///< coarse scan of the range before Brent refines
  std::size_t bootstrap_samples = 200;  ///< replicates for the error when errors are given
  std::uint64_t seed = 1;               ///< of the bootstrap (results are reproducible)
};

struct CollapseFit {
  bool valid = false;     ///< false when no ν in the range makes two curves overlap
  double nu = 0.0;        ///< the ν of the best collapse
  double nu_error = 0.0;  ///< bootstrap standard deviation (errors given), else doubling half-width
  double quality = 0.0;   ///< Q(ν) at the optimum
  /// Where Q first reaches 2 Q(ν) on either side of ν (NaN when it does not within the range).
  double nu_low = 0.0, nu_high = 0.0;
  std::size_t overlap_terms = 0;  ///< terms of Q at the optimum
  bool bootstrap = false;         ///< nu_error is a bootstrap standard deviation
  bool at_range_edge = false;     ///< ν is at nu_min or nu_max: widen the range
};

/// Collapse quality Q(ν): with X = ln ε̇ + ν ln ΔR, the mean, over every ordered pair of
/// different curves (i, j) and every point of i whose X lies within the X range of j, of
/// (S_i − S_j(X))², where S_j(X) interpolates curve j linearly in X. Lower is better; +∞ when
/// no point overlaps another curve. Errors are not used here (standard errors of S are often
/// exactly 0 on the plateaus S = 1 and S = 0, which would make a weighted measure singular).
double collapse_quality(const std::vector<CollapseCurve>& curves, double nu);

/// The ν that minimises Q over [nu_min, nu_max]: a scan of `grid_points` values (Q need not be
/// unimodal over a wide range), then Brent's method between the neighbours of the best one.
///
/// Uncertainty: with errors, a parametric bootstrap — `bootstrap_samples` replicates with
/// S_k + σ_k·N(0, 1) (fixed seed, Box–Muller from a std::mt19937_64, so the same on every
/// machine), each fitted the same way; nu_error is their standard deviation (to first order
/// the spread of ν over independent data sets). Without errors: half the width of the interval
/// where Q ≤ 2 Q_min (the "doubling" rule; a heuristic — 0 for noise-free data). Throws
/// std::invalid_argument for fewer than 2 curves, a curve with fewer than 2 points, a
/// thickness or rate that is not positive and finite, rates not strictly ascending, sizes that
/// differ, or errors given for some curves only.
CollapseFit fit_collapse_exponent(const std::vector<CollapseCurve>& curves,
                                  const CollapseOptions& options = {});

}  // namespace ringfrag
