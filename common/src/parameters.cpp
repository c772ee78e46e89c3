// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/parameters.hpp"

#include <fmt/format.h>

#include "ringfrag/common/parameter_binding.hpp"
#include "ringfrag/common/ring_mesh.hpp"

namespace ringfrag {

void declare_mesh_parameters(ParameterRegistry& registry) {
  declare_parameters<MeshParameters>(registry);
}

void declare_run_parameters(ParameterRegistry& registry) {
  declare_parameters<RunParameters>(registry);
  registry.declare_constraint([](const Config& c) { RunParameters::from_config(c).check(); });
}

RunParameters RunParameters::from_config(const Config& config) {
  return read_parameters<RunParameters>(config);
}

void RunParameters::check() const {
  if (t_min != RunParameters{}.t_min && t_min > t_max)
    throw ConfigError("run.t_min", fmt::format("{:g} R/v_e is after run.t_max = {:g} R/v_e (a run "
                                               "never lasts beyond run.t_max); lower run.t_min "
                                               "or raise run.t_max",
                                               t_min, t_max));
}

MeshParameters MeshParameters::from_config(const Config& config) {
  return read_parameters<MeshParameters>(config);
}

}  // namespace ringfrag
