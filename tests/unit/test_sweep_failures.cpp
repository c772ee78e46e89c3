// SPDX-License-Identifier: GPL-3.0-or-later
// A campaign survives a failing run: a toy method (the DEM, registered here under the name "dem"
// so that `ringfrag analyze` reads its campaigns) throws for chosen runs; the sweep journals the
// failure and goes on, a resumed sweep does not redo it unless asked (--retry-failed), the store
// and the analysis report it next to its grid point, sweep.retry_halved_step retries it at half
// the time step, a refinement round (sweep.refine) whose runs all fail ends the campaign, and a
// ConfigError or RunInterrupted still stops the campaign. The journal and
// store rules (a success supersedes a failure, duplicate failures collapse, store format 2 still
// reads) are checked on hand-made records; the MPI sweep with failures runs two ranks of
// tests/mpi/sweep_failures_mpi_worker.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "ringfrag/app/program_parameters.hpp"
#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/compare/analysis.hpp"
#include "ringfrag/compare/campaign_store.hpp"
#include "ringfrag/compare/sweep.hpp"
#include "ringfrag/dem/dem_method.hpp"
#include "support/ringfrag_cli.hpp"

using namespace ringfrag;

namespace {

/// What the toy does: `fail` may throw for a run (before any simulation); every call is counted
/// per (normalised rate, seed), i.e. per grid point of the one-thickness grids below.
struct Toy {
  std::mutex mutex;
  std::function<void(const Config&)> fail = [](const Config&) {};
  std::map<std::pair<double, std::int64_t>, int> calls;
  std::vector<double> dt_safety_seen;  ///< run.dt_safety of every call

  int calls_of(double rate, std::int64_t seed) {
    std::lock_guard<std::mutex> lock(mutex);
    return calls[{rate, seed}];
  }
  int total_calls() {
    std::lock_guard<std::mutex> lock(mutex);
    int n = 0;
    for (const auto& [key, count] : calls) n += count;
    return n;
  }
};

/// The DEM with `toy.fail` called first, under the DEM's name.
Method failing_dem(Toy& toy) {
  Method method = dem::dem_method();
  method.run = [run = method.run, &toy](const Config& config, const RunControl& control) {
    std::function<void(const Config&)> fail;
    {
      std::lock_guard<std::mutex> lock(toy.mutex);
      ++toy.calls[{config.real("load.strain_rate"), config.integer("lattice.seed")}];
      toy.dt_safety_seen.push_back(config.real("run.dt_safety"));
      fail = toy.fail;
    }
    fail(config);
    return run(config, control);
  };
  return method;
}

/// Throws `error` for the run at (rate, seed).
std::function<void(const Config&)> fail_at(double rate, std::int64_t seed,
                                           std::function<void()> error) {
  return [rate, seed, error](const Config& c) {
    if (c.real("load.strain_rate") == rate && c.integer("lattice.seed") == seed) error();
  };
}

// The grid of the campaign tests: ΔR/R = 0.3, rates 0.05 and 2, realizations 0 and 1 (seeds 1
// and 2): run_id = rate_index · 2 + realization. The failing run is run 1 (rate 0.05, seed 2).
const std::vector<std::string> kGrid = {"ring.R=10",
                                        "sweep.thicknesses=[0.3]",
                                        "sweep.strain_rates=[0.05,2]",
                                        "sweep.realizations=2",
                                        "run.t_max=3",
                                        "run.t_min=0"};
constexpr double kFailingRate = 0.05;
constexpr std::int64_t kFailingSeed = 2;
constexpr std::size_t kFailingRun = 1;
const char* kInstability = "instability at step 7 (t = 0.1): NaN velocity at body 3";

std::vector<std::string> with_workers(std::vector<std::string> settings, int workers) {
  settings.push_back("sweep.workers=" + std::to_string(workers));
  return settings;
}

/// A toy campaign in its own registry, with the grid, `extra` settings and sweep.workers.
struct Campaign {
  Toy toy;
  MethodRegistry methods;
  ParameterRegistry parameters;
  Config config;
  std::string dir;

  Campaign(const std::string& name, std::vector<std::string> settings, int workers = 1)
      : methods([this] {
          MethodRegistry r;
          r.add(failing_dem(toy));
          return r;
        }()),
        parameters(ringfrag::app::program_parameters(methods)),
        config(load_config(parameters, std::nullopt, with_workers(settings, workers))),
        dir(ringfrag::testing::scratch_dir("sweep_failures", name)) {}
  ~Campaign() { std::filesystem::remove_all(dir); }

  compare::SweepOutcome sweep(bool retry_failed = false) {
    compare::SweepOptions options;
    options.retry_failed = retry_failed;
    return compare::run_sweep(config, dir, methods, options);
  }
};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

/// Every line of DIR's journals that has "status": "failed".
std::vector<nlohmann::json> failure_lines(const std::string& dir) {
  std::vector<nlohmann::json> lines;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".jsonl") continue;
    std::ifstream in(e.path());
    std::string line;
    while (std::getline(in, line)) {
      const nlohmann::json j = nlohmann::json::parse(line);
      if (j.value("status", "") == "failed") lines.push_back(j);
    }
  }
  return lines;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The column `name` of a CSV table, one cell per row.
std::vector<std::string> csv_column(const std::string& path, const std::string& name) {
  std::istringstream text(read_text(path));
  std::string line;
  std::getline(text, line);
  std::vector<std::string> header;
  std::stringstream h(line);
  for (std::string cell; std::getline(h, cell, ',');) header.push_back(cell);
  const auto column =
      static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  EXPECT_LT(column, header.size()) << name << " missing in " << path;
  std::vector<std::string> cells;
  while (std::getline(text, line)) {
    std::stringstream row(line);
    std::string cell;
    for (std::size_t c = 0; c <= column && std::getline(row, cell, ','); ++c) {
    }
    cells.push_back(cell);
  }
  return cells;
}

}  // namespace

// (a) the campaign completes with the failure recorded everywhere, (b) a second sweep does not
// redo it, (c) --retry-failed does, once, and the failure is gone.
TEST(SweepFailures, AnInstabilityIsRecordedKeptAndRetriedOnlyOnRequest) {
  Campaign c("instability", kGrid, 2);
  c.toy.fail = fail_at(kFailingRate, kFailingSeed, [] { throw InstabilityError(kInstability); });

  // (a)
  const compare::SweepOutcome first = c.sweep();
  EXPECT_EQ(first.runs_planned, 4u);
  EXPECT_EQ(first.runs_this_session, 4u);
  EXPECT_EQ(first.runs_failed, 1u);
  ASSERT_EQ(first.failures_this_session.size(), 1u);
  EXPECT_EQ(first.failures_this_session[0].point.run_id, kFailingRun);
  EXPECT_EQ(first.failures_this_session[0].failure.kind, compare::FailureKind::instability);
  EXPECT_EQ(first.failures_this_session[0].failure.reason, kInstability);
  EXPECT_FALSE(first.failures_this_session[0].retry);  // sweep.retry_halved_step is off
  EXPECT_EQ(c.toy.total_calls(), 4);

  const auto lines = failure_lines(c.dir);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]["run_id"], kFailingRun);
  EXPECT_EQ(lines[0]["rate"], kFailingRate);
  EXPECT_EQ(lines[0]["seed"], kFailingSeed);
  EXPECT_EQ(lines[0]["realization"], 1);
  EXPECT_EQ(lines[0]["thickness"], 0.3);
  EXPECT_EQ(lines[0]["failure"], "instability");
  EXPECT_EQ(lines[0]["reason"], kInstability);
  EXPECT_TRUE(lines[0].contains("wall_time_s"));

  const compare::CampaignRuns stored = compare::read_store(c.dir + "/store.h5");
  EXPECT_EQ(stored.finished.size(), 3u);
  ASSERT_EQ(stored.failed.size(), 1u);
  EXPECT_EQ(stored.failed.begin()->first, kFailingRun);
  EXPECT_EQ(stored.failed.begin()->second.failure.reason, kInstability);
  EXPECT_EQ(stored.finished.count(kFailingRun), 0u);
  Hdf5File h5(c.dir + "/store.h5", Hdf5File::Mode::read);
  EXPECT_EQ(h5.read_integers("/failed_runs/seed"), std::vector<std::int64_t>{kFailingSeed});

  const nlohmann::json summary = compare::analyze_campaign(c.dir, c.parameters);
  EXPECT_EQ(summary["n_runs_finished"], 3);
  EXPECT_EQ(summary["n_runs_failed"], 1);
  EXPECT_TRUE(summary["complete"].get<bool>()) << "a failed run is done";
  const auto& points = summary["per_thickness"][0]["points"];
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0]["strain_rate"], kFailingRate);
  EXPECT_EQ(points[0]["n_failed"], 1);
  EXPECT_EQ(points[0]["realizations"], 1);
  EXPECT_FALSE(points[0]["complete"].get<bool>());
  ASSERT_EQ(points[0]["failed_runs"].size(), 1u);
  EXPECT_EQ(points[0]["failed_runs"][0]["run_id"], kFailingRun);
  EXPECT_EQ(points[0]["failed_runs"][0]["reason"], kInstability);
  EXPECT_EQ(points[1]["n_failed"], 0);
  EXPECT_EQ(points[1]["realizations"], 2);
  EXPECT_TRUE(points[1]["complete"].get<bool>());
  EXPECT_EQ(summary["per_thickness"][0]["n_failed"], 1);
  EXPECT_EQ(csv_column(c.dir + "/tables/points.csv", "n_failed"),
            (std::vector<std::string>{"1", "0"}));
  EXPECT_EQ(csv_column(c.dir + "/tables/points.csv", "realizations"),
            (std::vector<std::string>{"1", "2"}));
  EXPECT_EQ(csv_column(c.dir + "/tables/characteristic_rates.csv", "n_failed"),
            (std::vector<std::string>{"1"}));

  // The command line reports the same.
  const auto analyzed = ringfrag::testing::run_ringfrag_captured("analyze " + c.dir);
  EXPECT_EQ(analyzed.status, 0) << analyzed.output;
  EXPECT_NE(analyzed.output.find("4 of 4 runs done, 1 failed"), std::string::npos)
      << analyzed.output;
  EXPECT_NE(analyzed.output.find(std::string("ringfrag: failed: run 1 (t=0.3, rate=0.05, "
                                             "realisation 1): ") +
                                 kInstability),
            std::string::npos)
      << analyzed.output;

  // (b) Nothing is left to do: the failed run is not re-run and not lost.
  const compare::SweepOutcome second = c.sweep();
  EXPECT_EQ(second.runs_this_session, 0u);
  EXPECT_EQ(second.runs_finished_before, 3u);
  EXPECT_EQ(second.runs_failed_before, 1u);
  EXPECT_EQ(second.runs_failed, 1u);
  EXPECT_TRUE(second.failures_this_session.empty());
  EXPECT_EQ(c.toy.calls_of(kFailingRate, kFailingSeed), 1);
  EXPECT_EQ(c.toy.total_calls(), 4);
  EXPECT_EQ(compare::read_store(c.dir + "/store.h5").failed.size(), 1u);

  // (c) Asked to, the sweep runs the failed run again, once; it succeeds now.
  c.toy.fail = [](const Config&) {};
  const compare::SweepOutcome third = c.sweep(/*retry_failed=*/true);
  EXPECT_EQ(third.runs_this_session, 1u);
  EXPECT_EQ(third.runs_failed, 0u);
  EXPECT_EQ(c.toy.calls_of(kFailingRate, kFailingSeed), 2);
  EXPECT_EQ(c.toy.total_calls(), 5);
  const compare::CampaignRuns retried = compare::read_store(c.dir + "/store.h5");
  EXPECT_EQ(retried.finished.size(), 4u);
  EXPECT_TRUE(retried.failed.empty());
  EXPECT_EQ(retried.finished.at(kFailingRun).time_step_factor, 1.0);
  const nlohmann::json after = compare::analyze_campaign(c.dir, c.parameters);
  EXPECT_EQ(after["n_runs_failed"], 0);
  EXPECT_EQ(after["per_thickness"][0]["points"][0]["n_failed"], 0);
  EXPECT_TRUE(after["per_thickness"][0]["points"][0]["failed_runs"].empty());
  EXPECT_EQ(after["per_thickness"][0]["points"][0]["realizations"], 2);
}

// The flag of the command line reaches the sweep: the real DEM (which does not fail) re-runs the
// toy's failed run, and the report has no failure left.
TEST(SweepFailures, RetryFailedOnTheCommandLineRunsTheFailedRunAgain) {
  Campaign c("cli", with(kGrid, {"sweep.strain_rates=[0.05]"}));
  c.toy.fail = fail_at(kFailingRate, kFailingSeed, [] { throw InstabilityError(kInstability); });
  ASSERT_EQ(c.sweep().runs_failed, 1u);
  std::string sets;
  for (const std::string& s : with(kGrid, {"sweep.strain_rates=[0.05]"}))
    sets += " --set '" + s + "'";

  const auto again = ringfrag::testing::run_ringfrag_captured("sweep" + sets + " --out " + c.dir);
  EXPECT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("2 of 2 runs done, 1 failed"), std::string::npos) << again.output;
  EXPECT_EQ(compare::read_store(c.dir + "/store.h5").failed.size(), 1u);

  const auto retried =
      ringfrag::testing::run_ringfrag_captured("sweep" + sets + " --retry-failed --out " + c.dir);
  EXPECT_EQ(retried.status, 0) << retried.output;
  EXPECT_NE(retried.output.find("2 of 2 runs done;"), std::string::npos) << retried.output;
  EXPECT_EQ(retried.output.find("failed"), std::string::npos) << retried.output;
  const compare::CampaignRuns runs = compare::read_store(c.dir + "/store.h5");
  EXPECT_EQ(runs.finished.size(), 2u);
  EXPECT_TRUE(runs.failed.empty());
}

// Any other exception of a run is a failure of kind "error" (std::bad_alloc too); a campaign
// whose every run fails is complete and analysed without statistics.
TEST(SweepFailures, OtherExceptionsAreErrorsAndACampaignOfFailuresCompletes) {
  Campaign c("errors", with(kGrid, {"sweep.realizations=1"}));
  c.toy.fail = [](const Config& config) {
    if (config.real("load.strain_rate") == 2.0) throw std::runtime_error("cannot open the mesh");
    throw std::bad_alloc();
  };
  const compare::SweepOutcome outcome = c.sweep();
  EXPECT_EQ(outcome.runs_failed, 2u);
  const compare::CampaignRuns runs = compare::read_store(c.dir + "/store.h5");
  EXPECT_TRUE(runs.finished.empty());
  ASSERT_EQ(runs.failed.size(), 2u);
  EXPECT_EQ(runs.failed.at(0).failure.kind, compare::FailureKind::error);
  EXPECT_EQ(runs.failed.at(0).failure.reason, std::bad_alloc().what());
  EXPECT_EQ(runs.failed.at(1).failure.kind, compare::FailureKind::error);
  EXPECT_EQ(runs.failed.at(1).failure.reason, "cannot open the mesh");
  for (const auto& line : failure_lines(c.dir)) EXPECT_EQ(line["failure"], "error");

  const nlohmann::json summary = compare::analyze_campaign(c.dir, c.parameters);
  EXPECT_TRUE(summary["complete"].get<bool>());
  EXPECT_EQ(summary["n_runs_finished"], 0);
  EXPECT_EQ(summary["per_thickness"][0]["points"][1]["failed_runs"][0]["failure"], "error");
  EXPECT_EQ(summary["per_thickness"][0]["points"][1]["realizations"], 0);
}

// (d) With sweep.retry_halved_step a run that fails at the configured run.dt_safety is retried
// at once at half of it; it succeeds there and says so. A run that fails twice keeps both reasons.
TEST(SweepFailures, RetryAtTheHalvedTimeStep) {
  Campaign c("halved", with(kGrid, {"sweep.strain_rates=[2]", "sweep.realizations=1",
                                    "sweep.retry_halved_step=true"}));
  const double full = c.config.real("run.dt_safety");
  c.toy.fail = [full](const Config& config) {
    if (config.real("run.dt_safety") == full) throw InstabilityError(kInstability);
  };
  const compare::SweepOutcome outcome = c.sweep();
  EXPECT_EQ(outcome.runs_failed, 0u);
  EXPECT_EQ(c.toy.dt_safety_seen, (std::vector<double>{full, full * 0.5}));
  const compare::CampaignRuns runs = compare::read_store(c.dir + "/store.h5");
  ASSERT_EQ(runs.finished.size(), 1u);
  EXPECT_EQ(runs.finished.at(0).time_step_factor, 0.5);
  Hdf5File h5(c.dir + "/store.h5", Hdf5File::Mode::read);
  EXPECT_EQ(h5.read_doubles("/runs/time_step_factor"), std::vector<double>{0.5});
  EXPECT_NE(read_text(c.dir + "/journal.0.jsonl").find("\"time_step_factor\":0.5"),
            std::string::npos);

  // sweep.retry_halved_step changes results: it is part of the campaign's identity.
  Campaign plain("halved_identity",
                 with(kGrid, {"sweep.strain_rates=[2]", "sweep.realizations=1"}));
  try {
    compare::run_sweep(plain.config, c.dir, plain.methods, {});
    FAIL() << "a campaign without the retry ran in the directory of one with it";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sweep.retry_halved_step"), std::string::npos) << e.what();
  }

  Campaign twice("halved_twice", with(kGrid, {"sweep.strain_rates=[2]", "sweep.realizations=1",
                                              "sweep.retry_halved_step=true"}));
  twice.toy.fail = [](const Config& config) {
    throw InstabilityError("instability at dt_safety " +
                           std::to_string(config.real("run.dt_safety")));
  };
  EXPECT_EQ(twice.sweep().runs_failed, 1u);
  EXPECT_EQ(twice.toy.total_calls(), 2);
  const auto failed = compare::read_store(twice.dir + "/store.h5").failed;
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_EQ(failed.at(0).failure.reason, "instability at dt_safety " + std::to_string(full));
  ASSERT_TRUE(failed.at(0).retry);
  EXPECT_EQ(failed.at(0).retry->reason, "instability at dt_safety " + std::to_string(full * 0.5));
  const auto lines = failure_lines(twice.dir);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]["retry"]["time_step_factor"], 0.5);
  EXPECT_EQ(lines[0]["retry"]["failure"], "instability");
}

// A method that cannot change its time step refuses sweep.retry_halved_step, naming it.
TEST(SweepFailures, RetryHalvedStepNeedsAMethodThatCanHalveItsStep) {
  Campaign c("no_hook", with(kGrid, {"sweep.retry_halved_step=true"}));
  MethodRegistry methods;
  Method method = dem::dem_method();
  method.scale_time_step = {};
  methods.add(method);
  try {
    compare::run_sweep(c.config, c.dir, methods, {});
    FAIL() << "the sweep ran";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "sweep.retry_halved_step");
  }
  EXPECT_FALSE(std::filesystem::exists(c.dir + "/sweep.toml"));
}

// (e) A ConfigError or RunInterrupted from a run is no run failure: it stops the sweep.
TEST(SweepFailures, ConfigErrorAndInterruptStillStopTheSweep) {
  Campaign c("config_error", with(kGrid, {"sweep.realizations=1"}));
  c.toy.fail = [](const Config&) { throw ConfigError("beam.eps_th", "too large for this mesh"); };
  try {
    c.sweep();
    FAIL() << "the sweep went on after a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "beam.eps_th");
  }
  EXPECT_TRUE(failure_lines(c.dir).empty());

  Campaign i("interrupt", with(kGrid, {"sweep.realizations=1"}));
  i.toy.fail = [](const Config&) { throw RunInterrupted("interrupted at step 3"); };
  EXPECT_THROW(i.sweep(), RunInterrupted);
  EXPECT_TRUE(failure_lines(i.dir).empty());
}

// (f) The journal rules on hand-made records: a success supersedes a failure of the same run in
// either order and in either rank's journal; duplicate failures collapse to one.
TEST(SweepFailures, JournalSuccessSupersedesFailureAndDuplicatesCollapse) {
  const std::string dir = ringfrag::testing::scratch_dir("sweep_failures", "journal");
  std::filesystem::create_directories(dir);
  auto point = [](std::size_t id) {
    compare::SweepPoint p;
    p.run_id = id;
    p.thickness = 0.3;
    p.rate = 0.05;
    p.realization = id;
    p.seed = 1 + id;
    return p;
  };
  auto failure = [&](std::size_t id, const std::string& reason) {
    return compare::FailedRun{point(id), {compare::FailureKind::instability, reason}, {}, 1.5};
  };
  auto record = [&](std::size_t id) {
    compare::RunRecord r;
    r.point = point(id);
    r.fragment_mass = {2.0, 1.0};
    r.fragment_type = {0, 3};
    r.fragment_powder = {0, 1};
    r.mean_cell_mass = 1.0;
    return r;
  };
  {
    compare::Journal rank0(dir + "/journal.0.jsonl", {});
    compare::Journal rank1(dir + "/journal.1.jsonl", {});
    rank0.append(failure(0, "first"));  // run 0: failure, then success in the same journal
    rank0.append(record(0));
    rank1.append(failure(1, "early"));  // run 1: success on rank 0, failure later on rank 1
    rank0.append(record(1));
    rank0.append(failure(2, "a"));  // run 2: failed twice
    rank1.append(failure(2, "b"));
  }
  // The plan of these points: one thickness and rate, three realisations (run_id = realisation).
  MethodRegistry methods;
  methods.add(dem::dem_method());
  const ParameterRegistry parameters = ringfrag::app::program_parameters(methods);
  const compare::SweepPlan plan = compare::SweepPlan::from_config(load_config(
      parameters, std::nullopt,
      {"sweep.thicknesses=[0.3]", "sweep.strain_rates=[0.05]", "sweep.realizations=3"}));
  const compare::CampaignRuns runs = compare::read_journals(dir, plan).runs;
  EXPECT_EQ(runs.finished.size(), 2u);
  EXPECT_EQ(runs.finished.count(0), 1u);
  EXPECT_EQ(runs.finished.count(1), 1u);
  ASSERT_EQ(runs.failed.size(), 1u);
  EXPECT_EQ(runs.failed.at(2).failure.reason, "b") << "the last read (rank order)";
  EXPECT_EQ(runs.done(), 3u);
  EXPECT_EQ(runs.finished.at(0).summary.fragments.total, 2u);
  std::filesystem::remove_all(dir);
}

// Store format 3 round-trips the failures (with a retry); a store of format 2 (no /failed_runs,
// no /runs/time_step_factor) still reads.
TEST(SweepFailures, StoreKeepsFailuresAndReadsFormatTwo) {
  const std::string dir = ringfrag::testing::scratch_dir("sweep_failures", "store");
  std::filesystem::create_directories(dir);
  MethodRegistry methods;
  methods.add(dem::dem_method());
  const ParameterRegistry parameters = ringfrag::app::program_parameters(methods);
  const compare::SweepPlan plan =
      compare::SweepPlan::from_config(load_config(parameters, std::nullopt, kGrid));
  compare::CampaignRuns runs;
  compare::FailedRun f;
  f.point = plan.points[3];
  f.failure = {compare::FailureKind::instability, "instability at step 9"};
  f.retry = compare::RunFailure{compare::FailureKind::error, "out of memory"};
  f.wall_time_s = 2.5;
  runs.add(f);
  compare::RunRecord r;
  r.point = plan.points[0];
  r.fragment_mass = {1.0};
  r.fragment_type = {0};
  r.fragment_powder = {0};
  r.mean_cell_mass = 1.0;
  r.time_step_factor = 0.5;
  runs.add(r);
  compare::write_store(dir + "/v3.h5", plan, runs);
  const compare::CampaignRuns back = compare::read_store(dir + "/v3.h5");
  ASSERT_EQ(back.failed.size(), 1u);
  const compare::FailedRun& g = back.failed.at(3);
  EXPECT_EQ(g.point.seed, plan.points[3].seed);
  EXPECT_EQ(g.point.rate, plan.points[3].rate);
  EXPECT_EQ(g.failure.reason, "instability at step 9");
  ASSERT_TRUE(g.retry);
  EXPECT_EQ(g.retry->kind, compare::FailureKind::error);
  EXPECT_EQ(g.retry->reason, "out of memory");
  EXPECT_EQ(g.wall_time_s, 2.5);
  EXPECT_EQ(back.finished.at(0).time_step_factor, 0.5);
  {
    Hdf5File h5(dir + "/v3.h5", Hdf5File::Mode::read);
    EXPECT_EQ(h5.read_integers("/failed_runs/run_id"), std::vector<std::int64_t>{3});
  }

  // Format 2, written as that version did: /runs without time_step_factor, no /failed_runs.
  {
    Hdf5File h5(dir + "/v2.h5", Hdf5File::Mode::create);
    h5.write("/runs/run_id", std::vector<std::int64_t>{0}, "1");
    h5.write("/runs/thickness", std::vector<double>{0.3}, "1");
    h5.write("/runs/strain_rate_normalized", std::vector<double>{0.05}, "1");
    h5.write("/runs/realization", std::vector<std::int64_t>{0}, "1");
    h5.write("/runs/seed", std::vector<std::int64_t>{1}, "1");
    h5.write("/runs/mean_cell_mass", std::vector<double>{1.0}, "rho*l0^2");
    h5.write("/runs/wall_time_s", std::vector<double>{3.0}, "s");
    h5.write("/runs/n_fragments", std::vector<std::int64_t>{1}, "1");
    h5.write("/runs/n_links_broken", std::vector<std::int64_t>{0}, "1");
    h5.write("/runs/fragment_offset", std::vector<std::int64_t>{0, 1}, "1");
    h5.write("/fragments/mass", std::vector<double>{1.0}, "rho*l0^2");
    h5.write("/fragments/type", std::vector<std::int32_t>{0}, "1");
    h5.write("/fragments/powder", std::vector<std::uint8_t>{0}, "1");
    h5.write_text("/runs/summaries", "[" + to_json(RunSummary{}, false).dump() + "]");
    h5.set_attribute("/", "format_version", std::int64_t{2});
    h5.close();  // written here
  }
  const compare::CampaignRuns old = compare::read_store(dir + "/v2.h5");
  EXPECT_EQ(old.finished.size(), 1u);
  EXPECT_TRUE(old.failed.empty());
  EXPECT_EQ(old.finished.at(0).time_step_factor, 1.0);
  EXPECT_EQ(old.finished.at(0).wall_time_s, 3.0);
  std::filesystem::remove_all(dir);
}

#ifdef RINGFRAG_SWEEP_FAILURES_MPI_WORKER
// Over two MPI ranks (rank 0 hands out the runs): the failures are journalled by whichever rank
// ran them, nothing aborts, a second sweep re-runs nothing and --retry-failed re-runs them.
TEST(SweepFailures, TwoMpiRanksJournalTheirFailuresAndGoOn) {
  const std::string dir = ringfrag::testing::scratch_dir("sweep_failures", "mpi");
  auto mpirun = [&](const std::string& args) {
    const std::string command = "mpirun --oversubscribe --allow-run-as-root -np 2 " +
                                std::string(RINGFRAG_SWEEP_FAILURES_MPI_WORKER) + " " + dir + args +
                                " > /dev/null 2>&1";
    return std::system(command.c_str());
  };
  auto journal_lines = [&] {
    std::size_t n = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      if (e.path().extension() != ".jsonl") continue;
      std::ifstream in(e.path());
      for (std::string line; std::getline(in, line);)
        n += !line.empty() && line.rfind("{\"campaign\"", 0) != 0;  // runs, not the header
    }
    return n;
  };
  ASSERT_EQ(mpirun(""), 0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/journal.1.jsonl")) << "rank 1 did work";
  const compare::CampaignRuns first = compare::read_store(dir + "/store.h5");
  EXPECT_EQ(first.finished.size(), 2u);
  ASSERT_EQ(first.failed.size(), 2u);  // both realizations of rate 0.05: runs 0 and 1
  EXPECT_EQ(first.failed.count(0) + first.failed.count(1), 2u);
  EXPECT_EQ(failure_lines(dir).size(), 2u);
  EXPECT_EQ(journal_lines(), 4u);

  ASSERT_EQ(mpirun(""), 0);
  EXPECT_EQ(journal_lines(), 4u) << "a failed run was run again";
  EXPECT_EQ(compare::read_store(dir + "/store.h5").failed.size(), 2u);

  ASSERT_EQ(mpirun(" --retry-failed"), 0);
  EXPECT_EQ(journal_lines(), 6u) << "each failed run once more";
  const compare::CampaignRuns retried = compare::read_store(dir + "/store.h5");
  EXPECT_EQ(retried.finished.size(), 4u);
  EXPECT_TRUE(retried.failed.empty());
  std::filesystem::remove_all(dir);
}
#endif

// sweep.refine with a round whose runs all fail: the next round would only ask for the same
// midpoints again, so the campaign ends after that round (the bracket says `midpoint_failed`),
// complete, and a second sweep has nothing to do.
TEST(SweepFailures, ARefinementRoundWhoseRunsAllFailEndsTheCampaign) {
  Campaign c("refine_failed",
             {"ring.R=10", "sweep.thicknesses=[0.3]", "sweep.strain_rates=[0.0002,2]",
              "sweep.realizations=2", "run.t_max=3", "run.t_min=0", "sweep.refine=true"},
             2);
  c.toy.fail = [](const Config& config) {
    const double rate = config.real("load.strain_rate");
    if (rate != 0.0002 && rate != 2.0) throw std::runtime_error("no run between the grid's rates");
  };
  const compare::SweepOutcome first = c.sweep();
  ASSERT_GT(first.runs_planned, 4u) << "the first round added rates";
  EXPECT_EQ(first.runs_failed, first.runs_planned - 4);
  EXPECT_EQ(first.runs_this_session, first.runs_planned);
  EXPECT_EQ(c.toy.total_calls(), static_cast<int>(first.runs_planned)) << "every run once";

  const nlohmann::json summary = compare::analyze_campaign(c.dir, c.parameters);
  EXPECT_TRUE(summary["complete"].get<bool>());
  EXPECT_EQ(summary["refinement"]["rounds"], 1);
  const nlohmann::json& thickness = summary["per_thickness"][0];
  std::size_t bracketed = 0;
  for (const char* rate : {"rate_c", "rate_sc", "rate_f", "rate_s"}) {
    const nlohmann::json& bracket = thickness[std::string(rate) + "_bracket"];
    if (bracket["where"] != "bracketed") continue;
    ++bracketed;
    EXPECT_EQ(bracket["lower"], 0.0002) << rate;
    EXPECT_EQ(bracket["upper"], 2.0) << rate;
    EXPECT_EQ(bracket["refinement"], "midpoint_failed") << rate;
  }
  EXPECT_GT(bracketed, 0u) << "the ring breaks between 0.0002 and 2";
  for (const nlohmann::json& point : thickness["points"])
    EXPECT_EQ(point["n_failed"], point["refinement_round"] == 0 ? 0 : 2);

  const compare::SweepOutcome second = c.sweep();
  EXPECT_EQ(second.runs_this_session, 0u);
  EXPECT_EQ(second.runs_planned, first.runs_planned);
}
