// SPDX-License-Identifier: GPL-3.0-or-later
// Declaring and reading the DEM model's parameters through ModelParameters::bind (one default,
// one place), plus the checks across fields that a single key's range cannot express.
#include "ringfrag/dem/dem_parameters.hpp"

#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/parameter_binding.hpp"

namespace ringfrag::dem {

void declare_dem_model_parameters(ParameterRegistry& registry) {
  declare_parameters<ModelParameters>(registry);
}

ModelParameters model_parameters_from_config(const Config& config) {
  ModelParameters m = read_parameters<ModelParameters>(config);
  if (m.beam.threshold_distribution == ThresholdDistribution::uniform &&
      m.beam.threshold_spread >= 1.0)
    throw ConfigError("beam.threshold_spread", "must be below 1 for the uniform distribution");
  return m;
}

}  // namespace ringfrag::dem
