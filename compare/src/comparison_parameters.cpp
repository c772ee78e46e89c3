// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/compare/comparison_parameters.hpp"

#include "ringfrag/common/parameter_binding.hpp"

namespace ringfrag::compare {

ComparisonParameters ComparisonParameters::from_config(const Config& config) {
  return read_parameters<ComparisonParameters>(config);
}

void declare_comparison_parameters(ParameterRegistry& registry) {
  declare_parameters<ComparisonParameters>(registry);
  registry.declare_open_table(
      kArmsTable,
      "the arms: [compare.arms.NAME] method = \"dem\", calibration = \"dem\" (the FEM calibrated "
      "to the DEM), and [compare.arms.NAME.set] \"key\" = value (overrides applied last)");
  registry.declare_open_table(
      kFactorsTable,
      "one-factor changes of an arm, each run as an arm of its own and attributed "
      "(attribution.md): [compare.factors.NAME] arm = \"fem\" (the arm it changes), against = "
      "\"dem\" (whose verdicts it may flip), and [compare.factors.NAME.set] \"key\" = value");
}

}  // namespace ringfrag::compare
