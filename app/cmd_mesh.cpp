// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag mesh [FILE] [--set k=v ...] --out DIR`: the shared Voronoi ring mesh, its picture
// and summary.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <iostream>

#include "app.hpp"
#include "ringfrag/common/mesh_io.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/picture.hpp"
#include "ringfrag/common/provenance.hpp"
#include "ringfrag/common/ring_mesh.hpp"

namespace ringfrag::app {

namespace {

void run_mesh(const RunOptions& options) {
  const Config config = options.load();
  const MeshParameters parameters = MeshParameters::from_config(config);
  const DirectoryLock lock = claim_output_dir(options.output_dir, OutputKind::mesh);
  // The files appear together, when all are written (a failure leaves the directory as it was).
  OutputStage stage(options.output_dir,
                    {"config.toml", "mesh.h5", "mesh.xdmf", "mesh.png", "summary.json"});
  const std::string dir = stage.path() + "/";
  const Provenance provenance = current_provenance();
  write_text_file(dir + "config.toml", provenance_toml_header(provenance) + config.to_toml(true));

  const auto start = std::chrono::steady_clock::now();
  const RingMesh mesh = build_ring_mesh(parameters);
  const double mesh_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  {
    Hdf5File file(dir + "mesh.h5", Hdf5File::Mode::create);
    write_mesh(file, "/mesh", mesh);
    write_provenance(file, provenance);
    file.close();
  }
  XdmfGrid grid;
  grid.name = "mesh";
  grid.attributes = {{"cell_id", "/mesh/cells/id", 1, true, true},
                     {"area", "/mesh/cells/area", 1, true, false},
                     {"on_inner_surface", "/mesh/cells/on_inner_surface", 1, true, true},
                     {"on_outer_surface", "/mesh/cells/on_outer_surface", 1, true, true}};
  // uint8 datasets are read by ParaView as 1-byte integers.
  grid.attributes[2].integer = grid.attributes[3].integer = true;
  write_xdmf(dir + "mesh.xdmf", "mesh.h5", mesh, "/mesh", {grid});
  draw_mesh_png(dir + "mesh.png", mesh);

  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::json summary = {
      {"n_cells", mesh.n_cells()},
      {"n_links", mesh.n_links()},
      {"area_ring", mesh.area_ring},
      {"area_clipped", mesh.area_clipped},
      {"area_kept", mesh.area_kept},
      {"area_dropped_fraction", mesh.area_dropped_fraction()},
      {"n_dropped", mesh.n_dropped},
      {"n_merged", mesh.n_merged},
      {"area_merged", mesh.area_merged},
      {"min_cell_area",
       mesh.n_cells() > 0 ? *std::min_element(mesh.area.begin(), mesh.area.end()) : 0.0},
      {"n_outer_surface_cells",
       std::count(mesh.on_outer_surface.begin(), mesh.on_outer_surface.end(), 1)},
      {"n_inner_surface_cells",
       std::count(mesh.on_inner_surface.begin(), mesh.on_inner_surface.end(), 1)},
      {"mesh_time_s", mesh_seconds},
      {"cells_per_s", static_cast<double>(mesh.n_cells()) / mesh_seconds},
      {"wall_time_s", wall},
      {"provenance", provenance_json(provenance)},
  };
  write_json_file(dir + "summary.json", summary);
  stage.publish();
  std::cout << fmt::format(
      "ringfrag mesh: {} cells, {} links, kept area {:.6g} of {:.6g} (dropped {:.2e}), "
      "meshed in {:.3f} s; results in {}\n",
      mesh.n_cells(), mesh.n_links(), mesh.area_kept, mesh.area_ring, mesh.area_dropped_fraction(),
      mesh_seconds, options.output_dir);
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
