// SPDX-License-Identifier: GPL-3.0-or-later
// The comparison's files: DIR/comparison.json, DIR/comparison.md (the same as tables, the overlay
// figures, the pictures side by side), and DIR/point.json, DIR/point.md of
// `compare --point`. The figures DIR/plots/* are drawn afterwards from the arms' tables by the
// Python package (compare/figures.hpp). Nothing is computed here that a verdict depends on: every
// number comes from Comparison, ArmResults or ArmRun.
#include "ringfrag/compare/comparison_output.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "comparison_format.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/parameters.hpp"
#include "ringfrag/common/provenance.hpp"
#include "ringfrag/common/ring_mesh.hpp"

namespace ringfrag::compare {

namespace detail {

nlohmann::json arm_comparison_json(const ArmComparison& c) {
  nlohmann::json rates = nlohmann::json::array(), fits = nlohmann::json::array(),
                 points = nlohmann::json::array();
  for (const RateComparison& r : c.rates)
    rates.push_back({{"quantity", r.quantity},
                     {"thickness", r.thickness},
                     {"reference", rate_json(r.reference)},
                     {"arm", rate_json(r.arm)},
                     {"ratio", finite_json(r.ratio)},
                     {"ratio_error", finite_json(r.ratio_error)},
                     {"rate_factor", r.tolerance},
                     {"verdict", verdict_name(r.verdict)}});
  for (const FitComparison& f : c.fits)
    fits.push_back({{"quantity", f.quantity},
                    {"thickness", optional_json(f.thickness)},
                    {"strain_rate", optional_json(f.rate)},
                    {"reference", value_json(f.reference)},
                    {"arm", value_json(f.arm)},
                    {"difference", finite_json(f.difference)},
                    {"tolerance", finite_json(f.tolerance)},
                    {"tolerance_key", f.tolerance_key},
                    {"tolerance_setting", f.tolerance_setting},
                    {"allowed", finite_json(f.allowed)},
                    {"verdict", verdict_name(f.verdict)}});
  for (const PointComparison& p : c.points)
    points.push_back(
        {{"thickness", p.thickness},
         {"strain_rate", p.rate},
         {"realizations", {{"reference", p.realizations_reference}, {"arm", p.realizations_arm}}},
         {"mean_fragments",
          {{"reference", finite_json(p.mean_fragments_reference)},
           {"arm", finite_json(p.mean_fragments_arm)}}},
         {"count_ratio", finite_json(p.count_ratio)},
         {"fragments_pooled", {{"reference", p.ks.n_a}, {"arm", p.ks.n_b}}},
         {"ks_distance", finite_json(p.ks.distance)},
         {"ks_p_value", finite_json(p.ks.p_value)},
         {"ks_p_min", p.tolerance},
         {"verdict", verdict_name(p.verdict)}});
  return {{"reference", c.reference},      {"arm", c.arm}, {"overall", verdict_name(c.overall)},
          {"characteristic_rates", rates}, {"fits", fits}, {"points", points}};
}

}  // namespace detail

using namespace detail;

namespace {

nlohmann::json arms_json(const std::vector<ArmResults>& arms) {
  nlohmann::json list = nlohmann::json::array();
  for (const ArmResults& a : arms) {
    nlohmann::json overrides = nlohmann::json::array();
    for (const ArmOverride& o : a.arm.overrides)
      overrides.push_back({{"key", o.key}, {"value", o.text}, {"given_as", o.source}});
    list.push_back({{"name", a.arm.name},
                    {"method", a.arm.method},
                    {"overrides", overrides},
                    {"campaign", std::filesystem::path(a.dir).filename().string()},
                    {"n_runs_finished", a.statistics.runs_finished},
                    {"n_runs_failed", a.statistics.runs_failed}});
  }
  return list;
}

// --- Markdown -----------------------------------------------------------------------------------

std::string markdown(const std::string& dir, const Comparison& comparison,
                     const std::vector<ArmResults>& arms, const std::vector<ArmRun>& pictures) {
  const ComparisonParameters& p = comparison.parameters;
  const SweepPlan& plan = arms[comparison.reference].statistics.plan;
  std::string md = "# Comparison: ";
  for (std::size_t k = 0; k < arms.size(); ++k) md += (k ? " · " : "") + arms[k].arm.name;
  md += fmt::format("\n\n**Overall verdict: {}** (every arm against the reference arm `{}`).\n\n",
                    verdict_name(comparison.overall), comparison.arms[comparison.reference]);
  md += fmt::format(
      "Grid: ΔR/R ∈ {{{}}}, normalised rates {{{}}}, {} realisations from seed {} (the same "
      "lattices in every arm).\n\n",
      fmt::join(plan.thicknesses, ", "), fmt::join(plan.rates, ", "), plan.realizations,
      plan.base_seed);
  md +=
      "| arm | method | overrides | campaign | runs finished | failed "
      "|\n|---|---|---|---|---|---|\n";
  for (const ArmResults& a : arms)
    md +=
        fmt::format("| {} | {} | {} | [{}/]({}/summary.json) | {} | {} |\n", a.arm.name,
                    a.arm.method, overrides_text(a.arm), relative_to(dir, a.dir),
                    relative_to(dir, a.dir), a.statistics.runs_finished, a.statistics.runs_failed);
  md += fmt::format(
      "\nTolerances: `compare.rate_factor` = {}, `compare.tau_tolerance` = {}, "
      "`compare.alpha_tolerance` = {}, `compare.mu_tolerance` = {} (relative), "
      "`compare.nu_tolerance` = {}, `compare.ks_p_min` = {}. Rules: docs/compare.md.\n",
      p.rate_factor, p.tau_tolerance, p.alpha_tolerance, p.mu_tolerance, p.nu_tolerance,
      p.ks_p_min);

  for (const ArmComparison& c : comparison.against_reference) {
    md += fmt::format("\n## {} against {}: {}\n\n", c.arm, c.reference, verdict_name(c.overall));
    md +=
        "### Characteristic rates\n\nValue [bracketing sampled rates]; `<`/`>`: not bracketed, "
        "below or above the grid.\n\n";
    md += fmt::format("| ΔR/R | rate | {} | {} | ratio | factor | verdict |\n", c.reference, c.arm);
    md += "|---|---|---|---|---|---|---|\n";
    for (const RateComparison& r : c.rates)
      md += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", r.thickness, r.quantity,
                        md_rate(r.reference), md_rate(r.arm), md_ratio(r.ratio, r.ratio_error),
                        r.tolerance, md_verdict(r.verdict));
    md += "\n### Exponents and fits\n\n";
    md += fmt::format(
        "| quantity | ΔR/R | rate | {} | {} | difference | tolerance | allowed | "
        "verdict |\n",
        c.reference, c.arm);
    md += "|---|---|---|---|---|---|---|---|---|\n";
    for (const FitComparison& f : c.fits)
      md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", f.quantity,
                        f.thickness ? md_number(*f.thickness) : "all",
                        f.rate ? md_number(*f.rate) : "—", md_value(f.reference), md_value(f.arm),
                        md_number(f.difference), md_number(f.tolerance), md_number(f.allowed),
                        md_verdict(f.verdict));
    md +=
        "\n### Fragment masses per grid point\n\nKolmogorov–Smirnov test of every fragment "
        "mass (in mean cell masses) pooled over the realisations; mean fragment count per "
        "run.\n\n";
    md += fmt::format(
        "| ΔR/R | rate | runs | fragments {} | fragments {} | count ratio | KS "
        "distance | p | verdict |\n",
        c.reference, c.arm);
    md += "|---|---|---|---|---|---|---|---|---|\n";
    for (const PointComparison& pc : c.points)
      md += fmt::format("| {} | {} | {} / {} | {} | {} | {} | {} | {} | {} |\n", pc.thickness,
                        pc.rate, pc.realizations_reference, pc.realizations_arm,
                        md_number(pc.mean_fragments_reference), md_number(pc.mean_fragments_arm),
                        md_number(pc.count_ratio), md_number(pc.ks.distance),
                        md_number(pc.ks.p_value), md_verdict(pc.verdict));
  }

  md += "\n## Plots\n\n";
  for (const char* name :
       {"phase_diagram", "tau_vs_rate", "fractions_vs_rate", "mass_distributions"})
    md += fmt::format("![{}](plots/{}.png)\n\n", name, name);

  if (!pictures.empty()) {
    md +=
        "## Final states side by side\n\nFragments coloured, at their original positions "
        "(each arm's `fragments.png`; its run files are next to it).\n\n";
    std::vector<std::string> header;
    header.reserve(arms.size());
    for (const ArmResults& a : arms) header.push_back(a.arm.name);
    md += fmt::format("| point | {} |\n|---|", fmt::join(header, " | "));
    for (std::size_t k = 0; k < arms.size(); ++k) md += "---|";
    md += "\n";
    for (std::size_t i = 0; i + arms.size() <= pictures.size(); i += arms.size()) {
      const PicturePoint& pt = *pictures[i].point;
      md += fmt::format("| ΔR/R = {}, rate {}, realisation {} |", pt.thickness, pt.rate,
                        pt.realization);
      for (std::size_t k = 0; k < arms.size(); ++k) {
        const std::string link = relative_to(dir, pictures[i + k].dir);
        md += fmt::format(" ![{}]({}/fragments.png) |", pictures[i + k].arm, link);
      }
      md += "\n";
    }
  }
  return md;
}

}  // namespace

nlohmann::json write_comparison(const std::string& dir, const Comparison& comparison,
                                const std::vector<ArmResults>& arms,
                                const std::vector<ArmRun>& pictures) {
  nlohmann::json comparisons = nlohmann::json::array();
  for (const ArmComparison& c : comparison.against_reference)
    comparisons.push_back(arm_comparison_json(c));
  nlohmann::json picture_list = nlohmann::json::array();
  for (const ArmRun& run : pictures)
    picture_list.push_back(
        {{"arm", run.arm},
         {"thickness", run.point ? nlohmann::json(run.point->thickness) : nlohmann::json(nullptr)},
         {"strain_rate", run.point ? nlohmann::json(run.point->rate) : nlohmann::json(nullptr)},
         {"realization",
          run.point ? nlohmann::json(run.point->realization) : nlohmann::json(nullptr)},
         {"dir", relative_to(dir, run.dir)}});
  nlohmann::json document = {{"arms", arms_json(arms)},
                             {"reference", comparison.arms[comparison.reference]},
                             {"tolerances", tolerances_json(comparison.parameters)},
                             {"overall", verdict_name(comparison.overall)},
                             {"comparisons", comparisons},
                             {"pictures", picture_list},
                             {"provenance", provenance_json(current_provenance())}};
  write_json_file(dir + "/comparison.json", document);
  write_text_file(dir + "/comparison.md", markdown(dir, comparison, arms, pictures));
  return document;
}

nlohmann::json write_point_comparison(const std::string& dir, const Config& config,
                                      const std::vector<ArmRun>& runs) {
  nlohmann::json list = nlohmann::json::array();
  for (const ArmRun& r : runs) {
    const FragmentSummary& f = r.summary.fragments;
    const double mean_mass = f.total > 0 && r.mean_cell_mass > 0
                                 ? f.mass_total / static_cast<double>(f.total) / r.mean_cell_mass
                                 : std::numeric_limits<double>::quiet_NaN();
    list.push_back({{"arm", r.arm},
                    {"method", r.summary.method},
                    {"dir", relative_to(dir, r.dir)},
                    {"n_cells", r.summary.n_cells},
                    {"fragments", to_json(f)},
                    {"S", f.S},
                    {"mean_mass_cells", finite_json(mean_mass)},
                    {"n_links", r.summary.n_links},
                    {"n_links_broken", r.summary.n_links_broken},
                    {"strain_rate_normalized", r.summary.strain_rate_normalized},
                    {"end_reason", r.summary.end_reason},
                    {"t_end_normalized", r.summary.t_end_normalized},
                    {"wall_time_s", r.summary.performance.wall_time_s}});
  }
  const MeshParameters mesh = MeshParameters::from_config(config);
  const double rate = RunParameters::from_config(config).strain_rate;
  nlohmann::json document = {{"thickness", mesh.thickness},
                             {"strain_rate", rate},
                             {"lattice_seed", mesh.seed},
                             {"runs", list},
                             {"provenance", provenance_json(current_provenance())}};
  write_json_file(dir + "/point.json", document);

  std::string md = "# One point, every arm\n\n";
  md += fmt::format(
      "ΔR/R = {}, normalised rate {}, lattice seed {} (each arm's overrides applied last).\n\n",
      mesh.thickness, rate, mesh.seed);
  std::vector<std::string> names;
  names.reserve(runs.size());
  for (const ArmRun& r : runs) names.push_back(r.arm);
  md += fmt::format("| | {} |\n|---|", fmt::join(names, " | "));
  for (std::size_t k = 0; k < runs.size(); ++k) md += "---|";
  md += "\n";
  const auto row = [&](const std::string& label, auto cell) {
    md += "| " + label + " |";
    for (const ArmRun& r : runs) md += " " + cell(r) + " |";
    md += "\n";
  };
  row("method", [](const ArmRun& r) { return r.summary.method; });
  row("fragments", [](const ArmRun& r) { return std::to_string(r.summary.fragments.total); });
  row("spanning", [](const ArmRun& r) { return std::to_string(r.summary.fragments.spanning); });
  row("inner surface",
      [](const ArmRun& r) { return std::to_string(r.summary.fragments.inner_surface); });
  row("outer surface",
      [](const ArmRun& r) { return std::to_string(r.summary.fragments.outer_surface); });
  row("bulk", [](const ArmRun& r) { return std::to_string(r.summary.fragments.bulk); });
  row("powder", [](const ArmRun& r) { return std::to_string(r.summary.fragments.powder); });
  row("spanning mass fraction",
      [](const ArmRun& r) { return fmt::format("{:.3f}", r.summary.fragments.fraction_spanning); });
  row("S", [](const ArmRun& r) { return fmt::format("{:.3f}", r.summary.fragments.S); });
  row("mean mass [cells]", [](const ArmRun& r) {
    const FragmentSummary& f = r.summary.fragments;
    return f.total > 0 && r.mean_cell_mass > 0
               ? fmt::format("{:.3g}",
                             f.mass_total / static_cast<double>(f.total) / r.mean_cell_mass)
               : std::string("—");
  });
  row("links broken", [](const ArmRun& r) {
    return fmt::format("{} of {}", r.summary.n_links_broken, r.summary.n_links);
  });
  row("end", [](const ArmRun& r) {
    return fmt::format("{} at t = {:.2f} R/v_e", r.summary.end_reason, r.summary.t_end_normalized);
  });
  row("wall time",
      [](const ArmRun& r) { return fmt::format("{:.1f} s", r.summary.performance.wall_time_s); });
  row("final state", [&](const ArmRun& r) {
    return fmt::format("![{}]({}/fragments.png)", r.arm, relative_to(dir, r.dir));
  });
  write_text_file(dir + "/point.md", md);
  return document;
}

}  // namespace ringfrag::compare
