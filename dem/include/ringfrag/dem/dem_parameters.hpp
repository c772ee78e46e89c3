// SPDX-License-Identifier: GPL-3.0-or-later
// The DEM model's configuration keys: declared from, and read into, ModelParameters through its
// bind() (common/include/ringfrag/common/parameter_binding.hpp), so that every default is
// written once, in the member initialisers of ModelParameters, BeamParameters and
// ContactParameters. The driver-only keys (run.threads, dem.wave_speed) stay with dem_run.
#pragma once

#include "ringfrag/common/config.hpp"
#include "ringfrag/dem/dem_model.hpp"

namespace ringfrag::dem {

/// beam.*, contact.*, run.integrator, run.dt_safety, with the defaults of a default-constructed
/// ModelParameters (material.density is declared with the mesh parameters).
void declare_dem_model_parameters(ParameterRegistry& registry);

/// The model parameters from a resolved configuration; throws ConfigError naming the key when a
/// value is invalid in combination with another (beam.threshold_spread ≥ 1 with the uniform
/// distribution).
ModelParameters model_parameters_from_config(const Config& config);

}  // namespace ringfrag::dem
