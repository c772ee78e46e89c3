// SPDX-License-Identifier: GPL-3.0-or-later
// Resolved phase boundaries (sweep.refine): after the grid, a campaign bisects in ln ε̇ around
// each characteristic rate of each thickness (common/statistics/characteristic_rates.hpp) until the
// two sampled rates that bracket it are closer than the factor sweep.rate_resolution. Each round
// adds the geometric midpoint √(lower·upper) of every bracket still wider than that, at every
// realisation of the grid (the same seeds: the same lattices), after every run of the rounds
// before has ended. The added rates are a function of the finished runs alone, so the plan of a
// resumed campaign is rebuilt from its journals (extend_refinement), identically on every rank.
//
// A crossing that the sampled rates do not bracket (below or above the grid) is not refined: no
// midpoint can move it into the grid. A bracket whose midpoint ran without a finished run (every
// realisation failed) is left as it is. sweep.refine_max_rounds bounds the rounds, so the
// campaign ends. A bracket of ratio B needs ⌈log₂(ln B / ln resolution)⌉ rounds
// (bisection_rounds): its midpoint either reaches the level or not, so the first crossing stays
// in one half. (With noisy ensemble means a midpoint added for another rate, below the bracket,
// may reach the level first and open a new bracket: more rounds, within the cap.)
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "ringfrag/common/statistics/characteristic_rates.hpp"
#include "ringfrag/common/statistics/ensemble_statistics.hpp"
#include "ringfrag/compare/campaign_store.hpp"
#include "ringfrag/compare/sweep_plan.hpp"

namespace ringfrag::compare {

/// Where one characteristic rate's bracket stands with respect to the refinement.
enum class BracketState {
  resolved,         ///< bracketed, upper/lower ≤ the resolution
  needs_bisection,  ///< bracketed and wider: its midpoint is a rate to add
  midpoint_failed,  ///< wider, but its midpoint was run and no realisation finished there
  below_grid,       ///< not bracketed: the lowest sampled rate already reaches the level
  above_grid,       ///< not bracketed: no sampled rate reaches the level
  unknown,          ///< fewer than two sampled rates
};
/// "resolved", "needs_bisection", "midpoint_failed", "below_grid", "above_grid", "unknown".
const char* to_string(BracketState state);

/// The refinement's view of one bracket: its state and, when it needs bisection, the rate to add.
struct BracketRefinement {
  BracketState state = BracketState::unknown;
  double ratio = 0;     ///< upper / lower (∞ when not bracketed)
  double midpoint = 0;  ///< √(lower·upper) when state is needs_bisection
};

/// The state of the bracket of `rate` (characteristic_rates' rate and bracket) for a resolution
/// (a ratio > 1); `rates_run` are every rate run at that thickness, finished or not.
BracketRefinement refine_bracket(const std::optional<double>& rate, const RateBracket& bracket,
                                 double resolution, const std::vector<double>& rates_run);

/// The rates to add at one thickness: the midpoints of its four brackets that need bisection,
/// ascending, each once. Pure and deterministic.
std::vector<double> rates_to_add(const CharacteristicRates& rates, double resolution,
                                 const std::vector<double>& rates_run);

/// Rounds of bisection that take a bracket of ratio `bracket_ratio` (≥ 1) to `resolution` (> 1):
/// ⌈log₂(ln bracket_ratio / ln resolution)⌉, 0 when it is already there.
std::size_t bisection_rounds(double bracket_ratio, double resolution);

/// The ensemble statistics of thickness index t at its rates (grid and added) with a finished run,
/// ascending: what its characteristic rates are computed from (the analysis passes the same
/// summaries in the same order, so it finds the same brackets).
struct ThicknessResponse {
  std::vector<double> rates;
  std::vector<EnsembleStatistics> points;
};
ThicknessResponse thickness_response(const SweepPlan& plan, std::size_t t,
                                     const CampaignRuns& runs);

/// Adds the next refinement round to `plan` when sweep.refine is on, fewer than
/// sweep.refine_max_rounds are planned, every run of the plan is done (finished or failed) and
/// some bracket needs bisection; returns whether it did.
bool add_refinement_round(SweepPlan& plan, const CampaignRuns& runs);

/// `plan` extended by every round that `known` (runs found elsewhere, e.g. a store) and DIR's
/// journals determine, and the journals read with the extended plan. Every rank that calls this
/// on the same directory gets the same plan.
JournalContents extend_refinement(SweepPlan& plan, const std::string& dir,
                                  const CampaignRuns& known = {});

}  // namespace ringfrag::compare
