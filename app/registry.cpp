// SPDX-License-Identifier: GPL-3.0-or-later
#include "app.hpp"

#ifdef RINGFRAG_HAVE_MPI
#include <mpi.h>
#endif

#include "ringfrag/app/program_parameters.hpp"

namespace ringfrag::app {

const ParameterRegistry& registry() {
  static const ParameterRegistry all = program_parameters(methods());
  return all;
}

MpiSession::MpiSession() {
  // Under a launcher every rank takes part from the start; otherwise MPI starts when a command
  // needs it (common/mpi_process.hpp).
  if (mpi_launch_size() > 0) ensure_mpi();
}
MpiSession::~MpiSession() {
  finish_mpi();
}

void on_rank0_agreed(const std::function<void()>& step) {
  std::exception_ptr failure;
  if (world_rank() == 0) {
    try {
      step();
    } catch (...) {
      failure = std::current_exception();
    }
  }
  int status = failure ? exit_status(failure) : 0;
#ifdef RINGFRAG_HAVE_MPI
  if (world_size() > 1) MPI_Bcast(&status, 1, MPI_INT, 0, MPI_COMM_WORLD);
#endif
  if (failure) std::rethrow_exception(failure);
  if (status != 0) throw FailedOnAnotherRank(status);
}

std::string rank_suffix() {
  return world_size() > 1 ? " on rank " + std::to_string(world_rank()) : std::string();
}

Config RunOptions::load() const {
  return load_config(registry(),
                     input_file.empty() ? std::nullopt : std::optional<std::string>(input_file),
                     overrides);
}

void add_run_options(CLI::App& command, RunOptions& options, const std::string& default_out) {
  command.add_option("file", options.input_file,
                     "TOML input file (omit for the embedded defaults)");
  command.add_option("--set", options.overrides, "override one parameter: --set key=value")
      ->take_all()
      ->allow_extra_args(false);
  options.output_dir = default_out;
  command.add_option("--out", options.output_dir, "output directory")->capture_default_str();
}

}  // namespace ringfrag::app
