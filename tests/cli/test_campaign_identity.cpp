// SPDX-License-Identifier: GPL-3.0-or-later
// A campaign owns its runs (docs/campaigns.md), through the executable: the journals keep the
// campaign's identity (the measured wave speed included), so that neither a missing sweep.toml
// nor another cached wave speed lets another configuration adopt them; journal lines that are no
// valid record of the plan are reported and their runs redone; a second sweep of a directory is
// refused while the first lives, and the lock of a dead one is taken over.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "support/ringfrag_cli.hpp"

namespace {

// A small ring; one thickness, one rate, three realisations: runs 0, 1, 2 (seeds 1, 2, 3).
const std::string kSmall =
    " --set ring.R=8 --set ring.thickness=0.3 --set run.t_max=2 --set run.t_min=0"
    " --set 'sweep.thicknesses=[0.3]' --set 'sweep.strain_rates=[0.05]'"
    " --set sweep.realizations=3 --set sweep.workers=1";

std::string fresh_dir(const std::string& name) {
  return ringfrag::testing::scratch_dir("campaign_identity", name);
}

ringfrag::testing::CliResult run(const std::string& args) {
  return ringfrag::testing::run_ringfrag_captured(args);
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  return lines;
}

void write_lines(const std::string& path, const std::vector<std::string>& lines) {
  std::ofstream out(path, std::ios::trunc);
  for (const std::string& line : lines) out << line << "\n";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

// Before: with sweep.toml deleted, a sweep with another ring.R took the old runs as its own.
TEST(CampaignIdentity, AMissingSweepTomlDoesNotLetAnotherRingAdoptTheRuns) {
  const std::string dir = fresh_dir("missing_toml");
  ASSERT_EQ(run("sweep" + kSmall + " --out " + dir).status, 0);
  std::filesystem::remove(dir + "/sweep.toml");

  const auto other = run("sweep" + kSmall + " --set ring.R=9 --out " + dir);
  EXPECT_EQ(other.status, 2) << other.output;
  EXPECT_TRUE(contains(other.output, "ring.R = 8.0 there, 9.0 here")) << other.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/sweep.toml")) << "a refused sweep records nothing";

  // The same campaign resumes (nothing left to run) and records sweep.toml again.
  const auto same = run("sweep" + kSmall + " --out " + dir);
  EXPECT_EQ(same.status, 0) << same.output;
  EXPECT_TRUE(contains(same.output, "3 of 3 runs done;")) << same.output;
  EXPECT_TRUE(std::filesystem::exists(dir + "/sweep.toml"));
  std::filesystem::remove_all(dir);
}

// The sliver rule changes the mesh and the probe's strip: a campaign of the drop rule is not
// continued with the merge rule.
TEST(CampaignIdentity, AnotherSliverRuleIsAnotherCampaign) {
  const std::string dir = fresh_dir("sliver_rule");
  ASSERT_EQ(run("sweep" + kSmall + " --out " + dir).status, 0);
  const auto other = run("sweep" + kSmall + " --set mesh.sliver_rule=merge --out " + dir);
  EXPECT_EQ(other.status, 2) << other.output;
  EXPECT_TRUE(contains(other.output, "mesh.sliver_rule = ")) << other.output;
  std::filesystem::remove_all(dir);
}

// Journals of an earlier version (no header line) and no sweep.toml: nobody can tell whose runs
// they are, so they are refused; with sweep.toml they are that campaign's.
TEST(CampaignIdentity, HeaderlessJournalsAreTheCampaignOfSweepToml) {
  const std::string dir = fresh_dir("legacy");
  ASSERT_EQ(run("sweep" + kSmall + " --out " + dir).status, 0);
  std::vector<std::string> lines = lines_of(dir + "/journal.0.jsonl");
  ASSERT_EQ(lines.size(), 4u);
  ASSERT_EQ(lines[0].rfind("{\"campaign\":", 0), 0u) << lines[0];
  lines.erase(lines.begin());
  write_lines(dir + "/journal.0.jsonl", lines);

  const auto resumed = run("sweep" + kSmall + " --out " + dir);
  EXPECT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_TRUE(contains(resumed.output, "3 of 3 runs done;")) << resumed.output;
  EXPECT_EQ(lines_of(dir + "/journal.0.jsonl").size(), 3u) << "nothing run again, no header added";

  std::filesystem::remove(dir + "/sweep.toml");
  const auto unknown = run("sweep" + kSmall + " --out " + dir);
  EXPECT_EQ(unknown.status, 2) << unknown.output;
  EXPECT_TRUE(contains(unknown.output, "runs of an unknown campaign")) << unknown.output;
  std::filesystem::remove_all(dir);
}

namespace {

/// Every wave speed of the cache in `cache` through `change`, stored as ringfrag stores them
/// (with their checksums): what another ringfrag, or a measurement on another machine, leaves.
template <class Change>
void store_changed_wave_speeds(const std::string& cache, Change change) {
  nlohmann::json speeds;
  std::ifstream(cache + "/wave_speed.json") >> speeds;
  ASSERT_FALSE(speeds.empty());
  setenv("RINGFRAG_CACHE_DIR", cache.c_str(), 1);
  for (const auto& [key, value] : speeds.items())
    if (key != "checksums")
      ringfrag::store_cached_document("wave_speed.json", key, change(value.template get<double>()));
  unsetenv("RINGFRAG_CACHE_DIR");
}

/// A small DEM run into `dir` with its wave speed cached in `cache` (the shell sets the cache of
/// the one command).
std::string dem_with_cache(const std::string& cache, const std::string& dir) {
  return "RINGFRAG_CACHE_DIR=" + cache + " " + RINGFRAG_BINARY +
         " dem --set ring.R=8 --set ring.thickness=0.3 --set run.t_max=1 --out " + dir;
}

}  // namespace

// Before: resuming with another cached wave speed mixed two wave speeds in one campaign.
TEST(CampaignIdentity, AnotherCachedWaveSpeedIsAnotherCampaign) {
  const std::string dir = fresh_dir("wave_speed"), cache = fresh_dir("wave_speed_cache");
  std::filesystem::create_directories(cache);
  const std::string env = "RINGFRAG_CACHE_DIR=" + cache + " ";
  // The shell sets the cache of the one command (the assignment before the binary's path).
  const auto with_cache = [&](const std::string& args) {
    return ringfrag::testing::run_captured(env + RINGFRAG_BINARY + " " + args + " --out " + dir);
  };
  ASSERT_EQ(with_cache("sweep" + kSmall).status, 0);
  ASSERT_TRUE(std::filesystem::exists(cache + "/wave_speed.json"));
  store_changed_wave_speeds(cache, [](double v) { return v * 1.01; });

  const auto resumed = with_cache("sweep" + kSmall);
  EXPECT_EQ(resumed.status, 2) << resumed.output;
  EXPECT_TRUE(contains(resumed.output, "dem.wave_speed =")) << resumed.output;
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(cache);
}

// Before: a cached wave speed of −1 was used as it stood (status 0, a negative strain rate, "ended
// at t = −0.00 R/v_e after 1 step"), and one of 1e308 too. Now the entry is measured again, said
// on one line, and replaced.
TEST(CampaignIdentity, ACachedWaveSpeedOutOfItsRangeIsMeasuredAgain) {
  const std::string dir = fresh_dir("bad_wave_speed"), cache = fresh_dir("bad_wave_speed_cache");
  std::filesystem::create_directories(cache);
  const std::string command = dem_with_cache(cache, dir);
  const auto run_dem = [&] { return ringfrag::testing::run_captured(command); };
  ASSERT_EQ(run_dem().status, 0);
  const std::string cache_file = cache + "/wave_speed.json";
  nlohmann::json good;
  std::ifstream(cache_file) >> good;
  // −1, and 1e308 (a positive number, but no wave speed: the run used to end with status 1 and
  // an instability blamed on run.dt_safety).
  for (const auto& [bad, text] :
       std::vector<std::pair<double, std::string>>{{-1.0, "(-1.0)"}, {1e308, "(1e+308)"}}) {
    store_changed_wave_speeds(cache, [bad = bad](double) { return bad; });
    const auto again = run_dem();
    EXPECT_EQ(again.status, 0) << again.output;
    EXPECT_TRUE(contains(again.output,
                         "is not a wave speed in [1e-12, 1e12] " + text + ": measuring again"))
        << again.output;
    nlohmann::json replaced;
    std::ifstream(cache_file) >> replaced;
    EXPECT_EQ(replaced, good);  // the measurement is deterministic
  }
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(cache);
}

// Before: a wave speed edited in the cache (0.5 for 0.925) was used as it stood: status 0 and
// every rate of the run 0.54 of what was asked. Now an entry that does not match the checksum it
// was stored with is measured again, said on one line, and replaced.
TEST(CampaignIdentity, AnEditedCachedWaveSpeedIsMeasuredAgain) {
  const std::string dir = fresh_dir("edited_wave_speed"), cache = fresh_dir("edited_cache");
  std::filesystem::create_directories(cache);
  const std::string command = dem_with_cache(cache, dir);
  ASSERT_EQ(ringfrag::testing::run_captured(command).status, 0);
  const std::string cache_file = cache + "/wave_speed.json";
  nlohmann::json good, edited;
  std::ifstream(cache_file) >> good;
  edited = good;
  for (auto& [key, value] : edited.items())
    if (key != "checksums") value = 0.5;  // the checksums left as they were
  std::ofstream(cache_file, std::ios::trunc) << edited.dump();
  const auto again = ringfrag::testing::run_captured(command);
  EXPECT_EQ(again.status, 0) << again.output;
  EXPECT_TRUE(contains(again.output, "does not match its checksum")) << again.output;
  nlohmann::json replaced;
  std::ifstream(cache_file) >> replaced;
  EXPECT_EQ(replaced, good);
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(cache);
}

// Before: a cache that could not be written failed silently (a fresh measurement every run).
TEST(CampaignIdentity, ACacheThatCannotBeWrittenSaysSoOnce) {
  const std::string dir = fresh_dir("unwritable_cache"), blocker = fresh_dir("cache_blocker");
  std::ofstream(blocker) << "a file where the cache directory's parent should be\n";
  const auto ran = ringfrag::testing::run_captured(
      "RINGFRAG_CACHE_DIR=" + blocker + "/cache " + RINGFRAG_BINARY +
      " dem --set ring.R=8 --set ring.thickness=0.3 --set run.t_max=1 --out " + dir);
  EXPECT_EQ(ran.status, 0) << ran.output;  // the run goes on with its measured value
  const std::string warning =
      "ringfrag: warning: cannot write the cache " + blocker + "/cache/wave_speed.json";
  const std::size_t first = ran.output.find(warning);
  EXPECT_NE(first, std::string::npos) << ran.output;
  EXPECT_EQ(ran.output.find(warning, first + 1), std::string::npos) << "said once\n" << ran.output;
  std::filesystem::remove_all(dir);
  std::filesystem::remove(blocker);
}

// Before: run_id 999 counted as a 13th of 12 runs; a line with another thickness or with fragment
// arrays of different lengths was stored as written.
TEST(CampaignIdentity, InvalidJournalLinesAreReportedAndTheirRunsRedone) {
  const std::string dir = fresh_dir("invalid_lines"), whole = fresh_dir("invalid_whole");
  ASSERT_EQ(run("sweep" + kSmall + " --out " + whole).status, 0);
  ASSERT_EQ(run("sweep" + kSmall + " --out " + dir).status, 0);
  std::vector<std::string> lines = lines_of(dir + "/journal.0.jsonl");
  ASSERT_EQ(lines.size(), 4u);
  for (std::size_t k = 1; k < lines.size(); ++k) {
    nlohmann::json j = nlohmann::json::parse(lines[k]);
    switch (j.at("run_id").get<int>()) {
      case 0:
        j["run_id"] = 999;
        break;
      case 1:
        j["thickness"] = 0.5;
        break;
      default:
        j["fragment_type"].push_back(0);
    }
    lines[k] = j.dump();
  }
  write_lines(dir + "/journal.0.jsonl", lines);
  std::filesystem::remove(dir + "/store.h5");  // it holds the runs as they were written first

  const auto analyzed = run("analyze " + dir);
  EXPECT_EQ(analyzed.status, 0) << analyzed.output;
  EXPECT_TRUE(contains(analyzed.output, "journal.0.jsonl: 3 invalid journal lines skipped"))
      << analyzed.output;
  EXPECT_TRUE(contains(analyzed.output, "0 of 3 runs done;")) << analyzed.output;

  const auto resumed = run("sweep" + kSmall + " --out " + dir);
  EXPECT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_TRUE(contains(resumed.output, "3 invalid journal lines skipped")) << resumed.output;
  EXPECT_TRUE(contains(resumed.output, "3 of 3 runs done;")) << resumed.output;
  EXPECT_EQ(lines_of(dir + "/journal.0.jsonl").size(), 7u) << "each run once more";
  // The redone runs are the runs of the campaign, bit for bit.
  ringfrag::Hdf5File a(whole + "/store.h5", ringfrag::Hdf5File::Mode::read);
  ringfrag::Hdf5File b(dir + "/store.h5", ringfrag::Hdf5File::Mode::read);
  EXPECT_EQ(a.read_integers("/runs/run_id"), b.read_integers("/runs/run_id"));
  EXPECT_EQ(a.read_doubles("/runs/thickness"), b.read_doubles("/runs/thickness"));
  EXPECT_EQ(a.read_doubles("/fragments/mass"), b.read_doubles("/fragments/mass"));
  EXPECT_EQ(a.read_integers("/fragments/type"), b.read_integers("/fragments/type"));
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(whole);
}

// Before: two sweeps started at once in one directory both ran everything.
TEST(CampaignIdentity, ASecondSweepIsRefusedWhileTheFirstRunsAndADeadOnesLockIsTakenOver) {
  const std::string dir = fresh_dir("lock");
  // Runs long enough (≈ 1 s each: t_min = t_max, so that no end rule shortens them) that the
  // first sweep is still running them when the second has started (a process start takes ≈ 1 s
  // here).
  const std::string many =
      kSmall + " --set sweep.realizations=12 --set run.t_max=250 --set run.t_min=250";
  const pid_t first = fork();
  if (first == 0) {
    execl("/bin/sh", "sh", "-c",
          (std::string("exec ") + RINGFRAG_BINARY + " sweep" + many + " --out " + dir +
           " > /dev/null 2>&1")
              .c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait for the first to have begun its runs (its journal exists: it holds the lock).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(2);
  while (!std::filesystem::exists(dir + "/journal.0.jsonl") &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const auto second = run("sweep" + many + " --out " + dir);
  int status = 0;
  const bool first_still_running = waitpid(first, &status, WNOHANG) == 0;
  EXPECT_EQ(second.status, 2) << second.output;
  EXPECT_TRUE(contains(second.output, "is in use: process " + std::to_string(first)))
      << second.output;
  ASSERT_TRUE(first_still_running) << "the first sweep ended before the second was tried";

  // Killed hard, the first leaves its lock file; the next sweep takes it over and finishes.
  kill(first, SIGKILL);
  waitpid(first, &status, 0);
  ASSERT_TRUE(std::filesystem::exists(dir + "/.ringfrag.lock"));
  const auto resumed = run("sweep" + many + " --out " + dir);
  EXPECT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_TRUE(contains(resumed.output, "12 of 12 runs done;")) << resumed.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/.ringfrag.lock")) << "released at the end";
  std::filesystem::remove_all(dir);
}

// A lock file naming a process that no longer exists (no flock held on it) is taken over.
TEST(CampaignIdentity, AStaleLockFileIsTakenOver) {
  const std::string dir = fresh_dir("stale_lock");
  std::filesystem::create_directories(dir);
  const pid_t gone = fork();
  if (gone == 0) _exit(0);
  waitpid(gone, nullptr, 0);
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  std::ofstream(dir + "/.ringfrag.lock")
      << nlohmann::json{{"host", host}, {"pid", static_cast<long>(gone)}}.dump() << "\n";
  const auto swept = run("sweep" + kSmall + " --out " + dir);
  EXPECT_EQ(swept.status, 0) << swept.output;
  EXPECT_TRUE(contains(swept.output, "3 of 3 runs done;")) << swept.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/.ringfrag.lock"));
  std::filesystem::remove_all(dir);
}

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// A finished campaign of kSmall in `dir`, and one of another ring (R = 9: another identity,
/// the same grid, so that its lines are valid records of the plan) in `other`.
void two_campaigns(const std::string& dir, const std::string& other) {
  ASSERT_EQ(run("sweep" + kSmall + " --out " + dir).status, 0);
  ASSERT_EQ(run("sweep" + kSmall + " --set ring.R=9 --out " + other).status, 0);
}

}  // namespace

// Before: a line of another campaign's journal (same thickness, rate, realisation and seed)
// appended to journal.0.jsonl, or that whole journal saved as journal.1.jsonl, was taken by
// `analyze` without a word and changed the tables; in an empty campaign it made `sweep` skip the
// run and use the other ring's result.
TEST(CampaignIdentity, LinesAndJournalsOfAnotherCampaignAreIgnoredWithALine) {
  const std::string dir = fresh_dir("foreign_lines"), other = fresh_dir("foreign_other");
  two_campaigns(dir, other);
  const std::string points = read_text(dir + "/tables/points.csv");
  const std::vector<std::string> foreign = lines_of(other + "/journal.0.jsonl");
  ASSERT_EQ(foreign.size(), 4U);
  std::vector<std::string> own = lines_of(dir + "/journal.0.jsonl");
  std::vector<std::string> appended = own;
  appended.push_back(foreign[1]);  // run 0 of the other ring
  write_lines(dir + "/journal.0.jsonl", appended);
  std::filesystem::copy_file(other + "/journal.0.jsonl", dir + "/journal.1.jsonl");

  const auto analyzed = run("analyze " + dir);
  EXPECT_EQ(analyzed.status, 0) << analyzed.output;
  EXPECT_TRUE(contains(analyzed.output,
                       "journal.0.jsonl: 1 journal line of another campaign ignored (campaign "))
      << analyzed.output;
  EXPECT_TRUE(contains(analyzed.output, "journal.1.jsonl: 3 journal lines of another campaign"))
      << analyzed.output;
  EXPECT_TRUE(contains(analyzed.output, "3 of 3 runs done")) << analyzed.output;
  EXPECT_EQ(read_text(dir + "/tables/points.csv"), points) << "the tables are the campaign's own";

  // An empty campaign (its header only) with the other ring's run 0 appended: the sweep runs run
  // 0 itself, and says why.
  std::filesystem::remove(dir + "/journal.1.jsonl");
  std::filesystem::remove(dir + "/store.h5");
  write_lines(dir + "/journal.0.jsonl", {own[0], foreign[1]});
  const auto swept = run("sweep" + kSmall + " --out " + dir);
  EXPECT_EQ(swept.status, 0) << swept.output;
  EXPECT_TRUE(contains(swept.output, "1 journal line of another campaign ignored")) << swept.output;
  EXPECT_TRUE(contains(swept.output, "3 of 3 runs done")) << swept.output;
  EXPECT_EQ(read_text(dir + "/tables/points.csv"), points) << "run 0 is this ring's again";
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(other);
}

// Before: a journal line edited after it was written (a mass ×10) was used as it was.
TEST(CampaignIdentity, AnEditedJournalLineFailsItsChecksumAndItsRunIsDoneAgain) {
  const std::string dir = fresh_dir("edited_line");
  ASSERT_EQ(run("sweep" + kSmall + " --out " + dir).status, 0);
  const std::string points = read_text(dir + "/tables/points.csv");
  std::vector<std::string> lines = lines_of(dir + "/journal.0.jsonl");
  ASSERT_EQ(lines.size(), 4U);
  const std::size_t at = lines[2].find("\"fragment_mass\":[");
  ASSERT_NE(at, std::string::npos);
  lines[2].insert(at + std::string("\"fragment_mass\":[").size(), "1");  // 0.93 → 10.93
  write_lines(dir + "/journal.0.jsonl", lines);
  std::filesystem::remove(dir + "/store.h5");

  const auto analyzed = run("analyze " + dir);
  EXPECT_EQ(analyzed.status, 0) << analyzed.output;
  EXPECT_TRUE(contains(analyzed.output,
                       "1 invalid journal line skipped (the first, line 3: its "
                       "checksum does not match"))
      << analyzed.output;
  EXPECT_TRUE(contains(analyzed.output, "2 of 3 runs done")) << analyzed.output;

  const auto resumed = run("sweep" + kSmall + " --out " + dir);
  EXPECT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_TRUE(contains(resumed.output, "3 of 3 runs done")) << resumed.output;
  EXPECT_EQ(read_text(dir + "/tables/points.csv"), points) << "the run done again, as it was";
  std::filesystem::remove_all(dir);
}

// Before: a store.h5 of another campaign was merged into the analysis.
TEST(CampaignIdentity, AStoreOfAnotherCampaignIsNotRead) {
  const std::string dir = fresh_dir("foreign_store"), other = fresh_dir("foreign_store_other");
  two_campaigns(dir, other);
  const std::string points = read_text(dir + "/tables/points.csv");
  std::filesystem::copy_file(other + "/store.h5", dir + "/store.h5",
                             std::filesystem::copy_options::overwrite_existing);
  // Its journal cut to the header and one run: the store would otherwise fill the other two.
  const std::vector<std::string> lines = lines_of(dir + "/journal.0.jsonl");
  write_lines(dir + "/journal.0.jsonl", {lines[0], lines[1]});
  const auto analyzed = run("analyze " + dir);
  EXPECT_EQ(analyzed.status, 0) << analyzed.output;
  EXPECT_TRUE(contains(analyzed.output, "store.h5: a store of another campaign ignored"))
      << analyzed.output;
  EXPECT_TRUE(contains(analyzed.output, "1 of 3 runs done")) << analyzed.output;
  EXPECT_NE(read_text(dir + "/tables/points.csv"), points);
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(other);
}

// Before: a store.h5 with 50 bytes flipped ended `analyze` with status 1 and HDF5's own words
// ("no dataset /runs/run_id", once "cannot create std::vector larger than max_size()"). Now it is
// the campaign's input: status 2 naming the file, the reason, and what to do — which works.
TEST(CampaignIdentity, AGarbledStoreIsRefusedNamingItAndWhatToDo) {
  const std::string dir = fresh_dir("garbled_store");
  ASSERT_EQ(run("sweep" + kSmall + " --out " + dir).status, 0);
  const std::string store = dir + "/store.h5";
  std::string bytes = read_text(store);
  ASSERT_GT(bytes.size(), 1000u);
  for (std::size_t k = 0; k < 50; ++k) bytes[(k * 7919 + 512) % bytes.size()] ^= 0x5a;
  std::ofstream(store, std::ios::binary | std::ios::trunc) << bytes;
  const auto analyzed = run("analyze " + dir);
  EXPECT_EQ(analyzed.status, 2) << analyzed.output;
  EXPECT_TRUE(contains(analyzed.output, "ringfrag: error: " + store + ": ")) << analyzed.output;
  EXPECT_TRUE(contains(analyzed.output, "remove it: the sweep writes it again from the journals"))
      << analyzed.output;
  std::filesystem::remove(store);
  const auto resumed = run("sweep" + kSmall + " --out " + dir);
  EXPECT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_TRUE(contains(resumed.output, "3 of 3 runs done")) << resumed.output;
  EXPECT_TRUE(std::filesystem::exists(store));
  std::filesystem::remove_all(dir);
}

// Before: sweep.toml edited to two rates instead of four: `analyze` said "12 of 8 runs done" and
// a point showed another point's fragments.
TEST(CampaignIdentity, AnEditedSweepTomlIsRefusedByTheAnalysisAndTheSweep) {
  const std::string dir = fresh_dir("edited_toml");
  ASSERT_EQ(run("sweep" + kSmall + " --out " + dir).status, 0);
  std::string text = read_text(dir + "/sweep.toml");
  const std::size_t at = text.find("realizations = 3");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, std::string("realizations = 3").size(), "realizations = 2");
  std::ofstream(dir + "/sweep.toml", std::ios::trunc) << text;

  const auto analyzed = run("analyze " + dir);
  EXPECT_EQ(analyzed.status, 2) << analyzed.output;
  EXPECT_TRUE(contains(analyzed.output, dir + "/sweep.toml: was changed after the campaign began"))
      << analyzed.output;
  const auto swept = run("sweep " + dir + "/sweep.toml --set sweep.workers=1 --out " + dir);
  EXPECT_EQ(swept.status, 2) << swept.output;
  EXPECT_TRUE(contains(swept.output, "was changed after the campaign began")) << swept.output;
  std::filesystem::remove_all(dir);
}

// Before: `analyze` on a run's directory said "sweep.toml missing".
TEST(CampaignIdentity, AnalyzingARunsDirectorySaysWhatItHolds) {
  const std::string dir = fresh_dir("run_dir");
  ASSERT_EQ(
      run("dem --set ring.R=8 --set ring.thickness=0.3 --set run.t_max=1 --out " + dir).status, 0);
  const auto analyzed = run("analyze " + dir);
  EXPECT_EQ(analyzed.status, 2) << analyzed.output;
  EXPECT_TRUE(contains(analyzed.output, dir + ": holds a run (.ringfrag), not a campaign"))
      << analyzed.output;
  std::filesystem::remove_all(dir);
}
