// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/dem/breaking_rule_registry.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <utility>

#include "ringfrag/common/errors.hpp"

namespace ringfrag::dem {

// The built-in rules, each defined in its own file under src/breaking_rules/.
BreakingRuleEntry strain_rotation_breaking_rule();

namespace {

/// The registration list: one line per built-in rule, the default first.
std::vector<BreakingRuleEntry> builtin_breaking_rules() {
  return {
      strain_rotation_breaking_rule(),  // breaking_rules/strain_rotation.cpp
  };
}

std::vector<BreakingRuleEntry>& registry() {
  static std::vector<BreakingRuleEntry> rules = builtin_breaking_rules();
  return rules;
}

}  // namespace

void register_breaking_rule(BreakingRuleEntry entry) {
  if (entry.name.empty() || entry.forces == nullptr)
    throw std::invalid_argument(
        "register_breaking_rule: a rule needs a name and a forces function");
  for (const BreakingRuleEntry& rule : registry())
    if (rule.name == entry.name)
      throw std::invalid_argument(fmt::format(
          "register_breaking_rule: a rule named '{}' is already registered", entry.name));
  registry().push_back(std::move(entry));
}

const BreakingRuleEntry& find_breaking_rule(const std::string& name) {
  for (const BreakingRuleEntry& rule : registry())
    if (rule.name == name) return rule;
  throw ConfigError("beam.breaking_rule",
                    fmt::format("'{}' is not a registered rule (one of {})", name,
                                fmt::join(breaking_rule_names(), ", ")));
}

std::vector<std::string> breaking_rule_names() {
  std::vector<std::string> names;
  for (const BreakingRuleEntry& rule : registry()) names.push_back(rule.name);
  return names;
}

}  // namespace ringfrag::dem
