// SPDX-License-Identifier: GPL-3.0-or-later
// How the comparison's files (comparison_output.cpp) and the attribution's (attribution.cpp)
// write the same things: numbers that may not exist, rates with their brackets and errors,
// fitted values with their errors, verdicts, an arm's overrides, an arm comparison as JSON.
// Internal to compare/.
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "ringfrag/compare/comparison.hpp"

namespace ringfrag::compare::detail {

// --- JSON ---------------------------------------------------------------------------------------

inline nlohmann::json finite_json(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

inline nlohmann::json rate_json(const RateEstimate& r) {
  return {{"value", r.value ? nlohmann::json(*r.value) : nlohmann::json(nullptr)},
          {"lower", finite_json(r.bracket.lower)},
          {"upper", finite_json(r.bracket.upper)},
          {"bracketed", r.value.has_value()},
          {"error", finite_json(r.error)}};
}

inline nlohmann::json value_json(const ValueError& v) {
  return {{"value", finite_json(v.value)}, {"error", finite_json(v.error)}};
}

inline nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

inline nlohmann::json tolerances_json(const ComparisonParameters& p) {
  return {{"rate_factor", p.rate_factor},         {"tau_tolerance", p.tau_tolerance},
          {"alpha_tolerance", p.alpha_tolerance}, {"mu_tolerance", p.mu_tolerance},
          {"nu_tolerance", p.nu_tolerance},       {"ks_p_min", p.ks_p_min}};
}

inline std::string relative_to(const std::string& dir, const std::string& path) {
  return std::filesystem::relative(path, dir).generic_string();
}

// --- Markdown -----------------------------------------------------------------------------------

inline std::string md_number(double v) {
  return std::isfinite(v) ? fmt::format("{:.4g}", v) : "—";
}

inline std::string md_rate(const RateEstimate& r) {
  if (r.value)
    return fmt::format("{:.4g} [{:.3g}, {:.3g}]", *r.value, r.bracket.lower, r.bracket.upper);
  if (r.bracket.below_grid()) return fmt::format("< {:.3g}", r.bracket.upper);
  if (r.bracket.above_grid()) return fmt::format("> {:.3g}", r.bracket.lower);
  return "—";
}

inline std::string md_value(const ValueError& v) {
  if (!std::isfinite(v.value)) return "—";
  return std::isfinite(v.error) ? fmt::format("{:.4g} ± {:.2g}", v.value, v.error)
                                : fmt::format("{:.4g}", v.value);
}

/// A ratio with its error when known ("3.2 ± 0.4"), "—" when there is none.
inline std::string md_ratio(double ratio, double error) {
  if (!std::isfinite(ratio)) return "—";
  return std::isfinite(error) ? fmt::format("{:.3g} ± {:.2g}", ratio, error)
                              : fmt::format("{:.3g}", ratio);
}

inline std::string md_verdict(Verdict v) {
  return v == Verdict::disagree ? "**disagree**" : verdict_name(v);
}

inline std::string overrides_text(const Arm& arm) {
  std::string text;
  for (const ArmOverride& o : arm.overrides)
    text += (text.empty() ? "" : ", ") + fmt::format("`{} = {}`", o.key, o.text);
  return text.empty() ? "—" : text;
}

/// The verdicts of one arm comparison: characteristic_rates, fits, points (docs/compare.md).
nlohmann::json arm_comparison_json(const ArmComparison& c);

}  // namespace ringfrag::compare::detail
