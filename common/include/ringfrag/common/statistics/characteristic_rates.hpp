// SPDX-License-Identifier: GPL-3.0-or-later
// The characteristic strain rates of one thickness (docs/campaigns.md: ε̇_c, ε̇_sc, ε̇_f, ε̇_s), each
// the first crossing of a level by an ensemble mean, interpolated in ln ε̇ between sampled rates
// (`first_crossing`, `characteristic_rates`). Pure computation, thread-safe.
//
// Error handling: arguments a caller can get wrong (sizes that do not match, rates that are not
// positive, finite and ascending) throw std::invalid_argument with a one-line message naming
// the argument; a crossing that the sampled rates do not bracket is std::nullopt, not an error.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/statistics/ensemble_statistics.hpp"

namespace ringfrag {

// --- Characteristic strain rates ---------------------------------------------------------------

/// The rate at which `values` first reaches `level`, interpolated linearly in ln(rate).
///
/// Rising: the first sample j with values[j] ≥ level; falling: the first with values[j] ≤
/// level. The crossing is then placed where the straight line through (ln r[j−1], v[j−1]) and
/// (ln r[j], v[j]) takes the value `level`. std::nullopt when it is not bracketed: no sample
/// reaches the level, or the first sample already does (the crossing lies below the sampled
/// rates). Throws std::invalid_argument when the sizes differ or a rate is not positive and
/// finite, rates are not strictly ascending, or a value is not finite.
std::optional<double> first_crossing(const std::vector<double>& rates,
                                     const std::vector<double>& values, double level, bool rising);

/// The rates known to hold a crossing, [lower, upper]: the two sampled rates that bracket it;
/// (0, lowest rate] when the lowest sample already reaches the level (the crossing lies below
/// the grid); [highest rate, ∞) when no sample reaches it (above the grid). Without samples
/// (fewer than two rates), (0, ∞).
struct RateBracket {
  double lower = 0.0;
  double upper = std::numeric_limits<double>::infinity();
  bool below_grid() const { return lower == 0.0 && std::isfinite(upper); }
  bool above_grid() const { return lower > 0.0 && !std::isfinite(upper); }
};

/// A first crossing with its bracket: `rate` as first_crossing gives it (nullopt when not
/// bracketed), `bracket` where it lies in either case.
struct Crossing {
  std::optional<double> rate;
  RateBracket bracket;
};

/// first_crossing and where the crossing lies. Same rules and argument checks.
Crossing locate_crossing(const std::vector<double>& rates, const std::vector<double>& values,
                         double level, bool rising);

/// The four characteristic rates of one thickness (docs/campaigns.md); each nullopt when not
/// bracketed.
struct CharacteristicRates {
  /// ε̇_c, onset of breakup: fraction_broken.mean rises to 1/2.
  std::optional<double> breakup;
  /// ε̇_sc, start of the crossover: fraction_non_spanning.mean (1 − spanning mass fraction)
  /// rises to 1/2 — non-spanning pieces hold most of the mass.
  std::optional<double> crossover_start;
  /// ε̇_f, end of the crossover: the mean number of spanning fragments falls to 1/2 — the
  /// first rate at which most realizations have none left ("reaches zero" on a discrete count
  /// averaged over few realizations). N_s rises from 1 (the intact ring spans) before it falls,
  /// so this is the first crossing from above.
  std::optional<double> crossover_end;
  /// ε̇_s, shattering: S.mean falls to 1/2 — powder mass reaches non-powder mass.
  std::optional<double> shattering;

  /// Where each lies (RateBracket): the sampled rates around it, or the side of the grid when
  /// it is not bracketed.
  RateBracket breakup_bracket, crossover_start_bracket, crossover_end_bracket, shattering_bracket;
};

inline constexpr double kBreakupLevel = 0.5;         ///< of fraction_broken
inline constexpr double kCrossoverStartLevel = 0.5;  ///< of fraction_non_spanning
inline constexpr double kCrossoverEndLevel = 0.5;    ///< of the mean spanning count
inline constexpr double kShatteringLevel = 0.5;      ///< of S

/// Characteristic rates from the ensemble statistics `points[k]` at `rates[k]` (ascending) of
/// one thickness, by first_crossing with the levels above. Throws as first_crossing, or when
/// the sizes differ.
CharacteristicRates characteristic_rates(const std::vector<double>& rates,
                                         const std::vector<EnsembleStatistics>& points);

/// The statistical uncertainty of one characteristic rate: the spread of the rate over bootstrap
/// replicates of the realisations (bootstrap_characteristic_rates). The interval and the error
/// are NaN when fewer than two replicates bracket the rate.
struct RateUncertainty {
  std::size_t samples = 0;    ///< replicates drawn
  std::size_t bracketed = 0;  ///< of them, those in which the rate is bracketed
  /// The 16th and 84th percentiles of the bracketed replicates' rates: a 68 % interval.
  double low = std::numeric_limits<double>::quiet_NaN();
  double high = std::numeric_limits<double>::quiet_NaN();
  /// Standard deviation of the bracketed replicates' rates (the bootstrap standard error).
  double standard_error = std::numeric_limits<double>::quiet_NaN();
};

/// The uncertainties of the four rates of CharacteristicRates.
struct CharacteristicRateUncertainties {
  RateUncertainty breakup, crossover_start, crossover_end, shattering;
};

/// Bootstrap over realisations: `runs[k][z]` is the fragment summary of realisation z at
/// `rates[k]` (ascending), null when that run did not finish; every rate has the same number of
/// realisations. Each of `samples` replicates draws that many realisation indices with
/// replacement — the same draw at every rate, since realisation z is the same lattice at every
/// rate (common random numbers) — and computes characteristic_rates over the rates where a drawn
/// realisation finished (from 2 of them). Deterministic: the replicates depend on `seed` only.
/// Throws std::invalid_argument when the sizes differ or the realisation counts differ.
CharacteristicRateUncertainties bootstrap_characteristic_rates(
    const std::vector<double>& rates, const std::vector<std::vector<const FragmentSummary*>>& runs,
    std::size_t samples, std::uint64_t seed);

}  // namespace ringfrag
