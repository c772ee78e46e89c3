// SPDX-License-Identifier: GPL-3.0-or-later
// The `ringfrag` command line: each sub-command parses its options and calls the libraries.
#pragma once

#include <CLI/CLI.hpp>
#include <csignal>
#include <optional>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"

namespace ringfrag::app {

/// Every parameter of every module, declared once.
const ParameterRegistry& registry();

/// The options shared by the run-like sub-commands: [FILE] [--set k=v ...] --out DIR.
struct RunOptions {
  std::string input_file;
  std::vector<std::string> overrides;
  std::string output_dir;
  Config load() const;
};
void add_run_options(CLI::App& command, RunOptions& options, const std::string& default_out);

/// Set by SIGINT / SIGTERM once install_stop_handlers() ran: a run finishes its step, removes
/// its partial files and the command exits with status 130.
extern volatile std::sig_atomic_t stop_requested;
void install_stop_handlers();

void add_mesh_command(CLI::App& app);
void add_config_command(CLI::App& app);
void add_dem_command(CLI::App& app);
/// `ringfrag fem` (without the FEM built in: a command that says so and exits with status 2).
void add_fem_command(CLI::App& app);
void add_sweep_commands(CLI::App& app);  ///< sweep and analyze
/// `ringfrag run`: the main job, the embedded default DEM explosion.
void add_run_command(CLI::App& app);

}  // namespace ringfrag::app
