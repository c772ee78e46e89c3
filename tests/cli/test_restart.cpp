// SPDX-License-Identifier: GPL-3.0-or-later
// Checkpoint and restart of a single run (common/checkpoint.hpp, docs/user-guide.md): a run
// stopped at a step — by the test hook RINGFRAG_CHECKPOINT_AT_STEP or by SIGTERM — leaves
// DIR/checkpoint.h5 and status 130; `--restart` continues it, and its run.h5 and summary.json
// are those of the run that was never stopped, bit for bit (every dataset, every summary field
// but the machine-dependent ones). A checkpoint of another configuration is refused by name.
// Without a terminal, the progress is written as plain lines.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ringfrag/common/checkpoint.hpp"
#include "ringfrag/common/run_result.hpp"
#include "support/ringfrag_cli.hpp"
#include "support/same_bits.hpp"

namespace {

using ringfrag::testing::run_captured;
using ringfrag::testing::run_ringfrag_captured;
using ringfrag::testing::scratch_dir;

/// Every dataset of an HDF5 file as its raw bytes (in the native form of its type), by path.
std::map<std::string, std::vector<char>> dataset_bytes(const std::string& path) {
  std::map<std::string, std::vector<char>> out;
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(file, 0) << path;
  if (file < 0) return out;
  struct Visit {
    hid_t file;
    std::map<std::string, std::vector<char>>* out;
  } visit{file, &out};
  // Visits every object; keeps the datasets.
  const auto collect = [](const char* name, H5O_type_t type, Visit* v) {
    if (type != H5O_TYPE_DATASET) return;
    const hid_t set = H5Dopen2(v->file, name, H5P_DEFAULT);
    const hid_t stored = H5Dget_type(set);
    const hid_t native = H5Tget_native_type(stored, H5T_DIR_ASCEND);
    const hid_t space = H5Dget_space(set);
    const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space));
    std::vector<char> bytes(n * H5Tget_size(native));
    if (n > 0) H5Dread(set, native, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
    (*v->out)[name] = std::move(bytes);
    H5Sclose(space);
    H5Tclose(native);
    H5Tclose(stored);
    H5Dclose(set);
  };
  static decltype(collect)* visit_one = nullptr;
  visit_one = &collect;
#if H5_VERSION_GE(1, 12, 0)
  H5Ovisit3(
      file, H5_INDEX_NAME, H5_ITER_INC,
      [](hid_t, const char* name, const H5O_info2_t* info, void* data) -> herr_t {
        (*visit_one)(name, info->type, static_cast<Visit*>(data));
        return 0;
      },
      &visit, H5O_INFO_BASIC);
#else
  H5Ovisit(
      file, H5_INDEX_NAME, H5_ITER_INC,
      [](hid_t, const char* name, const H5O_info_t* info, void* data) -> herr_t {
        (*visit_one)(name, info->type, static_cast<Visit*>(data));
        return 0;
      },
      &visit);
#endif
  H5Fclose(file);
  return out;
}

/// summary.json without what depends on the machine and the wall clock (wall time, throughput)
/// and on what ran before it: `wave_speed_source` is "measured" for the first run on a machine
/// with an empty cache and "cache" for every later one (the same v_e, bit for bit).
nlohmann::json result_summary(const std::string& dir) {
  std::ifstream in(dir + "/summary.json");
  nlohmann::json summary =
      ringfrag::to_json(ringfrag::run_summary_from_json(nlohmann::json::parse(in)), false);
  summary.erase("wave_speed_source");
  return summary;
}

/// run.h5 and summary.json of two runs are the same bit for bit.
void expect_same_results(const std::string& expected, const std::string& actual) {
  const auto a = dataset_bytes(expected + "/run.h5"), b = dataset_bytes(actual + "/run.h5");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a.size(), b.size()) << "the runs have different datasets";
  std::size_t compared = 0;
  for (const auto& [name, bytes] : a) {
    const auto it = b.find(name);
    if (it == b.end()) {
      ADD_FAILURE() << name << " is missing after the restart";
      continue;
    }
    EXPECT_TRUE(bytes == it->second) << name << " differs after the restart";
    ++compared;
  }
  EXPECT_GT(compared, 10u);
  EXPECT_EQ(result_summary(expected).dump(1), result_summary(actual).dump(1));
}

/// Runs the shell command with RINGFRAG_CHECKPOINT_AT_STEP = step.
ringfrag::testing::CliResult run_stopped_at(std::uint64_t step, const std::string& args) {
  return run_captured("RINGFRAG_CHECKPOINT_AT_STEP=" + std::to_string(step) + " " +
                      std::string(RINGFRAG_BINARY) + " " + args);
}

/// A small ring at a moderate rate: cracks still form after the checkpoints below (at about a
/// third of the run: it takes 490 Verlet steps at the default step), while contacts act between
/// the first fragments. The uniform kick: the
/// default homogeneous expansion shatters this ring at once (every beam broken by 0.04 R/v_e),
/// leaving nothing to break after a checkpoint.
const std::string kDemCase =
    " --set ring.R=8 --set ring.thickness=0.3 --set load.strain_rate=0.1 --set run.t_max=4"
    " --set run.t_min=1 --set run.snapshots=5 --set load.profile=uniform";

void check_dem_restart(const std::string& name, const std::string& extra, std::uint64_t step) {
  const std::string whole = scratch_dir("restart", name + "_whole"),
                    parts = scratch_dir("restart", name + "_parts");
  ASSERT_EQ(run_ringfrag_captured("dem" + kDemCase + extra + " --out " + whole).status, 0);

  const auto stopped = run_stopped_at(step, "dem" + kDemCase + extra + " --out " + parts);
  EXPECT_EQ(stopped.status, 130) << stopped.output;
  EXPECT_NE(stopped.output.find("interrupted at step " + std::to_string(step)), std::string::npos)
      << stopped.output;
  EXPECT_NE(stopped.output.find("checkpoint written"), std::string::npos) << stopped.output;
  EXPECT_TRUE(std::filesystem::exists(parts + "/checkpoint.h5"));
  EXPECT_FALSE(std::filesystem::exists(parts + "/run.h5"));

  const auto resumed =
      run_ringfrag_captured("dem" + kDemCase + extra + " --out " + parts + " --restart");
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  expect_same_results(whole, parts);
  EXPECT_FALSE(std::filesystem::exists(parts + "/checkpoint.h5"))
      << "a finished run keeps no checkpoint";
  std::filesystem::remove_all(whole);
  std::filesystem::remove_all(parts);
}

}  // namespace

// One field list saves and restores: every kind of field comes back with its exact bits,
// also through the byte image the MPI ranks send; a field the state lacks is named.
TEST(Restart, StateArchiveRoundTripsEveryFieldExactly) {
  std::vector<double> reals{0.1, -0.0, 1e-310, 3.0};
  std::vector<std::uint64_t> masks{~std::uint64_t{0}, 0, 42};
  std::vector<std::uint8_t> flags{1, 0, 1};
  std::vector<std::int32_t> ids{-1, 7};
  double time = 1.0 / 3.0;
  std::uint64_t steps = (std::uint64_t{1} << 62) + 1;
  bool armed = true;
  ringfrag::RunState state;
  const auto fields = [&](ringfrag::StateArchive a) {
    a.field("reals", reals);
    a.group("model").field("masks", masks);
    a.group("model").field("flags", flags);
    a.field("ids", ids);
    a.field("time", time);
    a.field("steps", steps);
    a.field("armed", armed);
  };
  fields(ringfrag::StateArchive::saving(state));
  const std::vector<double> reals_saved = reals;
  const auto masks_saved = masks;
  reals.clear(), masks.clear(), flags.clear(), ids.clear();
  time = 0, steps = 0, armed = false;
  ringfrag::RunState sent;
  sent.merge("rank1", state);
  const ringfrag::RunState received = ringfrag::RunState::unpack(sent.pack()).part("rank1");
  fields(ringfrag::StateArchive::restoring(received));
  EXPECT_TRUE(ringfrag::testing::same_bits(reals, reals_saved));
  EXPECT_EQ(masks, masks_saved);
  EXPECT_EQ(flags, (std::vector<std::uint8_t>{1, 0, 1}));
  EXPECT_EQ(ids, (std::vector<std::int32_t>{-1, 7}));
  EXPECT_EQ(time, 1.0 / 3.0);
  EXPECT_EQ(steps, (std::uint64_t{1} << 62) + 1);
  EXPECT_TRUE(armed);
  double missing = 0;
  try {
    ringfrag::StateArchive::restoring(received).group("model").field("absent", missing);
    ADD_FAILURE() << "a missing field was not reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("model/absent"), std::string::npos) << e.what();
  }
  std::vector<char> truncated = sent.pack();
  truncated.resize(truncated.size() / 2);
  EXPECT_THROW(ringfrag::RunState::unpack(truncated), std::runtime_error);
}

// Gear's six scaled derivatives, the contact list with its reference state and the residual
// overlaps of broken beams all cross the checkpoint.
TEST(Restart, DemGearRestartIsBitIdentical) {
  check_dem_restart("gear", " --set run.integrator=gear6", 1500);
}

// Velocity Verlet keeps other state (a, v*): the same with it.
TEST(Restart, DemVerletRestartIsBitIdentical) {
  check_dem_restart("verlet", " --set run.integrator=verlet", 250);
}

// A checkpoint is the run's: another value of a parameter that changes results is refused,
// naming it; how often checkpoints and log lines are written may change.
TEST(Restart, CheckpointOfAnotherConfigurationIsRefused) {
  const std::string dir = scratch_dir("restart", "other");
  const auto stopped = run_stopped_at(160, "dem" + kDemCase + " --out " + dir);
  ASSERT_EQ(stopped.status, 130) << stopped.output;
  const auto other = run_ringfrag_captured("dem" + kDemCase + " --set load.strain_rate=0.2 --out " +
                                           dir + " --restart");
  EXPECT_EQ(other.status, 2) << other.output;
  EXPECT_NE(other.output.find("load.strain_rate"), std::string::npos) << other.output;
  EXPECT_NE(other.output.find("another configuration"), std::string::npos) << other.output;
  const auto fem = run_ringfrag_captured("fem" + kDemCase + " --out " + dir + " --restart");
  EXPECT_NE(fem.status, 0) << fem.output;
  const auto same = run_ringfrag_captured("dem" + kDemCase +
                                          " --set run.checkpoint_interval=5 --set "
                                          "run.log_interval=7 --out " +
                                          dir + " --restart");
  EXPECT_EQ(same.status, 0) << same.output;
  std::filesystem::remove_all(dir);
}

// Before: 50 flipped bytes in checkpoint.h5 and --restart exited 0 with 40 datasets unlike the
// uninterrupted run's. A damaged state is refused by its checksum, a damaged file by the reader;
// both with status 2 naming the file, and nothing run.
TEST(Restart, ADamagedCheckpointIsRefusedNamingTheFile) {
  const std::string dir = scratch_dir("restart", "damaged");
  ASSERT_EQ(run_stopped_at(160, "dem" + kDemCase + " --out " + dir).status, 130);
  const std::string path = dir + "/checkpoint.h5";
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  const auto write_bytes = [&path](const std::string& text) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
  };

  // One byte of the state's data: the largest real array, found by its bytes in the file.
  const ringfrag::RunState state = ringfrag::read_checkpoint_state(path);
  const std::vector<double>* largest = nullptr;
  for (const auto& [name, values] : state.reals)
    if (!largest || values.size() > largest->size()) largest = &values;
  ASSERT_TRUE(largest && largest->size() >= 4);
  const std::string pattern(reinterpret_cast<const char*>(largest->data()), 4 * sizeof(double));
  const std::size_t at = bytes.find(pattern);
  ASSERT_NE(at, std::string::npos);
  std::string damaged = bytes;
  damaged[at + 3 * sizeof(double) - 1] ^= 0x10;  // the third value's top byte
  write_bytes(damaged);
  const auto data = run_ringfrag_captured("dem" + kDemCase + " --out " + dir + " --restart");
  EXPECT_EQ(data.status, 2) << data.output;
  EXPECT_NE(data.output.find("--restart: " + path + " is corrupt: its checksum does not match"),
            std::string::npos)
      << data.output;

  // 50 bytes flipped across the file (its metadata too).
  damaged = bytes;
  for (std::size_t k = 0; k < 50; ++k) damaged[(k * 7919 + 512) % damaged.size()] ^= 0x5a;
  write_bytes(damaged);
  const auto file = run_ringfrag_captured("dem" + kDemCase + " --out " + dir + " --restart");
  EXPECT_EQ(file.status, 2) << file.output;
  EXPECT_NE(file.output.find("--restart: " + path), std::string::npos) << file.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/summary.json")) << "nothing was run";

  write_bytes(bytes);  // the checkpoint as written continues
  const auto intact = run_ringfrag_captured("dem" + kDemCase + " --out " + dir + " --restart");
  EXPECT_EQ(intact.status, 0) << intact.output;
  std::filesystem::remove_all(dir);
}

TEST(Restart, RestartWithoutCheckpointIsRefused) {
  const std::string dir = scratch_dir("restart", "none");
  const auto r = run_ringfrag_captured("dem" + kDemCase + " --out " + dir + " --restart");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--restart"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no checkpoint"), std::string::npos) << r.output;
  std::filesystem::remove_all(dir);
}

namespace {

/// Long enough (t_min = t_max) that a signal lands inside the loop, a few seconds here; the run
/// logs its progress (stderr is a file), which tells when its time loop is under way.
const std::vector<std::string> kLongDem{"dem",
                                        "--set",
                                        "ring.R=12",
                                        "--set",
                                        "ring.thickness=0.3",
                                        "--set",
                                        "load.strain_rate=0.1",
                                        "--set",
                                        "run.t_max=400",
                                        "--set",
                                        "run.t_min=400",
                                        "--set",
                                        "run.snapshots=4",
                                        "--set",
                                        "run.log_interval=0.1"};

std::string joined(const std::vector<std::string>& args) {
  std::string text;
  for (const std::string& a : args) text += " " + a;
  return text;
}

struct Signalled {
  int status = -1;  ///< exit status; -1 when killed by the signal
  std::string output;
};

/// Starts `ringfrag ARGS`, sends `signal` once its loop runs (its first progress line, then
/// 300 ms for some breaks), waits for its end.
Signalled signal_in_loop(std::vector<std::string> args, int signal, const std::string& log) {
  const pid_t child = fork();
  if (child == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>(RINGFRAG_BINARY)};
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(RINGFRAG_BINARY, argv.data());
    _exit(127);
  }
  const auto read_log = [&] {
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  };
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (read_log().find("progress:") == std::string::npos &&
         std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(child, signal);
  int raw = 0;
  waitpid(child, &raw, 0);
  Signalled r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.output = read_log();
  std::filesystem::remove(log);
  return r;
}

}  // namespace

// The real path: SIGTERM to a running `ringfrag dem` (as a batch system sends it before its
// time limit) — status 130, a checkpoint — then --restart gives the uninterrupted run's results.
// And a crash (SIGKILL: no chance to write) leaves the last periodic checkpoint, complete, from
// which the run continues to the same results.
TEST(Restart, SigtermOrCrashThenRestartIsBitIdentical) {
  const std::string whole = scratch_dir("restart", "term_whole"),
                    parts = scratch_dir("restart", "term_parts"),
                    log = scratch_dir("restart", "term_log");
  ASSERT_EQ(run_ringfrag_captured(joined(kLongDem) + " --out " + whole).status, 0);

  std::vector<std::string> args = kLongDem;
  args.insert(args.end(), {"--out", parts});
  const Signalled term = signal_in_loop(args, SIGTERM, log);
  EXPECT_EQ(term.status, 130) << term.output;
  ASSERT_NE(term.output.find("checkpoint written"), std::string::npos)
      << "the signal came after the loop? " << term.output;
  ASSERT_TRUE(std::filesystem::exists(parts + "/checkpoint.h5"));
  const auto resumed = run_ringfrag_captured(joined(kLongDem) + " --out " + parts + " --restart");
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  expect_same_results(whole, parts);
  std::filesystem::remove_all(parts);

  // Checkpoints every 64 steps (the loop's finest), then a kill.
  args.insert(args.end(), {"--set", "run.checkpoint_interval=1e-9"});
  const Signalled crash = signal_in_loop(args, SIGKILL, log);
  EXPECT_EQ(crash.status, -1) << crash.output;
  ASSERT_TRUE(std::filesystem::exists(parts + "/checkpoint.h5")) << crash.output;
  const auto continued = run_ringfrag_captured(joined(kLongDem) + " --out " + parts + " --restart");
  ASSERT_EQ(continued.status, 0) << continued.output;
  expect_same_results(whole, parts);
  std::filesystem::remove_all(whole);
  std::filesystem::remove_all(parts);
}

// stderr is a pipe here, no terminal: plain lines (no carriage return) with the time, the step,
// the broken links, and the two ends of the run that are bounds, with the wall time to each at
// the present pace (an estimate, not called a bound). The interval is far below the wall time
// of 64 steps, so a line comes at the first check however fast the machine is (the whole loop of
// this small ring can take less than 10 ms).
TEST(Restart, ProgressIsLoggedAsPlainLinesWithoutATerminal) {
  const std::string dir = scratch_dir("restart", "log");
  const auto r =
      run_ringfrag_captured("dem" + kDemCase + " --set run.log_interval=1e-9 --out " + dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos) << r.output;
  const auto at = r.output.find("progress: t = ");
  ASSERT_NE(at, std::string::npos) << r.output;
  const std::string line = r.output.substr(at, r.output.find('\n', at) - at);
  EXPECT_NE(line.find("R/v_e, step "), std::string::npos) << line;
  EXPECT_NE(line.find("broken "), std::string::npos) << line;
  EXPECT_NE(line.find("at this pace"), std::string::npos) << line;
  // What every line calls bounds holds for this breaking run: it ends between the earliest end
  // given the breaks so far and t_max (the line used to call the earliest end "at the latest",
  // and its wall time "<=", which a later break made false).
  nlohmann::json summary;
  std::ifstream(dir + "/summary.json") >> summary;
  const double t_end = summary.at("t_end_normalized").get<double>();
  ASSERT_GT(summary.at("n_links_broken").get<int>(), 0) << "the case must break";
  std::size_t n_lines = 0;
  for (std::size_t p = r.output.find("progress: t = "); p != std::string::npos;
       p = r.output.find("progress: t = ", p + 1)) {
    const std::string l = r.output.substr(p, r.output.find('\n', p) - p);
    const auto between = l.find("ends between t = "), and_t = l.find(" and t = ");
    ASSERT_NE(between, std::string::npos) << l;
    ASSERT_NE(and_t, std::string::npos) << l;
    const double earliest = std::stod(l.substr(between + 17));
    const double latest = std::stod(l.substr(and_t + 9));
    // The line prints 3 decimals (earliest) and 3 significant digits (t_max = 4 exactly).
    EXPECT_LE(earliest, t_end + 5e-4) << l << "\nended at " << t_end;
    EXPECT_GE(latest, t_end) << l << "\nended at " << t_end;
    ++n_lines;
  }
  EXPECT_GT(n_lines, 1U) << r.output;
  const auto quiet =
      run_ringfrag_captured("dem" + kDemCase + " --set run.log_interval=0 --out " + dir);
  ASSERT_EQ(quiet.status, 0) << quiet.output;
  EXPECT_EQ(quiet.output.find("progress:"), std::string::npos) << quiet.output;
  std::filesystem::remove_all(dir);
}

// A campaign logs a plain line after its runs (at most every run.log_interval).
TEST(Restart, SweepProgressIsLoggedAsPlainLinesWithoutATerminal) {
  const std::string dir = scratch_dir("restart", "sweep_log");
  const auto r = run_ringfrag_captured(
      "sweep --set ring.R=8 --set sweep.thicknesses=[0.3] --set sweep.strain_rates=[0.4,0.5]"
      " --set sweep.realizations=1 --set sweep.workers=1 --set run.t_max=2 --set run.t_min=1"
      " --set run.log_interval=1e-9 --out " +
      dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sweep: 0 of 2 runs done before (0 failed), 2 of 2 started now"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("at this pace"), std::string::npos) << r.output;
  std::filesystem::remove_all(dir);
}

#ifdef RINGFRAG_HAVE_FEM
namespace {

const std::string kFemCase =
    " --set ring.R=8 --set ring.thickness=0.3 --set load.strain_rate=0.05 --set run.t_max=3"
    " --set run.t_min=1 --set run.snapshots=4";

std::string mpirun(int ranks) {
  return "mpirun --oversubscribe --allow-run-as-root -np " + std::to_string(ranks) + " " +
         std::string(RINGFRAG_BINARY);
}

}  // namespace

// The FEM's displacements, velocities and forces, the damage history of every interface point
// and the links' state cross the checkpoint: on 1 rank and, gathered into one file by rank 0, on
// 2 (a restart needs as many ranks as the run had).
TEST(Restart, FemRestartIsBitIdenticalOnOneAndTwoRanks) {
  for (const int ranks : {1, 2}) {
    const std::string n = std::to_string(ranks);
    const std::string whole = scratch_dir("restart", "fem_whole" + n),
                      parts = scratch_dir("restart", "fem_parts" + n);
    const std::string launch = ranks == 1 ? std::string(RINGFRAG_BINARY) : mpirun(ranks);
    const auto complete = run_captured(launch + " fem" + kFemCase + " --out " + whole);
    ASSERT_EQ(complete.status, 0) << complete.output;
    const auto stopped = run_captured("RINGFRAG_CHECKPOINT_AT_STEP=400 " + launch + " fem" +
                                      kFemCase + " --out " + parts);
    EXPECT_EQ(stopped.status, 130) << stopped.output;
    ASSERT_TRUE(std::filesystem::exists(parts + "/checkpoint.h5")) << stopped.output;
    if (ranks == 2) {
      const auto one_rank =
          run_ringfrag_captured("fem" + kFemCase + " --out " + parts + " --restart");
      EXPECT_EQ(one_rank.status, 2) << one_rank.output;
      EXPECT_NE(one_rank.output.find("2 MPI rank(s)"), std::string::npos) << one_rank.output;
    }
    const auto resumed =
        run_captured(launch + " fem" + kFemCase + " --out " + parts + " --restart");
    ASSERT_EQ(resumed.status, 0) << resumed.output;
    expect_same_results(whole, parts);
    std::filesystem::remove_all(whole);
    std::filesystem::remove_all(parts);
  }
}
#endif
