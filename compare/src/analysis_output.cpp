// SPDX-License-Identifier: GPL-3.0-or-later
// Campaign analysis, the write step: DIR/summary.json and the tables DIR/tables/*.csv (each
// generated from one list of columns); the figures are drawn from them by the Python package
// (python/ringfrag/figures.py, through compare/figures.hpp). Nothing is computed here
// that a later step could need: every number comes from CampaignStatistics or CampaignFits.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/provenance.hpp"
#include "ringfrag/compare/analysis.hpp"

namespace ringfrag::compare {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// --- JSON and CSV cells -------------------------------------------------------------------------

nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}
nlohmann::json finite_json(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
nlohmann::json value_error(double v, double e) {
  return {{"value", finite_json(v)}, {"error", finite_json(e)}};
}
/// A number in a table: 10 significant digits; empty for NaN and ±∞.
std::string csv(double v) {
  return std::isfinite(v) ? fmt::format("{:.10g}", v) : "";
}
std::string csv(const std::optional<double>& v) {
  return v ? csv(*v) : "";
}

// --- summary.json -------------------------------------------------------------------------------

nlohmann::json likelihood_ratio_json(const LikelihoodRatioTest& t) {
  return {{"statistic", finite_json(t.statistic)}, {"p_value", finite_json(t.p_value)}};
}

/// A τ fit: the quoted τ (of the pure power law while the cutoff is not needed), its window,
/// goodness of fit and model comparison (power_law_window.hpp).
nlohmann::json tau_json(const PowerLawWindowFit& f) {
  const PowerLawCutoffFit& c = f.cutoff;
  const bool truncated = f.valid && c.valid && !c.pure_power_law;
  return {{"value", finite_json(f.tau())},
          {"error", finite_json(f.tau_error())},
          {"n", f.valid ? f.tail.n_tail : 0},
          {"tau_at_bound", quoted_tau_at_bound(f)},
          {"pure_power_law", f.valid && !truncated},
          {"xmin", finite_json(f.valid ? f.tail.xmin : kNaN)},
          {"n_tail", f.valid ? f.tail.n_tail : 0},
          {"xmin_candidates", f.candidates},
          {"m0", finite_json(truncated ? c.m0 : kNaN)},
          {"m0_error", finite_json(truncated ? c.m0_error : kNaN)},
          {"tau_pure", value_error(f.valid ? f.tail.tau : kNaN, f.valid ? f.tail.tau_error : kNaN)},
          {"tau_truncated",
           value_error(f.valid && c.valid ? c.tau : kNaN, f.valid && c.valid ? c.tau_error : kNaN)},
          {"ks_distance", finite_json(f.valid ? f.tail.ks_distance : kNaN)},
          {"ks_p_value", finite_json(f.valid ? f.ks_p_value : kNaN)},
          {"bootstrap", f.bootstrap},
          {"lognormal",
           {{"mu", finite_json(f.lognormal.valid ? f.lognormal.mu : kNaN)},
            {"sigma", finite_json(f.lognormal.valid ? f.lognormal.sigma : kNaN)}}},
          {"truncated_vs_pure", likelihood_ratio_json(f.truncated_vs_pure)},
          {"power_law_vs_lognormal", likelihood_ratio_json(f.pure_vs_lognormal)},
          {"truncated_vs_lognormal", likelihood_ratio_json(f.truncated_vs_lognormal)},
          {"verdict", f.valid ? power_law_verdict_name(f.verdict) : "undecided"}};
}

/// Where a characteristic rate lies: its bracket of sampled rates and the side of the grid when
/// it is not bracketed ("bracketed", "below" the lowest rate, "above" the highest, "unknown"
/// without two sampled rates). The figures mark a rate outside the grid as such.
nlohmann::json bracket_json(const std::optional<double>& rate, const RateBracket& b) {
  const char* where = rate             ? "bracketed"
                      : b.below_grid() ? "below"
                      : b.above_grid() ? "above"
                                       : "unknown";
  return {{"lower", finite_json(b.lower)}, {"upper", finite_json(b.upper)}, {"where", where}};
}

/// A bracket (bracket_json) with where the refinement stands with it: "ratio" upper/lower (null
/// when not bracketed) and "refinement" — a BracketState, or "max_rounds_reached" when it still
/// needs bisection and sweep.refine has done its sweep.refine_max_rounds, or "not_refined" when
/// it needs bisection in a campaign without sweep.refine.
nlohmann::json refined_bracket_json(const std::optional<double>& rate, const RateBracket& b,
                                    const BracketRefinement& refinement, const SweepPlan& plan) {
  nlohmann::json j = bracket_json(rate, b);
  j["ratio"] = finite_json(refinement.ratio);
  std::string state = to_string(refinement.state);
  if (refinement.state == BracketState::needs_bisection) {
    if (!plan.refine)
      state = "not_refined";
    else if (plan.rounds >= plan.refine_max_rounds)
      state = "max_rounds_reached";
  }
  j["refinement"] = state;
  return j;
}

/// The bootstrap error of a characteristic rate: {"standard_error", "low", "high" (the 68 %
/// interval), "bracketed" (replicates that bracket it), "samples"}.
nlohmann::json uncertainty_json(const RateUncertainty& u) {
  return {{"standard_error", finite_json(u.standard_error)},
          {"low", finite_json(u.low)},
          {"high", finite_json(u.high)},
          {"bracketed", u.bracketed},
          {"samples", u.samples}};
}

/// A power law of a quantity against the rate: y = prefactor · ε̇^exponent over [rate_min,
/// rate_max] (nulls when not fitted).
nlohmann::json rate_power_json(const RatePowerFit& f) {
  return {{"exponent", finite_json(f.valid ? f.exponent : kNaN)},
          {"error", finite_json(f.valid ? f.exponent_error : kNaN)},
          {"prefactor", finite_json(f.valid ? f.prefactor : kNaN)},
          {"points", f.points},
          {"rate_min", finite_json(f.valid ? f.rate_min : kNaN)},
          {"rate_max", finite_json(f.valid ? f.rate_max : kNaN)}};
}

/// The failed runs of a grid point: which realization and why.
nlohmann::json failed_runs_json(const std::vector<FailedRun>& failed) {
  nlohmann::json list = nlohmann::json::array();
  for (const FailedRun& f : failed) {
    nlohmann::json j = {
        {"run_id", f.point.run_id}, {"realization", f.point.realization}, {"seed", f.point.seed}};
    j.update(failure_json(f));
    list.push_back(j);
  }
  return list;
}

/// The failed runs of the grid points of thickness index t.
std::size_t failed_at_thickness(const CampaignStatistics& statistics, std::size_t t) {
  std::size_t n = 0;
  for (const PointStatistics& p : statistics.points[t]) n += p.failed.size();
  return n;
}

/// The rates the refinement added at thickness index t: [{"strain_rate", "round"}], as added.
nlohmann::json added_rates_json(const SweepPlan& plan, std::size_t t) {
  nlohmann::json list = nlohmann::json::array();
  for (const AddedRate& a : plan.added_at(t))
    list.push_back({{"strain_rate", a.rate}, {"round", a.round}});
  return list;
}

nlohmann::json summary_json(const CampaignStatistics& statistics, const CampaignFits& fits) {
  const SweepPlan& plan = statistics.plan;
  nlohmann::json per_thickness = nlohmann::json::array();
  for (std::size_t t = 0; t < fits.per_thickness.size(); ++t) {
    const ThicknessFits& fit = fits.per_thickness[t];
    const CharacteristicRates& cr = fit.characteristic;
    nlohmann::json tau = nlohmann::json::array();
    for (const std::size_t q : plan.rate_order(t)) {  // ascending rates, grid and refinement
      const PointStatistics& point = statistics.points[t][q];
      const PowerLawWindowFit& f = fit.points[q].tau;
      const bool truncated = f.valid && f.cutoff.valid && !f.cutoff.pure_power_law;
      const WeibullFit& w = fit.points[q].weibull;
      tau.push_back(
          {{"strain_rate", point.rate},
           {"refinement_round", point.round},
           {"realizations", point.stats.realizations},
           {"n_failed", point.failed.size()},
           {"complete", point.complete},
           {"failed_runs", failed_runs_json(point.failed)},
           {"tau", finite_json(f.tau())},
           {"tau_error", finite_json(f.tau_error())},
           {"m0", finite_json(truncated ? f.cutoff.m0 : kNaN)},
           {"n", f.valid ? f.tail.n_tail : 0},
           {"tau_at_bound", quoted_tau_at_bound(f)},
           {"pure_power_law", f.valid && !truncated},
           {"tau_fit", tau_json(f)},
           {"weibull_mu", value_error(w.valid ? w.shape : kNaN, w.valid ? w.shape_error : kNaN)},
           {"weibull_lambda",
            value_error(w.valid ? w.scale : kNaN, w.valid ? w.scale_error : kNaN)},
           {"spanning_mass",
            {{"n", fit.points[q].spanning.n},
             {"mean", finite_json(fit.points[q].spanning.mean)},
             {"min", finite_json(fit.points[q].spanning.min)},
             {"max", finite_json(fit.points[q].spanning.max)},
             {"sigma", finite_json(fit.points[q].spanning.sigma)}}}});
    }
    per_thickness.push_back(
        {{"thickness", fit.thickness},
         {"n_failed", failed_at_thickness(statistics, t)},
         {"rate_c", optional_json(cr.breakup)},
         {"rate_sc", optional_json(cr.crossover_start)},
         {"rate_f", optional_json(cr.crossover_end)},
         {"rate_s", optional_json(cr.shattering)},
         {"alpha", value_error(fit.alpha, fit.alpha_error)},
         {"rate_c_bracket",
          refined_bracket_json(cr.breakup, cr.breakup_bracket, fit.refinement_c, plan)},
         {"rate_sc_bracket", refined_bracket_json(cr.crossover_start, cr.crossover_start_bracket,
                                                  fit.refinement_sc, plan)},
         {"rate_f_bracket",
          refined_bracket_json(cr.crossover_end, cr.crossover_end_bracket, fit.refinement_f, plan)},
         {"rate_s_bracket",
          refined_bracket_json(cr.shattering, cr.shattering_bracket, fit.refinement_s, plan)},
         {"rate_c_uncertainty", uncertainty_json(fit.characteristic_uncertainty.breakup)},
         {"rate_sc_uncertainty", uncertainty_json(fit.characteristic_uncertainty.crossover_start)},
         {"rate_f_uncertainty", uncertainty_json(fit.characteristic_uncertainty.crossover_end)},
         {"rate_s_uncertainty", uncertainty_json(fit.characteristic_uncertainty.shattering)},
         {"added_rates", added_rates_json(plan, t)},
         {"alpha_points", fit.alpha_points},
         {"alpha_fit",
          {{"prefactor", finite_json(fit.alpha_prefactor)},
           {"rate_min", finite_json(fit.alpha_rate_min)},
           {"rate_max", finite_json(fit.alpha_rate_max)}}},
         {"spanning_mass_fits",
          {{"mean", rate_power_json(fit.spanning_mean)},
           {"min", rate_power_json(fit.spanning_min)},
           {"max", rate_power_json(fit.spanning_max)},
           {"sigma", rate_power_json(fit.spanning_sigma)}}},
         {"tau_planar",
          [&fit] {
            nlohmann::json j = tau_json(fit.tau_planar);
            j["error_realizations"] = finite_json(fit.tau_planar_realization_error);
            j["realizations"] = fit.tau_planar_realizations;
            return j;
          }()},
         {"tau_planar_rates", fit.tau_planar_rates},
         {"points", tau}});
  }
  const CollapseFit& collapse = fits.collapse;
  return {
      {"method", plan.method},
      {"n_runs_planned", plan.points.size()},
      {"n_runs_finished", statistics.runs_finished},
      {"n_runs_failed", statistics.runs_failed},
      // Nothing left to run (a failed run is done; its point says it is not complete).
      {"complete", statistics.runs_finished + statistics.runs_failed == plan.points.size()},
      {"thicknesses", plan.thicknesses},
      {"strain_rates", plan.rates},
      {"realizations", plan.realizations},
      {"refinement",
       {{"enabled", plan.refine},
        {"rate_resolution", plan.rate_resolution},
        {"max_rounds", plan.refine_max_rounds},
        {"rounds", plan.rounds},
        {"runs_added", plan.points.size() - plan.grid_runs()}}},
      {"rate_bootstrap_samples", statistics.analysis.rate_bootstrap_samples},
      {"tau_min_mass", statistics.analysis.tau_min_mass},
      {"tau_min_tail", statistics.analysis.tau_min_tail},
      {"tau_xmin_candidates", statistics.analysis.tau_xmin_candidates},
      {"tau_bootstrap", statistics.analysis.tau_bootstrap},
      {"per_thickness", per_thickness},
      {"nu_collapse",
       value_error(collapse.valid ? collapse.nu : kNaN, collapse.valid ? collapse.nu_error : kNaN)},
      {"nu_collapse_at_range_edge", collapse.valid && collapse.at_range_edge},
      {"nu_direct", value_error(fits.nu_direct, fits.nu_direct_error)},
  };
}

// --- Tables -------------------------------------------------------------------------------------
//
// A table is a list of columns, each its header and the function that gives its cell in a row:
// the header line and every row come from the same list, so a column is added in one line.

template <class Row>
struct Column {
  std::string header;
  std::function<std::string(const Row&)> cell;
};

template <class Row>
std::string csv_table(const std::vector<Column<Row>>& columns, const std::vector<Row>& rows) {
  std::string text;
  for (std::size_t c = 0; c < columns.size(); ++c) text += (c ? "," : "") + columns[c].header;
  text += '\n';
  for (const Row& row : rows) {
    for (std::size_t c = 0; c < columns.size(); ++c) text += (c ? "," : "") + columns[c].cell(row);
    text += '\n';
  }
  return text;
}

/// One row of tables/points.csv: a grid point and its fits.
struct PointRow {
  const PointStatistics* point;
  const PointFits* fits;
};

/// The mean and the standard error of one ensemble statistic as columns.
Column<PointRow> mean_of(const char* header, MeanError EnsembleStatistics::*statistic) {
  return {header, [statistic](const PointRow& r) { return csv((r.point->stats.*statistic).mean); }};
}
Column<PointRow> error_of(const char* header, MeanError EnsembleStatistics::*statistic) {
  return {header, [statistic](const PointRow& r) {
            return csv((r.point->stats.*statistic).standard_error);
          }};
}
/// The mean and the standard error of a per-point statistic outside the fragment ensemble.
Column<PointRow> point_mean(const char* header, MeanError PointStatistics::*statistic) {
  return {header, [statistic](const PointRow& r) { return csv((r.point->*statistic).mean); }};
}
Column<PointRow> point_error(const char* header, MeanError PointStatistics::*statistic) {
  return {header,
          [statistic](const PointRow& r) { return csv((r.point->*statistic).standard_error); }};
}
/// A number of a fit as a column: empty when the fit is not valid.
template <class Fit>
Column<PointRow> fitted(const char* header, Fit PointFits::*fit, double Fit::*number) {
  return {header, [fit, number](const PointRow& r) {
            const Fit& f = r.fits->*fit;
            return csv(f.valid ? f.*number : kNaN);
          }};
}

/// A number of the τ fit as a column: empty when the fit is not valid.
Column<PointRow> tau_column(const char* header, double (*number)(const PowerLawWindowFit&)) {
  return {header, [number](const PointRow& r) {
            const PowerLawWindowFit& f = r.fits->tau;
            return csv(f.valid ? number(f) : kNaN);
          }};
}

using Ensemble = EnsembleStatistics;

std::vector<Column<PointRow>> point_columns() {
  return {
      {"thickness", [](const PointRow& r) { return csv(r.point->thickness); }},
      {"strain_rate", [](const PointRow& r) { return csv(r.point->rate); }},
      {"realizations",
       [](const PointRow& r) { return std::to_string(r.point->stats.realizations); }},
      {"n_failed", [](const PointRow& r) { return std::to_string(r.point->failed.size()); }},
      mean_of("n_total", &Ensemble::total),
      error_of("n_total_se", &Ensemble::total),
      mean_of("n_spanning", &Ensemble::spanning),
      error_of("n_spanning_se", &Ensemble::spanning),
      mean_of("n_non_spanning", &Ensemble::non_spanning),
      mean_of("n_powder", &Ensemble::powder),
      error_of("n_powder_se", &Ensemble::powder),
      mean_of("n_bulk", &Ensemble::bulk),
      error_of("n_bulk_se", &Ensemble::bulk),
      mean_of("n_inner", &Ensemble::inner_surface),
      error_of("n_inner_se", &Ensemble::inner_surface),
      mean_of("n_outer", &Ensemble::outer_surface),
      error_of("n_outer_se", &Ensemble::outer_surface),
      mean_of("fraction_broken", &Ensemble::fraction_broken),
      // Mass fractions (the names of the first version of this table) ...
      mean_of("fraction_spanning", &Ensemble::fraction_spanning),
      error_of("fraction_spanning_se", &Ensemble::fraction_spanning),
      mean_of("fraction_non_spanning", &Ensemble::fraction_non_spanning),
      mean_of("fraction_powder", &Ensemble::fraction_powder),
      error_of("fraction_powder_se", &Ensemble::fraction_powder),
      // ... and number fractions.
      mean_of("number_fraction_spanning", &Ensemble::number_fraction_spanning),
      error_of("number_fraction_spanning_se", &Ensemble::number_fraction_spanning),
      mean_of("number_fraction_bulk", &Ensemble::number_fraction_bulk),
      error_of("number_fraction_bulk_se", &Ensemble::number_fraction_bulk),
      mean_of("number_fraction_inner", &Ensemble::number_fraction_inner_surface),
      error_of("number_fraction_inner_se", &Ensemble::number_fraction_inner_surface),
      mean_of("number_fraction_outer", &Ensemble::number_fraction_outer_surface),
      error_of("number_fraction_outer_se", &Ensemble::number_fraction_outer_surface),
      mean_of("number_fraction_powder", &Ensemble::number_fraction_powder),
      error_of("number_fraction_powder_se", &Ensemble::number_fraction_powder),
      mean_of("S", &Ensemble::S),
      error_of("S_se", &Ensemble::S),
      mean_of("mean_mass", &Ensemble::mean_mass),
      error_of("mean_mass_se", &Ensemble::mean_mass),
      mean_of("mean_mass_spanning", &Ensemble::mean_mass_spanning),
      error_of("mean_mass_spanning_se", &Ensemble::mean_mass_spanning),
      mean_of("mean_mass_non_spanning", &Ensemble::mean_mass_non_spanning),
      error_of("mean_mass_non_spanning_se", &Ensemble::mean_mass_non_spanning),
      mean_of("mean_mass_bulk", &Ensemble::mean_mass_bulk),
      error_of("mean_mass_bulk_se", &Ensemble::mean_mass_bulk),
      mean_of("mean_mass_inner", &Ensemble::mean_mass_inner_surface),
      error_of("mean_mass_inner_se", &Ensemble::mean_mass_inner_surface),
      mean_of("mean_mass_outer", &Ensemble::mean_mass_outer_surface),
      error_of("mean_mass_outer_se", &Ensemble::mean_mass_outer_surface),
      mean_of("mean_mass_powder", &Ensemble::mean_mass_powder),
      error_of("mean_mass_powder_se", &Ensemble::mean_mass_powder),
      tau_column("tau", [](const PowerLawWindowFit& f) { return f.tau(); }),
      tau_column("tau_se", [](const PowerLawWindowFit& f) { return f.tau_error(); }),
      tau_column("m0",
                 [](const PowerLawWindowFit& f) {
                   return f.cutoff.valid && !f.cutoff.pure_power_law ? f.cutoff.m0 : kNaN;
                 }),
      {"pure_power_law",
       [](const PointRow& r) {
         const PowerLawWindowFit& f = r.fits->tau;
         return std::string(f.valid ? (f.cutoff.valid && !f.cutoff.pure_power_law ? "0" : "1")
                                    : "");
       }},
      tau_column("tau_xmin", [](const PowerLawWindowFit& f) { return f.tail.xmin; }),
      tau_column("tau_n_tail",
                 [](const PowerLawWindowFit& f) { return static_cast<double>(f.tail.n_tail); }),
      tau_column("tau_ks_distance", [](const PowerLawWindowFit& f) { return f.tail.ks_distance; }),
      tau_column("tau_ks_p", [](const PowerLawWindowFit& f) { return f.ks_p_value; }),
      tau_column("tau_lr_cutoff",
                 [](const PowerLawWindowFit& f) { return f.truncated_vs_pure.statistic; }),
      tau_column("tau_lr_cutoff_p",
                 [](const PowerLawWindowFit& f) { return f.truncated_vs_pure.p_value; }),
      tau_column("tau_vuong_pl_ln",
                 [](const PowerLawWindowFit& f) { return f.pure_vs_lognormal.statistic; }),
      tau_column("tau_vuong_pl_ln_p",
                 [](const PowerLawWindowFit& f) { return f.pure_vs_lognormal.p_value; }),
      tau_column("tau_vuong_tpl_ln",
                 [](const PowerLawWindowFit& f) { return f.truncated_vs_lognormal.statistic; }),
      tau_column("tau_vuong_tpl_ln_p",
                 [](const PowerLawWindowFit& f) { return f.truncated_vs_lognormal.p_value; }),
      {"tau_verdict",
       [](const PointRow& r) {
         const PowerLawWindowFit& f = r.fits->tau;
         return f.valid ? std::string(power_law_verdict_name(f.verdict)) : std::string();
       }},
      fitted("weibull_mu", &PointFits::weibull, &WeibullFit::shape),
      fitted("weibull_mu_se", &PointFits::weibull, &WeibullFit::shape_error),
      fitted("weibull_lambda", &PointFits::weibull, &WeibullFit::scale),
      {"refinement_round", [](const PointRow& r) { return std::to_string(r.point->round); }},
      // How the runs ended (docs/output.md: end_time in R/v_e, the share ended by the quiet
      // rule, the last break and the fraction of breaks after 2 R/v_e).
      point_mean("end_time", &PointStatistics::end_time),
      point_mean("quiet_fraction", &PointStatistics::quiet_fraction),
      point_mean("last_break_time", &PointStatistics::last_break_time),
      point_error("last_break_time_se", &PointStatistics::last_break_time),
      point_mean("late_break_fraction", &PointStatistics::late_break_fraction),
      point_error("late_break_fraction_se", &PointStatistics::late_break_fraction),
  };
}

/// One row of tables/characteristic_rates.csv: a thickness, its fits and its failed runs.
struct ThicknessRow {
  const ThicknessFits* fits;
  std::size_t n_failed;
};

/// The lower and upper end of a bracket as columns (empty for 0 and ∞: outside the grid).
Column<ThicknessRow> bracket_lower(const char* header, RateBracket CharacteristicRates::*bracket) {
  return {header, [bracket](const ThicknessRow& t) {
            const double v = (t.fits->characteristic.*bracket).lower;
            return csv(v > 0 ? v : kNaN);
          }};
}
Column<ThicknessRow> bracket_upper(const char* header, RateBracket CharacteristicRates::*bracket) {
  return {header, [bracket](const ThicknessRow& t) {
            return csv((t.fits->characteristic.*bracket).upper);
          }};
}
/// A number of a rate's bootstrap error as a column.
Column<ThicknessRow> uncertainty_of(const char* header,
                                    RateUncertainty CharacteristicRateUncertainties::*rate,
                                    double RateUncertainty::*number) {
  return {header, [rate, number](const ThicknessRow& t) {
            return csv(t.fits->characteristic_uncertainty.*rate.*number);
          }};
}

std::vector<Column<ThicknessRow>> characteristic_rate_columns() {
  return {
      {"thickness", [](const ThicknessRow& t) { return csv(t.fits->thickness); }},
      {"n_failed", [](const ThicknessRow& t) { return std::to_string(t.n_failed); }},
      {"rate_c", [](const ThicknessRow& t) { return csv(t.fits->characteristic.breakup); }},
      {"rate_sc",
       [](const ThicknessRow& t) { return csv(t.fits->characteristic.crossover_start); }},
      {"rate_f", [](const ThicknessRow& t) { return csv(t.fits->characteristic.crossover_end); }},
      {"rate_s", [](const ThicknessRow& t) { return csv(t.fits->characteristic.shattering); }},
      // Each rate's bracket and its bootstrap error (summary.json has the same and more).
      bracket_lower("rate_c_lower", &CharacteristicRates::breakup_bracket),
      bracket_upper("rate_c_upper", &CharacteristicRates::breakup_bracket),
      uncertainty_of("rate_c_se", &CharacteristicRateUncertainties::breakup,
                     &RateUncertainty::standard_error),
      uncertainty_of("rate_c_low", &CharacteristicRateUncertainties::breakup,
                     &RateUncertainty::low),
      uncertainty_of("rate_c_high", &CharacteristicRateUncertainties::breakup,
                     &RateUncertainty::high),
      bracket_lower("rate_sc_lower", &CharacteristicRates::crossover_start_bracket),
      bracket_upper("rate_sc_upper", &CharacteristicRates::crossover_start_bracket),
      uncertainty_of("rate_sc_se", &CharacteristicRateUncertainties::crossover_start,
                     &RateUncertainty::standard_error),
      uncertainty_of("rate_sc_low", &CharacteristicRateUncertainties::crossover_start,
                     &RateUncertainty::low),
      uncertainty_of("rate_sc_high", &CharacteristicRateUncertainties::crossover_start,
                     &RateUncertainty::high),
      bracket_lower("rate_f_lower", &CharacteristicRates::crossover_end_bracket),
      bracket_upper("rate_f_upper", &CharacteristicRates::crossover_end_bracket),
      uncertainty_of("rate_f_se", &CharacteristicRateUncertainties::crossover_end,
                     &RateUncertainty::standard_error),
      uncertainty_of("rate_f_low", &CharacteristicRateUncertainties::crossover_end,
                     &RateUncertainty::low),
      uncertainty_of("rate_f_high", &CharacteristicRateUncertainties::crossover_end,
                     &RateUncertainty::high),
      bracket_lower("rate_s_lower", &CharacteristicRates::shattering_bracket),
      bracket_upper("rate_s_upper", &CharacteristicRates::shattering_bracket),
      uncertainty_of("rate_s_se", &CharacteristicRateUncertainties::shattering,
                     &RateUncertainty::standard_error),
      uncertainty_of("rate_s_low", &CharacteristicRateUncertainties::shattering,
                     &RateUncertainty::low),
      uncertainty_of("rate_s_high", &CharacteristicRateUncertainties::shattering,
                     &RateUncertainty::high),
  };
}

/// One row of tables/histograms.csv: one bin of one population's mass histogram at a grid point.
struct HistogramRow {
  const PointStatistics* point;
  const char* population;
  const LogHistogram* histogram;
  const std::vector<MeanError>* density;  ///< per realization, one per bin
  std::size_t bin;
};

std::vector<Column<HistogramRow>> histogram_columns() {
  return {
      {"thickness", [](const HistogramRow& r) { return csv(r.point->thickness); }},
      {"strain_rate", [](const HistogramRow& r) { return csv(r.point->rate); }},
      {"population", [](const HistogramRow& r) { return std::string(r.population); }},
      {"bin_lower", [](const HistogramRow& r) { return csv(r.histogram->edges[r.bin]); }},
      {"bin_upper", [](const HistogramRow& r) { return csv(r.histogram->edges[r.bin + 1]); }},
      {"count", [](const HistogramRow& r) { return std::to_string(r.histogram->counts[r.bin]); }},
      {"density", [](const HistogramRow& r) { return csv((*r.density)[r.bin].mean); }},
      {"density_se", [](const HistogramRow& r) { return csv((*r.density)[r.bin].standard_error); }},
  };
}

/// Every bin of the spanning and the non-spanning mass histogram of every grid point with
/// fragments of that population, thickness-major, ascending rates.
std::vector<HistogramRow> histogram_rows(const CampaignStatistics& statistics) {
  std::vector<HistogramRow> rows;
  for (std::size_t t = 0; t < statistics.points.size(); ++t)
    for (const std::size_t q : statistics.plan.rate_order(t)) {
      const PointStatistics& point = statistics.points[t][q];
      const EnsembleStatistics& s = point.stats;
      const HistogramRow populations[] = {
          {&point, "spanning", &s.histogram_spanning, &s.density_per_realization_spanning, 0},
          {&point, "non_spanning", &s.histogram_non_spanning,
           &s.density_per_realization_non_spanning, 0}};
      for (HistogramRow row : populations)
        for (row.bin = 0; row.bin < row.histogram->counts.size(); ++row.bin) rows.push_back(row);
    }
  return rows;
}

/// point_columns() and then the mean and the standard error of every registered statistic of
/// the runs (run_statistics.hpp); a registered column that is a built-in one is refused.
std::vector<Column<PointRow>> point_columns(const std::vector<RunStatistic>& registered) {
  std::vector<Column<PointRow>> columns = point_columns();
  for (std::size_t k = 0; k < registered.size(); ++k) {
    const std::string& name = registered[k].column;
    for (const Column<PointRow>& c : columns)
      if (c.header == name || c.header == name + "_se")
        throw std::logic_error("run statistic '" + name + "': column " + c.header +
                               " of tables/points.csv is a built-in one");
    columns.push_back(
        {name, [k](const PointRow& r) { return csv(r.point->run_statistics.at(k).mean); }});
    columns.push_back({name + "_se", [k](const PointRow& r) {
                         return csv(r.point->run_statistics.at(k).standard_error);
                       }});
  }
  return columns;
}

void write_tables(const std::string& dir, const CampaignStatistics& statistics,
                  const CampaignFits& fits) {
  std::filesystem::create_directories(dir + "/tables");
  std::vector<PointRow> rows;  // thickness-major, ascending rates (grid and refinement)
  for (std::size_t t = 0; t < statistics.points.size(); ++t)
    for (const std::size_t q : statistics.plan.rate_order(t))
      rows.push_back({&statistics.points[t][q], &fits.per_thickness[t].points[q]});
  write_text_file(dir + "/tables/points.csv",
                  csv_table(point_columns(statistics.run_statistics), rows));
  std::vector<ThicknessRow> thickness_rows;
  for (std::size_t t = 0; t < fits.per_thickness.size(); ++t)
    thickness_rows.push_back({&fits.per_thickness[t], failed_at_thickness(statistics, t)});
  write_text_file(dir + "/tables/characteristic_rates.csv",
                  csv_table(characteristic_rate_columns(), thickness_rows));
  write_text_file(dir + "/tables/histograms.csv",
                  csv_table(histogram_columns(), histogram_rows(statistics)));
}

}  // namespace

nlohmann::json write_campaign(const std::string& dir, const CampaignStatistics& statistics,
                              const CampaignFits& fits) {
  nlohmann::json summary = summary_json(statistics, fits);
  summary["provenance"] = provenance_json(current_provenance());
  write_json_file(dir + "/summary.json", summary);
  write_tables(dir, statistics, fits);
  return summary;
}

}  // namespace ringfrag::compare
