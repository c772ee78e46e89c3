// SPDX-License-Identifier: GPL-3.0-or-later
// Breaking rules of the beams, as compile-time policies of the beam kernel (beam_kernel.hpp).
// They live apart from the beam law so that a new rule is a new type here, not an edit of the
// force arithmetic, and so that choosing a rule costs no virtual call and no branch per beam.
//
// A breaking rule is a small copyable type with one member
//
//   double measure(std::ptrdiff_t b, double strain, double theta_i, double theta_j) const;
//
// returning the dimensionless breaking measure of beam b at axial strain ε = `strain` and end
// rotations Θi, Θj [rad] (see beam_law.hpp). The beam breaks for good when its measure exceeds
// 1 (apply_breaking). The kernel calls `measure` once per beam and force evaluation, inlined into
// its vectorised loop: it must be branch-free arithmetic on its arguments and on per-beam
// arrays indexed by b (use std::max/std::min or selects, not `if`), with no side effect. The
// value is stored in BeamSet::breaking_measure and is masked to 0 for broken beams.
//
// Registration: a rule the model runs with is registered by name (breaking_rule_registry.hpp):
// its file instantiates the kernel with RINGFRAG_DEFINE_BEAM_FORCES (instruction-set clones,
// -ffp-contract=off) and the model calls it through BeamSet::forces. A rule object that is not
// registered runs through the template compute_beam_forces of beam_kernel.hpp, compiled in the
// caller's translation unit with the caller's flags.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace ringfrag::dem {

/// docs/dem.md: a beam breaks when (ε⁺/ε_th,b)² + max(|Θi|, |Θj|)/Θ_th > 1, with ε⁺ = max(ε, 0)
/// when only tension counts and ε⁺ = ε otherwise, and per-beam strain thresholds ε_th,b.
struct StrainRotationBreakingRule {
  const double* inv_eps_th;  ///< 1/ε_th,b of every beam [–]
  double inv_theta_th;       ///< 1/Θ_th [1/rad]
  /// 0 with tension_only (ε⁺ = max(ε, 0)), −∞ otherwise (max(ε, −∞) = ε): no branch per beam.
  double strain_floor;

  StrainRotationBreakingRule(const double* inv_eps_th_per_beam, double inv_theta_th_value,
                             bool tension_only)
      : inv_eps_th(inv_eps_th_per_beam),
        inv_theta_th(inv_theta_th_value),
        strain_floor(tension_only ? 0.0 : -std::numeric_limits<double>::infinity()) {}

  double measure(std::ptrdiff_t b, double strain, double theta_i, double theta_j) const {
    const double strain_ratio = std::max(strain, strain_floor) * inv_eps_th[b];
    return strain_ratio * strain_ratio +
           std::max(std::abs(theta_i), std::abs(theta_j)) * inv_theta_th;
  }
};

}  // namespace ringfrag::dem
