// SPDX-License-Identifier: GPL-3.0-or-later
// The comparison's parameters (compare.*, each bound once) and its two open tables, compare.arms
// and compare.factors (docs/compare.md).
#pragma once

#include <string>

#include "ringfrag/common/config.hpp"

namespace ringfrag::compare {

/// The open table of the arms: compare.arms.<arm>.method, .calibration, .set.<key>.
inline constexpr const char* kArmsTable = "compare.arms";
/// The open table of the one-factor changes of an arm (attribution.hpp): compare.factors.<factor>
/// .arm, .against, .set.<key>.
inline constexpr const char* kFactorsTable = "compare.factors";

/// The comparison's parameters, each declared once with default, doc and range.
struct ComparisonParameters {
  double rate_factor = 1.5;  ///< characteristic rates agree when their ratio is in [1/f, f]
  double tau_tolerance = 0.1;
  double alpha_tolerance = 0.1;
  double mu_tolerance = 0.2;  ///< relative to the mean of the two μ
  double nu_tolerance = 0.2;
  double ks_p_min = 0.01;
  std::string reference;  ///< the arm the others are compared with; empty: the first
  std::string pictures;   ///< grid points run with full outputs, "T:RATE[:REALISATION], …"

  template <class Binder>
  void bind(Binder& b) {
    const Range at_least_one{1.0, {}, false, false};
    const Range non_negative{0.0, {}, false, false};
    b.real("compare.rate_factor", rate_factor, "1",
           "characteristic rates of two arms agree when their ratio lies in [1/f, f]",
           at_least_one);
    b.real("compare.tau_tolerance", tau_tolerance, "1",
           "tau of the planar regime agrees when |difference| <= this + 2 combined errors",
           non_negative);
    b.real("compare.alpha_tolerance", alpha_tolerance, "1",
           "alpha agrees when |difference| <= this + 2 combined errors", non_negative);
    b.real("compare.mu_tolerance", mu_tolerance, "1",
           "Weibull mu agrees when |difference| <= this x their mean + 2 combined errors",
           non_negative);
    b.real("compare.nu_tolerance", nu_tolerance, "1",
           "nu (collapse and direct) agrees when |difference| <= this + 2 combined errors",
           non_negative);
    b.real("compare.ks_p_min", ks_p_min, "1",
           "fragment masses of a grid point agree when the KS p-value is at least this (0: "
           "never disagree)",
           Range{0.0, 1.0, false, false});
    b.string("compare.reference", reference,
             "the arm every other arm is compared with (empty: the first arm)");
    b.string(
        "compare.pictures", pictures,
        "grid points run once per arm with full outputs, \"THICKNESS:RATE[:REALISATION], ...\" "
        "(empty: none)");
  }
  static ComparisonParameters from_config(const Config& config);
};

/// compare.* (ComparisonParameters) and the open tables compare.arms and compare.factors.
void declare_comparison_parameters(ParameterRegistry& registry);

}  // namespace ringfrag::compare
