// SPDX-License-Identifier: GPL-3.0-or-later
// The `ringfrag` command line: each sub-command parses its options and calls the libraries.
#pragma once

#include <CLI/CLI.hpp>
#include <exception>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/common/mpi_process.hpp"

namespace ringfrag::app {

/// The methods of this build, each registered once (methods.cpp).
const MethodRegistry& methods();

/// Every parameter of every module and method, declared once.
const ParameterRegistry& registry();

/// MPI for the program (common/mpi_process.hpp): started at once under an MPI launcher, else
/// when a command first needs it (ensure_mpi); finalised at the end of main. world_rank() and
/// world_size() are common/mpi_process.hpp's (0 and 1 while MPI is not started).
struct MpiSession {
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};
/// Runs `step` on rank 0 only, and lets every rank know how it went: rank 0 rethrows what it
/// threw, the others throw FailedOnAnotherRank with its exit status (exit_status), so that no
/// rank waits in a collective call for one that has stopped (e.g. rank 0 refused the output
/// directory).
void on_rank0_agreed(const std::function<void()>& step);
/// " on rank N" under an MPI launch of more than one process, else empty: a failure that only
/// some ranks have says where it happened.
std::string rank_suffix();

/// The options shared by the run-like sub-commands: [FILE] [--set k=v ...] --out DIR.
struct RunOptions {
  std::string input_file;
  std::vector<std::string> overrides;
  std::string output_dir;
  Config load() const;
};
void add_run_options(CLI::App& command, RunOptions& options, const std::string& default_out);

void add_mesh_command(CLI::App& app);
void add_config_command(CLI::App& app);
/// One sub-command per registered method (`ringfrag dem`, `ringfrag fem`, …), `ringfrag fem` that
/// says it is missing in a build without the FEM (status 2), and `ringfrag run`, the main job.
void add_method_commands(CLI::App& app);
void add_sweep_commands(CLI::App& app);  ///< sweep and analyze
void add_calibrate_command(CLI::App& app);
/// `config` with the method's material taken from another method when its calibration key
/// (e.g. fem.calibration = dem) says so: from the cache, or calibrated now (a line on stderr
/// says which and what it set); the command line's `overrides` are then applied again, so that
/// an explicit --set wins. The communicator is the calibration's.
/// A line of the calibration's progress on stderr (rank 0 only), "calibrate: …".
void print_calibration_line(const std::string& line);
Config calibrated_config(const Method& method, const Config& config, Communicator communicator,
                         const std::vector<std::string>& overrides);
void add_compare_command(CLI::App& app);

/// After a parse error: " (did you mean --out?)" for an option of the chosen sub-command that a
/// left-over argument is a typo of (--outt), else empty.
std::string option_hint(const CLI::App& app);

/// How main ends for a failure that reached it: prints its one line on stderr (nothing where it
/// has been said: an ExitStatus, another rank's failure; an error every rank agrees on on rank 0
/// only) and returns its exit status (exit_status, common/errors.hpp).
int report_failure(const std::exception_ptr& failure);

}  // namespace ringfrag::app
