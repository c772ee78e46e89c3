// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag dem [FILE] [--set k=v ...] --out DIR`: one DEM explosion; `ringfrag run`: the
// embedded default case (the same, with the defaults).
#include <fmt/format.h>
#include <unistd.h>

#include <csignal>
#include <iostream>

#include "app.hpp"
#include "ringfrag/dem/dem_run.hpp"

namespace ringfrag::app {

namespace {


void run_dem_command(const RunOptions& options) {
  const Config config = options.load();
  dem::DemRunOptions run;
  run.progress = isatty(fileno(stderr)) != 0;
  // Ctrl-C / SIGTERM: finish the current step, remove the partial files, exit with status 130.
  run.stop_requested = &stop_requested;
  install_stop_handlers();
  const nlohmann::json s = dem::run_dem(config, options.output_dir, run);
  std::cout << fmt::format(
      "ringfrag dem: {} cells, {} of {} beams broken, {} fragments ({} spanning, {} powder); "
      "rate {} (normalised) = {:.4g} /t; ended by {} at t = {:.2f} R/v_e after {} steps; "
      "energy balance error {:.1e}; {:.1f} s; results in {}\n",
      s["n_cells"].get<std::size_t>(), s["n_beams_broken"].get<std::size_t>(),
      s["n_beams"].get<std::size_t>(), s["fragments"]["total"].get<std::size_t>(),
      s["fragments"]["spanning"].get<std::size_t>(), s["fragments"]["powder"].get<std::size_t>(),
      s["strain_rate_normalized"].get<double>(), s["strain_rate"].get<double>(),
      s["end_reason"].get<std::string>(), s["t_end_normalized"].get<double>(),
      s["n_steps"].get<std::uint64_t>(), s["energy"]["balance_error"].get<double>(),
      s["wall_time_s"].get<double>(), options.output_dir);
}

}  // namespace

void add_dem_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("dem", "one DEM explosion (run.h5, run.xdmf, fragments.png, summary.json)");
  auto options = std::make_shared<RunOptions>();
  add_run_options(*cmd, *options, "out/dem");
  cmd->callback([options] { run_dem_command(*options); });
}

void add_run_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "the main job: the embedded default DEM explosion");
  auto options = std::make_shared<RunOptions>();
  add_run_options(*cmd, *options, "out/default");
  cmd->callback([options] { run_dem_command(*options); });
}

}  // namespace ringfrag::app
