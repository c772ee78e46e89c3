// SPDX-License-Identifier: GPL-3.0-or-later
// The breaking rules the model can run with, each chosen by name (beam.breaking_rule).
//
// A rule is one source file plus one registration line: the file defines the rule's policy type
// (breaking_rule.hpp explains the contract), instantiates the beam kernel for it with
// RINGFRAG_DEFINE_BEAM_FORCES (beam_kernel.hpp: the instruction-set clones, undamped and damped)
// and returns its BreakingRuleEntry; the line is in builtin_breaking_rules()
// (dem/src/breaking_rule_registry.cpp), or a call of register_breaking_rule for a rule that
// lives elsewhere (a test, a plug-in). The model looks the name up once, when the beams are
// built (build_beam_set), and keeps the entry's function pointer in the BeamSet: one indirect
// call per force evaluation, none per beam.
#pragma once

#include <string>
#include <vector>

#include "ringfrag/dem/beam_set.hpp"

namespace ringfrag::dem {

/// One registered breaking rule.
struct BreakingRuleEntry {
  std::string name;  ///< the beam.breaking_rule value
  std::string doc;   ///< one line for `ringfrag config --defaults` and docs/dem.md
  /// Per-beam forces, torques, energies and breaking measures with this rule (beam_law.hpp).
  BeamForcesFunction forces = nullptr;
};

/// Adds a rule. Throws std::invalid_argument when the name is empty, already taken, or the
/// entry has no forces function. Not thread-safe: register before the parameters are declared
/// (a rule registered later is runnable, but `ringfrag config` does not list it).
void register_breaking_rule(BreakingRuleEntry entry);

/// The rule called `name`; throws ConfigError("beam.breaking_rule", …) naming the registered
/// names when there is none.
const BreakingRuleEntry& find_breaking_rule(const std::string& name);

/// The names of the registered breaking rules, in registration order (the built-in ones first).
std::vector<std::string> breaking_rule_names();

}  // namespace ringfrag::dem
