// SPDX-License-Identifier: GPL-3.0-or-later
// The characteristic strain rates of one thickness, by first crossings interpolated in ln ε̇.
// The rules are documented in characteristic_rates.hpp.
#include "ringfrag/common/statistics/characteristic_rates.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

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

namespace {

/// The p-quantile of sorted values, linearly interpolated between order statistics.
double quantile(const std::vector<double>& sorted, double p) {
  const double position = p * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(position);
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double t = position - static_cast<double>(below);
  return sorted[below] + t * (sorted[above] - sorted[below]);
}

RateUncertainty uncertainty(std::vector<double> values, std::size_t samples) {
  RateUncertainty u;
  u.samples = samples;
  u.bracketed = values.size();
  if (values.size() < 2) return u;
  std::sort(values.begin(), values.end());
  // 68 %: the central interval of ±1 σ of a normal distribution (Φ(−1) = 0.1587).
  u.low = quantile(values, 0.15865525393145707);
  u.high = quantile(values, 0.8413447460685429);
  // Replicates that all agree (realisations that agree at every sampled rate) have no spread:
  // exactly 0, not the rounding of their mean.
  if (values.front() == values.back()) {
    u.standard_error = 0.0;
    return u;
  }
  const MeanError m = mean_and_error(values);
  u.standard_error = m.standard_error * std::sqrt(static_cast<double>(m.n));
  return u;
}

}  // namespace

CharacteristicRateUncertainties bootstrap_characteristic_rates(
    const std::vector<double>& rates, const std::vector<std::vector<const FragmentSummary*>>& runs,
    std::size_t samples, std::uint64_t seed) {
  constexpr const char* fn = "bootstrap_characteristic_rates";
  require_same_size(fn, "rates", rates.size(), "runs", runs.size());
  require_ascending_rates(fn, "rates", rates);
  const std::size_t n_real = runs.empty() ? 0 : runs.front().size();
  for (const auto& at_rate : runs)
    require_same_size(fn, "runs[0]", n_real, "runs[k]", at_rate.size());
  std::vector<double> breakup, crossover_start, crossover_end, shattering;
  if (n_real > 0) {
    std::mt19937_64 rng(seed);
    std::vector<std::size_t> draw(n_real);
    std::vector<double> replicate_rates;
    std::vector<EnsembleStatistics> replicate_points;
    std::vector<FragmentSummary> drawn;
    for (std::size_t b = 0; b < samples; ++b) {
      // rng() % n rather than std::uniform_int_distribution, whose mapping is the standard
      // library's choice: the replicates are the same with every compiler (the bias of the
      // modulo, n / 2^64, is nothing for any number of realisations).
      for (std::size_t& z : draw) z = static_cast<std::size_t>(rng() % n_real);
      replicate_rates.clear();
      replicate_points.clear();
      for (std::size_t k = 0; k < rates.size(); ++k) {
        drawn.clear();
        for (const std::size_t z : draw)
          if (runs[k][z]) drawn.push_back(*runs[k][z]);
        if (drawn.empty()) continue;
        replicate_rates.push_back(rates[k]);
        replicate_points.push_back(ensemble_statistics(drawn));
      }
      if (replicate_rates.size() < 2) continue;
      const CharacteristicRates c = characteristic_rates(replicate_rates, replicate_points);
      if (c.breakup) breakup.push_back(*c.breakup);
      if (c.crossover_start) crossover_start.push_back(*c.crossover_start);
      if (c.crossover_end) crossover_end.push_back(*c.crossover_end);
      if (c.shattering) shattering.push_back(*c.shattering);
    }
  }
  return {
      uncertainty(std::move(breakup), samples), uncertainty(std::move(crossover_start), samples),
      uncertainty(std::move(crossover_end), samples), uncertainty(std::move(shattering), samples)};
}

}  // namespace ringfrag
