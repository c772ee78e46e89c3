// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag fem [FILE] [--set k=v ...] --out DIR`: one FEM explosion, also under
// `mpirun -np N` (the cells are shared out over the ranks; rank 0 writes the results).
#include <fmt/format.h>
#include <mpi.h>
#include <unistd.h>

#include <csignal>
#include <iostream>

#include "app.hpp"
#include "ringfrag/fem/fem_run.hpp"

namespace ringfrag::app {

namespace {


/// MPI for the duration of the command (a single process is a world of one).
struct MpiSession {
  MpiSession() {
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized) {
      int provided = 0;
      MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
      owner = true;
    }
  }
  ~MpiSession() {
    if (owner) MPI_Finalize();
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  bool owner = false;
};

void run_fem_command(const RunOptions& options) {
  const Config config = options.load();
  MpiSession mpi;
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  fem::FemRunOptions run;
  run.progress = rank == 0 && isatty(fileno(stderr)) != 0;
  run.timing_table = rank == 0;
  run.stop_requested = &stop_requested;
  install_stop_handlers();
  const nlohmann::json s = fem::run_fem(config, options.output_dir, run, MPI_COMM_WORLD);
  if (rank != 0) return;
  std::cout << fmt::format(
      "ringfrag fem: {} cells, {} elements, {} DoFs on {} rank(s); {} of {} links broken, {} fragments "
      "({} spanning, {} powder); rate {} (normalised) = {:.4g} /t; ended by {} at t = {:.2f} R/v_e after "
      "{} steps; energy balance error {:.1e}; {:.3g} DoF-steps/s; {:.1f} s; results in {}\n",
      s["n_cells"].get<std::size_t>(), s["n_elements"].get<std::size_t>(), s["n_dofs"].get<std::size_t>(),
      s["ranks"].get<int>(), s["n_links_broken"].get<std::size_t>(), s["n_links"].get<std::size_t>(),
      s["fragments"]["total"].get<std::size_t>(), s["fragments"]["spanning"].get<std::size_t>(),
      s["fragments"]["powder"].get<std::size_t>(), s["strain_rate_normalized"].get<double>(),
      s["strain_rate"].get<double>(), s["end_reason"].get<std::string>(), s["t_end_normalized"].get<double>(),
      s["n_steps"].get<std::uint64_t>(), s["energy"]["balance_error"].get<double>(),
      s["dof_steps_per_s"].get<double>(), s["wall_time_s"].get<double>(), options.output_dir);
}

}  // namespace

void add_fem_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "fem", "one FEM explosion, also under mpirun (run.h5, run.xdmf, fragments.png, summary.json)");
  auto options = std::make_shared<RunOptions>();
  add_run_options(*cmd, *options, "out/fem");
  cmd->callback([options] { run_fem_command(*options); });
}

}  // namespace ringfrag::app
