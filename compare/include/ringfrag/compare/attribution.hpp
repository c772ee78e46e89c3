// SPDX-License-Identifier: GPL-3.0-or-later
// The attribution of a comparison (docs/compare.md, "Attribution: compare.factors"): one-factor
// changes of an arm, each run as an arm of its own on the same grid, and for every factor its
// effect on every boundary, exponent and fragment count, and the verdicts it flips.
//
// A factor changes one *base* arm (its method and overrides, then the factor's own overrides)
// and is judged against a *counterpart* arm: a factor on an arm compared with the reference is
// judged by the verdicts of that arm against the reference; a factor on the reference arm by the
// verdicts of the counterpart against it (the factor arm then stands in for the reference).
//
//   comparison_factors   the compare.factors table → Factor, checked against the arms
//   factor_arm           the arm a factor runs as
//   attribute            the arms' and factor arms' results → Attribution (pure computation)
//   write_attribution    → DIR/attribution.json, DIR/attribution.md
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/compare/comparison.hpp"

namespace ringfrag::compare {

/// One one-factor change: [compare.factors.<name>] arm = "…", against = "…", and its set table.
struct Factor {
  std::string name;     ///< the name of the arm it runs as (its campaign directory DIR/<name>)
  std::string base;     ///< the arm it changes
  std::string against;  ///< the arm whose verdicts with the base it may flip
  std::vector<ArmOverride> overrides;  ///< the change, applied after the base arm's overrides
};

/// The factors of `config`'s compare.factors table in the order first given, each checked: a
/// name like an arm's that is no arm's name; `arm` an arm (default: the first arm that is not
/// the reference); `against` another arm (default: the reference, or for a factor on the
/// reference the first other arm); at least one `set` key, each a registered parameter with a
/// valid value that an arm may set (ConfigError naming compare.factors.<factor>.…). Empty when
/// the table is.
std::vector<Factor> comparison_factors(const Config& config, const std::vector<Arm>& arms,
                                       std::size_t reference);

/// The arm `factor` runs as: its base arm's method and overrides, then the factor's.
Arm factor_arm(const Factor& factor, const std::vector<Arm>& arms);

/// One verdict that a factor changes: the verdict of the base arm with the counterpart
/// (`before`) and of the factor arm with the counterpart (`after`).
struct VerdictFlip {
  std::string quantity;  ///< as in ArmComparison: rate_c, …, tau_planar, …, "fragment masses"
  std::optional<double> thickness, rate;
  Verdict before = Verdict::not_available, after = Verdict::not_available;
};

/// What one factor does.
struct FactorAttribution {
  Factor factor;
  /// The factor arm against its base arm, the base as the reference: every rate's ratio
  /// (factor/base, with its error), every fit's difference (factor − base, with its error),
  /// every point's fragment-count ratio; each verdict says whether the factor moves the
  /// quantity beyond the comparison's own tolerance ("disagree": it does).
  ArmComparison effect;
  /// The verdicts of the base and of the factor arm with the counterpart, in the direction of
  /// the comparison (the counterpart against the reference, or the arm against it).
  ArmComparison before, after;
  std::vector<VerdictFlip> flips;  ///< every verdict that differs between before and after
};

struct Attribution {
  std::vector<FactorAttribution> factors;  ///< in the order of the table
  ComparisonParameters parameters;
};

/// The attribution of every factor. `arms` holds the results of the comparison's arms (in the
/// order of comparison_arms; `reference` indexes them), `factor_arms` those of the factor arms,
/// one per factor in the order of `factors`. Pure computation.
Attribution attribute(const std::vector<Factor>& factors, const std::vector<ArmResults>& arms,
                      const std::vector<ArmResults>& factor_arms, std::size_t reference,
                      const ComparisonParameters& parameters);

/// DIR/attribution.json and DIR/attribution.md; returns the JSON.
nlohmann::json write_attribution(const std::string& dir, const Attribution& attribution);

}  // namespace ringfrag::compare
