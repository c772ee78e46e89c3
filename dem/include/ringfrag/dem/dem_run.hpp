// SPDX-License-Identifier: GPL-3.0-or-later
// One DEM explosion from a resolved configuration: mesh, wave speed, loading, the shared time
// loop with the end-of-run rule, observation, fragments. Returns a RunResult; writing files is
// the caller's (common/run_files.hpp).
#pragma once

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/run_output.hpp"
#include "ringfrag/common/run_result.hpp"
#include "ringfrag/dem/dem_model.hpp"
#include "ringfrag/dem/dem_parameters.hpp"

namespace ringfrag::dem {

/// beam.*, contact.*, run.integrator, run.dt_safety (declare_dem_model_parameters), run.threads and
/// dem.wave_speed (the shared load.* and run.* keys come from declare_run_parameters).
/// model_parameters_from_config is in dem_parameters.hpp.
void declare_dem_parameters(ParameterRegistry& registry);

/// Runs the explosion. Throws ConfigError for bad input, InstabilityError (with the step) for
/// NaN/blow-up, RunInterrupted when control.stop_requested turns true (polled every step).
RunResult run_dem(const Config& config, const RunControl& control = {});

}  // namespace ringfrag::dem
