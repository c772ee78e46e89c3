// SPDX-License-Identifier: GPL-3.0-or-later
// The jobs behind the sub-commands, without their printing: a mesh, one run of a method, a
// campaign and its analysis. The command line (cmd_*.cpp) and the Python module
// (python_module.cpp) both call these, so a job from Python takes the same path and writes the
// same files as the command.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/common/run_result.hpp"
#include "ringfrag/compare/analysis.hpp"
#include "ringfrag/compare/figures.hpp"
#include "ringfrag/compare/sweep.hpp"

namespace ringfrag::app {

/// The mesh of `config` and its summary (summary.json's fields); with `output_dir` not empty its
/// files too (config.toml, mesh.h5, mesh.xdmf, mesh.png, summary.json; published together).
// The implicit moves are noexcept; clang-tidy reads a throw into nlohmann::json's noexcept move
// (its invariant check).
// NOLINTNEXTLINE(bugprone-exception-escape)
struct MeshJobOutcome {
  RingMesh mesh;
  nlohmann::json summary;
  double mesh_seconds = 0;
};
MeshJobOutcome mesh_job(const Config& config, const std::string& output_dir);

/// One run of a method. `overrides` are the --set texts the configuration was loaded with (an
/// explicit one wins over a calibrated material); `output_dir` empty: the run writes nothing
/// (no lock, no checkpoint, no snapshots), its results are only handed back.
struct RunJob {
  std::string output_dir;
  std::vector<std::string> overrides;
  bool restart = false;  ///< continue from output_dir's checkpoint (--restart)
  bool progress = false;
  double log_interval_s = 0;  ///< plain progress lines (run.log_interval; 0: none)
};
struct RunJobOutcome {
  Config config;  ///< as run: calibrated, with the overrides
  RunResult result;
  double output_seconds = 0;  ///< the writing of the files (0 without output_dir)
};
/// Refuses a ring that cannot be meshed before anything is written or calibrated; claims
/// output_dir from before the calibration until its files are published (on rank 0, agreed by
/// every rank); runs; writes the files on rank 0 and removes the checkpoint.
RunJobOutcome run_job(const Method& method, const Config& loaded, const RunJob& job);

/// A campaign: calibrates the method's material once (recorded in sweep.toml), runs what is
/// missing in `dir` (on the ranks of an MPI launch when there is one), writes store.h5. Returns
/// whether this process is rank 0 (the one that goes on to the analysis).
struct SweepJob {
  std::vector<std::string> overrides;
  compare::SweepOptions options;
};
bool sweep_job(const Config& loaded, const std::string& dir, const SweepJob& job);

/// The analysis of a campaign directory: its statistics and fits, the tables and summary.json
/// written, then the figures drawn when `figures` is set.
// NOLINTNEXTLINE(bugprone-exception-escape): as MeshJobOutcome's
struct AnalysisOutcome {
  compare::CampaignStatistics statistics;
  nlohmann::json summary;  ///< the campaign's summary.json as written
  compare::FiguresOutcome figures;
};
AnalysisOutcome analyze_job(const std::string& dir, bool figures);

}  // namespace ringfrag::app
