// SPDX-License-Identifier: GPL-3.0-or-later
// The characteristic strain rates of one thickness, by first crossings interpolated in ln ε̇.
// The rules are documented in characteristic_rates.hpp.
#include "ringfrag/common/characteristic_rates.hpp"

#include <cmath>
#include <limits>

#include "argument_checks.hpp"

namespace ringfrag {

using namespace statistics_detail;

// --- Characteristic strain rates ---------------------------------------------------------------

std::optional<double> first_crossing(const std::vector<double>& rates,
                                     const std::vector<double>& values, double level, bool rising) {
  return locate_crossing(rates, values, level, rising).rate;
}

Crossing locate_crossing(const std::vector<double>& rates, const std::vector<double>& values,
                         double level, bool rising) {
  constexpr const char* fn = "first_crossing";
  require_same_size(fn, "rates", rates.size(), "values", values.size());
  require_ascending_rates(fn, "rates", rates);
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i])) fail(index_message(fn, "values", i, "is not finite", values[i]));
  if (!std::isfinite(level)) fail("first_crossing: level is not finite");
  for (std::size_t j = 0; j < values.size(); ++j) {
    const bool reached = rising ? values[j] >= level : values[j] <= level;
    if (!reached) continue;
    if (j == 0) return {std::nullopt, {0.0, rates[0]}};  // already there: below the grid
    const double t = (level - values[j - 1]) / (values[j] - values[j - 1]);
    const double log_rate =
        std::log(rates[j - 1]) + t * (std::log(rates[j]) - std::log(rates[j - 1]));
    return {std::exp(log_rate), {rates[j - 1], rates[j]}};
  }
  if (rates.empty()) return {};
  return {std::nullopt, {rates.back(), std::numeric_limits<double>::infinity()}};
}

CharacteristicRates characteristic_rates(const std::vector<double>& rates,
                                         const std::vector<EnsembleStatistics>& points) {
  require_same_size("characteristic_rates", "rates", rates.size(), "points", points.size());
  std::vector<double> broken, non_spanning, spanning_count, big_s;
  for (const EnsembleStatistics& p : points) {
    broken.push_back(p.fraction_broken.mean);
    non_spanning.push_back(p.fraction_non_spanning.mean);
    spanning_count.push_back(p.spanning.mean);
    big_s.push_back(p.S.mean);
  }
  CharacteristicRates c;
  const auto locate = [&](std::optional<double>& rate, RateBracket& bracket,
                          const std::vector<double>& values, double level, bool rising) {
    const Crossing crossing = locate_crossing(rates, values, level, rising);
    rate = crossing.rate;
    bracket = crossing.bracket;
  };
  locate(c.breakup, c.breakup_bracket, broken, kBreakupLevel, true);
  locate(c.crossover_start, c.crossover_start_bracket, non_spanning, kCrossoverStartLevel, true);
  locate(c.crossover_end, c.crossover_end_bracket, spanning_count, kCrossoverEndLevel, false);
  locate(c.shattering, c.shattering_bracket, big_s, kShatteringLevel, false);
  return c;
}

}  // namespace ringfrag
