// SPDX-License-Identifier: GPL-3.0-or-later
// Ctrl-C and SIGTERM as a user or a batch system sends them (common/interruption.hpp): honoured
// within a second everywhere — at start-up, during the set-up that does not poll (meshing, the
// wave-speed probe, gmsh), in a campaign — with status 130 and one line saying so.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/ringfrag_cli.hpp"

namespace {

struct SignalledRun {
  bool exited = false;  ///< ended by exit() (not killed by the signal)
  int status = -1;
  double seconds_to_exit = -1;  ///< from the signal to the end of the process
  std::string output;           ///< stdout and stderr
};

/// Starts `ringfrag ARGS` with stdout and stderr into the file `log` (and RINGFRAG_CACHE_DIR =
/// `cache_dir` when given, so that set-up work is not read from a cache); returns its pid.
pid_t start_logged(const std::vector<std::string>& args, const std::string& log,
                   const std::string& cache_dir = {}) {
  const pid_t child = fork();
  if (child == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    if (!cache_dir.empty()) setenv("RINGFRAG_CACHE_DIR", cache_dir.c_str(), 1);
    std::vector<char*> argv{const_cast<char*>(RINGFRAG_BINARY)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(RINGFRAG_BINARY, argv.data());
    _exit(127);
  }
  return child;
}

/// Starts `ringfrag ARGS` (start_logged), sends `signal` after `delay`, waits for the end.
SignalledRun run_and_signal(const std::vector<std::string>& args, std::chrono::milliseconds delay,
                            int signal, const std::string& cache_dir = {}) {
  const std::string log = ringfrag::testing::scratch_dir("interruption", "log");
  const pid_t child = start_logged(args, log, cache_dir);
  std::this_thread::sleep_for(delay);
  kill(child, signal);
  const auto sent = std::chrono::steady_clock::now();
  int raw = 0;
  waitpid(child, &raw, 0);
  SignalledRun r;
  r.seconds_to_exit =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  r.exited = WIFEXITED(raw);
  r.status = r.exited ? WEXITSTATUS(raw) : -1;
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  r.output = text.str();
  std::filesystem::remove(log);
  return r;
}

/// Status 130, within `limit` seconds of the signal, with a line that says so. The limit is the
/// 1 s grace period plus the time a loaded 2-core machine needs to end a process that holds a
/// few hundred MB (page release) — not a performance figure.
void expect_interrupted(const SignalledRun& r, double limit) {
  EXPECT_TRUE(r.exited) << "killed by the signal instead of exiting\n" << r.output;
  EXPECT_EQ(r.status, 130) << r.output;
  EXPECT_LT(r.seconds_to_exit, limit) << r.output;
  EXPECT_NE(r.output.find("interrupted"), std::string::npos) << r.output;
}

void expect_no_final_results(const std::string& dir) {
  EXPECT_FALSE(std::filesystem::exists(dir + "/run.h5"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/summary.json"));
  if (!std::filesystem::exists(dir)) return;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir))
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
}

}  // namespace

// A signal in the first moments of the process — while its libraries are still being loaded,
// before any run or set-up began — is no death with 143: the launcher has blocked it, and the
// program takes it as soon as it starts.
TEST(Interruption, SignalAtStartUpExitsWith130) {
  // A DEM run starts in a few tens of milliseconds (no FEM stack, no MPI: docs/architecture.md,
  // "Plugins"): the signals land in the start-up, the meshing and the set-up, and the time loop
  // of a ring (R = 60, ~1 s) long enough that none lands after the run's end.
  const std::string dir = ringfrag::testing::scratch_dir("interruption", "start");
  for (const int delay_ms : {20, 50, 200, 500}) {
    const SignalledRun r = run_and_signal({"dem", "--set", "ring.R=60", "--out", dir},
                                          std::chrono::milliseconds(delay_ms), SIGTERM);
    expect_interrupted(r, 5.0);
    expect_no_final_results(dir);
  }
  std::filesystem::remove_all(dir);
}

// Building the Voronoi mesh of a large disc (CGAL, which cannot poll) is ended by the grace
// period: the process exits by itself, with 130, about a second after the signal.
TEST(Interruption, MeshingThatCannotPollEndsWithinTheGracePeriod) {
  const std::string dir = ringfrag::testing::scratch_dir("interruption", "mesh");
  const SignalledRun r =
      run_and_signal({"mesh", "--set", "ring.R=300", "--set", "ring.thickness=1", "--out", dir},
                     std::chrono::milliseconds(700), SIGINT);
  expect_interrupted(r, 4.0);
  EXPECT_FALSE(std::filesystem::exists(dir + "/mesh.h5"));
  std::filesystem::remove_all(dir);
}

// A campaign given SIGTERM stops its runs at their next step, says what it keeps and exits with
// 130 (it used to end with 143 and no word, then with the run's "no results written").
TEST(Interruption, SweepStopsWith130) {
  const std::string dir = ringfrag::testing::scratch_dir("interruption", "sweep");
  const std::vector<std::string> common{"--set", "ring.R=8",
                                        "--set", "ring.thickness=0.3",
                                        "--set", "run.t_min=50000",
                                        "--set", "sweep.realizations=1",
                                        "--set", "sweep.strain_rates=[0.5]",
                                        "--set", "sweep.thicknesses=[0.3]",
                                        "--set", "sweep.workers=1"};
  std::vector<std::string> args{"sweep"};
  args.insert(args.end(), common.begin(), common.end());
  for (const char* extra : {"--set", "run.t_max=100000", "--out"}) args.emplace_back(extra);
  args.push_back(dir);
  const SignalledRun r = run_and_signal(args, std::chrono::milliseconds(2500), SIGTERM);
  expect_interrupted(r, 4.0);
  // What it keeps and how to go on, not the run's "no results written" (it said that while the
  // finished runs were kept).
  EXPECT_NE(r.output.find("interrupted: 0 of 1 runs of the campaign are kept in the journals of"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("the same command continues it"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("no results written"), std::string::npos) << r.output;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
  std::filesystem::remove_all(dir);
}

// Before: `ringfrag plot DIR` given SIGTERM exited while its figure script kept running (its
// parent gone), writing figures 40 s later and leaving *.tmp files. The stop is forwarded to the
// script, which removes its temporaries; the command exits with 130 and says the figures are
// not drawn.
TEST(Interruption, PlotStopsItsFigureScriptWithIt) {
  const std::string dir = ringfrag::testing::scratch_dir("interruption", "plot");
  ASSERT_EQ(ringfrag::testing::run_ringfrag(
                "sweep --set ring.R=8 --set ring.thickness=0.3 --set run.t_max=2 --set "
                "'sweep.thicknesses=[0.3]' --set 'sweep.strain_rates=[0.05,0.5]' --set "
                "sweep.realizations=2 --set sweep.workers=1 --out " +
                dir),
            0);
  const std::string log = ringfrag::testing::scratch_dir("interruption", "plot_log");
  const pid_t plot = start_logged({"plot", dir}, log);
  // Its script: the child process of `plot` (found in /proc), once it has started.
  pid_t script = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (script == 0 && std::chrono::steady_clock::now() < deadline) {
    std::ifstream children("/proc/" + std::to_string(plot) + "/task/" + std::to_string(plot) +
                           "/children");
    children >> script;
    if (script == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_NE(script, 0) << "plot started no script";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // into its imports or drawing
  kill(plot, SIGTERM);
  int raw = 0;
  waitpid(plot, &raw, 0);
  // The script ends with it (it is reaped by init once its parent is gone). It takes the signal
  // between two bytecodes, so an import of matplotlib's C extensions holds it up: up to 10 s on a
  // machine loaded by the rest of the suite (a bound on waiting, not a performance figure).
  bool script_gone = false;
  for (int k = 0; k < 1000 && !script_gone; ++k) {
    std::ifstream stat("/proc/" + std::to_string(script) + "/stat");
    std::string pid, name, state;
    stat >> pid >> name >> state;
    script_gone = !stat || state == "Z" || state == "X";
    if (!script_gone) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::ifstream in(log);
  const std::string output((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(WIFEXITED(raw)) << output;
  EXPECT_EQ(WEXITSTATUS(raw), 130) << output;
  EXPECT_TRUE(script_gone) << "the figure script outlived plot";
  EXPECT_NE(output.find("interrupted while drawing the figures"), std::string::npos) << output;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir))
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
  std::filesystem::remove(log);
  std::filesystem::remove_all(dir);
}

// A stop that comes once the run has finished, while its results are being written (here a
// disc of R = 120 with 40 snapshots: about 1.5 s of output, more than the 1 s grace period),
// would lose the run: it used to end with 130 and "no results written" when the writing took
// longer than the grace period, and with 0 and no word when it did not. The results are now
// written within the longer grace period of a checkpoint, complete, and the stop is said to
// have come too late (status 0: the run is there).
TEST(Interruption, AStopWhileAFinishedRunIsWrittenKeepsItsResults) {
  const std::string dir = ringfrag::testing::scratch_dir("interruption", "finished");
  std::filesystem::remove_all(dir);
  const std::string log = ringfrag::testing::scratch_dir("interruption", "finished_log");
  const pid_t run =
      start_logged({"dem", "--set", "ring.R=120", "--set", "ring.thickness=1", "--set",
                    "run.t_max=0.05", "--set", "run.t_min=0", "--set", "run.snapshots=40", "--set",
                    "run.output_interval=0.00125", "--out", dir},
                   log);
  // The stage of the results (common/output_dir.hpp) exists only while they are written.
  const std::string stage = dir + "/.stage.tmp";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!std::filesystem::exists(stage) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_TRUE(std::filesystem::exists(stage)) << "no results were being written";
  kill(run, SIGTERM);
  int raw = 0;
  waitpid(run, &raw, 0);
  std::ifstream in(log);
  const std::string output((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(WIFEXITED(raw)) << output;
  EXPECT_EQ(WEXITSTATUS(raw), 0) << output;
  EXPECT_NE(output.find("SIGTERM came after the run had finished"), std::string::npos) << output;
  for (const char* f : {"run.h5", "run.xdmf", "summary.json", "config.toml", "fragments.png"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f << "\n" << output;
  EXPECT_FALSE(std::filesystem::exists(stage));
  std::filesystem::remove(log);
  std::filesystem::remove_all(dir);
}

#ifdef RINGFRAG_HAVE_FEM
// The FEM's set-up — gmsh and the wave-speed probe on a fine mesh — used to ignore SIGTERM for
// 30–90 s. A fresh cache directory makes sure the probe runs.
TEST(Interruption, FemSetUpHonoursSigtermWithinASecond) {
  const std::string dir = ringfrag::testing::scratch_dir("interruption", "fem");
  const std::string cache = ringfrag::testing::scratch_dir("interruption", "fem_cache");
  for (const int delay_ms : {400, 1500, 3000}) {
    const SignalledRun r =
        run_and_signal({"fem", "--set", "ring.R=4", "--set", "ring.thickness=0.3", "--set",
                        "fem.elements_per_edge=64", "--out", dir},
                       std::chrono::milliseconds(delay_ms), SIGTERM, cache);
    expect_interrupted(r, 4.0);
    expect_no_final_results(dir);
  }
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(cache);
}
#endif
