// SPDX-License-Identifier: GPL-3.0-or-later
// Declaring and reading the FEM model's parameters (fem_parameters.hpp), both from the one
// list in FemParameters::bind.
#include "ringfrag/fem/fem_parameters.hpp"

#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/parameters.hpp"

namespace ringfrag::fem {

void declare_fem_model_parameters(ParameterRegistry& registry) {
  declare_parameters<FemParameters>(registry);
}

FemParameters fem_parameters_from_config(const Config& config) {
  const FemParameters p = read_parameters<FemParameters>(config);
  p.cohesive.check();  // ConfigError naming the key for an impossible law
  // The cell kick is a direction of the uniform kick; the homogeneous expansion gives every
  // node v = rate·X, the DEM's cell-centre field at the nodes (docs/fem.md, "Loading").
  if (p.kick_per_cell && config.registry().find("load.profile") &&
      RunParameters::from_config(config).profile != LoadProfile::uniform)
    throw ConfigError("fem.kick",
                      "cell is a direction of the uniform kick (load.profile = uniform); the "
                      "homogeneous expansion gives every node v = rate X, the cell-centre field "
                      "of the DEM at the nodes: set fem.kick = node or load.profile = uniform");
  return p;
}

void declare_fem_parameters(ParameterRegistry& r) {
  declare_fem_model_parameters(r);
  declare_parameters<FemRunParameters>(r);
}

}  // namespace ringfrag::fem
