// SPDX-License-Identifier: GPL-3.0-or-later
// Statistics of a campaign built from each finished run's record (its RunSummary and fragment
// list): a number per run, averaged over the finished realisations of a grid point. Each one is
// one RunStatistic, registered once; the collect step (analysis.hpp: collect_campaign) computes
// every registered one at every grid point, and tables/points.csv gets two columns for it, the
// mean COLUMN and its standard error COLUMN_se, after the built-in columns
// (docs/architecture.md, "How to add … a statistic of the runs").
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ringfrag/compare/campaign_store.hpp"

namespace ringfrag::compare {

struct RunStatistic {
  std::string column;  ///< the column of tables/points.csv: letters, digits and '_'
  std::string unit;    ///< of the number, e.g. "1" or "R/v_e" (docs/campaigns.md lists it)
  std::string description;
  /// The number of one finished run; nullopt where it is not defined for that run (the run is
  /// left out of the mean, as the break times of runs without breaks are).
  std::function<std::optional<double>(const RunRecord&)> of_run;
};

/// Adds a statistic to every later analysis of this process. Throws std::logic_error for a
/// column that a registered statistic takes, is not a valid name, or without `of_run`; writing
/// tables/points.csv throws it for a column that is a built-in one.
void register_run_statistic(RunStatistic statistic);

/// The registered statistics, in registration order (a copy: registration may go on).
std::vector<RunStatistic> run_statistics();

/// Removes a registered statistic (a test's, when it is done); false when there was none.
bool unregister_run_statistic(const std::string& column);

}  // namespace ringfrag::compare
