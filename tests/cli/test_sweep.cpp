// SPDX-License-Identifier: GPL-3.0-or-later
// Campaigns: a sweep killed part-way and resumed gives the same store and summary as an
// uninterrupted one; 1 and 2 MPI ranks give identical per-run results; another configuration
// in an existing directory is refused; analyze works on a partial sweep; a refined sweep
// (sweep.refine) resumes and runs over two ranks to the same runs.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "ringfrag/common/hdf5_file.hpp"
#include "support/ringfrag_cli.hpp"

namespace {

const std::string kGrid =
    " --set ring.R=12 --set 'sweep.thicknesses=[0.2,0.5]' --set 'sweep.strain_rates=[0.001,0.05,2]'"
    " --set sweep.realizations=2 --set sweep.store_interval=0.2";
/// One run: the campaign of the refusal tests.
const std::string kOneRun =
    " --set ring.R=12 --set 'sweep.thicknesses=[0.3]' --set 'sweep.strain_rates=[0.01]'"
    " --set sweep.realizations=1";

int run(const std::string& args) {
  return ringfrag::testing::run_ringfrag(args);
}
std::string fresh_dir(const std::string& name) {
  return ringfrag::testing::scratch_dir("sweep", name);
}

std::size_t journal_lines(const std::string& dir) {
  std::size_t n = 0;
  if (!std::filesystem::exists(dir)) return 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".jsonl") continue;
    std::ifstream in(e.path());
    std::string line;
    while (std::getline(in, line))
      n += !line.empty() && line.rfind("{\"campaign\"", 0) != 0;  // runs, not the header
  }
  return n;
}

/// The per-run results of a store that must not depend on where or when a run was done.
void expect_same_store(const std::string& a, const std::string& b) {
  ringfrag::Hdf5File fa(a + "/store.h5", ringfrag::Hdf5File::Mode::read);
  ringfrag::Hdf5File fb(b + "/store.h5", ringfrag::Hdf5File::Mode::read);
  for (const char* name :
       {"/runs/run_id", "/runs/realization", "/runs/seed", "/runs/n_fragments",
        "/runs/n_links_broken", "/runs/fragment_offset", "/fragments/type", "/fragments/powder"})
    EXPECT_EQ(fa.read_integers(name), fb.read_integers(name)) << name;
  for (const char* name : {"/runs/thickness", "/runs/strain_rate_normalized",
                           "/runs/mean_cell_mass", "/fragments/mass"})
    EXPECT_EQ(fa.read_doubles(name), fb.read_doubles(name)) << name;  // bit for bit
  EXPECT_EQ(fa.read_text("/runs/summaries"), fb.read_text("/runs/summaries"));
}

nlohmann::json read_json(const std::string& path) {
  nlohmann::json j;
  std::ifstream(path) >> j;
  return j;
}

/// A campaign's summary.json without its provenance (the date and host of the writing).
nlohmann::json read_results(const std::string& path) {
  nlohmann::json j = read_json(path);
  j.erase("provenance");
  return j;
}

}  // namespace

TEST(Sweep, KilledAndResumedEqualsUninterrupted) {
  const std::string whole = fresh_dir("whole"), resumed = fresh_dir("resumed");
  ASSERT_EQ(run("sweep" + kGrid + " --set sweep.workers=2 --out " + whole), 0);

  // Start the same sweep in the background and kill it hard once a few runs are done.
  const pid_t child = fork();
  if (child == 0) {
    execl("/bin/sh", "sh", "-c",
          (std::string("exec ") + RINGFRAG_BINARY + " sweep" + kGrid +
           " --set sweep.workers=1 --out " + resumed + " > /dev/null 2>&1")
              .c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (journal_lines(resumed) < 4 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  const std::size_t done_before = journal_lines(resumed);
  ASSERT_GE(done_before, 4u);
  ASSERT_LT(done_before, 12u) << "the sweep finished before it could be killed";
  // A kill during a write leaves a cut line: the resumed sweep must ignore it.
  std::ofstream(resumed + "/journal.0.jsonl", std::ios::app) << "{\"run_id\": 3, \"thickn";

  // analyze works on the partial campaign.
  ASSERT_EQ(run("analyze " + resumed), 0);
  const auto partial = read_json(resumed + "/summary.json");
  EXPECT_EQ(partial["n_runs_finished"].get<std::size_t>(), done_before);
  EXPECT_FALSE(partial["complete"].get<bool>());

  ASSERT_EQ(run("sweep" + kGrid + " --set sweep.workers=2 --out " + resumed), 0);
  EXPECT_EQ(journal_lines(resumed), 12u + 0u)
      << "each run exactly once (the cut line does not count)";
  expect_same_store(whole, resumed);
  EXPECT_EQ(read_results(whole + "/summary.json"), read_results(resumed + "/summary.json"));
  // (The figures drawn from these tables are tested in tests/python.)
  for (const char* f : {"tables/points.csv", "tables/characteristic_rates.csv"})
    EXPECT_TRUE(std::filesystem::exists(whole + "/" + f)) << f;
  std::filesystem::remove_all(resumed);
}

TEST(Sweep, OneAndTwoMpiRanksGiveIdenticalRuns) {
  const std::string serial = fresh_dir("serial"), parallel = fresh_dir("mpi");
  ASSERT_EQ(run("sweep" + kGrid + " --set sweep.workers=1 --out " + serial), 0);
  const std::string command = "mpirun --oversubscribe --allow-run-as-root -np 2 " +
                              std::string(RINGFRAG_BINARY) + " sweep" + kGrid + " --out " +
                              parallel + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0);
  EXPECT_TRUE(std::filesystem::exists(parallel + "/journal.1.jsonl")) << "rank 1 did work";
  expect_same_store(serial, parallel);
  EXPECT_EQ(read_results(serial + "/summary.json"), read_results(parallel + "/summary.json"));
  std::filesystem::remove_all(serial);
  std::filesystem::remove_all(parallel);
}

// sweep.refine: rounds of rates added around the characteristic rates after the grid. The rates
// are derived from finished runs, so a campaign killed in a refinement round and resumed rebuilds
// the same rounds and ends with the same runs, and two MPI ranks plan the same rounds as one.
TEST(Sweep, RefinedSweepResumesAndRunsOnTwoRanksToTheSameRuns) {
  const std::string refined =
      " --set ring.R=12 --set 'sweep.thicknesses=[0.3]' --set 'sweep.strain_rates=[0.001,0.05,2]'"
      " --set sweep.realizations=2 --set sweep.store_interval=0.2 --set sweep.refine=true"
      " --set sweep.rate_resolution=3 --set sweep.refine_max_rounds=2";
  const std::string whole = fresh_dir("refined_whole"), resumed = fresh_dir("refined_resumed"),
                    parallel = fresh_dir("refined_mpi");
  ASSERT_EQ(run("sweep" + refined + " --set sweep.workers=2 --out " + whole), 0);
  const auto summary = read_results(whole + "/summary.json");
  const std::size_t total = journal_lines(whole);
  EXPECT_EQ(summary["refinement"]["rounds"].get<std::size_t>(), 2u);
  EXPECT_EQ(summary["n_runs_planned"].get<std::size_t>(), total);
  EXPECT_EQ(summary["refinement"]["runs_added"].get<std::size_t>(), total - 6);
  EXPECT_GT(total, 6u + 2u) << "the first round added rates";
  EXPECT_TRUE(summary["complete"].get<bool>());
  const auto& thickness = summary["per_thickness"][0];
  EXPECT_EQ(thickness["points"].size(), 3 + thickness["added_rates"].size());
  for (const char* rate : {"rate_c", "rate_sc", "rate_f", "rate_s"}) {
    const auto& bracket = thickness[std::string(rate) + "_bracket"];
    const auto& error = thickness[std::string(rate) + "_uncertainty"];
    EXPECT_TRUE(bracket.contains("refinement")) << rate;
    EXPECT_EQ(error["samples"].get<std::size_t>(), 400u) << rate;
    // Each bracketed rate lies in a grid interval of a factor 50 or 40, bisected twice.
    if (bracket["where"] == "bracketed") {
      EXPECT_LE(bracket["ratio"].get<double>(), std::pow(50.0, 0.25) * (1 + 1e-12)) << rate;
      EXPECT_EQ(bracket["refinement"], "resolved") << rate;
    }
  }

  // Killed during the first refinement round (the grid has 6 runs) and resumed.
  const pid_t child = fork();
  if (child == 0) {
    execl("/bin/sh", "sh", "-c",
          (std::string("exec ") + RINGFRAG_BINARY + " sweep" + refined +
           " --set sweep.workers=1 --out " + resumed + " > /dev/null 2>&1")
              .c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (journal_lines(resumed) < 7 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  const std::size_t done_before = journal_lines(resumed);
  ASSERT_GE(done_before, 7u);
  ASSERT_LT(done_before, total) << "the sweep finished before it could be killed";
  ASSERT_EQ(run("sweep" + refined + " --set sweep.workers=2 --out " + resumed), 0);
  EXPECT_EQ(journal_lines(resumed), total) << "each run exactly once";
  expect_same_store(whole, resumed);
  EXPECT_EQ(summary, read_results(resumed + "/summary.json"));

  const std::string command = "mpirun --oversubscribe --allow-run-as-root -np 2 " +
                              std::string(RINGFRAG_BINARY) + " sweep" + refined + " --out " +
                              parallel + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0);
  EXPECT_TRUE(std::filesystem::exists(parallel + "/journal.1.jsonl")) << "rank 1 did work";
  EXPECT_EQ(journal_lines(parallel), total);
  expect_same_store(whole, parallel);
  EXPECT_EQ(summary, read_results(parallel + "/summary.json"));
  for (const std::string& dir : {whole, resumed, parallel}) std::filesystem::remove_all(dir);
}

TEST(Sweep, AnotherConfigurationInAnExistingDirectoryIsRefused) {
  const std::string dir = fresh_dir("refuse");
  ASSERT_EQ(run("sweep" + kOneRun + " --out " + dir), 0);
  EXPECT_EQ(run("sweep" + kOneRun + " --set beam.eps_th=0.004 --out " + dir), 2);
  // Settings that cannot change a result are not a different configuration.
  EXPECT_EQ(run("sweep" + kOneRun + " --set sweep.workers=1 --set run.threads=2 --out " + dir), 0);
  EXPECT_EQ(run("analyze /nonexistent/campaign"), 2);
  EXPECT_EQ(run("sweep --set 'sweep.strain_rates=[0.1,0.01]' --out " + fresh_dir("unsorted")), 2);
  std::filesystem::remove_all(dir);
}

// Under mpirun a refused sweep used to end in the MPI_ABORT banner alone: now rank 0 says why,
// once, and every rank ends with the status a refusal has without MPI.
TEST(Sweep, RefusedUnderMpiSaysWhyOnce) {
  const std::string dir = fresh_dir("refuse_mpi");
  ASSERT_EQ(run("sweep" + kOneRun + " --out " + dir), 0);
  const ringfrag::testing::CliResult r = ringfrag::testing::run_captured(
      "mpirun --oversubscribe --allow-run-as-root -np 2 " + std::string(RINGFRAG_BINARY) +
      " sweep" + kOneRun + " --set ring.R=13 --out " + dir);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(r.output.find("MPI_ABORT"), std::string::npos) << r.output;
  const std::string line = "ringfrag: error: --out: " + dir + " holds a sweep with another";
  const auto first = r.output.find(line);
  EXPECT_NE(first, std::string::npos) << r.output;
  EXPECT_EQ(r.output.find(line, first + 1), std::string::npos) << "said more than once\n"
                                                               << r.output;
  std::filesystem::remove_all(dir);
}

// A journal that is a directory is input the user can fix: status 2 naming it (it was an unnamed
// stream error with status 1).
TEST(Sweep, AJournalThatIsADirectoryIsNamed) {
  const std::string dir = fresh_dir("journal_dir");
  std::filesystem::create_directories(dir + "/journal.0.jsonl");
  const ringfrag::testing::CliResult r = ringfrag::testing::run_ringfrag_captured(
      "sweep --set ring.R=12 --set 'sweep.thicknesses=[0.3]' --set 'sweep.strain_rates=[0.01]' "
      "--set sweep.realizations=1 --out " +
      dir);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(dir + "/journal.0.jsonl is not a file"), std::string::npos) << r.output;
  std::filesystem::remove_all(dir);
}
