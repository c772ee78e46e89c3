// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag METHOD [FILE] [--set k=v ...] --out DIR [--restart]` for every registered method
// (dem, fem, …): one explosion, its files, its timing table and one line of headline numbers;
// `ringfrag run`: the main job, the embedded default DEM case. An MPI method runs on every rank
// of an mpirun launch; rank 0 writes and prints. The run writes DIR/checkpoint.h5 every
// run.checkpoint_interval and when interrupted; --restart continues from it.
#include <fmt/format.h>
#include <unistd.h>

#include <iostream>

#include "app.hpp"
#include "jobs.hpp"
#include "ringfrag/common/interruption.hpp"
#include "ringfrag/common/parameters.hpp"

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

void run_method_command(const Method& method, const RunOptions& options, bool restart) {
  if (world_size() > 1 && !method.spreads_over_ranks)
    throw ConfigError(
        method.name,
        fmt::format("one {} run does not spread over MPI ranks (this launch has {}): every rank "
                    "would do the whole run; run it on one process (threads: run.threads), or "
                    "spread many runs over the ranks with `mpirun … ringfrag sweep`",
                    method.name, world_size()));
  RunJob job;
  job.output_dir = options.output_dir;
  job.overrides = options.overrides;
  job.restart = restart;
  job.progress = isatty(fileno(stderr)) != 0;
  const Config loaded = options.load();
  // Not a terminal (a batch job's log): plain lines now and then instead of a redrawn one.
  job.log_interval_s = RunParameters::from_config(loaded).log_interval;
  const RunJobOutcome outcome = run_job(method, loaded, job);
  if (world_rank() != 0) return;
  const RunResult& result = outcome.result;
  const double output_seconds = outcome.output_seconds;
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
