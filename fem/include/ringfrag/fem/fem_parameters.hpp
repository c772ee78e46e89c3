// SPDX-License-Identifier: GPL-3.0-or-later
// The parameters of the FEM model (docs/fem.md), each declared once: the struct members hold the
// defaults, bind() lists every key with unit, doc and range (common/parameter_binding.hpp), and
// the two functions below declare the keys and read them back. fem.wave_speed belongs to the
// run (fem_run.cpp), material.density to the shared material.* group.
#pragma once

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/parameter_binding.hpp"
#include "ringfrag/fem/bulk_law.hpp"
#include "ringfrag/fem/cohesive_law.hpp"

namespace ringfrag::fem {

struct FemParameters {
  double density = 1.0;  ///< ρ [mass / l0²]
  ElasticParameters elastic;
  CohesiveParameters cohesive;
  bool cohesive_enabled = true;  ///< false: the links are welded (no interface ever opens)
  int elements_per_edge = 2;     ///< element edges per l0 of cell edge [1/l0]
  double min_edge = 0.1;         ///< cell corners closer than this are merged [l0] (fem_mesh.hpp)
  double dt_safety = 0.8;        ///< fraction of the central-difference limit 2/ω_max
  /// A fully separated pair interacts while |Δ| ≤ ρ·|s| (opening against the span of its frame,
  /// docs/fem.md "Contact"); bounds the frame terms the time step accounts for [1].
  double contact_reach = 0.25;
  /// The uniform kick (load.profile = uniform) of a node: along its own radius X/|X| (false), or
  /// along the radius through its cell's mass centre, so that every cell starts as a rigid body
  /// moving at v0 as the DEM's cells do (true) [fem.kick = node | cell].
  bool kick_per_cell = false;

  /// fem.* (except fem.wave_speed) and cohesive.*, in the order `ringfrag config` lists them.
  template <class Binder>
  void bind(Binder& b) {
    b.shared_real("material.density", density);
    elastic.bind(b);
    b.integer("fem.elements_per_edge", elements_per_edge, "1/l0",
              "element edges per l0 of cell edge (target size l0/n; every edge gets at least one)",
              Range{1.0, 64.0, false, false});
    b.real("fem.min_edge", min_edge, "l0",
           "cell edges shorter than this collapse to a corner before meshing (their links become "
           "point links)",
           Range{0.0, 0.5, false, true});
    b.real("fem.dt_safety", dt_safety, "1",
           "time step as a fraction of the central-difference limit 2/omega_max",
           Range{0.0, 1.0, true, false});
    b.real("fem.contact_reach", contact_reach, "1",
           "a fully separated interface pair acts (contact) only while its copies are closer than "
           "this fraction of the span of its frame",
           Range{0.0, 1.0, true, false});
    b.choice("fem.kick", kick_per_cell,
             "direction of the uniform kick (load.profile = uniform only): each node along its "
             "own radius, or every node of a cell along the radius through the cell's mass "
             "centre (the DEM's rigid-cell kick)",
             {{false, "node"}, {true, "cell"}});
    b.boolean("cohesive.enabled", cohesive_enabled,
              "cohesive interfaces can open (false: links welded, unbreakable)");
    cohesive.bind(b);
  }
};

/// Declares the keys FemParameters binds, with its member defaults.
void declare_fem_model_parameters(ParameterRegistry& registry);

/// The FEM's keys beside its model's: its wave speed and the material it takes.
struct FemRunParameters {
  double wave_speed = 0.0;  ///< v_e [l0/t]; 0: measured on a strip (cached)
  std::string calibration = "none";

  template <class Binder>
  void bind(Binder& b) {
    b.real("fem.wave_speed", wave_speed, "l0/t",
           "elastic wave speed v_e; 0 = measured on a strip (cached)", material_scale(true));
    b.string("fem.calibration", calibration,
             "take the material of this method, measured (ringfrag calibrate; cached): sets "
             "fem.young_modulus, fem.poisson_ratio, cohesive.sigma_c and cohesive.G_c",
             {"none", "dem"});
  }
};

/// fem.* and cohesive.*: the model's keys (declare_fem_model_parameters) and fem.wave_speed and
/// fem.calibration (the shared material.density, load.* and run.* keys come from
/// declare_run_parameters). The model parameters are read by fem_parameters_from_config.
void declare_fem_parameters(ParameterRegistry& registry);

/// The model parameters from a resolved configuration; throws ConfigError naming the key,
/// also for an impossible cohesive law (e.g. G_c too small for the softening).
FemParameters fem_parameters_from_config(const Config& config);

}  // namespace ringfrag::fem
