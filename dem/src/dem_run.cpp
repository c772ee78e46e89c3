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
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/common/run_output.hpp"
#include "ringfrag/common/run_result.hpp"
#include "ringfrag/dem/wave_speed.hpp"

namespace ringfrag::dem {

void declare_dem_parameters(ParameterRegistry& r) {
  declare_dem_model_parameters(r);
  declare_parameters<DemRunParameters>(r);
}

namespace {

using Clock = std::chrono::steady_clock;

/// One state of the polygons and their beams for run.h5 / run.xdmf.
struct DemSnapshot {
  double time = 0;
  std::vector<double> vertices, velocity, angle;
  std::vector<double> position;           ///< centres of the bodies (n_cells × 2) [l0]
  std::vector<std::uint8_t> link_intact;  ///< per mesh link: 1 while its beam holds

  /// Every array of a snapshot, listed once with its name, units and columns: run.h5 writes
  /// them and a checkpoint keeps them (`S` is DemSnapshot or const DemSnapshot).
  template <class S, class F>
  static void for_each_array(S& s, F&& f) {
    f("vertices", s.vertices, "l0", 2);
    f("velocity", s.velocity, "l0/t", 3);
    f("angle", s.angle, "rad", 1);
    f("position", s.position, "l0", 2);
    f("link_intact", s.link_intact, "1", 1);
  }
};

/// The DEM's part of the run files: snapshots of the polygons, the final rotations.
class DemOutput : public MethodOutput, public SnapshotSeries<DemSnapshot> {
 public:
  std::vector<double> final_angle, final_angular_velocity;
  std::vector<double> link_break_time;  ///< per mesh link: when its beam broke [t], −1 intact

  void write_h5(Hdf5File& h5) const override {
    write_snapshots(h5);
    h5.write("/final/angle", final_angle, "rad");
    h5.write("/final/angular_velocity", final_angular_velocity, "1/t");
    h5.write("/final/link_break_time", link_break_time, "t");
  }

  void write_xdmf(const std::string& dir, const RingMesh& mesh) const override {
    std::vector<XdmfGrid> grids;
    std::vector<XdmfLineStep> links;
    for (std::size_t k = 0; k < snapshots.size(); ++k) {
      XdmfGrid grid;
      grid.name = fmt::format("snapshot_{:04d}", k);
      grid.time = snapshots[k].time;
      grid.time_normalized = snapshots[k].time / time_unit;
      grid.geometry_dataset = group(k) + "/vertices";
      // The final fragments on every step (docs/output.md): a colouring by fragment holds
      // while stepping through time and shows which cells end up together.
      grid.attributes = {{"velocity", group(k) + "/velocity", 3, true, false},
                         {"angle", group(k) + "/angle", 1, true, false},
                         {"cell_id", "/mesh/cells/id", 1, true, true},
                         {"fragment", "/fragments/cell_fragment", 1, true, true},
                         {"fragment_type", "/fragments/cell_type", 1, true, true},
                         {"powder", "/fragments/cell_powder", 1, true, true}};
      grids.push_back(grid);
      // The beams as lines between the two bodies' centres.
      XdmfLineStep step;
      step.time = grid.time;
      step.time_normalized = grid.time_normalized;
      step.lines.geometry_dataset = group(k) + "/position";
      step.lines.n_points = mesh.n_cells();
      step.lines.topology_dataset = "/mesh/links/cells";
      step.lines.n_lines = mesh.n_links();
      step.lines.attributes = {{"intact", group(k) + "/link_intact", 1, true, true}};
      links.push_back(step);
    }
    const std::string unit = fmt::format("t; R/v_e = {:.9g} t", time_unit);
    ringfrag::write_xdmf(dir + "/run.xdmf", "run.h5", mesh, "/mesh", grids, unit);
    write_lines_xdmf(dir + "/links.xdmf", "run.h5", links, unit);
  }
};

/// The DEM model as the shared time loop drives it (run_output.hpp: run_time_loop).
class DemStepper : public RunStepper {
 public:
  DemStepper(DemModel& model, const RingMesh& mesh, RunSummary& summary, RunTimeSeries& series,
             DemOutput* output, double e_initial)
      : model_(model),
        mesh_(mesh),
        summary_(summary),
        series_(series),
        output_(output),
        e_initial_(e_initial) {
    // E₀ = K + U + C + D: no external work after t = 0.
    series_.energies = {{"kinetic", {}, true},
                        {"elastic", {}, true},
                        {"contact", {}, true},
                        {"dissipated", {}, true}};
  }

  void step() override { model_.step(); }
  double time() const override { return model_.time(); }
  std::uint64_t n_steps() const override { return model_.n_steps(); }
  double last_break_time() const override { return model_.last_break_time(); }
  double last_sample_time() const override { return series_.time.back(); }
  std::string progress_detail() const override {
    return fmt::format("broken {}/{}", model_.n_links_broken(), model_.beams().size());
  }

  void sample() override {
    const double kinetic = model_.kinetic_energy(), elastic = model_.elastic_energy();
    series_.time.push_back(model_.time());
    series_.energies[0].values.push_back(kinetic);
    series_.energies[1].values.push_back(elastic);
    series_.energies[2].values.push_back(model_.contacts().energy());
    series_.energies[3].values.push_back(model_.dissipated_energy());
    series_.links_broken.push_back(static_cast<std::int64_t>(model_.n_links_broken()));
    // No external work is done after t = 0, so the mechanical energy cannot grow: a large
    // excess means the integration went unstable.
    const double total = kinetic + elastic;
    if (energy_blew_up(total, e_initial_)) {
      std::size_t fastest = 0;
      double vmax = 0;
      for (std::size_t b = 0; b < mesh_.n_cells(); ++b) {
        const double v = std::hypot(model_.vx(b), model_.vy(b));
        if (v > vmax) vmax = v, fastest = b;
      }
      throw InstabilityError(
          fmt::format("instability at step {} (t = {:.6g}): kinetic + elastic energy {:.4g} "
                      "exceeds the initial "
                      "{:.4g}; fastest body {} at speed {:.4g}; reduce run.dt_safety",
                      model_.n_steps(), model_.time(), total, e_initial_, fastest, vmax));
    }
  }

  /// The model, the time series, the snapshots kept so far and the wave speed's source.
  void archive(StateArchive archive) override {
    model_.archive(archive.group("model"));
    archive_time_series(archive.group("time_series"), series_);
    archive_wave_speed(archive.group("run"), summary_);
    if (output_) output_->archive_snapshots(archive);
  }

  void snapshot(std::size_t) override {
    if (!output_) return;
    DemSnapshot s;
    s.time = model_.time();
    s.vertices.reserve(2 * mesh_.vertices.size());
    s.velocity.reserve(3 * mesh_.n_cells());
    for (std::size_t b = 0; b < mesh_.n_cells(); ++b) {
      model_.world_polygon(b, polygon_);
      for (const Vec2& p : polygon_) s.vertices.insert(s.vertices.end(), {p.x, p.y});
      s.velocity.insert(s.velocity.end(), {model_.vx(b), model_.vy(b), 0.0});
      s.angle.push_back(model_.phi(b));
      s.position.insert(s.position.end(), {model_.x(b), model_.y(b)});
    }
    s.link_intact = model_.link_intact();
    output_->snapshots.push_back(std::move(s));
  }

 private:
  DemModel& model_;
  const RingMesh& mesh_;
  RunSummary& summary_;
  RunTimeSeries& series_;
  DemOutput* output_;
  double e_initial_;
  std::vector<Vec2> polygon_;
};

}  // namespace

RunResult run_dem(const Config& config, const RunControl& control) {
  const auto wall_start = Clock::now();
  const MeshParameters mesh_parameters = MeshParameters::from_config(config);
  const ModelParameters model_parameters = model_parameters_from_config(config);
  const DemRunParameters run_parameters = read_parameters<DemRunParameters>(config);
  const auto threads = run_parameters.threads;
  if (threads > 0) omp_set_num_threads(static_cast<int>(threads));
  const int n_threads = omp_get_max_threads();

  RunResult result;
  const auto setup_start = Clock::now();
  result.mesh = std::make_shared<const RingMesh>(build_ring_mesh(mesh_parameters));
  const RingMesh& mesh = *result.mesh;
  RunSummary& summary = result.summary;
  summary.wave_speed = run_parameters.wave_speed;
  if (summary.wave_speed == 0.0) {
    bool cached = false;
    summary.wave_speed = cached_wave_speed(model_parameters, mesh_parameters, &cached);
    summary.wave_speed_source = cached ? WaveSpeedSource::cache : WaveSpeedSource::measured;
  }

  const RunLoading loading(config, mesh.outer_radius, summary.wave_speed);
  RunSchedule schedule(config, loading.time_unit);

  DemModel model(mesh, model_parameters);
  loading.apply(model);
  const double e_initial = model.kinetic_energy();
  result.timing.setup_s = std::chrono::duration<double>(Clock::now() - setup_start).count();

  std::shared_ptr<DemOutput> output =
      control.keep_outputs ? std::make_shared<DemOutput>() : nullptr;
  if (output) output->time_unit = loading.time_unit;
  DemStepper stepper(model, mesh, summary, result.time_series, output.get(), e_initial);
  const LoopOutcome outcome = run_time_loop(stepper, schedule, control);

  // Fragments from the shared module, in the final state.
  result.cell_position.resize(mesh.n_cells());
  result.cell_velocity.resize(mesh.n_cells());
  for (std::size_t b = 0; b < mesh.n_cells(); ++b) {
    result.cell_position[b] = {model.x(b), model.y(b)};
    result.cell_velocity[b] = {model.vx(b), model.vy(b)};
  }
  result.link_intact = model.link_intact();
  result.fragments = identify_fragments(mesh, model.mass(), result.link_intact,
                                        &result.cell_position, &result.cell_velocity);
  if (output) {
    for (std::size_t b = 0; b < mesh.n_cells(); ++b) {
      output->final_angle.push_back(model.phi(b));
      output->final_angular_velocity.push_back(model.omega(b));
    }
    output->link_break_time = model.break_time();
  }

  summary.set_network("dem", mesh.n_cells(), model.beams().size(), model.n_links_broken());
  loading.describe(summary, model.n_steps(), model.time(), outcome.end_reason);
  summary.dt = model.time_step();
  summary.omega_max = model.omega_max();
  summary.energy = final_energies(result.time_series, e_initial);
  summary.energy.dissipated_breaking = model.dissipated_by_breaking();
  if (model.beams().damped) summary.energy.dissipated_damping = model.dissipated_by_damping();
  summary.breaks = break_timing(model.break_time(), loading.time_unit);
  summary.fragments = result.fragments.summary;
  summary.details = {{"omega_max_beams", model.omega_max_beams(), false},
                     {"omega_max_contact", model.omega_max_contact(), false},
                     {"damping_step_factor", model.damping_step_factor(), false},
                     {"added_mass_fraction", model.added_mass_fraction(), false},
                     {"mass_scaled_cells", static_cast<double>(model.n_mass_scaled_cells()), true}};
  const double steps = static_cast<double>(model.n_steps());
  summary.performance.threads = n_threads;
  summary.performance.throughput = {
      {"polygon_steps_per_s", static_cast<double>(mesh.n_cells()) * steps / outcome.loop_seconds,
       false},
      {"beam_steps_per_s", static_cast<double>(model.beams().size()) * steps / outcome.loop_seconds,
       false}};

  result.timing.loop_s = outcome.loop_seconds;
  result.timing.sections = model.section_times();
  result.timing.scope = fmt::format("{} thread(s)", n_threads);
  result.method_output = output;
  summary.performance.wall_time_s =
      std::chrono::duration<double>(Clock::now() - wall_start).count();
  return result;
}

}  // namespace ringfrag::dem
