// SPDX-License-Identifier: GPL-3.0-or-later
// One DEM explosion from a resolved configuration: mesh, wave speed, loading, the shared time
// loop with the end-of-run rule, observation, fragments. Returns a RunResult; writing files is
// the caller's (common/run_files.hpp).
#pragma once

#include <cstdint>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/parameter_binding.hpp"
#include "ringfrag/common/run_output.hpp"
#include "ringfrag/common/run_result.hpp"
#include "ringfrag/dem/dem_model.hpp"
#include "ringfrag/dem/dem_parameters.hpp"

namespace ringfrag::dem {

/// The DEM's keys beside its model's: its threads and its wave speed.
struct DemRunParameters {
  // One thread unless asked: OpenMP threads that spin while waiting make a run on a busy
  // machine slower than one thread (docs/dem.md, "Determinism and threads").
  std::int64_t threads = 1;
  double wave_speed = 0.0;  ///< v_e [l0/t]; 0: measured on the lattice (cached)

  template <class Binder>
  void bind(Binder& b) {
    b.integer("run.threads", threads, "",
              "OpenMP threads (0 = all cores; default 1, safe on a shared machine); results "
              "do not depend on it",
              Range{0.0, 1024.0, false, false});
    b.real("dem.wave_speed", wave_speed, "l0/t",
           "elastic wave speed v_e; 0 = measured on the lattice (cached)", material_scale(true));
  }
};

/// beam.*, contact.*, run.integrator, run.dt_safety (declare_dem_model_parameters), run.threads and
/// dem.wave_speed (DemRunParameters) (the shared load.* and run.* keys come from
/// declare_run_parameters). model_parameters_from_config is in dem_parameters.hpp.
void declare_dem_parameters(ParameterRegistry& registry);

/// Runs the explosion. Throws ConfigError for bad input, InstabilityError (with the step) for
/// NaN/blow-up, RunInterrupted when control.stop_requested turns true (polled every step).
RunResult run_dem(const Config& config, const RunControl& control = {});

}  // namespace ringfrag::dem
