// SPDX-License-Identifier: GPL-3.0-or-later
// The arms of a comparison (docs/compare.md): each a registered method plus parameter overrides,
// read from the compare.arms table (or the default arms, DEM against the FEM calibrated to it),
// and the configuration each arm's campaign and runs use.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/compare/arm_table.hpp"
#include "ringfrag/compare/comparison_parameters.hpp"

namespace ringfrag::compare {

/// The key of `below` in arm `arm`'s table: compare.arms.<arm>.<below> (what errors name).
std::string arm_key(const std::string& arm, const std::string& below);

struct Arm {
  std::string name;    ///< user-chosen; the campaign directory DIR/<name>
  std::string method;  ///< a registered method
  std::vector<ArmOverride> overrides;
};

/// The default comparison when no arm is given: `dem` (method dem) against `fem` (method fem,
/// calibrated to the DEM: fem.calibration = "dem"). The one place that knows it. Throws
/// ConfigError("compare.arms", …) saying which arms to give when this build cannot run it
/// (no fem method, or no fem.calibration parameter).
std::vector<Arm> default_arms(const MethodRegistry& methods, const ParameterRegistry& parameters);

/// The arms of `config`'s compare.arms table in the order first given, each checked: a name of
/// letters, digits, '_' and '-'; a registered method; `calibration` translated to the override
/// fem.calibration (ConfigError naming compare.arms.<arm>.calibration when that is no
/// parameter); every `set` key a registered parameter with a valid value (ConfigError naming
/// compare.arms.<arm>.set.<key>), and not one of the grid's (sweep.thicknesses, strain_rates,
/// realizations, seed, method) or the comparison's own. When no arm of the table gives a
/// method, the arms are the default ones, each with what the table gives for it (its `set`
/// overrides added, its calibration replaced; another arm name is an error naming
/// compare.arms.<arm>.method) — so `--set compare.arms.fem.set.cohesive.sigma_c=…` changes the
/// default comparison. Also checks that compare.reference names an arm and that there are at
/// least two.
std::vector<Arm> comparison_arms(const Config& config, const MethodRegistry& methods);

/// `base` with sweep.method = the arm's method and its overrides applied in order (ConfigError
/// naming the override's source key for a bad one), without the compare.arms and
/// compare.factors tables: the
/// configuration `ringfrag sweep` would run for this arm (its campaign's sweep.toml).
Config arm_config(const Config& base, const Arm& arm);
/// What an arm runs with: arm_config, with the material of a calibrated arm (fem.calibration =
/// dem: compare/calibration.hpp, from the cache or measured now) and then the arm's overrides
/// again, so that they apply last.
Config arm_run_config(const Config& base, const Arm& arm, const MethodRegistry& methods,
                      Communicator communicator,
                      const std::function<void(const std::string&)>& log = {});

/// The index of the reference arm (compare.reference, or 0).
std::size_t reference_arm(const std::vector<Arm>& arms, const ComparisonParameters& parameters);

}  // namespace ringfrag::compare
