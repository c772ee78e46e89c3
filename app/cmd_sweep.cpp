// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag sweep [FILE] [--set k=v ...] [--retry-failed] --out DIR` (also under mpirun): runs the
// campaign, then analyses it; `ringfrag analyze DIR`: the analysis alone. Both write the tables,
// then draw the figures (compare/figures.hpp), and end with the count of runs done and one line
// per failed run. `ringfrag plot DIR [FIGURE ...]`: the figures alone, of a campaign or a
// comparison.
#include <fmt/format.h>
#include <unistd.h>

#include <iostream>

#include "app.hpp"
#include "jobs.hpp"
#include "ringfrag/common/parameters.hpp"

namespace ringfrag::app {

namespace {

/// "run 7 (t=0.1, rate=0.5, realisation 1): instability at step …" (and the retry's reason).
std::string failed_run_line(double thickness, double rate, const nlohmann::json& failed) {
  std::string line = fmt::format("run {} (t={}, rate={}, realisation {}): {}",
                                 failed.at("run_id").get<std::size_t>(), thickness, rate,
                                 failed.at("realization").get<std::size_t>(),
                                 failed.at("reason").get<std::string>());
  if (failed.contains("retry"))
    line += fmt::format("; at time step factor {}: {}",
                        failed["retry"].at("time_step_factor").get<double>(),
                        failed["retry"].at("reason").get<std::string>());
  return line;
}

/// The analysis of DIR and its report; `warn`: first one line per journal with invalid lines
/// (the sweep has said so before it ran them again).
void analyze_and_print(const std::string& dir, bool warn) {
  const AnalysisOutcome analysis = analyze_job(dir, false);
  if (warn)
    for (const std::string& warning : analysis.statistics.journal_warnings)
      std::cerr << warning << "\n";
  const nlohmann::json& s = analysis.summary;
  // The tables are written: a figure script that cannot run or fails costs the figures only.
  const compare::FiguresOutcome figures = compare::draw_figures(dir);
  if (!figures.message.empty()) std::cerr << figures.message << "\n";
  const std::size_t finished = s.value("n_runs_finished", 0u),
                    failed = s.value("n_runs_failed", 0u);
  std::cout << fmt::format(
      "ringfrag: campaign in {}: {} of {} runs done{}; summary.json, "
      "tables/*.csv{} written\n",
      dir, finished + failed, s.value("n_runs_planned", 0u),
      failed ? fmt::format(", {} failed", failed) : std::string(),
      figures.drawn ? " and plots/*.png, *.pdf" : " (no figures)");
  for (const auto& thickness : s.at("per_thickness"))
    for (const auto& point : thickness.at("points"))
      for (const auto& run : point.at("failed_runs"))
        std::cout << "ringfrag: failed: "
                  << failed_run_line(thickness.at("thickness").get<double>(),
                                     point.at("strain_rate").get<double>(), run)
                  << "\n";
}

}  // namespace

void add_sweep_commands(CLI::App& app) {
  auto* sweep = app.add_subcommand(
      "sweep", "run a campaign: thicknesses x strain rates x realisations (resumable; MPI)");
  auto options = std::make_shared<RunOptions>();
  add_run_options(*sweep, *options, "out/sweep");
  auto retry_failed = std::make_shared<bool>(false);
  sweep->add_flag("--retry-failed", *retry_failed,
                  "run again the runs that failed in an earlier session (they count as done "
                  "otherwise)");
  sweep->callback([options, retry_failed] {
    SweepJob job;
    job.overrides = options->overrides;
    const Config loaded = options->load();
    job.options.progress = isatty(fileno(stderr)) != 0;
    job.options.log_interval_s = RunParameters::from_config(loaded).log_interval;
    job.options.retry_failed = *retry_failed;
    if (!sweep_job(loaded, options->output_dir, job)) return;  // not rank 0
    analyze_and_print(options->output_dir, false);
  });

  auto* analyze = app.add_subcommand(
      "analyze", "recompute statistics, fits, boundaries and plots of a campaign");
  auto dir = std::make_shared<std::string>();
  analyze->add_option("dir", *dir, "campaign directory (from ringfrag sweep)")->required();
  analyze->callback([dir] { analyze_and_print(*dir, true); });

  auto* plot = app.add_subcommand(
      "plot", "draw the figures of a campaign or a comparison from its tables (matplotlib)");
  auto plot_dir = std::make_shared<std::string>();
  auto names = std::make_shared<std::vector<std::string>>();
  plot->add_option("dir", *plot_dir, "campaign (ringfrag sweep / analyze) or comparison directory")
      ->required();
  plot->add_option("figures", *names, "figures to draw (default: all; docs/figures.md)");
  plot->callback([plot_dir, names] {
    // Drawing is all this command does: figures that cannot be drawn are a failure (status 1;
    // a bad directory or figure name, said by the script, is status 2).
    const compare::FiguresOutcome figures = compare::draw_figures(*plot_dir, *names);
    if (!figures.message.empty()) std::cerr << figures.message << "\n";
    if (!figures.drawn) throw ExitStatus(figures.bad_input ? 2 : 1);
  });
}

}  // namespace ringfrag::app
