// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag sweep [FILE] [--set k=v ...] --out DIR` (also under mpirun): runs the campaign, then
// analyses it; `ringfrag analyze DIR`: the analysis alone.
#include <fmt/format.h>
#include <unistd.h>

#include <iostream>

#include "app.hpp"
#include "ringfrag/compare/analysis.hpp"
#include "ringfrag/compare/sweep.hpp"

namespace ringfrag::app {

namespace {

void analyze_and_print(const std::string& dir) {
  const nlohmann::json s = compare::analyze_campaign(dir, registry());
  std::cout << fmt::format(
      "ringfrag: campaign in {}: {} of {} runs finished; summary.json, tables/*.csv and "
      "plots/*.png written\n",
      dir, s.value("n_runs_finished", 0), s.value("n_runs_planned", 0));
}

}  // namespace

void add_sweep_commands(CLI::App& app) {
  auto* sweep = app.add_subcommand(
      "sweep", "run a campaign: thicknesses x strain rates x realisations (resumable; MPI)");
  auto options = std::make_shared<RunOptions>();
  add_run_options(*sweep, *options, "out/sweep");
  sweep->callback([options] {
    const Config config = options->load();
    const bool progress = isatty(fileno(stderr)) != 0;
    if (compare::launched_under_mpi()) {
      if (compare::run_sweep_mpi(config, options->output_dir, methods(), progress) != 0) return;
    } else {
      compare::run_sweep(config, options->output_dir, methods(),
                         compare::SweepOptions{progress, 0, 1, {}, {}, {}});
    }
    analyze_and_print(options->output_dir);
  });

  auto* analyze = app.add_subcommand(
      "analyze", "recompute statistics, fits, boundaries and plots of a campaign");
  auto dir = std::make_shared<std::string>();
  analyze->add_option("dir", *dir, "campaign directory (from ringfrag sweep)")->required();
  analyze->callback([dir] { analyze_and_print(*dir); });
}

}  // namespace ringfrag::app
