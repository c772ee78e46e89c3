// SPDX-License-Identifier: GPL-3.0-or-later
// Declaring and reading the FEM model's parameters (fem_parameters.hpp), both from the one
// list in FemParameters::bind.
#include "ringfrag/fem/fem_parameters.hpp"

#include "ringfrag/common/errors.hpp"

namespace ringfrag::fem {

void declare_fem_model_parameters(ParameterRegistry& registry) {
  declare_parameters<FemParameters>(registry);
}

FemParameters fem_parameters_from_config(const Config& config) {
  const FemParameters p = read_parameters<FemParameters>(config);
  const CohesiveLaw check(p.cohesive);  // throws ConfigError naming the key for an impossible law
  // The cell kick is a direction of the uniform kick; the homogeneous expansion gives every
  // node v = rate·X, the DEM's cell-centre field at the nodes (docs/fem.md, "Loading").
  if (p.kick_per_cell && config.registry().find("load.profile") &&
      config.string("load.profile") != "uniform")
    throw ConfigError("fem.kick",
                      "cell is a direction of the uniform kick (load.profile = uniform); the " +
                          config.string("load.profile") +
                          " expansion gives every node v = rate X, the cell-centre field of the "
                          "DEM at the nodes: set fem.kick = node or load.profile = uniform");
  return p;
}

void declare_fem_parameters(ParameterRegistry& r) {
  declare_fem_model_parameters(r);
  r.declare_real("fem.wave_speed", 0.0, "l0/t",
                 "elastic wave speed v_e; 0 = measured on a strip (cached)", material_scale(true));
  r.declare_string("fem.calibration", "none",
                   "take the material of this method, measured (ringfrag calibrate; cached): "
                   "sets fem.young_modulus, fem.poisson_ratio, cohesive.sigma_c and cohesive.G_c",
                   {"none", "dem"});
}

}  // namespace ringfrag::fem
