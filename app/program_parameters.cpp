// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/app/program_parameters.hpp"

#include "ringfrag/common/parameters.hpp"
#include "ringfrag/compare/analysis.hpp"
#include "ringfrag/compare/calibration.hpp"
#include "ringfrag/compare/comparison.hpp"
#include "ringfrag/compare/sweep_plan.hpp"

namespace ringfrag::app {

ParameterRegistry program_parameters(const MethodRegistry& methods) {
  ParameterRegistry r;
  declare_mesh_parameters(r);
  declare_run_parameters(r);
  for (const Method& m : methods.all())
    if (m.declare_parameters) m.declare_parameters(r);
  compare::declare_sweep_parameters(r, methods.names());
  compare::declare_analysis_parameters(r);
  compare::declare_calibration_parameters(r);
  compare::declare_comparison_parameters(r);
  return r;
}

}  // namespace ringfrag::app
