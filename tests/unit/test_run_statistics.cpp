// SPDX-License-Identifier: GPL-3.0-or-later
// A statistic of the runs added in one place, as docs/architecture.md ("How to add … a statistic
// of the runs") says: the toy statistic below — the fraction of a run's links that broke — is
// defined and registered in this file alone, a two-point campaign is run and analysed by the
// unchanged analysis, and tables/points.csv holds its mean and standard error at every point,
// equal to the same numbers computed here from the store's records.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "ringfrag/app/program_parameters.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/common/statistics/ensemble_statistics.hpp"
#include "ringfrag/compare/analysis.hpp"
#include "ringfrag/compare/campaign_store.hpp"
#include "ringfrag/compare/run_statistics.hpp"
#include "ringfrag/compare/sweep.hpp"
#include "ringfrag/dem/dem_method.hpp"
#include "support/ringfrag_cli.hpp"

using namespace ringfrag;

namespace {

/// The toy statistic: broken links / links of one run.
compare::RunStatistic broken_link_fraction() {
  return {"toy_broken_link_fraction", "1", "fraction of the run's links that broke",
          [](const compare::RunRecord& r) -> std::optional<double> {
            if (r.summary.n_links == 0) return std::nullopt;
            return static_cast<double>(r.summary.n_links_broken) /
                   static_cast<double>(r.summary.n_links);
          }};
}

/// tables/points.csv as rows of named cells.
std::vector<std::map<std::string, std::string>> read_points(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::stringstream s(line); std::getline(s, line, ',');) header.push_back(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::map<std::string, std::string> row;
    std::stringstream s(line);
    for (const std::string& name : header) std::getline(s, row[name], ',');
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST(RunStatistics, ARegisteredStatisticIsAColumnOfThePointsTable) {
  compare::register_run_statistic(broken_link_fraction());
  MethodRegistry methods;
  methods.add(dem::dem_method());
  const ParameterRegistry parameters = app::program_parameters(methods);
  const Config config =
      load_config(parameters, std::nullopt,
                  {"ring.R=10", "sweep.thicknesses=[0.3]", "sweep.strain_rates=[0.05,2]",
                   "sweep.realizations=2", "sweep.workers=1", "run.t_max=3", "run.t_min=0"});
  const std::string dir = ringfrag::testing::scratch_dir("run_statistics", "toy");
  std::filesystem::remove_all(dir);
  compare::run_sweep(config, dir, methods, compare::SweepOptions{});
  compare::analyze_campaign(dir, parameters);
  EXPECT_TRUE(compare::unregister_run_statistic("toy_broken_link_fraction"));

  // The same mean and standard error from the store's records, point by point.
  const compare::CampaignRuns runs = compare::read_store(dir + "/store.h5");
  const auto rows = read_points(dir + "/tables/points.csv");
  ASSERT_EQ(rows.size(), 2u);
  for (std::size_t q = 0; q < rows.size(); ++q) {
    std::vector<double> values;
    for (std::size_t z = 0; z < 2; ++z) {
      const compare::RunRecord& r = runs.finished.at(q * 2 + z);
      values.push_back(static_cast<double>(r.summary.n_links_broken) /
                       static_cast<double>(r.summary.n_links));
    }
    const MeanError expected = mean_and_error(values);
    ASSERT_TRUE(rows[q].count("toy_broken_link_fraction")) << "no column for the statistic";
    // The table prints 10 significant digits: the numbers agree to that.
    EXPECT_NEAR(std::stod(rows[q].at("toy_broken_link_fraction")), expected.mean,
                1e-9 * expected.mean)
        << "point " << q;
    EXPECT_NEAR(std::stod(rows[q].at("toy_broken_link_fraction_se")), expected.standard_error,
                1e-9 * expected.mean);
  }
  // The slower ring breaks less: the statistic tells the points apart.
  EXPECT_LT(std::stod(rows[0].at("toy_broken_link_fraction")),
            std::stod(rows[1].at("toy_broken_link_fraction")));

  // A statistic named like a built-in column is refused when the table is written.
  compare::RunStatistic clash = broken_link_fraction();
  clash.column = "n_total";
  compare::register_run_statistic(clash);
  EXPECT_THROW(compare::analyze_campaign(dir, parameters), std::logic_error);
  EXPECT_TRUE(compare::unregister_run_statistic("n_total"));
  std::filesystem::remove_all(dir);
}

TEST(RunStatistics, AColumnThatIsTakenIsRefused) {
  compare::register_run_statistic(broken_link_fraction());
  EXPECT_THROW(compare::register_run_statistic(broken_link_fraction()), std::logic_error);
  EXPECT_THROW(
      compare::register_run_statistic({"bad name", "1", "", broken_link_fraction().of_run}),
      std::logic_error);
  EXPECT_TRUE(compare::unregister_run_statistic("toy_broken_link_fraction"));
  EXPECT_FALSE(compare::unregister_run_statistic("toy_broken_link_fraction"));
}
