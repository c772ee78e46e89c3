// SPDX-License-Identifier: GPL-3.0-or-later
// The FEM solver as the program reaches it: the entry of libringfrag-fem.so (deal.II, gmsh, TBB,
// Trilinos behind it), a plugin opened on first use (common/plugin.hpp), so that commands that
// run no FEM start without that stack. The method's description, parameters and calibration
// keys (fem_method.hpp, fem_parameters.hpp) are in the program itself; its runs, its material
// and its wave speed come through this struct.
#pragma once

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/material_probe.hpp"
#include "ringfrag/common/run_output.hpp"
#include "ringfrag/common/run_result.hpp"

namespace ringfrag::fem {

struct FemSolver {
  static constexpr int version = 1;
  int interface_version = version;
  /// run_fem (fem_run.hpp).
  RunResult (*run)(const Config&, const RunControl&) = nullptr;
  /// fem_material_model (fem_material.hpp) of the configuration, over the communicator.
  MaterialModel (*material)(const Config&, Communicator) = nullptr;
  /// cached_fem_wave_speed (fem_run.hpp) of the configuration.
  double (*wave_speed)(const Config&) = nullptr;
};

/// The solver of libringfrag-fem.so, opened on the first call (throws std::runtime_error naming
/// the file when it cannot be).
const FemSolver& fem_solver();

}  // namespace ringfrag::fem

/// The plugin's entry point.
extern "C" const ringfrag::fem::FemSolver* ringfrag_fem_solver();
