// SPDX-License-Identifier: GPL-3.0-or-later
// Two-sample tests of fragment data (docs/compare.md: whether two methods give the same
// fragment-mass distribution at a grid point): the two-sample Kolmogorov–Smirnov distance with its
// asymptotic p-value (`kolmogorov_smirnov`), and the Kolmogorov distribution it rests on
// (`kolmogorov_survival`). Pure computation, thread-safe.
//
// Error handling: a value that is not finite throws std::invalid_argument naming the argument;
// an empty sample is no error (the test comes back with valid == false and NaN numbers).
#pragma once

#include <cstddef>
#include <vector>

namespace ringfrag {

/// Q_KS(λ) = P(K > λ) of the Kolmogorov distribution, the limit of √n·D for a sample of n from
/// its own distribution: 2 Σ_{k≥1} (−1)^{k−1} exp(−2k²λ²) for λ ≥ 1.18, and
/// 1 − (√(2π)/λ) Σ_{k≥1} exp(−(2k−1)²π²/(8λ²)) below, where that alternating series converges
/// slowly (both to double precision; the two forms are the same function by Jacobi's theta
/// identity). 1 for λ ≤ 0. Throws std::invalid_argument when λ is NaN.
double kolmogorov_survival(double lambda);

/// The two-sample Kolmogorov–Smirnov test of samples a and b.
struct KolmogorovSmirnovTest {
  bool valid = false;     ///< both samples non-empty
  double distance = 0.0;  ///< D = sup_x |F_a(x) − F_b(x)| of the empirical distributions [1]
  /// P(D ≥ observed) under "same distribution", asymptotic: Q_KS(λ) with
  /// λ = (√n_e + 0.12 + 0.11/√n_e)·D, n_e = n_a n_b / (n_a + n_b) (Stephens' correction for
  /// finite n, as in Numerical Recipes §14.3); good to a few per cent from n_e ≈ 4 on. It
  /// assumes independent values: fragments of one run are not, so read it as a measure of
  /// distance, not as an exact probability.
  double p_value = 1.0;
  std::size_t n_a = 0, n_b = 0;
};

/// D and its p-value for the samples `a` and `b` (any order; ties are handled exactly: the
/// empirical distributions are compared after every distinct value). O((n_a + n_b) log). Throws
/// std::invalid_argument when a value is not finite.
KolmogorovSmirnovTest kolmogorov_smirnov(std::vector<double> a, std::vector<double> b);

}  // namespace ringfrag
