// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/parameters.hpp"

#include "ringfrag/common/ring_mesh.hpp"

namespace ringfrag {

void declare_mesh_parameters(ParameterRegistry& registry) {
  registry.declare_real("ring.R", 30.0, "l0", "outer radius R of the ring",
                        Range{2.0, 5000.0, false, false});
  registry.declare_real("ring.thickness", 0.1, "1",
                        "relative thickness dR/R of the ring; 1 is a full disc",
                        Range{0.0, 1.0, true, false});
  registry.declare_string("lattice.type", "vectorizable",
                          "generator points: one per grid cell (vectorizable) or fully random",
                          {"vectorizable", "poisson"});
  registry.declare_real("lattice.disorder", 1.0, "l0",
                        "side b of the centred sub-square holding each generator (vectorizable)",
                        Range{0.0, 1.0, true, false});
  registry.declare_integer("lattice.seed", 1, "", "seed of the lattice's random numbers",
                           Range{0.0, 9.007199254740992e15, false, false});
  registry.declare_real("mesh.min_area", 0.1, "l0^2",
                        "cells clipped to an area below this are dropped as slivers",
                        Range{0.0, 1.0, false, true});
}

void declare_run_parameters(ParameterRegistry& r) {
  const Range positive{0.0, {}, true, false};
  r.declare_real("material.density", 1.0, "rho", "mass density of the solid (the unit of mass)", positive);
  r.declare_real("load.strain_rate", 0.004, "1",
                 "normalised loading rate eps_dot * R / v_e (the raw rate is reported)",
                 Range{0.0, 1000.0, true, false});
  r.declare_string("load.profile", "uniform",
                   "initial radial velocity: uniform speed v0 = eps_dot R, or homogeneous v = eps_dot r",
                   {"uniform", "homogeneous"});
  r.declare_real("run.t_max", 20.0, "R/v_e", "end of the run at the latest", positive);
  r.declare_real("run.quiet_time", 1.0, "R/v_e", "end the run when no link broke for this long", positive);
  r.declare_real("run.t_min", 6.283185307179586, "R/v_e",
                 "never end before this (one breathing period 2 pi R/v_e by default)",
                 Range{0.0, {}, false, false});
  r.declare_real("run.output_interval", 0.05, "R/v_e", "time between samples of the energy time series",
                 positive);
  r.declare_integer("run.snapshots", 10, "", "snapshots of the deformed state in run.h5 / run.xdmf",
                    Range{0.0, 1000.0, false, false});
}

MeshParameters MeshParameters::from_config(const Config& config) {
  MeshParameters p;
  p.outer_radius = config.real("ring.R");
  p.thickness = config.real("ring.thickness");
  p.lattice = config.string("lattice.type") == "poisson" ? LatticeType::poisson
                                                          : LatticeType::vectorizable;
  p.disorder = config.real("lattice.disorder");
  p.seed = static_cast<std::uint64_t>(config.integer("lattice.seed"));
  p.min_area = config.real("mesh.min_area");
  return p;
}

}  // namespace ringfrag
