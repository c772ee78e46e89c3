// SPDX-License-Identifier: GPL-3.0-or-later
// Declarations of the parameters owned by common/ (ring, lattice, mesh, and the loading and run
// parameters shared by both solvers).
#pragma once

#include <cstdint>
#include <string>

#include "ringfrag/common/config.hpp"

namespace ringfrag {

/// ring.R, ring.thickness, lattice.type, lattice.disorder, lattice.seed, mesh.min_area,
/// mesh.sliver_rule.
void declare_mesh_parameters(ParameterRegistry& registry);

/// The initial velocity of a run (load.profile, docs/dem.md).
enum class LoadProfile { homogeneous, uniform };

/// The parameters every solver shares (the density, the loading and the run's time line and
/// files), each bound once with its default, unit, doc and range (parameter_binding.hpp).
struct RunParameters {
  double density = 1.0;
  double strain_rate = 0.004;  ///< ε̇R/v_e [1]
  // Homogeneous by default: the model choice of the screening in docs/reproduction.md ("Model
  // variants"), for both methods (the same loading is the like-for-like comparison).
  LoadProfile profile = LoadProfile::homogeneous;
  double t_max = 20.0, quiet_time = 1.0;
  /// Half a breathing period π R/v_e: a ring below the threshold has been through its greatest
  /// strain, at a quarter period (docs/dem.md, "Loading and the end of a run").
  double t_min = 3.141592653589793;
  double output_interval = 0.05;  ///< [R/v_e]
  std::int64_t snapshots = 10;
  double checkpoint_interval = 1800.0, log_interval = 60.0;  ///< [s]
  std::string fragment_colours = "type";

  template <class Binder>
  void bind(Binder& b) {
    const Range positive{0.0, {}, true, false};
    const Range non_negative{0.0, {}, false, false};
    b.real("material.density", density, "rho", "mass density of the solid (the unit of mass)",
           material_scale());
    b.real("load.strain_rate", strain_rate, "1",
           "normalised loading rate eps_dot * R / v_e (the raw rate is reported)",
           normalised_rate_range());
    b.choice("load.profile", profile,
             "initial radial velocity: homogeneous expansion v = eps_dot r, or uniform speed v0 "
             "= eps_dot R",
             {{LoadProfile::homogeneous, "homogeneous"}, {LoadProfile::uniform, "uniform"}});
    b.real("run.t_max", t_max, "R/v_e", "end of the run at the latest", positive);
    b.real("run.quiet_time", quiet_time, "R/v_e", "end the run when no link broke for this long",
           positive);
    b.real("run.t_min", t_min, "R/v_e",
           "never end before this (half a breathing period, pi R/v_e, by default)", non_negative);
    b.real("run.output_interval", output_interval, "R/v_e",
           "time between samples of the energy time series", positive);
    b.integer("run.snapshots", snapshots, "",
              "snapshots of the deformed state in run.h5 / run.xdmf",
              Range{0.0, 1000.0, false, false});
    b.real("run.checkpoint_interval", checkpoint_interval, "s",
           "wall time between checkpoints of a single run (DIR/checkpoint.h5, continued by "
           "--restart); 0 = only when interrupted",
           non_negative);
    b.real("run.log_interval", log_interval, "s",
           "wall time between plain progress lines when stderr is no terminal (a batch job's "
           "log); 0 = none",
           non_negative);
    b.string("run.fragment_colours", fragment_colours,
             "colours of fragments.png: by fragment type (spanning, bulk, inner and outer "
             "surface, powder; with a legend) or one colour per fragment",
             {"type", "fragment"});
  }

  static RunParameters from_config(const Config& config);
  /// The check across fields: a run.t_min set after run.t_max would never act (ConfigError
  /// naming run.t_min); the default run.t_min is only a floor.
  void check() const;
};

/// RunParameters, and its check across fields as a constraint of the registry.
void declare_run_parameters(ParameterRegistry& registry);

}  // namespace ringfrag
