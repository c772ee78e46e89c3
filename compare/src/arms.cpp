// SPDX-License-Identifier: GPL-3.0-or-later
// The arms of a comparison: the compare.arms table read and checked, the default arms, and each
// arm's configuration (arms.hpp, docs/compare.md).
#include "ringfrag/compare/arms.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "ringfrag/common/errors.hpp"
#include "ringfrag/compare/calibration.hpp"

namespace ringfrag::compare {

namespace {

constexpr const char* kCalibrationKey = "fem.calibration";

std::vector<std::string> default_arm_names(const std::vector<Arm>& arms) {
  std::vector<std::string> names;
  names.reserve(arms.size());
  for (const Arm& a : arms) names.push_back(a.name);
  return names;
}

}  // namespace

std::string arm_key(const std::string& arm, const std::string& below) {
  return std::string(kArmsTable) + "." + arm + "." + below;
}

std::vector<Arm> default_arms(const MethodRegistry& methods, const ParameterRegistry& parameters) {
  // The comparison the project exists for: the DEM against the FEM calibrated to it.
  std::string missing;
  if (!methods.contains("dem") || !methods.contains("fem"))
    missing = "both the dem and the fem method (this build has: " +
              fmt::format("{}", fmt::join(methods.names(), ", ")) + ")";
  else if (!parameters.find(kCalibrationKey))
    missing = std::string("the parameter ") + kCalibrationKey + " (the FEM calibrated to the DEM)";
  if (!missing.empty())
    throw ConfigError(
        kArmsTable,
        "no arm with a method given, and the default arms (dem against fem calibrated to it) "
        "need " +
            missing +
            "; give two arms, e.g. --set compare.arms.a.method=dem --set compare.arms.b.method=dem "
            "--set compare.arms.b.set.beam.eps_th=0.006");
  Arm dem{"dem", "dem", {}};
  Arm fem{"fem", "fem", {{kCalibrationKey, "\"dem\"", arm_key("fem", "calibration")}}};
  return {dem, fem};
}

Config arm_config(const Config& base, const Arm& arm) {
  Config config = base;
  config.clear_open_table(kArmsTable);  // a plain campaign configuration: the arm's own
  config.clear_open_table(kFactorsTable);
  config.set("sweep.method", arm.method);
  for (const ArmOverride& o : arm.overrides) {
    try {
      config.set_from_string(o.key, o.text);
    } catch (const ConfigError& e) {
      throw ConfigError(o.source, e.reason());
    }
  }
  return config;
}

Config arm_run_config(const Config& base, const Arm& arm, const MethodRegistry& methods,
                      Communicator communicator, const CalibrationLog& log) {
  // The calibration (named by the arm's overrides) first, then the overrides once more: an
  // arm's set table is applied last, also over the calibrated parameters.
  bool from_cache = false;
  const Config configured = arm_config(base, arm);
  const Config calibrated =
      apply_calibration(configured, methods, methods.find(arm.method, arm_key(arm.name, "method")),
                        communicator, log, &from_cache);
  if (log && from_cache)
    log(fmt::format("arm {}: the calibration {} read from the cache", arm.name,
                    configured.value_text(kCalibrationKey)));
  return arm_config(calibrated, arm);
}

std::vector<Arm> comparison_arms(const Config& config, const MethodRegistry& methods) {
  const ParameterRegistry& parameters = config.registry();
  std::vector<Arm> arms;
  const std::vector<detail::NamedEntries> given =
      detail::named_entries(config, {kArmsTable,
                                     "an arm",
                                     ".method = \"dem\" (and .calibration, .set.<key>)",
                                     {"method", "calibration"},
                                     "a string",
                                     "every arm"});
  // Without any method in the table the arms are the default ones, each modified by what the
  // table gives for it (e.g. --set compare.arms.fem.set.cohesive.sigma_c=…); with one, the table
  // is the whole list and every arm gives its method.
  const bool any_method =
      std::any_of(given.begin(), given.end(), [](const auto& g) { return g.field("method"); });
  if (!any_method) arms = default_arms(methods, parameters);
  for (const detail::NamedEntries& g : given) {
    const std::string& name = g.name;
    const std::optional<std::string> method = g.field("method"),
                                     calibration = g.field("calibration");
    Arm* arm = nullptr;
    if (any_method) {
      if (!method)
        throw ConfigError(arm_key(name, "method"),
                          "missing: the method of the arm (this build has: " +
                              fmt::format("{}", fmt::join(methods.names(), ", ")) + ")");
      arm = &arms.emplace_back();
      arm->name = name;
      arm->method = methods.find(*method, arm_key(name, "method")).name;
    } else {
      const auto it =
          std::find_if(arms.begin(), arms.end(), [&](const Arm& a) { return a.name == name; });
      if (it == arms.end())
        throw ConfigError(arm_key(name, "method"),
                          "missing: no arm gives a method, so the arms are the default ones (" +
                              fmt::format("{}", fmt::join(default_arm_names(arms), ", ")) +
                              "), and this is not one of them; give every arm its method");
      arm = &*it;
    }
    if (calibration) {
      const std::string source = arm_key(name, "calibration");
      if (!parameters.find(kCalibrationKey))
        throw ConfigError(source, std::string("this build has no calibrated FEM (no parameter ") +
                                      kCalibrationKey +
                                      "); drop the key or build the calibration (ringfrag "
                                      "calibrate)");
      // Replaces the default arm's calibration.
      auto& o = arm->overrides;
      o.erase(std::remove_if(o.begin(), o.end(),
                             [](const ArmOverride& x) { return x.key == kCalibrationKey; }),
              o.end());
      arm->overrides.insert(arm->overrides.begin(),
                            {kCalibrationKey, "\"" + *calibration + "\"", source});
    }
    arm->overrides.insert(arm->overrides.end(), g.set.begin(), g.set.end());
  }
  for (const Arm& arm : arms) arm_config(config, arm);  // every override checked now
  if (arms.size() < 2)
    throw ConfigError(
        kArmsTable,
        "a comparison needs at least two arms (only " + arms.front().name +
            " given); add one, e.g. --set compare.arms.b.method=" + arms.front().method);
  reference_arm(arms, ComparisonParameters::from_config(config));
  return arms;
}

std::size_t reference_arm(const std::vector<Arm>& arms, const ComparisonParameters& parameters) {
  if (parameters.reference.empty()) return 0;
  std::string names;
  for (std::size_t k = 0; k < arms.size(); ++k) {
    if (arms[k].name == parameters.reference) return k;
    names += (k ? ", " : "") + arms[k].name;
  }
  throw ConfigError("compare.reference",
                    "no arm named '" + parameters.reference + "' (the arms: " + names + ")");
}

}  // namespace ringfrag::compare
