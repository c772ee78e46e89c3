// SPDX-License-Identifier: GPL-3.0-or-later
// The single runs of a comparison with their full outputs (docs/compare.md): the grid points of
// compare.pictures, run once per arm exactly as the sweep runs them, and `compare --point`.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/common/run_result.hpp"
#include "ringfrag/compare/arms.hpp"

namespace ringfrag::compare {

/// A grid point of compare.pictures.
struct PicturePoint {
  double thickness = 0, rate = 0;
  std::size_t realization = 0;
};

/// compare.pictures parsed and checked against the grid of `config` (ConfigError naming
/// compare.pictures for bad syntax or a point not on the grid).
std::vector<PicturePoint> picture_points(const Config& config);

/// What one run of an arm left in its directory.
struct ArmRun {
  std::string arm;
  std::optional<PicturePoint> point;  ///< the grid point (pictures); none for `compare --point`
  std::string dir;  ///< its run files (config.toml, run.h5, fragments.png, summary.json, …)
  RunSummary summary;
  double mean_cell_mass = 0;  ///< total mass / cells (0 when reused)
  bool reused = false;  ///< found finished in `dir` (not run again; summary without fragments)
};

/// One run of `arm` from `run_config` (the arm's configuration of that run) with its full
/// outputs (method.run with keep_outputs, then the run files) into `dir`, on this process
/// alone. With `reuse`, a run whose summary.json is already in `dir` is read back, not redone.
ArmRun run_arm_point(const Arm& arm, const Config& run_config, const MethodRegistry& methods,
                     const std::string& dir, bool reuse);

/// The run of `point` of the campaign of `arm_configuration` exactly as the sweep runs it (the
/// method's campaign preparation, then SweepPlan::run_config), with the base configuration's
/// run.snapshots so that run.h5 has its snapshots.
Config picture_run_config(const Config& arm_configuration, const MethodRegistry& methods,
                          const PicturePoint& point);

/// The pictures of compare.pictures: every point for every arm, DIR/pictures/<arm>/<point>/
/// (finished ones are reused). In the order point-major, arms in order.
std::vector<ArmRun> run_pictures(const Config& config, const std::vector<Arm>& arms,
                                 const MethodRegistry& methods, const std::string& dir);

}  // namespace ringfrag::compare
