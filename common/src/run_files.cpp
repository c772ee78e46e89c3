// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/run_files.hpp"

#include <fmt/format.h>

#include <cctype>
#include <chrono>

#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/mesh_io.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/provenance.hpp"
#include "ringfrag/common/run_output.hpp"

namespace ringfrag {

DirectoryLock begin_run_files(const std::string& dir) {
  return claim_output_dir(dir, OutputKind::run);
}

const std::vector<std::string>& shared_run_files() {
  static const std::vector<std::string> files = {"config.toml", "run.h5", "fragments.xdmf",
                                                 "fragments.png", "summary.json"};
  return files;
}

double write_run_files(const std::string& run_dir, const Config& config, const RunResult& result,
                       const std::vector<std::string>& method_files) {
  const auto start = std::chrono::steady_clock::now();
  // Written into a stage and published together: a failure leaves the directory as it was, and
  // a completed run replaces every file of the previous one (of whichever method).
  std::vector<std::string> owned = shared_run_files();
  owned.insert(owned.end(), method_files.begin(), method_files.end());
  OutputStage stage(run_dir, owned);
  const std::string& dir = stage.path();
  const Provenance provenance = current_provenance();
  write_text_file(dir + "/config.toml", provenance_toml_header(provenance) + config.to_toml(true));
  const RingMesh& mesh = *result.mesh;
  const RunSummary& s = result.summary;
  nlohmann::json summary = to_json(s);
  summary["provenance"] = provenance_json(provenance);
  {
    Hdf5File h5(dir + "/run.h5", Hdf5File::Mode::create);
    write_mesh(h5, "/mesh", mesh);
    if (result.method_output) result.method_output->write_h5(h5);
    write_fragment_table(h5, result.fragments);
    std::vector<double> position, velocity;
    for (std::size_t c = 0; c < result.cell_position.size(); ++c) {
      position.insert(position.end(), {result.cell_position[c].x, result.cell_position[c].y});
      velocity.insert(velocity.end(), {result.cell_velocity[c].x, result.cell_velocity[c].y});
    }
    h5.write("/final/position", position, "l0", 2);
    h5.write("/final/velocity", velocity, "l0/t", 2);
    h5.write("/final/link_intact", result.link_intact, "1");
    h5.write("/time_series/time", result.time_series.time, "t");
    for (const EnergySeries& e : result.time_series.energies)
      h5.write("/time_series/" + e.name, e.values, "E*l0^2");
    h5.write("/time_series/broken_links", result.time_series.links_broken, "1");
    h5.set_attribute("/", "method", s.method);
    write_provenance(h5, provenance);
    h5.set_attribute("/", "summary", summary.dump());
    h5.close();
  }
  if (result.method_output) result.method_output->write_xdmf(dir, mesh);
  XdmfGrid final_grid;
  final_grid.name = "fragments";
  final_grid.time = s.t_end;
  final_grid.attributes = {{"fragment", "/fragments/cell_fragment", 1, true, true},
                           {"cell_id", "/mesh/cells/id", 1, true, true}};
  write_xdmf(dir + "/fragments.xdmf", "run.h5", mesh, "/mesh", {final_grid});
  std::string method = s.method;
  for (char& c : method) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const FragmentSummary& f = s.fragments;
  draw_fragments_png(
      dir + "/fragments.png", mesh, result.fragments,
      fmt::format(
          "{}  R = {} l0, dR/R = {}, rate {} (normalised): {} fragments, {} spanning, {} powder",
          method, mesh.outer_radius, MeshParameters::from_config(config).thickness,
          s.strain_rate_normalized, f.total, f.spanning, f.powder),
      fragment_colours_from_config(config));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary["wall_time_s"] = s.performance.wall_time_s + seconds;
  write_json_file(dir + "/summary.json", summary);
  stage.publish();
  return seconds;
}

}  // namespace ringfrag
