// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/dem/dem_run.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/mesh_io.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/run_output.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/dem/wave_speed.hpp"

namespace ringfrag::dem {

void declare_dem_parameters(ParameterRegistry& r) {
  declare_dem_model_parameters(r);
  r.declare_integer("run.threads", 0, "", "OpenMP threads (0 = all cores); results do not depend on it",
                    Range{0.0, 1024.0, false, false});
  r.declare_real("dem.wave_speed", 0.0, "l0/t",
                 "elastic wave speed v_e; 0 = measured on the lattice (cached)",
                 Range{0.0, {}, false, false});
}

namespace {

using Clock = std::chrono::steady_clock;

struct TimeSeries {
  std::vector<double> time, kinetic, elastic, contact, dissipated;
  std::vector<std::int64_t> broken;
};

}  // namespace

nlohmann::json run_dem(const Config& config, const std::string& out_dir, const DemRunOptions& options) {
  const auto wall_start = Clock::now();
  const MeshParameters mesh_parameters = MeshParameters::from_config(config);
  const ModelParameters model_parameters = model_parameters_from_config(config);
  const double rate_normalized = config.real("load.strain_rate");
  const bool homogeneous = config.string("load.profile") == "homogeneous";
  const auto threads = config.integer("run.threads");
  if (threads > 0) omp_set_num_threads(static_cast<int>(threads));
  const int n_threads = omp_get_max_threads();

  if (options.write_files) {
    prepare_output_dir(out_dir);
    write_text_file(out_dir + "/config.toml", config.to_toml(true));
  }

  const RingMesh mesh = build_ring_mesh(mesh_parameters);
  bool wave_speed_cached = false;
  double wave_speed = config.real("dem.wave_speed");
  const bool wave_speed_measured = wave_speed == 0.0;
  if (wave_speed_measured) wave_speed = cached_wave_speed(model_parameters, mesh_parameters, &wave_speed_cached);

  const double R = mesh.outer_radius;
  const double time_unit = R / wave_speed;  // R / v_e
  const double strain_rate = rate_normalized * wave_speed / R;
  RunSchedule schedule(config, time_unit);

  DemModel model(mesh, model_parameters);
  if (homogeneous) model.set_radial_velocity_homogeneous(strain_rate);
  else model.set_radial_velocity_uniform(strain_rate * R);
  const double e_initial = model.kinetic_energy();
  const double dt = model.time_step();

  // run.h5 is written to a temporary and renamed into place at the end: an interrupted run
  // leaves no run.h5 behind.
  std::unique_ptr<AtomicFile> h5_file;
  std::unique_ptr<Hdf5File> h5;
  if (options.write_files) {
    h5_file = std::make_unique<AtomicFile>(out_dir + "/run.h5");
    h5 = std::make_unique<Hdf5File>(h5_file->temporary_path(), Hdf5File::Mode::create);
    write_mesh(*h5, "/mesh", mesh);
  }
  std::vector<XdmfGrid> grids;
  std::vector<Vec2> polygon;
  auto write_snapshot = [&](std::size_t k) {
    if (!h5) return;
    std::vector<double> vertices, velocity, angle;
    vertices.reserve(2 * mesh.vertices.size());
    velocity.reserve(3 * mesh.n_cells());
    for (std::size_t b = 0; b < mesh.n_cells(); ++b) {
      model.world_polygon(b, polygon);
      for (const Vec2& p : polygon) vertices.insert(vertices.end(), {p.x, p.y});
      velocity.insert(velocity.end(), {model.vx(b), model.vy(b), 0.0});
      angle.push_back(model.phi(b));
    }
    const std::string g = fmt::format("/snapshots/{:04d}/", k);
    h5->write(g + "vertices", vertices, 2);
    h5->write(g + "velocity", velocity, 3);
    h5->write(g + "angle", angle);
    h5->set_attribute(g.substr(0, g.size() - 1), "time", model.time());
    XdmfGrid grid;
    grid.name = fmt::format("snapshot_{:04d}", k);
    grid.time = model.time();
    grid.geometry_dataset = g + "vertices";
    grid.attributes = {{"velocity", g + "velocity", 3, true, false}, {"angle", g + "angle", 1, true, false},
                       {"cell_id", "/mesh/cells/id", 1, true, true}};
    grids.push_back(grid);
  };

  TimeSeries series;
  auto sample = [&] {
    series.time.push_back(model.time());
    series.kinetic.push_back(model.kinetic_energy());
    series.elastic.push_back(model.elastic_energy());
    series.contact.push_back(model.contact_energy());
    series.dissipated.push_back(model.dissipated_energy());
    series.broken.push_back(static_cast<std::int64_t>(model.n_beams_broken()));
    const double total = series.kinetic.back() + series.elastic.back();
    // No external work is done after t = 0, so the mechanical energy cannot grow: a large
    // excess means the integration went unstable.
    if (!(total <= 1.5 * e_initial + 1e-300)) {
      std::size_t fastest = 0;
      double vmax = 0;
      for (std::size_t b = 0; b < mesh.n_cells(); ++b) {
        const double v = std::hypot(model.vx(b), model.vy(b));
        if (v > vmax) vmax = v, fastest = b;
      }
      throw InstabilityError(fmt::format(
          "instability at step {} (t = {:.6g}): kinetic + elastic energy {:.4g} exceeds the initial "
          "{:.4g}; fastest body {} at speed {:.4g}; reduce run.dt_safety",
          model.n_steps(), model.time(), total, e_initial, fastest, vmax));
    }
  };

  sample();
  write_snapshot(0);
  ProgressLine progress(options.progress);
  const auto loop_start = Clock::now();
  std::string end_reason;
  while (true) {
    model.step();
    const double t = model.time();
    if (options.stop_requested && *options.stop_requested)
      throw RunInterrupted(fmt::format("interrupted at step {} (t = {:.3f} R/v_e); no results written",
                                       model.n_steps(), t / time_unit));
    if (schedule.sample_due(t)) sample();
    if (schedule.snapshot_due(t)) write_snapshot(schedule.next_snapshot());
    end_reason = schedule.end_reason(t, model.last_break_time());
    if (!end_reason.empty()) break;
    if (progress.due(model.n_steps()))
      progress.show(model.n_steps(), t, schedule, model.last_break_time(),
                    fmt::format("broken {}/{}", model.n_beams_broken(), model.beams().size()));
  }
  progress.finish();
  const double loop_seconds = std::chrono::duration<double>(Clock::now() - loop_start).count();
  if (series.time.back() < model.time()) sample();
  if (schedule.final_snapshot_due()) write_snapshot(schedule.next_snapshot());

  // Fragments from the shared module, in the final state.
  const auto output_start = Clock::now();
  std::vector<Vec2> position(mesh.n_cells()), velocity(mesh.n_cells());
  for (std::size_t b = 0; b < mesh.n_cells(); ++b) {
    position[b] = {model.x(b), model.y(b)};
    velocity[b] = {model.vx(b), model.vy(b)};
  }
  const std::vector<std::uint8_t> intact = model.link_intact();
  const FragmentAnalysis fragments = identify_fragments(mesh, model.mass(), intact, &position, &velocity);

  const double e_kin = series.kinetic.back(), e_el = series.elastic.back();
  const double e_con = series.contact.back(), e_dis = series.dissipated.back();
  const double balance_error = std::abs(e_kin + e_el + e_con + e_dis - e_initial) / e_initial;
  const double steps = static_cast<double>(model.n_steps());

  nlohmann::json summary = {
      {"method", "dem"},
      {"n_cells", mesh.n_cells()},
      {"n_beams", model.beams().size()},
      {"n_beams_broken", model.n_beams_broken()},
      {"strain_rate", strain_rate},
      {"strain_rate_normalized", rate_normalized},
      {"load_profile", homogeneous ? "homogeneous" : "uniform"},
      {"wave_speed", wave_speed},
      {"wave_speed_source", wave_speed_measured ? (wave_speed_cached ? "cache" : "measured") : "configured"},
      {"dt", dt},
      {"omega_max", model.omega_max()},
      {"omega_max_beams", model.omega_max_beams()},
      {"omega_max_contact", model.omega_max_contact()},
      {"n_steps", model.n_steps()},
      {"t_end", model.time()},
      {"t_end_normalized", model.time() / time_unit},
      {"end_reason", end_reason},
      {"threads", n_threads},
      {"beam_steps_per_s", static_cast<double>(model.beams().size()) * steps / loop_seconds},
      {"polygon_steps_per_s", static_cast<double>(mesh.n_cells()) * steps / loop_seconds},
      {"energy",
       {{"initial", e_initial},
        {"kinetic", e_kin},
        {"elastic", e_el},
        {"contact", e_con},
        {"dissipated", e_dis},
        {"dissipated_breaking", model.dissipated_by_breaking()},
        {"balance_error", balance_error}}},
  };
  const nlohmann::json fragment_json = to_json(fragments.summary);
  for (const auto& [key, value] : fragment_json.items()) summary[key] = value;

  if (options.write_files) {
    write_fragment_table(*h5, fragments);
    // The final state: positions and velocities as gathered for the fragments above.
    std::vector<double> pos, vel, angle, omega;
    for (std::size_t b = 0; b < mesh.n_cells(); ++b) {
      pos.insert(pos.end(), {position[b].x, position[b].y});
      vel.insert(vel.end(), {velocity[b].x, velocity[b].y});
      angle.push_back(model.phi(b));
      omega.push_back(model.omega(b));
    }
    h5->write("/final/position", pos, 2);
    h5->write("/final/velocity", vel, 2);
    h5->write("/final/angle", angle);
    h5->write("/final/angular_velocity", omega);
    h5->write("/final/link_intact", intact);
    h5->write("/time_series/time", series.time);
    h5->write("/time_series/kinetic", series.kinetic);
    h5->write("/time_series/elastic", series.elastic);
    h5->write("/time_series/contact", series.contact);
    h5->write("/time_series/dissipated", series.dissipated);
    h5->write("/time_series/broken_beams", series.broken);
    h5->set_attribute("/", "method", std::string("dem"));
    h5->set_attribute("/", "summary", summary.dump());
    h5->close();
    h5_file->commit();

    // The final state in ParaView: original positions coloured by fragment.
    XdmfGrid final_grid;
    final_grid.name = "fragments";
    final_grid.time = model.time();
    final_grid.attributes = {{"fragment", "/fragments/cell_fragment", 1, true, true},
                             {"cell_id", "/mesh/cells/id", 1, true, true}};
    std::vector<XdmfGrid> all = grids;
    write_xdmf(out_dir + "/run.xdmf", "run.h5", mesh, "/mesh", all.empty() ? std::vector<XdmfGrid>{final_grid} : all);
    write_xdmf(out_dir + "/fragments.xdmf", "run.h5", mesh, "/mesh", {final_grid});

    const auto& s = fragments.summary;
    draw_fragments_png(out_dir + "/fragments.png", mesh, fragments,
                       fmt::format("DEM  R = {} l0, dR/R = {}, rate {} (normalised): {} fragments, {} spanning, {} powder",
                                   R, mesh_parameters.thickness, rate_normalized, s.total, s.spanning, s.powder));
  }
  const double output_seconds = std::chrono::duration<double>(Clock::now() - output_start).count();
  summary["wall_time_s"] = std::chrono::duration<double>(Clock::now() - wall_start).count();
  if (options.write_files) write_json_file(out_dir + "/summary.json", summary);

  if (options.fragments_out) *options.fragments_out = fragments;
  if (options.timing_table) {
    const ringfrag::SectionTimes& st = model.section_times();
    const double other = std::max(0.0, loop_seconds - st.total());
    std::printf("\n  section          time [s]      %%\n");
    for (std::size_t k = 0; k < st.size(); ++k)
      std::printf("  %-15s %9.3f  %5.1f\n", st.name(k).c_str(), st.seconds(k),
                  100 * st.seconds(k) / loop_seconds);
    std::printf("  %-15s %9.3f  %5.1f\n", "observe/other", other, 100 * other / loop_seconds);
    std::printf("  %-15s %9.3f\n", "output", output_seconds);
    std::printf("  %.3g polygon-steps/s, %.3g beam-steps/s on %d thread(s)\n\n",
                summary["polygon_steps_per_s"].get<double>(), summary["beam_steps_per_s"].get<double>(), n_threads);
  }
  return summary;
}

}  // namespace ringfrag::dem
