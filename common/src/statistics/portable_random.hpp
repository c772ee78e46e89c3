// SPDX-License-Identifier: GPL-3.0-or-later
// Private to common/: random deviates that are the same on every platform (the std::
// distributions are not specified to be), from a std::mt19937_64, for the bootstraps of
// fits.cpp and power_law_window.cpp.
#pragma once

#include <cmath>
#include <random>

namespace ringfrag::statistics_detail {

/// Uniform double in (0, 1) from the top 53 bits of one 64-bit draw.
inline double uniform_open(std::mt19937_64& rng) {
  return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
}

/// Standard normal deviate by Box–Muller (one of the pair).
inline double standard_normal(std::mt19937_64& rng) {
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  const double u1 = uniform_open(rng);
  const double u2 = uniform_open(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

}  // namespace ringfrag::statistics_detail
