// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/parameters.hpp"

#include <fmt/format.h>

#include "ringfrag/common/parameter_binding.hpp"
#include "ringfrag/common/ring_mesh.hpp"

namespace ringfrag {

void declare_mesh_parameters(ParameterRegistry& registry) {
  declare_parameters<MeshParameters>(registry);
}

void declare_run_parameters(ParameterRegistry& r) {
  const Range positive{0.0, {}, true, false};
  r.declare_real("material.density", 1.0, "rho", "mass density of the solid (the unit of mass)",
                 material_scale());
  r.declare_real("load.strain_rate", 0.004, "1",
                 "normalised loading rate eps_dot * R / v_e (the raw rate is reported)",
                 Range{0.0, 1000.0, true, false});
  // homogeneous by default: the model choice of the screening in docs/reproduction.md ("Model
  // variants"), for both methods (the same loading is the like-for-like comparison).
  r.declare_string(
      "load.profile", "homogeneous",
      "initial radial velocity: homogeneous expansion v = eps_dot r, or uniform speed v0 = "
      "eps_dot R",
      {"homogeneous", "uniform"});
  r.declare_real("run.t_max", 20.0, "R/v_e", "end of the run at the latest", positive);
  r.declare_real("run.quiet_time", 1.0, "R/v_e", "end the run when no link broke for this long",
                 positive);
  r.declare_real("run.t_min", 6.283185307179586, "R/v_e",
                 "never end before this (one breathing period 2 pi R/v_e by default)",
                 Range{0.0, {}, false, false});
  // A run.t_min set after run.t_max would never act (the run ends at run.t_max): a mistake. The
  // default one (2 pi) is only a floor, and a short run.t_max alone ends the run earlier.
  r.declare_constraint([](const Config& c) {
    const bool set = c.real("run.t_min") != Config(c.registry()).real("run.t_min");
    if (set && c.real("run.t_min") > c.real("run.t_max"))
      throw ConfigError("run.t_min",
                        fmt::format("{:g} R/v_e is after run.t_max = {:g} R/v_e (a run "
                                    "never lasts beyond run.t_max); lower run.t_min "
                                    "or raise run.t_max",
                                    c.real("run.t_min"), c.real("run.t_max")));
  });
  r.declare_real("run.output_interval", 0.05, "R/v_e",
                 "time between samples of the energy time series", positive);
  r.declare_integer("run.snapshots", 10, "", "snapshots of the deformed state in run.h5 / run.xdmf",
                    Range{0.0, 1000.0, false, false});
  r.declare_real("run.checkpoint_interval", 1800.0, "s",
                 "wall time between checkpoints of a single run (DIR/checkpoint.h5, continued by "
                 "--restart); 0 = only when interrupted",
                 Range{0.0, {}, false, false});
  r.declare_real("run.log_interval", 60.0, "s",
                 "wall time between plain progress lines when stderr is no terminal (a batch "
                 "job's log); 0 = none",
                 Range{0.0, {}, false, false});
  r.declare_string("run.fragment_colours", "type",
                   "colours of fragments.png: by fragment type (spanning, bulk, inner and outer "
                   "surface, powder; with a legend) or one colour per fragment",
                   {"type", "fragment"});
}

MeshParameters MeshParameters::from_config(const Config& config) {
  return read_parameters<MeshParameters>(config);
}

}  // namespace ringfrag
