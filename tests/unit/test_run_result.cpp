// SPDX-License-Identifier: GPL-3.0-or-later
// The typed run summary at its JSON edge: to_json → run_summary_from_json gives back every field
// bit for bit (campaign journals and stores are read this way), the DEM's key names of stores
// written before format 2 are read, and the energy balance follows the series marked in_balance.
#include <gtest/gtest.h>

#include <cmath>

#include "ringfrag/common/run_result.hpp"

using namespace ringfrag;

namespace {

RunSummary example_summary() {
  RunSummary s;
  s.set_network("dem", 687, 1658, 428);
  s.strain_rate =
      1.234e-4 / 3.0;  // not representable in few digits: the round trip must keep every bit
  s.strain_rate_normalized = 0.004;
  s.load_profile = "uniform";
  s.wave_speed = 0.9253385409409646;
  s.wave_speed_source = WaveSpeedSource::cache;
  s.dt = 0.1 / 7.0;
  s.omega_max = 23.0 / 3.0;
  s.n_steps = 60983;
  s.t_end = 402.5 / 3.0;
  s.t_end_normalized = 12.43;
  s.end_reason = "quiet";
  s.energy.initial = 1.0 / 3.0;
  s.energy.kinetic = 0.3;
  s.energy.elastic = 0.01;
  s.energy.contact = 0.002;
  s.energy.dissipated = 0.02;
  s.energy.dissipated_breaking = 0.015;
  s.energy.dissipated_damping = 0.004;
  s.energy.balance_error = 7e-4;
  s.breaks = BreakTiming{11.45, 0.229};
  // Every count and fraction different, so that a field read into another one shows.
  s.fragments.total = 44;
  s.fragments.spanning = 32;
  s.fragments.bulk = 1;
  s.fragments.inner_surface = 2;
  s.fragments.outer_surface = 3;
  s.fragments.powder = 9;
  s.fragments.fraction_spanning = 0.9 / 1.1;
  s.fragments.fraction_bulk = 0.01;
  s.fragments.fraction_inner_surface = 0.02;
  s.fragments.fraction_outer_surface = 0.03;
  s.fragments.fraction_powder = 0.07 / 3.0;
  s.fragments.shattering_degree = s.fragments.fraction_powder;
  s.fragments.S = 1.0 - s.fragments.shattering_degree;
  s.details = {{"omega_max_beams", 7.5, false}, {"n_dofs", 13960, true}};
  s.performance.wall_time_s = 4.9;
  s.performance.threads = 2;
  s.performance.throughput = {{"polygon_steps_per_s", 5.1e6, false}};
  return s;
}

}  // namespace

TEST(RunSummaryJson, RoundTripKeepsEveryField) {
  const RunSummary s = example_summary();
  const RunSummary r = run_summary_from_json(nlohmann::json::parse(to_json(s).dump()));
  EXPECT_EQ(r.method, s.method);
  EXPECT_EQ(r.n_cells, s.n_cells);
  EXPECT_EQ(r.n_links, s.n_links);
  EXPECT_EQ(r.n_links_broken, s.n_links_broken);
  // Exact equality: nlohmann writes doubles with round-trip precision.
  EXPECT_EQ(r.strain_rate, s.strain_rate);
  EXPECT_EQ(r.dt, s.dt);
  EXPECT_EQ(r.omega_max, s.omega_max);
  EXPECT_EQ(r.t_end, s.t_end);
  EXPECT_EQ(r.n_steps, s.n_steps);
  EXPECT_EQ(r.end_reason, s.end_reason);
  EXPECT_EQ(r.wave_speed_source, WaveSpeedSource::cache);
  EXPECT_EQ(r.energy.initial, s.energy.initial);
  ASSERT_TRUE(r.energy.dissipated_breaking.has_value());
  EXPECT_EQ(*r.energy.dissipated_breaking, 0.015);
  EXPECT_FALSE(r.energy.cohesive.has_value());
  ASSERT_TRUE(r.energy.dissipated_damping.has_value());
  EXPECT_EQ(*r.energy.dissipated_damping, 0.004);
  ASSERT_TRUE(r.breaks.has_value());
  EXPECT_EQ(r.breaks->last_break_time, 11.45);
  EXPECT_EQ(r.breaks->late_break_fraction, 0.229);
  // The fragment counts and fractions (a reused picture of `compare` shows them; they were
  // read back as zeros before).
  EXPECT_EQ(r.fragments.total, 44u);
  EXPECT_EQ(r.fragments.spanning, 32u);
  EXPECT_EQ(r.fragments.bulk, 1u);
  EXPECT_EQ(r.fragments.inner_surface, 2u);
  EXPECT_EQ(r.fragments.outer_surface, 3u);
  EXPECT_EQ(r.fragments.powder, 9u);
  EXPECT_EQ(r.fragments.fraction_spanning, s.fragments.fraction_spanning);
  EXPECT_EQ(r.fragments.fraction_bulk, 0.01);
  EXPECT_EQ(r.fragments.fraction_inner_surface, 0.02);
  EXPECT_EQ(r.fragments.fraction_outer_surface, 0.03);
  EXPECT_EQ(r.fragments.fraction_powder, s.fragments.fraction_powder);
  EXPECT_EQ(r.fragments.shattering_degree, s.fragments.shattering_degree);
  EXPECT_EQ(r.fragments.S, s.fragments.S);
  ASSERT_EQ(r.details.size(), 2u);
  EXPECT_EQ(r.performance.threads, 2);
  ASSERT_EQ(r.performance.throughput.size(), 1u);
  EXPECT_EQ(r.performance.throughput[0].name, "polygon_steps_per_s");
  // The JSON of the round-tripped summary is the same document.
  EXPECT_EQ(to_json(r), to_json(s));
}

TEST(BreakTiming, LastBreakAndLateFractionFromTheBreakTimes) {
  // R/v_e = 20: breaks at 10, 30, 40 (not after 2 R/v_e = 40) and 70; two links intact.
  const BreakTiming t = break_timing({-1.0, 10.0, 70.0, 30.0, -1.0, 40.0}, 20.0);
  EXPECT_EQ(t.last_break_time, 3.5);
  EXPECT_EQ(t.late_break_fraction, 0.25);
  const BreakTiming none = break_timing({-1.0, -1.0}, 20.0);
  EXPECT_EQ(none.last_break_time, -1.0);
  EXPECT_EQ(none.late_break_fraction, 0.0);
}

TEST(RunSummaryJson, CampaignRecordsLeaveOutTheMachineDependentFigures) {
  const nlohmann::json j = to_json(example_summary(), false);
  for (const char* key : {"wall_time_s", "threads", "ranks", "polygon_steps_per_s"})
    EXPECT_FALSE(j.contains(key)) << key;
  EXPECT_TRUE(j.contains("omega_max_beams"));
}

TEST(RunSummaryJson, ReadsTheDemKeyNamesOfFormatOneStores) {
  nlohmann::json old = to_json(example_summary(), false);
  old.erase("n_links");
  old.erase("n_links_broken");
  old["n_beams"] = 1658;
  old["n_beams_broken"] = 428;
  const RunSummary r = run_summary_from_json(old);
  EXPECT_EQ(r.n_links, 1658u);
  EXPECT_EQ(r.n_links_broken, 428u);
  for (const MethodQuantity& q : r.details) EXPECT_NE(q.name.rfind("n_beams", 0), 0u) << q.name;
}

TEST(FinalEnergies, BalanceCountsTheTermsMarkedInBalance) {
  RunTimeSeries series;
  series.time = {0.0, 1.0};
  series.energies = {{"kinetic", {1.0, 0.5}, true},
                     {"elastic", {0.0, 0.25}, true},
                     {"cohesive", {0.0, 0.125}, true},
                     {"contact", {0.0, 0.0625}, false},  // held by the cohesive term
                     {"dissipated", {0.0, 0.0625}, true}};
  const RunEnergies e = final_energies(series, 1.0);
  EXPECT_EQ(e.kinetic, 0.5);
  EXPECT_EQ(e.contact, 0.0625);
  ASSERT_TRUE(e.cohesive.has_value());
  // 0.5 + 0.25 + 0.125 + 0.0625 = 0.9375 (all exact in binary): error 0.0625 exactly.
  EXPECT_EQ(e.balance_error, 0.0625);
}
