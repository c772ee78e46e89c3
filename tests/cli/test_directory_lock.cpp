// SPDX-License-Identifier: GPL-3.0-or-later
// One writer per output directory (docs/output.md, "One writer per directory"): every command
// that writes --out DIR holds DIR/.ringfrag.lock until its results are published, and a second
// writer is refused with status 2 naming the owner — before it has done any work — instead of
// mixing its files with the first's.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "ringfrag/common/directory_lock.hpp"
#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "support/ringfrag_cli.hpp"

namespace {

using ringfrag::DirectoryLock;

std::string fresh_dir(const std::string& name) {
  return ringfrag::testing::scratch_dir("directory_lock", name);
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(DirectoryLock, ASecondHolderIsRefusedNamingTheFirstAndTheFileGoesWithTheLock) {
  const std::string dir = fresh_dir("in_process");
  std::filesystem::create_directories(dir);
  {
    const DirectoryLock first(dir, "a run");
    EXPECT_TRUE(first.held());
    const nlohmann::json owner = read_json(dir + "/" + DirectoryLock::kFileName);
    EXPECT_EQ(owner.at("pid").get<long>(), static_cast<long>(getpid()));
    EXPECT_EQ(owner.at("writes").get<std::string>(), "a run");
    // flock(2) locks belong to the open file: a second open in this process conflicts too.
    try {
      const DirectoryLock second(dir, "a mesh");
      ADD_FAILURE() << "the second lock was granted";
    } catch (const ringfrag::ConfigError& e) {
      EXPECT_EQ(e.key(), "--out");
      EXPECT_TRUE(contains(e.what(), "is in use: process " + std::to_string(getpid()))) << e.what();
      EXPECT_TRUE(contains(e.what(), "is writing a run into it")) << e.what();
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/" + DirectoryLock::kFileName));
  const DirectoryLock again(dir, "a mesh");  // released: free for the next writer
  EXPECT_TRUE(again.held());
  std::filesystem::remove_all(dir);
}

TEST(DirectoryLock, AMovedLockIsHeldOnceAndReleasedOnce) {
  const std::string dir = fresh_dir("moved");
  std::filesystem::create_directories(dir);
  DirectoryLock outer;
  EXPECT_FALSE(outer.held());
  {
    DirectoryLock inner(dir, "a campaign");
    outer = std::move(inner);
    EXPECT_FALSE(inner.held());  // NOLINT(bugprone-use-after-move): the moved-from state
  }
  EXPECT_TRUE(outer.held());
  EXPECT_TRUE(std::filesystem::exists(dir + "/" + DirectoryLock::kFileName))
      << "the moved-from lock released nothing";
  EXPECT_THROW(DirectoryLock(dir, "a run"), ringfrag::ConfigError);
  outer = DirectoryLock();
  EXPECT_FALSE(std::filesystem::exists(dir + "/" + DirectoryLock::kFileName));
  std::filesystem::remove_all(dir);
}

TEST(DirectoryLock, ClaimingADirectoryTakesItsLockBeforeLookingAtIt) {
  const std::string dir = fresh_dir("claim");
  const DirectoryLock held = ringfrag::claim_output_dir(dir, ringfrag::OutputKind::run);
  EXPECT_TRUE(held.held());
  // Another kind into the same directory: refused for the lock, not for the marker (the owner
  // may be about to write either).
  try {
    (void)ringfrag::claim_output_dir(dir, ringfrag::OutputKind::mesh);
    ADD_FAILURE() << "claimed twice";
  } catch (const ringfrag::ConfigError& e) {
    EXPECT_TRUE(contains(e.what(), "is in use")) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// Every command that writes a directory is refused while another process holds it, with status
// 2, the owner named, and nothing of its own written (each is refused before its work: the
// calibration's measurement, the comparison's campaigns).
TEST(DirectoryLock, EveryWritingCommandIsRefusedWhileAnotherProcessWritesItsDirectory) {
  const std::string small = " --set ring.R=8 --set ring.thickness=0.3 --set run.t_max=2";
  const std::string grid =
      " --set 'sweep.thicknesses=[0.3]' --set 'sweep.strain_rates=[0.05]'"
      " --set sweep.realizations=1 --set sweep.workers=1";
  const std::vector<std::pair<std::string, std::string>> commands = {
      {"run", "run" + small},
      {"dem", "dem" + small},
      {"mesh", "mesh" + small},
      {"calibrate", "calibrate"},
      {"sweep", "sweep" + small + grid},
      {"compare", "compare" + small + grid},
  };
  for (const auto& [name, args] : commands) {
    const std::string dir = fresh_dir("held_" + name);
    std::filesystem::create_directories(dir);
    const DirectoryLock held(dir, "a test's files");
    const auto start = std::chrono::steady_clock::now();
    const auto refused = ringfrag::testing::run_ringfrag_captured(args + " --out " + dir);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(refused.status, 2) << name << ": " << refused.output;
    EXPECT_TRUE(contains(refused.output, "--out: " + dir + " is in use: process " +
                                             std::to_string(getpid()) + " on "))
        << name << ": " << refused.output;
    EXPECT_TRUE(contains(refused.output, "is writing a test's files into it")) << refused.output;
    // Nothing but the lock itself: no marker, no configuration, no journal.
    std::size_t entries = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      EXPECT_EQ(entry.path().filename().string(), DirectoryLock::kFileName)
          << name << " wrote " << entry.path();
      ++entries;
    }
    EXPECT_EQ(entries, 1U) << name;
    // Refused up front (a process start is well under this; the work would take longer).
    EXPECT_LT(seconds, 30.0) << name;
    std::filesystem::remove_all(dir);
  }
}

// The reliability battery's case: two runs started into one --out. The second is refused while
// the first runs, and the first's results are whole and its own.
TEST(DirectoryLock, TwoRunsIntoOneDirectoryOneIsRefusedAndTheOthersResultIsIntact) {
  const std::string dir = fresh_dir("two_runs");
  // ≈ 1–2 s of run (t_min = t_max: no end rule shortens it), longer than a process start.
  const std::string first_args =
      "dem --set ring.R=8 --set ring.thickness=0.3 --set run.t_max=250 --set run.t_min=250 "
      "--set load.strain_rate=0.004 --set lattice.seed=3 --out " +
      dir;
  const pid_t first = fork();
  if (first == 0) {
    execl("/bin/sh", "sh", "-c",
          (std::string("exec ") + RINGFRAG_BINARY + " " + first_args + " > /dev/null 2>&1").c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const std::string lock_file = dir + "/" + DirectoryLock::kFileName;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(2);
  while (!std::filesystem::exists(lock_file) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const auto second = ringfrag::testing::run_ringfrag_captured(
      "dem --set ring.R=8 --set ring.thickness=0.3 --set run.t_max=2 --set load.strain_rate=0.05 "
      "--set lattice.seed=7 --out " +
      dir);
  int status = 0;
  const bool first_still_running = waitpid(first, &status, WNOHANG) == 0;
  EXPECT_EQ(second.status, 2) << second.output;
  EXPECT_TRUE(contains(second.output, "is in use: process " + std::to_string(first)))
      << second.output;
  EXPECT_TRUE(contains(second.output, "is writing a run into it")) << second.output;
  ASSERT_TRUE(first_still_running) << "the first run ended before the second was tried";
  waitpid(first, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  // The first's files, all of them: summary.json and config.toml agree on its rate and seed.
  const nlohmann::json summary = read_json(dir + "/summary.json");
  EXPECT_DOUBLE_EQ(summary.at("strain_rate_normalized").get<double>(), 0.004);
  std::ifstream config(dir + "/config.toml");
  const std::string text((std::istreambuf_iterator<char>(config)), {});
  EXPECT_TRUE(contains(text, "seed = 3")) << text;
  EXPECT_FALSE(contains(text, "seed = 7")) << text;
  EXPECT_TRUE(std::filesystem::exists(dir + "/run.h5"));
  EXPECT_FALSE(std::filesystem::exists(lock_file)) << "released when the run ended";
  std::filesystem::remove_all(dir);
}

}  // namespace
