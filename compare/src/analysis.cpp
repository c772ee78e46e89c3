// SPDX-License-Identifier: GPL-3.0-or-later
// Campaign analysis, the collect and fit steps and analyze_campaign, which runs them and the
// write step (analysis_output.cpp). The statistics and fits themselves are common/'s
// (ensemble_statistics.hpp, fits.hpp, characteristic_rates.hpp); what is here is which data
// each one gets.
#include "ringfrag/compare/analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <random>
#include <utility>

#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/parameter_binding.hpp"
#include "ringfrag/compare/refinement.hpp"

namespace ringfrag::compare {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The fragment masses of one run, spanning and non-spanning apart.
RealizationMasses masses_by_type(const RunRecord& r) {
  RealizationMasses masses;
  for (std::size_t f = 0; f < r.fragment_mass.size(); ++f)
    (static_cast<FragmentType>(r.fragment_type[f]) == FragmentType::spanning ? masses.spanning
                                                                             : masses.non_spanning)
        .push_back(r.fragment_mass[f]);
  return masses;
}

/// Standard error of ln ε̇_s: the error of S where it crosses 1/2 divided by the slope
/// |dS/d ln ε̇| of the interpolation between the bracketing samples. Floored at the resolution of
/// the sampling, Δln ε̇/√(12 n) (the crossing is only located within the interval), so that a
/// grid point whose realisations all agree does not get zero error.
double log_rate_error(const std::vector<double>& rates,
                      const std::vector<EnsembleStatistics>& points, double crossing) {
  std::size_t j = 1;
  while (j + 1 < rates.size() && rates[j] < crossing) ++j;
  const double dln = std::log(rates[j]) - std::log(rates[j - 1]);
  const double slope = std::abs(points[j].S.mean - points[j - 1].S.mean) / dln;
  const double sigma_s =
      std::sqrt(0.5 * (points[j].S.standard_error * points[j].S.standard_error +
                       points[j - 1].S.standard_error * points[j - 1].S.standard_error));
  const double n = static_cast<double>(std::max<std::size_t>(points[j].realizations, 1));
  const double floor = dln / std::sqrt(12.0 * n);
  return slope > 0 ? std::max(sigma_s / slope, floor) : dln;
}

}  // namespace

// --- collect ----------------------------------------------------------------------------------

void declare_analysis_parameters(ParameterRegistry& registry) {
  declare_parameters<AnalysisParameters>(registry);
}

CampaignStatistics collect_campaign(const std::string& dir, const ParameterRegistry& parameters) {
  const std::string sweep_file = dir + "/sweep.toml";
  if (!std::filesystem::exists(sweep_file)) {
    // A directory of another kind says what it holds instead.
    if (const auto held = output_dir_kind(dir); held && held->first != OutputKind::campaign)
      throw ConfigError(dir, fmt::format("holds a {} ({}), not a campaign: `ringfrag analyze` "
                                         "reads the directory of `ringfrag sweep`",
                                         output_kind_name(held->first), held->second));
    throw ConfigError(
        dir, "no campaign here (sweep.toml missing); run ringfrag sweep --out " + dir + " first");
  }
  const std::string recorded_id = recorded_campaign_id(sweep_file);  // refused when edited
  const Config config = load_config(parameters, sweep_file, {});
  CampaignStatistics campaign;
  campaign.plan = SweepPlan::from_config(config);
  campaign.plan.campaign_id = recorded_id;
  campaign.analysis = read_parameters<AnalysisParameters>(config);
  SweepPlan& plan = campaign.plan;

  // The finished and failed runs: the journals are the record; a store written by an older
  // session may hold runs whose journal was removed, so both are merged (a finished record
  // supersedes a failure of the same run wherever either was found). Journal lines that are no
  // valid record of the plan are skipped, and said so.
  // With sweep.refine the plan is extended by the rounds the finished runs determine, as the
  // sweep did (refinement.hpp).
  // A store of another campaign is not read (its runs are not this campaign's).
  CampaignRuns runs;
  const std::string store = dir + "/store.h5";
  if (std::filesystem::exists(store)) {
    const std::string store_id = store_campaign_id(store);
    if (!recorded_id.empty() && !store_id.empty() && store_id != recorded_id)
      campaign.journal_warnings.push_back(fmt::format(
          "ringfrag: warning: {}: a store of another campaign ignored (campaign {}; this campaign "
          "is {})",
          store, store_id, recorded_id));
    else
      runs = read_store(store);
  }
  JournalContents journals = extend_refinement(plan, dir, runs);
  runs.merge(std::move(journals.runs));
  for (const JournalFile& file : journals.files)
    for (std::string& warning : journal_warnings(file, recorded_id))
      campaign.journal_warnings.push_back(std::move(warning));
  campaign.runs_finished = runs.finished.size();
  campaign.runs_failed = runs.failed.size();

  campaign.run_statistics = run_statistics();
  const std::size_t nt = plan.thicknesses.size();
  campaign.points.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    campaign.points[t].resize(plan.n_rates(t));
    for (std::size_t q = 0; q < plan.n_rates(t); ++q) {
      PointStatistics& p = campaign.points[t][q];
      std::vector<FragmentSummary> summaries;
      std::vector<RealizationMasses> masses;
      std::vector<double> end_time, quiet, last_break, late_fraction;
      std::vector<std::vector<double>> registered(campaign.run_statistics.size());
      EnsembleOptions options;
      p.runs.assign(plan.realizations, std::nullopt);
      for (std::size_t z = 0; z < plan.realizations; ++z) {
        const std::size_t id = plan.run_id(t, q, z);
        if (const auto failed = runs.failed.find(id); failed != runs.failed.end())
          p.failed.push_back(failed->second);
        const auto it = runs.finished.find(id);
        if (it == runs.finished.end()) continue;
        p.runs[z] = it->second.summary.fragments;
        // The record's fragment summary was rebuilt from its fragment list when it was read
        // (campaign_store.hpp: summarize_record).
        summaries.push_back(it->second.summary.fragments);
        masses.push_back(masses_by_type(it->second));
        p.non_spanning_per_realization.push_back(masses.back().non_spanning.size());
        options.unit_mass.push_back(it->second.mean_cell_mass);
        const RunSummary& run = it->second.summary;
        end_time.push_back(run.t_end_normalized);
        quiet.push_back(run.end_reason == "quiet" ? 1.0 : 0.0);
        if (run.breaks) {
          last_break.push_back(run.breaks->last_break_time);
          late_fraction.push_back(run.breaks->late_break_fraction);
        }
        for (std::size_t k = 0; k < registered.size(); ++k)
          if (const auto v = campaign.run_statistics[k].of_run(it->second))
            registered[k].push_back(*v);
      }
      for (const std::vector<double>& values : registered)
        p.run_statistics.push_back(mean_and_error(values));
      p.end_time = mean_and_error(end_time);
      p.quiet_fraction = mean_and_error(quiet);
      p.last_break_time = mean_and_error(last_break);
      p.late_break_fraction = mean_and_error(late_fraction);
      p.thickness = plan.thicknesses[t];
      p.rate = plan.rate(t, q);
      p.round = plan.round(t, q);
      p.stats = ensemble_statistics(summaries, &masses, options);
      p.complete = summaries.size() == plan.realizations;
    }
  }
  return campaign;
}

// --- fit --------------------------------------------------------------------------------------

bool quoted_tau_at_bound(const PowerLawWindowFit& f) {
  return f.valid && f.cutoff.valid && !f.cutoff.pure_power_law && f.cutoff.tau_at_bound;
}

namespace {

SpanningMassScales spanning_mass_scales(const std::vector<double>& masses) {
  SpanningMassScales s;
  s.n = masses.size();
  s.mean = s.min = s.max = s.sigma = kNaN;
  if (masses.empty()) return s;
  const MeanError m = mean_and_error(masses);
  s.mean = m.mean;
  s.min = *std::min_element(masses.begin(), masses.end());
  s.max = *std::max_element(masses.begin(), masses.end());
  if (masses.size() >= 2) s.sigma = m.standard_error * std::sqrt(static_cast<double>(m.n));
  return s;
}

/// The spread of the quoted τ of the pooled non-spanning masses over resamples of the
/// realizations (each `units` entry one realization's masses), with the window chosen anew each
/// time (no p-value bootstrap inside); resamples whose τ sits on a bound are left out. NaN from
/// fewer than 2 realizations, 0 resamples or fewer than 2 resamples left.
double realization_bootstrap_error(const std::vector<std::vector<double>>& units,
                                   PowerLawWindowOptions options, std::size_t resamples) {
  if (units.size() < 2 || resamples == 0) return kNaN;
  options.bootstrap = 0;
  std::mt19937_64 rng(options.seed);
  std::vector<double> taus;
  std::vector<double> pooled;
  for (std::size_t b = 0; b < resamples; ++b) {
    pooled.clear();
    for (std::size_t k = 0; k < units.size(); ++k) {
      // A uniform index from the top 53 bits (portable, unlike std::uniform_int_distribution).
      const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
      const auto pick = std::min(units.size() - 1,
                                 static_cast<std::size_t>(u * static_cast<double>(units.size())));
      pooled.insert(pooled.end(), units[pick].begin(), units[pick].end());
    }
    const PowerLawWindowFit f = fit_power_law_window(pooled, options);
    if (f.valid && !quoted_tau_at_bound(f)) taus.push_back(f.tau());
  }
  if (taus.size() < 2) return kNaN;
  const MeanError m = mean_and_error(taus);
  return m.standard_error * std::sqrt(static_cast<double>(m.n));
}

/// One number of the spanning mass scales against the rate, as a power law (RatePowerFit), over
/// the points in `order` (ascending rates).
RatePowerFit rate_power_fit(const std::vector<PointStatistics>& statistics,
                            const std::vector<PointFits>& points,
                            const std::vector<std::size_t>& order,
                            double SpanningMassScales::*number) {
  std::vector<double> x, y;
  for (const std::size_t q : order) {
    const double v = points[q].spanning.*number;
    if (std::isfinite(v) && v > 0) x.push_back(statistics[q].rate), y.push_back(v);
  }
  RatePowerFit fit;
  fit.points = x.size();
  if (x.size() < 3) return fit;
  const PowerFit power = fit_power(x, y);
  fit.valid = true;
  fit.exponent = power.exponent;
  fit.exponent_error = power.exponent_error;
  fit.prefactor = power.prefactor;
  fit.rate_min = x.front();
  fit.rate_max = x.back();
  return fit;
}

}  // namespace

PowerLawWindowOptions tau_window_options(const CampaignStatistics& statistics) {
  // The masses are continuous: a fragment's mass is the sum of its cells' masses, which differ
  // from cell to cell (Voronoi cells), and the runs keep masses, not cell counts.
  PowerLawWindowOptions o;
  o.support = PowerLawSupport::continuous;
  o.xmin_floor = statistics.analysis.tau_min_mass;
  o.min_tail = statistics.analysis.tau_min_tail;
  o.max_candidates = statistics.analysis.tau_xmin_candidates;
  o.bootstrap = statistics.analysis.tau_bootstrap;
  o.seed = 1;
  return o;
}

namespace {

/// The rates of one thickness with finished runs, in ascending order, and what the fits of the
/// thickness take from them.
struct RatesWithRuns {
  std::vector<double> rates;      ///< with finished runs
  std::vector<double> rates_run;  ///< every rate of the plan (the refinement's brackets)
  std::vector<EnsembleStatistics> points;
  std::vector<std::vector<const FragmentSummary*>> runs_by_rate;
  std::vector<std::size_t> point_index;  ///< of each entry of rates, into the thickness's points
};

RatesWithRuns rates_with_runs(const std::vector<PointStatistics>& at_t,
                              const std::vector<std::size_t>& order) {
  RatesWithRuns r;
  for (const std::size_t q : order) {
    r.rates_run.push_back(at_t[q].rate);
    if (at_t[q].stats.realizations == 0) continue;
    r.rates.push_back(at_t[q].rate);
    r.point_index.push_back(q);
    r.points.push_back(at_t[q].stats);
    std::vector<const FragmentSummary*>& runs = r.runs_by_rate.emplace_back();
    for (const auto& run : at_t[q].runs) runs.push_back(run ? &*run : nullptr);
  }
  return r;
}

/// Per grid point: τ and m0 of the non-spanning masses, Weibull of the spanning ones; then the
/// spanning mass scales against the rate.
void fit_points(ThicknessFits& fit, const std::vector<PointStatistics>& at_t,
                const std::vector<std::size_t>& order, const PowerLawWindowOptions& tau_options) {
  fit.points.resize(at_t.size());
  for (std::size_t q = 0; q < at_t.size(); ++q) {
    const EnsembleStatistics& s = at_t[q].stats;
    PointFits& p = fit.points[q];
    p.tau = fit_power_law_window(s.masses_non_spanning, tau_options);
    if (s.masses_spanning.size() >= 2) p.weibull = fit_weibull(s.masses_spanning);
    p.spanning = spanning_mass_scales(s.masses_spanning);
  }
  fit.spanning_mean = rate_power_fit(at_t, fit.points, order, &SpanningMassScales::mean);
  fit.spanning_min = rate_power_fit(at_t, fit.points, order, &SpanningMassScales::min);
  fit.spanning_max = rate_power_fit(at_t, fit.points, order, &SpanningMassScales::max);
  fit.spanning_sigma = rate_power_fit(at_t, fit.points, order, &SpanningMassScales::sigma);
}

/// The characteristic rates over the rates with finished runs, their bootstrap errors over the
/// realisations (seed kRateBootstrapSeed + t) and where the refinement stands with each.
void fit_characteristic_rates(ThicknessFits& fit, const RatesWithRuns& r, std::size_t samples,
                              std::size_t t, double rate_resolution) {
  CharacteristicRates& cr = fit.characteristic;
  if (r.rates.size() >= 2) {
    cr = characteristic_rates(r.rates, r.points);
    fit.characteristic_uncertainty =
        bootstrap_characteristic_rates(r.rates, r.runs_by_rate, samples, kRateBootstrapSeed + t);
  }
  fit.refinement_c = refine_bracket(cr.breakup, cr.breakup_bracket, rate_resolution, r.rates_run);
  fit.refinement_sc =
      refine_bracket(cr.crossover_start, cr.crossover_start_bracket, rate_resolution, r.rates_run);
  fit.refinement_f =
      refine_bracket(cr.crossover_end, cr.crossover_end_bracket, rate_resolution, r.rates_run);
  fit.refinement_s =
      refine_bracket(cr.shattering, cr.shattering_bracket, rate_resolution, r.rates_run);
}

/// α: ⟨m⟩ ∝ ε̇^−α over the sampled rates of the segmentation range [ε̇_c, ε̇_sc] (all rates with
/// broken rings when ε̇_sc is not reached), needing at least three points.
void fit_alpha(ThicknessFits& fit, const RatesWithRuns& r) {
  const CharacteristicRates& cr = fit.characteristic;
  std::vector<double> ax, ay, ae;
  for (std::size_t k = 0; k < r.rates.size(); ++k) {
    const EnsembleStatistics& point = r.points[k];
    const bool above_c = cr.breakup ? r.rates[k] >= *cr.breakup : point.fraction_broken.mean >= 0.5;
    const bool below_sc = !cr.crossover_start || r.rates[k] <= *cr.crossover_start;
    if (above_c && below_sc && std::isfinite(point.mean_mass.mean) && point.mean_mass.mean > 0) {
      ax.push_back(r.rates[k]);
      ay.push_back(point.mean_mass.mean);
      ae.push_back(std::max(point.mean_mass.standard_error, 1e-3 * point.mean_mass.mean));
    }
  }
  fit.alpha = kNaN;
  fit.alpha_error = kNaN;
  fit.alpha_points = ax.size();
  fit.alpha_prefactor = fit.alpha_rate_min = fit.alpha_rate_max = kNaN;
  if (ax.size() >= 3) {
    const PowerFit power = fit_power(ax, ay, &ae);
    fit.alpha = -power.exponent;
    fit.alpha_error = power.exponent_error;
    fit.alpha_prefactor = power.prefactor;
    fit.alpha_rate_min = ax.front();
    fit.alpha_rate_max = ax.back();
  }
}

/// τ of the planar regime: the non-spanning masses pooled over the rates where (almost) nothing
/// spans any more, i.e. from the upper end of the ε̇_f bracket on, and its spread over
/// resamples of the pooled realizations.
void fit_tau_planar(ThicknessFits& fit, const RatesWithRuns& r,
                    const std::vector<PointStatistics>& at_t,
                    const PowerLawWindowOptions& tau_options, std::size_t resamples) {
  std::vector<double> planar_masses;
  std::vector<std::vector<double>> planar_realizations;  // the same masses, run by run
  fit.tau_planar_rates = 0;
  if (r.rates.size() >= 2)
    for (std::size_t k = 0; k < r.rates.size(); ++k) {
      if (!(r.rates[k] >= fit.characteristic.crossover_end_bracket.upper)) continue;
      const std::vector<double>& m = r.points[k].masses_non_spanning;
      planar_masses.insert(planar_masses.end(), m.begin(), m.end());
      ++fit.tau_planar_rates;
      std::size_t begin = 0;
      for (const std::size_t count : at_t[r.point_index[k]].non_spanning_per_realization) {
        if (begin + count > m.size()) break;  // statistics not from collect_campaign
        planar_realizations.emplace_back(m.begin() + static_cast<std::ptrdiff_t>(begin),
                                         m.begin() + static_cast<std::ptrdiff_t>(begin + count));
        begin += count;
      }
    }
  fit.tau_planar = fit_power_law_window(planar_masses, tau_options);
  fit.tau_planar_realizations = planar_realizations.size();
  fit.tau_planar_realization_error =
      fit.tau_planar.valid && !quoted_tau_at_bound(fit.tau_planar)
          ? realization_bootstrap_error(planar_realizations, tau_options, resamples)
          : kNaN;
}

}  // namespace

CampaignFits fit_campaign(const CampaignStatistics& campaign) {
  const SweepPlan& plan = campaign.plan;
  const PowerLawWindowOptions tau_options = tau_window_options(campaign);
  const std::size_t nt = plan.thicknesses.size();
  CampaignFits fits;
  fits.per_thickness.resize(nt);
  std::vector<double> shatter_thickness, shatter_rate, shatter_error;
  for (std::size_t t = 0; t < nt; ++t) {
    ThicknessFits& fit = fits.per_thickness[t];
    fit.thickness = plan.thicknesses[t];
    const std::vector<PointStatistics>& at_t = campaign.points[t];
    const std::vector<std::size_t> order = plan.rate_order(t);  // ascending rates
    fit_points(fit, at_t, order, tau_options);
    const RatesWithRuns r = rates_with_runs(at_t, order);
    fit_characteristic_rates(fit, r, campaign.analysis.rate_bootstrap_samples, t,
                             plan.rate_resolution);
    fit_alpha(fit, r);
    fit_tau_planar(fit, r, at_t, tau_options, campaign.analysis.tau_bootstrap);

    // The inputs of ν: S against the rate, and ε̇_s with its error.
    if (r.rates.size() >= 2) {
      CollapseCurve curve;
      curve.thickness = plan.thicknesses[t];
      curve.rates = r.rates;
      for (const auto& p : r.points) {
        curve.values.push_back(p.S.mean);
        curve.errors.push_back(p.S.standard_error);
      }
      fits.collapse_curves.push_back(curve);
    }
    if (const auto& shattering = fit.characteristic.shattering) {
      shatter_thickness.push_back(plan.thicknesses[t]);
      shatter_rate.push_back(*shattering);
      shatter_error.push_back(*shattering * log_rate_error(r.rates, r.points, *shattering));
    }
  }

  // Over the thicknesses: ν by the collapse of S and directly from ε̇_s ∝ ΔR^−ν.
  if (fits.collapse_curves.size() >= 2) {
    // ν may come out negative (shattering at lower rates in thinner rings); search both signs.
    CollapseOptions collapse_options;
    collapse_options.nu_min = -2.0;
    collapse_options.nu_max = 2.0;
    collapse_options.grid_points = 401;
    fits.collapse = fit_collapse_exponent(fits.collapse_curves, collapse_options);
  }
  fits.nu_direct = kNaN;
  fits.nu_direct_error = kNaN;
  if (shatter_thickness.size() >= 2) {
    const PowerFit power = fit_power(shatter_thickness, shatter_rate, &shatter_error);
    fits.nu_direct = -power.exponent;
    fits.nu_direct_error = power.exponent_error;
  }
  return fits;
}

nlohmann::json analyze_campaign(const std::string& dir, const ParameterRegistry& parameters) {
  const CampaignStatistics statistics = collect_campaign(dir, parameters);
  const CampaignFits fits = fit_campaign(statistics);
  return write_campaign(dir, statistics, fits);
}

}  // namespace ringfrag::compare
