// SPDX-License-Identifier: GPL-3.0-or-later
// The verdicts of a comparison (docs/compare.md): two characteristic rates agree within a
// factor, two fitted numbers within a tolerance plus their combined errors.
#pragma once

#include <limits>
#include <optional>

#include "ringfrag/common/statistics/characteristic_rates.hpp"

namespace ringfrag::compare {

enum class Verdict {
  agree,
  disagree,
  not_bracketed,  ///< a characteristic rate outside the grid that could still agree
  not_available,  ///< a fit or a grid point without data in either arm
};
/// "agree", "disagree", "not bracketed", "not available".
const char* verdict_name(Verdict verdict);

/// A characteristic rate of one arm: its value when bracketed, where it lies, and its bootstrap
/// standard error over the realisations (NaN: unknown; ThicknessFits::characteristic_uncertainty).
struct RateEstimate {
  std::optional<double> value;
  RateBracket bracket;
  double error = std::numeric_limits<double>::quiet_NaN();
};

/// The verdict on two characteristic rates with factor f ≥ 1. Both bracketed: agree when
/// max(b/a, a/b) ≤ f. Otherwise each is known only to lie in its interval (its bracket, or the
/// side of the grid): disagree when every ratio the two intervals allow lies outside [1/f, f],
/// else not bracketed. `ratio` gets b/a (NaN unless both are bracketed).
Verdict compare_rates(const RateEstimate& a, const RateEstimate& b, double factor, double& ratio);

/// A fitted number with its standard error (NaN value: not fitted; NaN error: unknown, taken
/// as 0).
struct ValueError {
  double value = 0.0, error = 0.0;
};

/// The verdict on two fitted numbers: not available when either value is NaN; else agree when
/// |b − a| ≤ tolerance + 2 √(σ_a² + σ_b²) (`allowed` gets the right-hand side).
Verdict compare_values(const ValueError& a, const ValueError& b, double tolerance, double& allowed);

}  // namespace ringfrag::compare
