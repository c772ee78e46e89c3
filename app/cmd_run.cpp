// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag METHOD [FILE] [--set k=v ...] --out DIR` for every registered method (dem, fem, …):
// one explosion, its files, its timing table and one line of headline numbers; `ringfrag run`:
// the main job, the embedded default DEM case. An MPI method runs on every rank of an mpirun
// launch; rank 0 writes and prints.
#include <fmt/format.h>
#include <unistd.h>

#include <iostream>

#include "app.hpp"
#include "ringfrag/common/run_files.hpp"

namespace ringfrag::app {

namespace {

void print_headline(const RunSummary& s, double wall_time_s, const std::string& dir) {
  std::string place;
  if (s.performance.ranks > 0) place = fmt::format(" on {} rank(s)", s.performance.ranks);
  if (s.performance.threads > 0) place = fmt::format(" on {} thread(s)", s.performance.threads);
  const MethodQuantity* speed =
      s.performance.throughput.empty() ? nullptr : &s.performance.throughput.front();
  std::cout << fmt::format(
      "ringfrag {}: {} cells{}, {} of {} links broken, {} fragments ({} spanning, {} powder); "
      "rate {} (normalised) = {:.4g} /t; ended by {} at t = {:.2f} R/v_e after {} steps; "
      "energy balance error {:.1e}; {}{:.1f} s; results in {}\n",
      s.method, s.n_cells, place, s.n_links_broken, s.n_links, s.fragments.total,
      s.fragments.spanning, s.fragments.powder, s.strain_rate_normalized, s.strain_rate,
      s.end_reason, s.t_end_normalized, s.n_steps, s.energy.balance_error,
      speed ? fmt::format("{:.3g} {}; ", speed->value, speed->name) : std::string(), wall_time_s,
      dir);
}

void run_method_command(const Method& method, const RunOptions& options) {
  const Config config =
      calibrated_config(method, options.load(), Communicator::world, options.overrides);
  const bool root = world_rank() == 0;
  if (root) begin_run_files(options.output_dir);
  RunControl control;
  control.progress = isatty(fileno(stderr)) != 0;
  // Ctrl-C / SIGTERM (common/interruption.hpp, polled through control.stop_requested): finish
  // the current step, leave no results, exit with status 130.
  const RunResult result = method.run(config, control);
  if (!root) return;
  const double output_seconds = write_run_files(options.output_dir, config, result);
  print_timing_table(result, output_seconds);
  print_headline(result.summary, result.summary.performance.wall_time_s + output_seconds,
                 options.output_dir);
}

}  // namespace

void add_method_commands(CLI::App& app) {
  for (const Method& method : methods().all()) {
    auto* cmd = app.add_subcommand(method.name, method.description);
    auto options = std::make_shared<RunOptions>();
    add_run_options(*cmd, *options, "out/" + method.name);
    cmd->callback([&method, options] { run_method_command(method, *options); });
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
  run->callback([options] { run_method_command(methods().find("dem", "run"), *options); });
}

}  // namespace ringfrag::app
