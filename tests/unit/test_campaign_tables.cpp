// SPDX-License-Identifier: GPL-3.0-or-later
// The tables of a campaign's analysis (tables/points.csv, tables/histograms.csv) from hand-made
// journal records whose numbers are worked out below: counts, number fractions and mean masses of
// every fragment type with their standard errors, and every mass histogram as data.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "ringfrag/app/program_parameters.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/compare/analysis.hpp"
#include "ringfrag/compare/campaign_store.hpp"
#include "ringfrag/compare/sweep.hpp"
#include "ringfrag/dem/dem_method.hpp"
#include "support/ringfrag_cli.hpp"

using namespace ringfrag;

namespace {

/// A CSV table as rows of (header → cell).
std::vector<std::map<std::string, std::string>> read_csv(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    return cells;
  };
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    EXPECT_EQ(cells.size(), header.size()) << path << ": " << line;
    std::map<std::string, std::string> row;
    for (std::size_t c = 0; c < header.size() && c < cells.size(); ++c) row[header[c]] = cells[c];
    rows.push_back(row);
  }
  return rows;
}

double number(const std::map<std::string, std::string>& row, const std::string& column) {
  const auto it = row.find(column);
  EXPECT_NE(it, row.end()) << column << " missing";
  if (it == row.end() || it->second.empty()) return std::nan("");
  return std::stod(it->second);
}

/// A finished run of the plan with the given fragments (masses in the solver's unit).
compare::RunRecord record(const compare::SweepPoint& point, std::vector<double> mass,
                          std::vector<std::int8_t> type, std::vector<std::uint8_t> powder,
                          double mean_cell_mass) {
  compare::RunRecord r;
  r.point = point;
  r.fragment_mass = std::move(mass);
  r.fragment_type = std::move(type);
  r.fragment_powder = std::move(powder);
  r.mean_cell_mass = mean_cell_mass;
  return r;
}

}  // namespace

// One thickness, rates 0.05 and 2, two realizations; only the rate 0.05 has run. Mean cell mass
// 2, so in mean cell masses (types 0 spanning, 1 inner, 2 outer, 3 bulk; * powder):
//   realization 0: spanning 5, 2; bulk 1*; outer 3
//   realization 1: spanning 10; inner 1*, 2; outer 1*
TEST(CampaignTables, CountsFractionsMeanMassesAndHistogramsOfEveryType) {
  const std::string dir = ringfrag::testing::scratch_dir("campaign_tables", "hand");
  std::filesystem::create_directories(dir);
  MethodRegistry methods;
  methods.add(dem::dem_method());
  const ParameterRegistry parameters = ringfrag::app::program_parameters(methods);
  write_text_file(dir + "/sweep.toml",
                  "[sweep]\nmethod = \"dem\"\nthicknesses = [0.3]\nstrain_rates = [0.05, 2.0]\n"
                  "realizations = 2\n");
  const compare::SweepPlan plan =
      compare::SweepPlan::from_config(load_config(parameters, dir + "/sweep.toml", {}));
  {
    compare::Journal journal(dir + "/journal.0.jsonl", {});
    compare::RunRecord r0 = record(plan.points[0], {10, 4, 2, 6}, {0, 0, 3, 2}, {0, 0, 1, 0}, 2.0);
    compare::RunRecord r1 = record(plan.points[1], {20, 2, 4, 2}, {0, 1, 1, 2}, {0, 1, 0, 1}, 2.0);
    // How the two runs ended (end time, reason, last break [R/v_e], late break fraction).
    r0.summary.t_end_normalized = 6.5, r0.summary.end_reason = "quiet";
    r0.summary.breaks = BreakTiming{2.5, 0.25};
    r1.summary.t_end_normalized = 20.0, r1.summary.end_reason = "t_max";
    r1.summary.breaks = BreakTiming{19.0, 0.75};
    journal.append(r0);
    journal.append(r1);
  }
  compare::analyze_campaign(dir, parameters);

  const auto points = read_csv(dir + "/tables/points.csv");
  ASSERT_EQ(points.size(), 2u);
  const auto& p = points[0];
  // Values of two realizations {a, b}: mean (a+b)/2, standard error |a−b|/2. Every expected
  // number is a short binary fraction or a ratio of small integers; the table keeps 10
  // significant digits, hence the tolerance.
  constexpr double tol = 1e-9;
  EXPECT_EQ(p.at("realizations"), "2");
  EXPECT_NEAR(number(p, "n_spanning"), 1.5, tol);  // {2, 1}
  EXPECT_NEAR(number(p, "n_spanning_se"), 0.5, tol);
  EXPECT_NEAR(number(p, "n_bulk"), 0.5, tol);  // {1, 0}
  EXPECT_NEAR(number(p, "n_bulk_se"), 0.5, tol);
  EXPECT_NEAR(number(p, "n_inner"), 1.0, tol);  // {0, 2}
  EXPECT_NEAR(number(p, "n_inner_se"), 1.0, tol);
  EXPECT_NEAR(number(p, "n_outer"), 1.0, tol);  // {1, 1}
  EXPECT_NEAR(number(p, "n_outer_se"), 0.0, tol);
  EXPECT_NEAR(number(p, "n_powder"), 1.5, tol);  // {1, 2}: powder grains keep their type
  EXPECT_NEAR(number(p, "n_powder_se"), 0.5, tol);
  EXPECT_NEAR(number(p, "number_fraction_spanning"), 0.375, tol);  // {2/4, 1/4}
  EXPECT_NEAR(number(p, "number_fraction_spanning_se"), 0.125, tol);
  EXPECT_NEAR(number(p, "number_fraction_bulk"), 0.125, tol);  // {1/4, 0}
  EXPECT_NEAR(number(p, "number_fraction_bulk_se"), 0.125, tol);
  EXPECT_NEAR(number(p, "number_fraction_inner"), 0.25, tol);  // {0, 2/4}
  EXPECT_NEAR(number(p, "number_fraction_inner_se"), 0.25, tol);
  EXPECT_NEAR(number(p, "number_fraction_outer"), 0.25, tol);  // {1/4, 1/4}
  EXPECT_NEAR(number(p, "number_fraction_outer_se"), 0.0, tol);
  EXPECT_NEAR(number(p, "number_fraction_powder"), 0.375, tol);  // {1/4, 2/4}
  EXPECT_NEAR(number(p, "number_fraction_powder_se"), 0.125, tol);
  EXPECT_NEAR(number(p, "mean_mass_spanning"), 6.75, tol);  // {(5 + 2)/2, 10}
  EXPECT_NEAR(number(p, "mean_mass_spanning_se"), 3.25, tol);
  EXPECT_NEAR(number(p, "mean_mass_bulk"), 1.0, tol);  // realization 0 alone
  EXPECT_NEAR(number(p, "mean_mass_bulk_se"), 0.0, tol);
  EXPECT_NEAR(number(p, "mean_mass_inner"), 1.5, tol);  // realization 1 alone: (1 + 2)/2
  EXPECT_NEAR(number(p, "mean_mass_outer"), 2.0, tol);  // {3, 1}
  EXPECT_NEAR(number(p, "mean_mass_outer_se"), 1.0, tol);
  EXPECT_NEAR(number(p, "mean_mass_powder"), 1.0, tol);  // {1, 1}
  EXPECT_NEAR(number(p, "mean_mass_powder_se"), 0.0, tol);
  // How the runs ended: {6.5, 20}, {quiet, t_max}, last break {2.5, 19}, late {1/4, 3/4}.
  EXPECT_NEAR(number(p, "end_time"), 13.25, tol);
  EXPECT_NEAR(number(p, "quiet_fraction"), 0.5, tol);
  EXPECT_NEAR(number(p, "last_break_time"), 10.75, tol);
  EXPECT_NEAR(number(p, "last_break_time_se"), 8.25, tol);
  EXPECT_NEAR(number(p, "late_break_fraction"), 0.5, tol);
  EXPECT_NEAR(number(p, "late_break_fraction_se"), 0.25, tol);
  // The columns of the first version of the table keep their names and meaning (mass fractions).
  EXPECT_NEAR(number(p, "fraction_spanning"), (14.0 / 22.0 + 20.0 / 28.0) / 2.0, tol);
  EXPECT_NEAR(number(p, "fraction_powder"), (2.0 / 22.0 + 4.0 / 28.0) / 2.0, tol);
  // The point that has not run: no realization, every statistic empty.
  EXPECT_EQ(points[1].at("realizations"), "0");
  EXPECT_EQ(points[1].at("n_bulk"), "");
  EXPECT_EQ(points[1].at("mean_mass_bulk_se"), "");

  // Histograms: 5 bins per decade on the edges 10^(k/5), of the rate 0.05 only (the other point
  // has no fragments). Spanning {5, 2, 10}: bins k = 1 … 5; non-spanning {1, 3, 1, 2, 1}: k = 0
  // … 2.
  const auto bins = read_csv(dir + "/tables/histograms.csv");
  std::map<std::string, double> count_sum;
  std::map<std::string, std::size_t> n_bins;
  for (const auto& b : bins) {
    EXPECT_NEAR(number(b, "strain_rate"), 0.05, tol);
    const std::string population = b.at("population");
    const double lower = number(b, "bin_lower"), upper = number(b, "bin_upper");
    const double count = number(b, "count");
    count_sum[population] += count;
    ++n_bins[population];
    // On the logarithmic grid: upper/lower = 10^(1/5), lower = 10^(k/5) for an integer k.
    EXPECT_NEAR(upper / lower, std::pow(10.0, 0.2), 1e-9);
    EXPECT_NEAR(std::log10(lower) * 5.0, std::round(std::log10(lower) * 5.0), 1e-9);
    // density = count / (n_runs · width), n_runs = 2.
    EXPECT_NEAR(number(b, "density"), count / (2.0 * (upper - lower)), 1e-9 * (1 + count));
  }
  EXPECT_EQ(count_sum["spanning"], 3.0);  // the spanning fragments of the two realizations
  EXPECT_EQ(count_sum["non_spanning"], 5.0);
  EXPECT_EQ(n_bins["spanning"], 5u);
  EXPECT_EQ(n_bins["non_spanning"], 3u);
  EXPECT_EQ(bins.size(), 8u);
  // The spread over realizations: the bin [10, 10^1.2) holds realization 1's 10 alone, so the
  // per-realization densities are {0, 1/w} (mean 1/(2w), standard error 1/(2w)).
  bool seen = false;
  for (const auto& b : bins)
    if (b.at("population") == "spanning" && std::abs(number(b, "bin_lower") - 10.0) < 1e-9) {
      const double w = std::pow(10.0, 1.2) - 10.0;
      EXPECT_NEAR(number(b, "density_se"), 1.0 / (2.0 * w), 1e-9);
      seen = true;
    }
  EXPECT_TRUE(seen);
  std::filesystem::remove_all(dir);
}

// The τ window in the tables: one grid point whose non-spanning masses are a power law τ = 1.6
// above 4 mean cell masses (70 % of 3000) and uniform on [2, 3) below (a gap before the power
// law, so that 3000 values are enough to place xmin). points.csv and
// summary.json carry the window (xmin, n_tail, KS distance and p-value, the likelihood-ratio
// tests, the verdict), the same numbers in both.
TEST(CampaignTables, TauWindowColumnsOfAPowerLawPoint) {
  const std::string dir = ringfrag::testing::scratch_dir("campaign_tables", "tau_window");
  std::filesystem::create_directories(dir);
  compare::CampaignStatistics s;
  s.plan.method = "dem";
  s.plan.thicknesses = {0.3};
  s.plan.rates = {1.0};
  s.plan.realizations = 1;
  s.analysis.tau_min_mass = 2;
  s.analysis.rate_bootstrap_samples = 0;
  s.points.assign(1, std::vector<compare::PointStatistics>(1));
  compare::PointStatistics& p = s.points[0][0];
  p.thickness = 0.3;
  p.rate = 1.0;
  p.complete = true;
  p.stats.realizations = 1;
  std::mt19937_64 rng(4);
  auto uniform = [&rng]() { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  for (int k = 0; k < 3000; ++k)
    p.stats.masses_non_spanning.push_back(uniform() < 0.7 ? 4.0 * std::pow(uniform(), -1.0 / 0.6)
                                                          : 2.0 + uniform());
  const compare::CampaignFits fits = compare::fit_campaign(s);
  const nlohmann::json summary = compare::write_campaign(dir, s, fits);
  const auto rows = read_csv(dir + "/tables/points.csv");
  ASSERT_EQ(rows.size(), 1u);
  const auto& row = rows[0];
  const nlohmann::json& fit = summary["per_thickness"][0]["points"][0]["tau_fit"];
  // The window starts at or above the true xmin (a candidate below 3 would take in the uniform
  // part, a share 0.3 of the values: D ≳ 0.1 against ~0.02 of the noise), at most the factor
  // of the window tests above it, and the tail keeps at least analysis.tau_min_tail masses.
  EXPECT_GE(number(row, "tau_xmin"), 4.0);
  EXPECT_LE(number(row, "tau_xmin"), 15.0 * 4.0);
  EXPECT_GE(number(row, "tau_n_tail"), 50.0);
  EXPECT_NEAR(number(row, "tau_xmin"), fit["xmin"].get<double>(),
              1e-9 * std::abs(fit["xmin"].get<double>()));  // 10 digits in the CSV
  EXPECT_EQ(number(row, "tau_n_tail"), fit["n_tail"].get<double>());
  // τ within 3 standard errors (p ≈ 0.003 by chance), the same number in both files.
  EXPECT_NEAR(number(row, "tau"), 1.6, 3.0 * number(row, "tau_se"));
  EXPECT_NEAR(number(row, "tau"), fit["value"].get<double>(),
              1e-9 * std::abs(fit["value"].get<double>()));  // 10 digits in the CSV
  EXPECT_GT(number(row, "tau_ks_distance"), 0.0);
  const double p_value = number(row, "tau_ks_p");
  EXPECT_TRUE(p_value >= 0.0 && p_value <= 1.0) << p_value;
  EXPECT_EQ(fit["bootstrap"], 50);
  EXPECT_GE(number(row, "tau_lr_cutoff"), 0.0);
  EXPECT_FALSE(std::isnan(number(row, "tau_vuong_pl_ln")));
  EXPECT_EQ(row.at("tau_verdict"), fit["verdict"].get<std::string>());
  const std::string verdict = row.at("tau_verdict");
  EXPECT_TRUE(verdict == "power law" || verdict == "truncated power law" ||
              verdict == "log-normal" || verdict == "undecided")
      << verdict;
  // A pure power law sample: the cutoff is not needed and the quoted τ is the pure one.
  EXPECT_EQ(row.at("pure_power_law"), "1");
  EXPECT_NEAR(number(row, "tau"), fit["tau_pure"]["value"].get<double>(),
              1e-9 * std::abs(fit["tau_pure"]["value"].get<double>()));  // 10 digits in the CSV
}

// The pooled τ of the planar regime and its error over resampled realizations: two rates where
// nothing spans (so both are pooled), 10 realizations each of 400 independent masses, a power
// law τ = 1.6 above 4 with uniform on [2, 3) below. The masses are independent, so the spread
// over resampled realizations estimates the same error as the Fisher information, plus the
// scatter of the window's choice: with 50 resamples the spread itself is known to ±10 %, and
// the choice of xmin can add as much again (the RMS z of the window tests), hence [0.7, 2.5].
TEST(CampaignTables, PlanarTauHasARealizationBootstrapError) {
  compare::CampaignStatistics s;
  s.plan.method = "dem";
  s.plan.thicknesses = {0.3};
  s.plan.rates = {1.0, 2.0};
  s.plan.realizations = 10;
  s.analysis.tau_min_mass = 2;
  s.analysis.rate_bootstrap_samples = 0;
  s.points.assign(1, std::vector<compare::PointStatistics>(2));
  std::mt19937_64 rng(8);
  auto uniform = [&rng]() { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  for (std::size_t q = 0; q < 2; ++q) {
    compare::PointStatistics& p = s.points[0][q];
    p.thickness = 0.3;
    p.rate = s.plan.rates[q];
    p.complete = true;
    p.stats.realizations = 10;
    p.stats.fraction_broken.mean = 1.0;
    p.stats.spanning.mean = 0.0;  // nothing spans: every rate is planar
    for (int r = 0; r < 10; ++r) {
      for (int k = 0; k < 400; ++k)
        p.stats.masses_non_spanning.push_back(
            uniform() < 0.7 ? 4.0 * std::pow(uniform(), -1.0 / 0.6) : 2.0 + uniform());
      p.non_spanning_per_realization.push_back(400);
    }
  }
  const compare::CampaignFits fits = compare::fit_campaign(s);
  const compare::ThicknessFits& f = fits.per_thickness[0];
  ASSERT_EQ(f.tau_planar_rates, 2u);
  EXPECT_EQ(f.tau_planar_realizations, 20u);
  ASSERT_TRUE(f.tau_planar.valid);
  EXPECT_NEAR(f.tau_planar.tau(), 1.6, 3.0 * f.tau_planar.tau_error());  // 3σ: p ≈ 0.003
  std::cout << "[ planar   ] tau " << f.tau_planar.tau() << " ± " << f.tau_planar.tau_error()
            << " (Fisher), ± " << f.tau_planar_realization_error << " (realizations)\n";
  EXPECT_GT(f.tau_planar_realization_error, 0.7 * f.tau_planar.tau_error());
  EXPECT_LT(f.tau_planar_realization_error, 2.5 * f.tau_planar.tau_error());
}
