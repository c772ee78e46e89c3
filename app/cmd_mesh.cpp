// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag mesh [FILE] [--set k=v ...] --out DIR`: the shared Voronoi ring mesh, its picture
// and summary.
#include <fmt/format.h>

#include <iostream>

#include "app.hpp"
#include "jobs.hpp"

namespace ringfrag::app {

namespace {

void run_mesh(const RunOptions& options) {
  const MeshJobOutcome outcome = mesh_job(options.load(), options.output_dir);
  const RingMesh& mesh = outcome.mesh;
  std::cout << fmt::format(
      "ringfrag mesh: {} cells, {} links, kept area {:.6g} of {:.6g} (dropped {:.2e}), "
      "meshed in {:.3f} s; results in {}\n",
      mesh.n_cells(), mesh.n_links(), mesh.area_kept, mesh.area_ring, mesh.area_dropped_fraction(),
      outcome.mesh_seconds, options.output_dir);
}

}  // namespace

void add_mesh_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("mesh", "generate the Voronoi ring mesh (mesh.h5, mesh.xdmf, mesh.png)");
  auto options = std::make_shared<RunOptions>();
  add_run_options(*cmd, *options, "out/mesh");
  cmd->callback([options] { run_mesh(*options); });
}

}  // namespace ringfrag::app
