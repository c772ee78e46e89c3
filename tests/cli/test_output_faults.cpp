// SPDX-License-Identifier: GPL-3.0-or-later
// Output under failure (docs/output.md): a write that fails — injected at every file a command
// writes with the test hook RINGFRAG_FAIL_WRITE, as on a full disk — stops the command with
// status 1 and one line naming the file, never a crash, and leaves no corrupt, half-new or
// temporary file behind. A run that fails leaves its directory as the previous run
// left it; a directory is owned by one kind of result (a run is refused a campaign's directory
// and the other way round).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "ringfrag/common/hdf5_file.hpp"
#include "support/ringfrag_cli.hpp"

namespace {

namespace fs = std::filesystem;
using ringfrag::testing::CliResult;

const std::string kSmall =
    " --set ring.R=8 --set ring.thickness=0.3 --set run.t_max=2 --set run.t_min=0"
    " --set run.threads=1";
// A tiny campaign: two runs.
const std::string kCampaign = kSmall +
                              " --set 'sweep.thicknesses=[0.3]' --set 'sweep.strain_rates=[0.05,2]'"
                              " --set sweep.realizations=1 --set sweep.workers=1";

std::string fresh_dir(const std::string& name) {
  return ringfrag::testing::scratch_dir("faults", name);
}

/// Every regular file under `dir` (relative path → bytes).
using Snapshot = std::map<std::string, std::string>;
Snapshot snapshot(const std::string& dir) {
  Snapshot files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    files[fs::relative(e.path(), dir).string()] = bytes.str();
  }
  return files;
}

/// A campaign's files as results: its summary.json without the provenance (the date of the
/// analysis that wrote it), every other file byte for byte.
Snapshot campaign_results(const std::string& dir) {
  Snapshot files = snapshot(dir);
  if (const auto it = files.find("summary.json"); it != files.end()) {
    nlohmann::json summary = nlohmann::json::parse(it->second);
    summary.erase("provenance");
    it->second = summary.dump();
  }
  return files;
}

/// Paths under `dir` that are temporaries (a name with ".tmp": files and the run's stage).
std::vector<std::string> temporaries(const std::string& dir) {
  std::vector<std::string> found;
  if (!fs::exists(dir)) return found;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos)
      found.push_back(e.path().string());
  return found;
}

/// Runs ringfrag with RINGFRAG_FAIL_WRITE=<fail> (none if empty).
CliResult run_failing(const std::string& fail, const std::string& args) {
  if (!fail.empty()) setenv("RINGFRAG_FAIL_WRITE", fail.c_str(), 1);
  CliResult r = ringfrag::testing::run_ringfrag_captured(args);
  unsetenv("RINGFRAG_FAIL_WRITE");
  return r;
}

std::vector<std::string> lines_with(const std::string& text, const std::string& word) {
  std::vector<std::string> found;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.find(word) != std::string::npos) found.push_back(line);
  return found;
}

/// The failed write of `file`: status 1 (not a crash, ≥ 128), exactly one line of failure and
/// it names the file and the reason, and no temporary is left in `dir`.
void expect_failed_write(const CliResult& r, const std::string& file, const std::string& dir,
                         const std::string& reason = "No space left on device") {
  EXPECT_EQ(r.status, 1) << file << "\n" << r.output;
  const auto failures = lines_with(r.output, "ringfrag: failed");
  ASSERT_EQ(failures.size(), 1u) << file << "\n" << r.output;
  EXPECT_NE(failures[0].find("cannot write " + file + ": " + reason), std::string::npos)
      << failures[0];
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{}) << file;
}

/// The files a command wrote into a fresh directory, the marker included.
std::vector<std::string> names(const Snapshot& s) {
  std::vector<std::string> n;
  for (const auto& [name, bytes] : s) n.push_back(name);
  return n;
}

/// A result written together (run, mesh): a failure at any of its files leaves a fresh
/// directory holding at most its marker, and a directory with a previous result byte for byte
/// as that result left it.
void expect_result_all_or_nothing(const std::string& command, const std::string& first,
                                  const std::string& second, const std::string& name) {
  const std::string reference = fresh_dir(name + "_reference");
  ASSERT_EQ(ringfrag::testing::run_ringfrag(command + second + " --out " + reference), 0);
  const Snapshot written = snapshot(reference);
  ASSERT_GE(written.size(), 4u);
  ASSERT_TRUE(written.count(".ringfrag"));
  for (const std::string& file : names(written)) {
    SCOPED_TRACE(file);
    // Into a fresh directory: nothing under a final name but, once claimed, the marker.
    const std::string fresh = fresh_dir(name + "_fresh");
    expect_failed_write(run_failing(fresh + "/" + file, command + second + " --out " + fresh),
                        fresh + "/" + file, fresh);
    for (const auto& [left, bytes] : snapshot(fresh)) {
      EXPECT_EQ(left, ".ringfrag");
      EXPECT_EQ(bytes, written.at(".ringfrag"));
    }
    // Over a previous result (another seed): every file keeps its bytes, none is added. (Its
    // marker is there already: not written again.)
    if (file == ".ringfrag") continue;
    const std::string previous = fresh_dir(name + "_previous");
    ASSERT_EQ(ringfrag::testing::run_ringfrag(command + first + " --out " + previous), 0);
    const Snapshot before = snapshot(previous);
    expect_failed_write(run_failing(previous + "/" + file, command + second + " --out " + previous),
                        previous + "/" + file, previous);
    EXPECT_EQ(snapshot(previous), before);
  }
}

const std::string kSeed1 = " --set lattice.seed=1", kSeed2 = " --set lattice.seed=2";

/// A complete file: JSON parses, HDF5 opens and reads, a PNG ends with its IEND chunk.
void expect_complete(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  if (ext == ".json") {
    EXPECT_TRUE(nlohmann::json::accept(bytes)) << path;
  } else if (ext == ".jsonl") {
    std::istringstream lines(bytes);
    for (std::string line; std::getline(lines, line);)
      EXPECT_TRUE(nlohmann::json::accept(line)) << path;
  } else if (ext == ".h5") {
    EXPECT_NO_THROW({
      ringfrag::Hdf5File h5(path, ringfrag::Hdf5File::Mode::read);
      (void)h5.read_string_attribute("/", "method");
    }) << path;
  } else if (ext == ".png") {
    ASSERT_GE(bytes.size(), 12u) << path;
    EXPECT_EQ(bytes.substr(bytes.size() - 8, 4), "IEND") << path;
  }
}

/// Removes this process's scratch directories when the tests end.
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    const std::string suffix = "_" + std::to_string(static_cast<long>(getpid()));
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(fs::temp_directory_path(), ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("ringfrag_faults_", 0) == 0 && name.size() > suffix.size() &&
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
        fs::remove_all(e.path(), ec);
    }
  }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

}  // namespace

TEST(OutputFaults, MeshFailedWriteLeavesNoFile) {
  expect_result_all_or_nothing("mesh" + kSmall, kSeed2, kSeed1, "mesh");
}

TEST(OutputFaults, DemFailedWriteLeavesDirectoryAsItWas) {
  expect_result_all_or_nothing("dem" + kSmall, kSeed2, kSeed1, "dem");
}

#ifdef RINGFRAG_HAVE_FEM
TEST(OutputFaults, FemFailedWriteLeavesDirectoryAsItWas) {
  expect_result_all_or_nothing("fem" + kSmall + " --set ring.R=5", kSeed2, kSeed1, "fem");
}
#endif

// A sweep writes file by file: at a failure each file of the campaign is complete or absent,
// and running the sweep again completes the campaign and its analysis.
TEST(OutputFaults, SweepFailedWriteLeavesCompleteFilesAndResumes) {
  const std::string reference = fresh_dir("sweep_reference");
  ASSERT_EQ(ringfrag::testing::run_ringfrag("sweep" + kCampaign + " --out " + reference), 0);
  const Snapshot written = snapshot(reference);
  ASSERT_TRUE(written.count("store.h5"));
  ASSERT_TRUE(written.count("summary.json"));
  for (const std::string& file : names(written)) {
    if (file.rfind("journal.", 0) == 0) continue;  // appended line by line, not a whole file
    // Drawn by the Python figure script after the tables, with the same hook and temporary
    // names (tests/python/test_figures.py): a figure that cannot be written costs the figures.
    if (file.rfind("plots/", 0) == 0) continue;
    SCOPED_TRACE(file);
    const std::string dir = fresh_dir("sweep");
    expect_failed_write(run_failing(dir + "/" + file, "sweep" + kCampaign + " --out " + dir),
                        dir + "/" + file, dir);
    for (const auto& [left, bytes] : snapshot(dir)) {
      EXPECT_NE(left, file);
      expect_complete(dir + "/" + left);
    }
    ASSERT_EQ(ringfrag::testing::run_ringfrag("sweep" + kCampaign + " --out " + dir), 0);
    EXPECT_EQ(ringfrag::testing::run_ringfrag("analyze " + dir), 0);
    EXPECT_EQ(names(snapshot(dir)), names(written));
  }
}

// The analysis rewrites its files one by one; as it is deterministic, a failure at any of them
// leaves the campaign directory byte for byte as the complete analysis before it (all but the
// date of the writing in summary.json's provenance).
TEST(OutputFaults, AnalyzeFailedWriteLeavesCampaignAsItWas) {
  const std::string dir = fresh_dir("analyze");
  ASSERT_EQ(ringfrag::testing::run_ringfrag("sweep" + kCampaign + " --out " + dir), 0);
  ASSERT_EQ(ringfrag::testing::run_ringfrag("analyze " + dir), 0);
  const Snapshot before = campaign_results(dir);
  std::size_t analysis_files = 0;
  for (const std::string& file : names(before)) {
    if (file == "summary.json" || file.rfind("tables/", 0) == 0)
      ++analysis_files;
    else
      continue;
    SCOPED_TRACE(file);
    expect_failed_write(run_failing(dir + "/" + file, "analyze " + dir), dir + "/" + file, dir);
    EXPECT_EQ(campaign_results(dir), before);
  }
  EXPECT_GE(analysis_files, 3u);
}

// A completed run, then one that fails at its last file: the directory is the first run's,
// byte for byte (before, the new config.toml stood beside the old results). A completed second
// run replaces every file.
TEST(OutputFaults, FailedRunLeavesNoStaleMix) {
  const std::string dir = fresh_dir("stale");
  ASSERT_EQ(ringfrag::testing::run_ringfrag("dem" + kSmall + kSeed1 + " --out " + dir), 0);
  const Snapshot first = snapshot(dir);
  for (const char* last : {"summary.json", "fragments.png", "run.h5"}) {
    const CliResult r = run_failing(dir + "/" + last, "dem" + kSmall + kSeed2 + " --out " + dir);
    expect_failed_write(r, dir + "/" + last, dir);
    EXPECT_EQ(snapshot(dir), first) << last;
  }
  // A refused configuration leaves it too.
  EXPECT_EQ(
      ringfrag::testing::run_ringfrag("dem" + kSmall + " --set ring.thickness=2 --out " + dir), 2);
  EXPECT_EQ(snapshot(dir), first);
  ASSERT_EQ(ringfrag::testing::run_ringfrag("dem" + kSmall + kSeed2 + " --out " + dir), 0);
  const Snapshot second = snapshot(dir);
  EXPECT_EQ(names(second), names(first));
  for (const auto& [name, bytes] : second)
    if (name != ".ringfrag") {
      EXPECT_NE(bytes, first.at(name)) << name;
    }
  EXPECT_NE(second.at("config.toml").find("seed = 2"), std::string::npos);
}

// A run never writes into a campaign's directory, nor a campaign into a run's: status 2 naming
// --out, the other's files untouched — also for directories written before the marker.
TEST(OutputFaults, DirectoryOwnedByOneKind) {
  const std::string campaign = fresh_dir("owned_campaign");
  ASSERT_EQ(ringfrag::testing::run_ringfrag("sweep" + kCampaign + " --out " + campaign), 0);
  const Snapshot campaign_files = snapshot(campaign);
  CliResult r = ringfrag::testing::run_ringfrag_captured("dem" + kSmall + " --out " + campaign);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--out: " + campaign + " holds a campaign (.ringfrag)"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(snapshot(campaign), campaign_files);
  // Without the marker the campaign is recognised by sweep.toml.
  fs::remove(campaign + "/.ringfrag");
  r = ringfrag::testing::run_ringfrag_captured("mesh" + kSmall + " --out " + campaign);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("holds a campaign (sweep.toml)"), std::string::npos) << r.output;

  const std::string run = fresh_dir("owned_run");
  ASSERT_EQ(ringfrag::testing::run_ringfrag("dem" + kSmall + " --out " + run), 0);
  const Snapshot run_files = snapshot(run);
  EXPECT_EQ(run_files.at(".ringfrag"), "run\n");
  r = ringfrag::testing::run_ringfrag_captured("sweep" + kCampaign + " --out " + run);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--out: " + run + " holds a run"), std::string::npos) << r.output;
  EXPECT_EQ(snapshot(run), run_files);
  fs::remove(run + "/.ringfrag");
  EXPECT_EQ(ringfrag::testing::run_ringfrag("sweep" + kCampaign + " --out " + run), 2);
}
