// SPDX-License-Identifier: GPL-3.0-or-later
// The attribution of a comparison: the compare.factors table, the factor arms, the effect of
// every factor and the verdicts it flips, and DIR/attribution.json and DIR/attribution.md.
// Rules: attribution.hpp and docs/compare.md.
#include "ringfrag/compare/attribution.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "comparison_format.hpp"
#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/provenance.hpp"
#include "ringfrag/compare/arm_table.hpp"

namespace ringfrag::compare {

using namespace detail;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string factor_key(const std::string& factor, const std::string& below) {
  return std::string(kFactorsTable) + "." + factor + "." + below;
}

std::string arm_names(const std::vector<Arm>& arms) {
  std::vector<std::string> names;
  names.reserve(arms.size());
  for (const Arm& a : arms) names.push_back(a.name);
  return fmt::format("{}", fmt::join(names, ", "));
}

std::optional<std::size_t> arm_index(const std::vector<Arm>& arms, const std::string& name) {
  for (std::size_t k = 0; k < arms.size(); ++k)
    if (arms[k].name == name) return k;
  return std::nullopt;
}

/// Where a verdict row lies: quantity, thickness and rate (NaN where it has none).
using RowKey = std::tuple<std::string, double, double>;

RowKey key_of(const RateComparison& r) {
  return {r.quantity, r.thickness, kNaN};
}
RowKey key_of(const FitComparison& f) {
  return {f.quantity, f.thickness.value_or(kNaN), f.rate.value_or(kNaN)};
}
RowKey key_of(const PointComparison& p) {
  return {"fragment masses", p.thickness, p.rate};
}

bool same_key(const RowKey& a, const RowKey& b) {
  const auto same = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); };
  return std::get<0>(a) == std::get<0>(b) && same(std::get<1>(a), std::get<1>(b)) &&
         same(std::get<2>(a), std::get<2>(b));
}

/// Every verdict of a comparison with where it lies, in its order.
std::vector<std::pair<RowKey, Verdict>> verdict_rows(const ArmComparison& c) {
  std::vector<std::pair<RowKey, Verdict>> rows;
  for (const RateComparison& r : c.rates) rows.emplace_back(key_of(r), r.verdict);
  for (const FitComparison& f : c.fits) rows.emplace_back(key_of(f), f.verdict);
  for (const PointComparison& p : c.points) rows.emplace_back(key_of(p), p.verdict);
  return rows;
}

/// The verdicts that differ between two comparisons of the same grid; a row that only one has
/// (a Weibull μ where only one arm's rings are in segments) is "not available" in the other.
std::vector<VerdictFlip> flips_between(const ArmComparison& before, const ArmComparison& after) {
  const auto b = verdict_rows(before), a = verdict_rows(after);
  std::vector<VerdictFlip> flips;
  const auto flip = [&](const RowKey& key, Verdict vb, Verdict va) {
    if (vb == va) return;
    VerdictFlip f;
    f.quantity = std::get<0>(key);
    if (!std::isnan(std::get<1>(key))) f.thickness = std::get<1>(key);
    if (!std::isnan(std::get<2>(key))) f.rate = std::get<2>(key);
    f.before = vb;
    f.after = va;
    flips.push_back(f);
  };
  const auto find = [](const auto& rows, const RowKey& key) -> std::optional<Verdict> {
    for (const auto& [k, v] : rows)
      if (same_key(k, key)) return v;
    return std::nullopt;
  };
  for (const auto& [key, verdict] : b)
    flip(key, verdict, find(a, key).value_or(Verdict::not_available));
  for (const auto& [key, verdict] : a)
    if (!find(b, key)) flip(key, Verdict::not_available, verdict);
  return flips;
}

}  // namespace

std::vector<Factor> comparison_factors(const Config& config, const std::vector<Arm>& arms,
                                       std::size_t reference) {
  const std::vector<NamedEntries> given =
      named_entries(config, {kFactorsTable,
                             "a factor",
                             ".set.<parameter> = value (and .arm, .against)",
                             {"arm", "against"},
                             "the name of an arm",
                             "every arm and factor"});
  std::vector<Factor> factors;
  for (const NamedEntries& g : given) {
    const std::string& name = g.name;
    const std::optional<std::string> base_arm = g.field("arm"), against_arm = g.field("against");
    if (arm_index(arms, name))
      throw ConfigError(factor_key(name, "arm"),
                        "a factor runs as an arm of its own name, and '" + name +
                            "' is an arm already (the arms: " + arm_names(arms) + ")");
    Factor f;
    f.name = name;
    if (base_arm) {
      if (!arm_index(arms, *base_arm))
        throw ConfigError(factor_key(name, "arm"),
                          "no arm named '" + *base_arm + "' (the arms: " + arm_names(arms) + ")");
      f.base = *base_arm;
    } else {
      f.base = arms[reference == 0 ? 1 : 0].name;  // the first arm that is not the reference
    }
    const std::size_t base = *arm_index(arms, f.base);
    if (against_arm) {
      const auto against = arm_index(arms, *against_arm);
      if (!against)
        throw ConfigError(factor_key(name, "against"), "no arm named '" + *against_arm +
                                                           "' (the arms: " + arm_names(arms) + ")");
      if (*against == base)
        throw ConfigError(
            factor_key(name, "against"),
            "the arm the factor changes (" + f.base + "): a factor is judged against another arm");
      f.against = *against_arm;
    } else {
      std::size_t against = reference;
      if (base == reference) against = reference == 0 ? 1 : 0;
      f.against = arms[against].name;
    }
    if (g.set.empty())
      throw ConfigError(factor_key(name, "set"),
                        "missing: a factor changes at least one parameter, compare.factors." +
                            name + ".set.<parameter> = value");
    f.overrides = g.set;
    factors.push_back(f);
    arm_config(config, factor_arm(factors.back(), arms));  // every override checked now
  }
  return factors;
}

Arm factor_arm(const Factor& factor, const std::vector<Arm>& arms) {
  const auto base = arm_index(arms, factor.base);
  if (!base) throw std::invalid_argument("factor_arm: no arm named " + factor.base);
  Arm arm = arms[*base];
  arm.name = factor.name;
  arm.overrides.insert(arm.overrides.end(), factor.overrides.begin(), factor.overrides.end());
  return arm;
}

Attribution attribute(const std::vector<Factor>& factors, const std::vector<ArmResults>& arms,
                      const std::vector<ArmResults>& factor_arms, std::size_t reference,
                      const ComparisonParameters& parameters) {
  if (factor_arms.size() != factors.size())
    throw std::invalid_argument("attribute: one factor arm per factor");
  const auto index = [&](const std::string& name) {
    for (std::size_t k = 0; k < arms.size(); ++k)
      if (arms[k].arm.name == name) return k;
    throw std::invalid_argument("attribute: no arm named " + name);
  };
  Attribution attribution;
  attribution.parameters = parameters;
  for (std::size_t k = 0; k < factors.size(); ++k) {
    const Factor& f = factors[k];
    const std::size_t base = index(f.base);
    const ArmResults& changed = factor_arms[k];
    const ArmResults& counterpart = arms[index(f.against)];
    FactorAttribution a;
    a.factor = f;
    a.effect = compare_arm(arms[base], changed, parameters);
    // The direction of the comparison: a factor on the reference stands in for it.
    if (base == reference) {
      a.before = compare_arm(arms[base], counterpart, parameters);
      a.after = compare_arm(changed, counterpart, parameters);
    } else {
      a.before = compare_arm(counterpart, arms[base], parameters);
      a.after = compare_arm(counterpart, changed, parameters);
    }
    a.flips = flips_between(a.before, a.after);
    attribution.factors.push_back(std::move(a));
  }
  return attribution;
}

// --- files --------------------------------------------------------------------------------------

namespace {

std::string where(const std::optional<double>& thickness, const std::optional<double>& rate) {
  std::string text = thickness ? fmt::format("ΔR/R = {}", *thickness) : "all thicknesses";
  if (rate) text += fmt::format(", rate {}", *rate);
  return text;
}

std::string change_text(const Factor& f) {
  std::string text;
  for (const ArmOverride& o : f.overrides)
    text += (text.empty() ? "" : ", ") + fmt::format("`{} = {}`", o.key, o.text);
  return text;
}

/// An effect cell: the number, in bold when the factor moves the quantity beyond the
/// comparison's tolerance.
std::string effect_cell(const std::string& number, Verdict moved) {
  if (number == "—") return number;
  if (moved == Verdict::disagree) return "**" + number + "**";
  if (moved == Verdict::not_bracketed) return number + " (n.b.)";
  return number;
}

std::string fit_effect(const FitComparison& f) {
  if (!std::isfinite(f.difference)) return "—";
  const double ea = std::isfinite(f.reference.error) ? f.reference.error : 0.0,
               eb = std::isfinite(f.arm.error) ? f.arm.error : 0.0;
  const double error = std::sqrt(ea * ea + eb * eb);
  return error > 0 ? fmt::format("{:+.3g} ± {:.2g}", f.difference, error)
                   : fmt::format("{:+.3g}", f.difference);
}

/// A rate's effect when one side is not bracketed: where the factor arm's rate lies.
std::string rate_effect(const RateComparison& r) {
  if (std::isfinite(r.ratio)) return md_ratio(r.ratio, r.ratio_error);
  if (!r.reference.value && !r.arm.value) return "—";
  return md_rate(r.reference) + " → " + md_rate(r.arm);
}

std::string markdown(const Attribution& attribution) {
  const ComparisonParameters& p = attribution.parameters;
  const auto& factors = attribution.factors;
  std::string md = "# Attribution: what each factor does\n\n";
  md +=
      "Each factor is one change of one arm, run as an arm of its own on the same grid and "
      "lattices. Its **effect** is the factor arm against its base arm: the ratio of every "
      "characteristic rate (factor / base, ± the bootstrap error), the difference of every "
      "exponent (factor − base, ± the combined error), the ratio of the fragment counts. An "
      "effect in **bold** moves the quantity beyond the comparison's own tolerance "
      "(`compare.rate_factor`, `compare.tau_tolerance`, …, docs/compare.md); (n.b.): a rate "
      "not bracketed on one side. The **flips** are the verdicts that change when the factor arm "
      "takes the base arm's place in the comparison with the counterpart.\n\n";
  md +=
      "| factor | arm | change | against | verdicts flipped | overall before → after "
      "|\n|---|---|---|---|---|---|\n";
  for (const FactorAttribution& a : factors)
    md += fmt::format("| {} | {} | {} | {} | {} | {} → {} |\n", a.factor.name, a.factor.base,
                      change_text(a.factor), a.factor.against, a.flips.size(),
                      verdict_name(a.before.overall), verdict_name(a.after.overall));
  md += fmt::format(
      "\nTolerances: `compare.rate_factor` = {}, `compare.tau_tolerance` = {}, "
      "`compare.alpha_tolerance` = {}, `compare.nu_tolerance` = {}.\n",
      p.rate_factor, p.tau_tolerance, p.alpha_tolerance, p.nu_tolerance);
  if (factors.empty()) return md;

  std::string header = "| quantity | where |", rule = "|---|---|";
  for (const FactorAttribution& a : factors) {
    header += " " + a.factor.name + " |";
    rule += "---|";
  }
  header += "\n" + rule + "\n";
  const ArmComparison& first = factors.front().effect;

  md += "\n## Effects on the characteristic rates (factor / base)\n\n" + header;
  for (std::size_t i = 0; i < first.rates.size(); ++i) {
    const RateComparison& row = first.rates[i];
    md += fmt::format("| {} | ΔR/R = {} |", row.quantity, row.thickness);
    for (const FactorAttribution& a : factors) {
      const RateComparison& r = a.effect.rates[i];
      md += " " + effect_cell(rate_effect(r), r.verdict) + " |";
    }
    md += "\n";
  }

  md += "\n## Effects on the exponents (factor − base)\n\n" + header;
  for (const FitComparison& row : first.fits) {
    if (row.quantity == "weibull_mu") continue;  // per grid point: attribution.json
    md += fmt::format("| {} | {} |", row.quantity, where(row.thickness, row.rate));
    for (const FactorAttribution& a : factors) {
      const auto it =
          std::find_if(a.effect.fits.begin(), a.effect.fits.end(),
                       [&](const FitComparison& f) { return same_key(key_of(f), key_of(row)); });
      md += " " +
            (it == a.effect.fits.end() ? std::string("—")
                                       : effect_cell(fit_effect(*it), it->verdict)) +
            " |";
    }
    md += "\n";
  }

  md += "\n## Effects on the fragment count per run (factor / base)\n\n" + header;
  for (std::size_t i = 0; i < first.points.size(); ++i) {
    const PointComparison& row = first.points[i];
    md += fmt::format("| fragments | ΔR/R = {}, rate {} |", row.thickness, row.rate);
    for (const FactorAttribution& a : factors)
      md += " " + md_ratio(a.effect.points[i].count_ratio, kNaN) + " |";
    md += "\n";
  }

  md += "\n## Verdicts flipped\n\n";
  for (const FactorAttribution& a : factors) {
    const std::string pair = a.factor.base == a.before.reference
                                 ? fmt::format("{} against {}", a.factor.against, a.factor.base)
                                 : fmt::format("{} against {}", a.factor.base, a.factor.against);
    md += fmt::format("**{}** ({}; {}): ", a.factor.name, change_text(a.factor), pair);
    if (a.flips.empty()) {
      md += "none.\n\n";
      continue;
    }
    md += fmt::format("{} verdict{}.\n\n", a.flips.size(), a.flips.size() == 1 ? "" : "s");
    for (const VerdictFlip& f : a.flips)
      md += fmt::format("- {} at {}: {} → {}\n", f.quantity, where(f.thickness, f.rate),
                        verdict_name(f.before), verdict_name(f.after));
    md += "\n";
  }
  return md;
}

}  // namespace

nlohmann::json write_attribution(const std::string& dir, const Attribution& attribution) {
  nlohmann::json list = nlohmann::json::array();
  for (const FactorAttribution& a : attribution.factors) {
    nlohmann::json overrides = nlohmann::json::array(), flips = nlohmann::json::array();
    for (const ArmOverride& o : a.factor.overrides)
      overrides.push_back({{"key", o.key}, {"value", o.text}, {"given_as", o.source}});
    for (const VerdictFlip& f : a.flips)
      flips.push_back({{"quantity", f.quantity},
                       {"thickness", optional_json(f.thickness)},
                       {"strain_rate", optional_json(f.rate)},
                       {"before", verdict_name(f.before)},
                       {"after", verdict_name(f.after)}});
    list.push_back({{"name", a.factor.name},
                    {"arm", a.factor.base},
                    {"against", a.factor.against},
                    {"overrides", overrides},
                    {"effect", arm_comparison_json(a.effect)},
                    {"overall_before", verdict_name(a.before.overall)},
                    {"overall_after", verdict_name(a.after.overall)},
                    {"flips", flips}});
  }
  nlohmann::json document = {{"tolerances", tolerances_json(attribution.parameters)},
                             {"factors", list},
                             {"provenance", provenance_json(current_provenance())}};
  write_json_file(dir + "/attribution.json", document);
  write_text_file(dir + "/attribution.md", markdown(attribution));
  return document;
}

}  // namespace ringfrag::compare
