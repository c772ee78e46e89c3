// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag METHOD [FILE] [--set k=v ...] --out DIR [--restart]` for every registered method
// (dem, fem, …): one explosion, its files, its timing table and one line of headline numbers;
// `ringfrag run`: the main job, the embedded default DEM case. An MPI method runs on every rank
// of an mpirun launch; rank 0 writes and prints. The run writes DIR/checkpoint.h5 every
// run.checkpoint_interval and when interrupted; --restart continues from it.
#include <fmt/format.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "app.hpp"
#include "ringfrag/common/checkpoint.hpp"
#include "ringfrag/common/interruption.hpp"
#include "ringfrag/common/parameters.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/common/run_files.hpp"

namespace ringfrag::app {

namespace {

void print_headline(const RunSummary& s, double wall_time_s, const std::string& dir) {
  std::string place;
  if (s.performance.ranks > 0) place = fmt::format(" on {} rank(s)", s.performance.ranks);
  if (s.performance.threads > 0) place = fmt::format(" on {} thread(s)", s.performance.threads);
  const MethodQuantity* speed =
      s.performance.throughput.empty() ? nullptr : &s.performance.throughput.front();
  // The break timing where the method reports it and something broke.
  const std::string breaks =
      s.breaks && s.breaks->last_break_time >= 0
          ? fmt::format("; last break at {:.2f} R/v_e, {:.1f} % of the breaks after {:g} R/v_e",
                        s.breaks->last_break_time, 100 * s.breaks->late_break_fraction,
                        BreakTiming::late_break_after)
          : std::string();
  std::cout << fmt::format(
      "ringfrag {}: {} cells{}, {} of {} links broken, {} fragments ({} spanning, {} powder); "
      "rate {} (normalised) = {:.4g} /t; ended by {} at t = {:.2f} R/v_e after {} steps{}; "
      "energy balance error {:.1e}; {}{:.1f} s; results in {}\n",
      s.method, s.n_cells, place, s.n_links_broken, s.n_links, s.fragments.total,
      s.fragments.spanning, s.fragments.powder, s.strain_rate_normalized, s.strain_rate,
      s.end_reason, s.t_end_normalized, s.n_steps, breaks, s.energy.balance_error,
      speed ? fmt::format("{:.3g} {}; ", speed->value, speed->name) : std::string(), wall_time_s,
      dir);
}

/// The test hook RINGFRAG_CHECKPOINT_AT_STEP=N: checkpoint after step N and stop as if
/// interrupted (0 or unset: never).
std::uint64_t checkpoint_test_step() {
  const char* text = std::getenv("RINGFRAG_CHECKPOINT_AT_STEP");
  return text && *text ? std::strtoull(text, nullptr, 10) : 0;
}

/// Where the run's checkpoints go, how often, and (with --restart) the state it continues from:
/// the checkpoint of DIR, refused when it belongs to another method, configuration or number
/// of ranks (ConfigError naming the first differing parameter).
RunCheckpoints run_checkpoints(const Method& method, const Config& config, const std::string& dir,
                               bool restart) {
  RunCheckpoints c;
  c.path = dir + "/" + kCheckpointFile;
  c.identity = checkpoint_identity(method.name, config, world_size());
  c.interval_s = RunParameters::from_config(config).checkpoint_interval;
  c.stop_at_step = checkpoint_test_step();
  if (!restart) {
    if (world_rank() == 0 && std::filesystem::exists(c.path))
      std::cerr << fmt::format(
          "ringfrag: note: {} of an unfinished run is replaced by this run's (continue that run "
          "with --restart instead)\n",
          c.path);
    return c;
  }
  if (!std::filesystem::exists(c.path))
    throw ConfigError("--restart", fmt::format("{} holds no checkpoint ({}): nothing to continue; "
                                               "start the run without --restart",
                                               dir, kCheckpointFile));
  std::vector<std::string> free_keys = method.keys_without_effect;
  for (const std::string& key : restart_keys_without_effect()) free_keys.push_back(key);
  // A file that is no readable checkpoint — damaged, cut short, another file — is the user's
  // input to --restart: status 2 with the reason, not a failure of the run.
  // The state first: its checksum covers the recorded configuration too, so that a damaged
  // file is called damaged rather than a run of another configuration.
  try {
    auto state = std::make_shared<const RunState>(read_checkpoint_state(c.path));
    check_checkpoint_identity(read_checkpoint_identity(c.path), c.identity, config, free_keys,
                              c.path);
    c.restart = std::move(state);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw ConfigError("--restart", fmt::format("{} cannot be read as a checkpoint ({}); start the "
                                               "run without --restart",
                                               c.path, e.what()));
  }
  return c;
}

void run_method_command(const Method& method, const RunOptions& options, bool restart) {
  if (world_size() > 1 && !method.spreads_over_ranks)
    throw ConfigError(
        method.name,
        fmt::format("one {} run does not spread over MPI ranks (this launch has {}): every rank "
                    "would do the whole run; run it on one process (threads: run.threads), or "
                    "spread many runs over the ranks with `mpirun … ringfrag sweep`",
                    method.name, world_size()));
  const Config loaded = options.load();
  const bool root = world_rank() == 0;
  // A ring that cannot be meshed is refused before a calibration (minutes) is spent on it, and
  // before DIR is made.
  check_mesh_geometry(MeshParameters::from_config(loaded));
  // DIR is this process's from before the calibration until its files are published: a second
  // command into the same --out is refused at once (the other ranks write nothing).
  DirectoryLock lock;
  on_rank0_agreed([&] { lock = begin_run_files(options.output_dir); });
  const Config config = calibrated_config(method, loaded, Communicator::world, options.overrides);
  RunControl control;
  control.checkpoints = run_checkpoints(method, config, options.output_dir, restart);
  control.progress = isatty(fileno(stderr)) != 0;
  // Not a terminal (a batch job's log): plain lines now and then instead of a redrawn one.
  control.log_interval_s = RunParameters::from_config(config).log_interval;
  // Ctrl-C / SIGTERM (common/interruption.hpp, polled through control.stop_requested): finish
  // the current step, write a checkpoint, leave no results, exit with status 130.
  const RunResult result = method.run(config, control);
  if (!root) return;
  double output_seconds = 0;
  {
    // The run has finished: a stop that comes now would lose it, so its results are written
    // within the longer grace period of a checkpoint, and the stop is reported as too late.
    const FinishingWrite writing;
    output_seconds = write_run_files(options.output_dir, config, result, methods().output_files());
    // The results supersede the checkpoint: a finished run has nothing to continue.
    std::error_code ignored;
    std::filesystem::remove(control.checkpoints.path, ignored);
  }
  print_timing_table(result, output_seconds);
  print_headline(result.summary, result.summary.performance.wall_time_s + output_seconds,
                 options.output_dir);
  if (interruption_requested()) {
    std::cerr << "ringfrag: " << interruption_signal_name()
              << " came after the run had finished, while its results were written; they are "
                 "complete in "
              << options.output_dir << " (exit status 0)\n";
    interruption_reported();
  }
}

}  // namespace

void add_method_commands(CLI::App& app) {
  for (const Method& method : methods().all()) {
    auto* cmd = app.add_subcommand(method.name, method.description);
    auto options = std::make_shared<RunOptions>();
    add_run_options(*cmd, *options, "out/" + method.name);
    auto restart = std::make_shared<bool>(false);
    cmd->add_flag("--restart", *restart,
                  "continue the interrupted run of --out DIR from DIR/checkpoint.h5 (same input)");
    cmd->callback([&method, options, restart] { run_method_command(method, *options, *restart); });
  }
  if (!methods().contains("fem")) {
    // Asked for in a build without deal.II: say so (exit status 2).
    auto* fem = app.add_subcommand(
        "fem", "one FEM explosion (not in this build: configured with -DRINGFRAG_FEM=OFF)");
    fem->allow_extras();
    fem->callback([] {
      throw ConfigError("fem",
                        "this ringfrag was built without the FEM solver (-DRINGFRAG_FEM=OFF); "
                        "rebuild with -DRINGFRAG_FEM=ON and libdeal.ii-dev installed");
    });
  }
  auto* run = app.add_subcommand("run", "the main job: the embedded default DEM explosion");
  auto options = std::make_shared<RunOptions>();
  add_run_options(*run, *options, "out/default");
  auto restart = std::make_shared<bool>(false);
  run->add_flag("--restart", *restart,
                "continue the interrupted run of --out DIR from DIR/checkpoint.h5 (same input)");
  run->callback(
      [options, restart] { run_method_command(methods().find("dem", "run"), *options, *restart); });
}

}  // namespace ringfrag::app
