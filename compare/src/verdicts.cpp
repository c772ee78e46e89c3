// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/compare/verdicts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ringfrag::compare {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

const char* verdict_name(Verdict verdict) {
  switch (verdict) {
    case Verdict::agree:
      return "agree";
    case Verdict::disagree:
      return "disagree";
    case Verdict::not_bracketed:
      return "not bracketed";
    case Verdict::not_available:
      return "not available";
  }
  return "?";
}

Verdict compare_rates(const RateEstimate& a, const RateEstimate& b, double factor, double& ratio) {
  ratio = kNaN;
  if (a.value && b.value) {
    ratio = *b.value / *a.value;
    return std::max(ratio, 1.0 / ratio) <= factor ? Verdict::agree : Verdict::disagree;
  }
  // Each rate lies in [low, high] (its value, its bracket, or a side of the grid); b/a then lies
  // in [low_b / high_a, high_b / low_a]. A disagreement is certain when that whole range lies
  // outside [1/f, f].
  const double inf = std::numeric_limits<double>::infinity();
  const double low_a = a.value ? *a.value : a.bracket.lower,
               high_a = a.value ? *a.value : a.bracket.upper;
  const double low_b = b.value ? *b.value : b.bracket.lower,
               high_b = b.value ? *b.value : b.bracket.upper;
  const double smallest = high_a == inf ? 0.0 : low_b / high_a;
  const double largest = low_a == 0.0 ? inf : high_b / low_a;
  if (smallest > factor || largest < 1.0 / factor) return Verdict::disagree;
  return Verdict::not_bracketed;
}

Verdict compare_values(const ValueError& a, const ValueError& b, double tolerance,
                       double& allowed) {
  allowed = kNaN;
  if (!std::isfinite(a.value) || !std::isfinite(b.value)) return Verdict::not_available;
  const double ea = std::isfinite(a.error) ? a.error : 0.0,
               eb = std::isfinite(b.error) ? b.error : 0.0;
  allowed = tolerance + 2.0 * std::sqrt(ea * ea + eb * eb);
  return std::abs(b.value - a.value) <= allowed ? Verdict::agree : Verdict::disagree;
}

}  // namespace ringfrag::compare
