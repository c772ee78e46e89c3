// SPDX-License-Identifier: GPL-3.0-or-later
// Declaring and reading the FEM model's parameters (fem_parameters.hpp), both from the one
// list in FemParameters::bind.
#include "ringfrag/fem/fem_parameters.hpp"

namespace ringfrag::fem {

void declare_fem_model_parameters(ParameterRegistry& registry) {
  declare_parameters<FemParameters>(registry);
}

FemParameters fem_parameters_from_config(const Config& config) {
  const FemParameters p = read_parameters<FemParameters>(config);
  const CohesiveLaw check(p.cohesive);  // throws ConfigError naming the key for an impossible law
  return p;
}

}  // namespace ringfrag::fem
