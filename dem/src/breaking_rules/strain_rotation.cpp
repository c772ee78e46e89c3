// SPDX-License-Identifier: GPL-3.0-or-later
// The model's breaking rule (docs/dem.md, "Breaking rules"), beam.breaking_rule =
// "strain_rotation", the default: a beam breaks when
//   (ε⁺/ε_th,b)² + max(|Θi|, |Θj|)/Θ_th > 1,
// ε⁺ = max(ε, 0) with beam.tension_only and ε otherwise, ε_th,b the beam's strain threshold
// (constant or drawn per beam, beam.threshold_spread) and Θ_th = beam.theta_th. The policy is
// StrainRotationBreakingRule (breaking_rule.hpp); this file instantiates the kernel for it.
#include "ringfrag/dem/beam_kernel.hpp"
#include "ringfrag/dem/breaking_rule_registry.hpp"

namespace ringfrag::dem {

namespace {

/// The rule with the thresholds and the tension-only option of the set.
StrainRotationBreakingRule strain_rotation_rule(const BeamSet& beams) {
  return StrainRotationBreakingRule(beams.inv_eps_th.data(), beams.inv_theta_th,
                                    beams.tension_only);
}

}  // namespace

RINGFRAG_DEFINE_BEAM_FORCES(strain_rotation_forces, StrainRotationBreakingRule,
                            strain_rotation_rule)

BreakingRuleEntry strain_rotation_breaking_rule() {
  return {"strain_rotation",
          "(eps/eps_th)^2 + max(|theta_i|, |theta_j|)/theta_th > 1 (beam.tension_only: only "
          "eps > 0 counts)",
          &strain_rotation_forces};
}

}  // namespace ringfrag::dem
