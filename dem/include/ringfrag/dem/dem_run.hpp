// SPDX-License-Identifier: GPL-3.0-or-later
// One DEM explosion from a resolved configuration: mesh, wave speed, loading, the time loop
// with the end-of-run rule, progress, observation, and the outputs of docs/output.md
// (run.h5, run.xdmf, fragments.png, summary.json).
#pragma once

#include <csignal>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/run_output.hpp"
#include "ringfrag/dem/dem_model.hpp"
#include "ringfrag/dem/dem_parameters.hpp"

namespace ringfrag::dem {

/// beam.*, contact.*, run.dt_safety (declare_dem_model_parameters), run.threads and
/// dem.wave_speed (the shared load.* and run.* keys come from declare_run_parameters).
/// model_parameters_from_config is in dem_parameters.hpp.
void declare_dem_parameters(ParameterRegistry& registry);

struct DemRunOptions {
  bool progress = false;       ///< progress line on stderr (the CLI sets it on a terminal)
  bool timing_table = true;    ///< per-section table on stdout at the end
  bool write_files = true;     ///< run.h5, run.xdmf, fragments.png, summary.json in out_dir
  /// When set, receives the final fragments (for campaigns: masses and types of every piece).
  FragmentAnalysis* fragments_out = nullptr;
  /// Polled every step; when it turns true the run stops with RunInterrupted and leaves no
  /// result files behind (the CLI sets it from SIGINT / SIGTERM).
  const volatile std::sig_atomic_t* stop_requested = nullptr;
};

/// The run was stopped on request (Ctrl-C): nothing was written under the final names.
using RunInterrupted = ringfrag::RunInterrupted;

/// Runs the explosion and returns the summary (also written to out_dir/summary.json).
/// Throws ConfigError for bad input and InstabilityError (with the step) for NaN/blow-up.
nlohmann::json run_dem(const Config& config, const std::string& out_dir,
                       const DemRunOptions& options = {});

}  // namespace ringfrag::dem
