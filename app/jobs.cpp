// SPDX-License-Identifier: GPL-3.0-or-later
#include "jobs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "app.hpp"
#include "ringfrag/common/checkpoint.hpp"
#include "ringfrag/common/interruption.hpp"
#include "ringfrag/common/mesh_io.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/parameter_binding.hpp"
#include "ringfrag/common/parameters.hpp"
#include "ringfrag/common/picture.hpp"
#include "ringfrag/common/provenance.hpp"
#include "ringfrag/common/run_files.hpp"
#include "ringfrag/compare/sweep_plan.hpp"

namespace ringfrag::app {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

nlohmann::json mesh_summary(const RingMesh& mesh, double mesh_seconds) {
  return {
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
  };
}

void write_mesh_files(const std::string& dir, const RingMesh& mesh, const Provenance& provenance) {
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
}

/// The test hook RINGFRAG_CHECKPOINT_AT_STEP=N: checkpoint after step N and stop as if
/// interrupted (0 or unset: never).
std::uint64_t checkpoint_test_step() {
  const char* text = std::getenv("RINGFRAG_CHECKPOINT_AT_STEP");
  return text && *text ? std::strtoull(text, nullptr, 10) : 0;
}

/// Where the run's checkpoints go, how often, and (with --restart) the state it continues from:
/// the checkpoint of DIR, refused when it belongs to another method, configuration or number
/// of ranks (ConfigError naming the first differing parameter).
RunCheckpoints run_checkpoints(const Method& method, const Config& config, const std::string& dir,
                               bool restart) {
  RunCheckpoints c;
  c.path = dir + "/" + kCheckpointFile;
  c.identity = checkpoint_identity(method.name, config, world_size());
  c.interval_s = RunParameters::from_config(config).checkpoint_interval;
  c.stop_at_step = checkpoint_test_step();
  if (!restart) {
    if (world_rank() == 0 && std::filesystem::exists(c.path))
      std::cerr << fmt::format(
          "ringfrag: note: {} of an unfinished run is replaced by this run's (continue that run "
          "with --restart instead)\n",
          c.path);
    return c;
  }
  if (!std::filesystem::exists(c.path))
    throw ConfigError("--restart", fmt::format("{} holds no checkpoint ({}): nothing to continue; "
                                               "start the run without --restart",
                                               dir, kCheckpointFile));
  std::vector<std::string> free_keys = method.keys_without_effect;
  for (const std::string& key : restart_keys_without_effect()) free_keys.push_back(key);
  // A file that is no readable checkpoint — damaged, cut short, another file — is the user's
  // input to --restart: status 2 with the reason, not a failure of the run.
  // The state first: its checksum covers the recorded configuration too, so that a damaged
  // file is called damaged rather than a run of another configuration.
  try {
    auto state = std::make_shared<const RunState>(read_checkpoint_state(c.path));
    check_checkpoint_identity(read_checkpoint_identity(c.path), c.identity, config, free_keys,
                              c.path);
    c.restart = std::move(state);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw ConfigError("--restart", fmt::format("{} cannot be read as a checkpoint ({}); start the "
                                               "run without --restart",
                                               c.path, e.what()));
  }
  return c;
}

}  // namespace

MeshJobOutcome mesh_job(const Config& config, const std::string& output_dir) {
  const MeshParameters parameters = MeshParameters::from_config(config);
  const auto start = std::chrono::steady_clock::now();
  const Provenance provenance = current_provenance();
  std::optional<DirectoryLock> lock;
  std::optional<OutputStage> stage;
  if (!output_dir.empty()) {
    lock.emplace(claim_output_dir(output_dir, OutputKind::mesh));
    // The files appear together, when all are written (a failure leaves the directory as it was).
    stage.emplace(output_dir, std::vector<std::string>{"config.toml", "mesh.h5", "mesh.xdmf",
                                                       "mesh.png", "summary.json"});
    write_text_file(stage->path() + "/config.toml",
                    provenance_toml_header(provenance) + config.to_toml(true));
  }
  const auto meshing = std::chrono::steady_clock::now();
  MeshJobOutcome outcome;
  outcome.mesh = build_ring_mesh(parameters);
  outcome.mesh_seconds = seconds_since(meshing);
  outcome.summary = mesh_summary(outcome.mesh, outcome.mesh_seconds);
  if (stage) {
    const std::string dir = stage->path() + "/";
    write_mesh_files(dir, outcome.mesh, provenance);
  }
  outcome.summary["wall_time_s"] = seconds_since(start);
  outcome.summary["provenance"] = provenance_json(provenance);
  if (stage) {
    write_json_file(stage->path() + "/summary.json", outcome.summary);
    stage->publish();
  }
  return outcome;
}

RunJobOutcome run_job(const Method& method, const Config& loaded, const RunJob& job) {
  const bool root = world_rank() == 0;
  const bool files = !job.output_dir.empty();
  if (!files && job.restart)
    throw ConfigError("--restart",
                      "a run without an output directory has no checkpoint to "
                      "continue; give the directory of the interrupted run");
  // A ring that cannot be meshed is refused before a calibration (minutes) is spent on it, and
  // before DIR is made.
  check_mesh_geometry(MeshParameters::from_config(loaded));
  // DIR is this process's from before the calibration until its files are published: a second
  // command into the same --out is refused at once (the other ranks write nothing).
  DirectoryLock lock;
  if (files) on_rank0_agreed([&] { lock = begin_run_files(job.output_dir); });
  RunJobOutcome outcome{calibrated_config(method, loaded, Communicator::world, job.overrides),
                        RunResult{}, 0.0};
  RunControl control;
  if (files)
    control.checkpoints = run_checkpoints(method, outcome.config, job.output_dir, job.restart);
  // Without files there is nothing to keep the snapshots and the method's arrays for.
  control.keep_outputs = files;
  control.progress = job.progress;
  control.log_interval_s = job.log_interval_s;
  // Ctrl-C / SIGTERM (common/interruption.hpp, polled through control.stop_requested): finish
  // the current step, write a checkpoint, leave no results (RunInterrupted).
  outcome.result = method.run(outcome.config, control);
  if (!root || !files) return outcome;
  // The run has finished: a stop that comes now would lose it, so its results are written
  // within the longer grace period of a checkpoint, and the stop is reported as too late.
  const FinishingWrite writing;
  outcome.output_seconds =
      write_run_files(job.output_dir, outcome.config, outcome.result, methods().output_files());
  // The results supersede the checkpoint: a finished run has nothing to continue.
  std::error_code ignored;
  std::filesystem::remove(control.checkpoints.path, ignored);
  return outcome;
}

bool sweep_job(const Config& loaded, const std::string& dir, const SweepJob& job) {
  // Before the campaign's threads: its FEM runs and the probes' solves need MPI
  // (common/mpi_process.hpp).
  ensure_mpi();
  compare::check_sweep_geometry(loaded);  // before minutes of calibration are spent on it
  // A calibrated method's material is fixed before the campaign (each process calibrates alone,
  // so that the values do not depend on the rank count) and recorded in sweep.toml.
  const Config config =
      calibrated_config(methods().find(read_parameters<compare::SweepParameters>(loaded).method),
                        loaded, Communicator::self, job.overrides);
  if (compare::launched_under_mpi())
    return compare::run_sweep_mpi(config, dir, methods(), job.options) == 0;
  compare::run_sweep(config, dir, methods(), job.options);
  return true;
}

AnalysisOutcome analyze_job(const std::string& dir, bool figures) {
  AnalysisOutcome outcome;
  outcome.statistics = compare::collect_campaign(dir, registry());
  outcome.summary =
      compare::write_campaign(dir, outcome.statistics, compare::fit_campaign(outcome.statistics));
  // The tables are written: a figure script that cannot run or fails costs the figures only.
  if (figures) outcome.figures = compare::draw_figures(dir);
  return outcome;
}

}  // namespace ringfrag::app
