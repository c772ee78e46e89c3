// SPDX-License-Identifier: GPL-3.0-or-later
// Campaign analysis (docs/campaigns.md): statistics per grid point, fits, characteristic rates, the
// phase diagram, tables and plots — recomputed from the finished runs of a sweep directory
// without simulating anything (also for a sweep that is only partly done).
//
// Three steps with typed results, so that each can be used and tested on its own:
//   collect_campaign  finished and failed runs of DIR → CampaignStatistics (ensemble statistics
//                     per point, over its finished runs, and the point's failed runs)
//   fit_campaign      CampaignStatistics → CampaignFits (τ, Weibull per point; characteristic
//                     rates and α per thickness; ν over thicknesses)
//   write_campaign    both → DIR/summary.json, DIR/tables/*.csv, DIR/plots/*.png
// analyze_campaign runs the three.
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/statistics/characteristic_rates.hpp"
#include "ringfrag/common/statistics/ensemble_statistics.hpp"
#include "ringfrag/common/statistics/fits.hpp"
#include "ringfrag/common/statistics/power_law_window.hpp"
#include "ringfrag/compare/refinement.hpp"
#include "ringfrag/compare/run_statistics.hpp"
#include "ringfrag/compare/sweep_plan.hpp"

namespace ringfrag::compare {

/// The analysis.* keys: the τ window (power_law_window.hpp) and the bootstrap of the
/// characteristic rates, each bound once (common/parameter_binding.hpp). They cannot change a
/// campaign's runs: an analysis can be redone with other values.
struct AnalysisParameters {
  std::size_t rate_bootstrap_samples = 400;
  double tau_min_mass = 2.0;  ///< the smallest candidate xmin [mean cell mass]
  std::size_t tau_min_tail = 50, tau_xmin_candidates = 50, tau_bootstrap = 50;

  template <class Binder>
  void bind(Binder& b) {
    b.integer("analysis.rate_bootstrap_samples", rate_bootstrap_samples, "",
              "bootstrap replicates over realisations for the characteristic rates' errors",
              Range{0.0, 1e6, false, false});
    b.real("analysis.tau_min_mass", tau_min_mass, "cells",
           "smallest candidate lower cutoff xmin of the tau fit of the non-spanning masses "
           "(in mean cell masses; the window is chosen above it)",
           Range{0.0, {}, true, false});
    b.integer("analysis.tau_min_tail", tau_min_tail, "",
              "fewest masses at or above a candidate xmin of the tau fit",
              Range{3.0, 1e9, false, false});
    b.integer("analysis.tau_xmin_candidates", tau_xmin_candidates, "",
              "most candidate xmin of the tau fit (1 = the window starts at the first mass "
              "at or above analysis.tau_min_mass)",
              Range{1.0, 1e9, false, false});
    b.integer("analysis.tau_bootstrap", tau_bootstrap, "",
              "synthetic data sets of the p-value of the tau fit (0 = no p-value)",
              Range{0.0, 1e9, false, false});
  }
};

/// Declares the analysis.* keys (AnalysisParameters).
void declare_analysis_parameters(ParameterRegistry& registry);

/// Seed of the bootstrap of the characteristic rates of thickness index 0 (index t: + t).
inline constexpr std::uint64_t kRateBootstrapSeed = 20261218;

// --- collect ----------------------------------------------------------------------------------

/// The ensemble statistics of one grid point over its finished realizations (realizations = 0
/// when none has finished), and the realizations that failed: they are not in the statistics,
/// and every output of the statistics says so (n_failed, complete).
struct PointStatistics {
  double thickness = 0, rate = 0;  ///< ΔR/R and the normalised rate ε̇R/v_e
  std::size_t round = 0;           ///< 0: a rate of the grid; k: added by refinement round k
  EnsembleStatistics stats;
  /// The number of non-spanning masses of each finished realization, in the order in which
  /// stats.masses_non_spanning holds them (so that the realizations can be resampled).
  std::vector<std::size_t> non_spanning_per_realization;
  /// By realisation: the finished run's fragment summary (what `stats` is over; the bootstrap
  /// of the characteristic rates resamples them), nullopt when it has not finished.
  std::vector<std::optional<FragmentSummary>> runs;
  /// How the runs ended (RunSummary): the end time [R/v_e], the fraction that ended by the quiet
  /// rule, and the break timing (BreakTiming) of the runs that report it (NaN with none).
  MeanError end_time, quiet_fraction, last_break_time, late_break_fraction;
  /// The registered statistics of the runs (run_statistics.hpp), as CampaignStatistics lists
  /// them: each one's mean and standard error over the runs that define it.
  std::vector<MeanError> run_statistics;
  std::vector<FailedRun> failed;  ///< in realization order
  /// Every planned realization finished: false when one failed or has not run yet.
  bool complete = false;
};

/// What the collect step hands on.
struct CampaignStatistics {
  SweepPlan plan;               ///< from DIR/sweep.toml
  AnalysisParameters analysis;  ///< from DIR/sweep.toml
  /// The statistics of the runs registered when the campaign was collected (run_statistics.hpp),
  /// in order: PointStatistics::run_statistics holds their values.
  std::vector<RunStatistic> run_statistics;
  std::size_t runs_finished = 0;  ///< runs found in the journals and the store
  std::size_t runs_failed = 0;    ///< failed runs (without a finished record)
  /// [thickness index][rate index of the plan]: the grid's rates first, then those added by the
  /// refinement (SweepPlan::rate; SweepPlan::rate_order gives them by ascending rate).
  std::vector<std::vector<PointStatistics>> points;
  /// One line per journal file with lines skipped as invalid or of another campaign
  /// (journal_warnings), and one for a store of another campaign, not read.
  std::vector<std::string> journal_warnings;
};

/// Reads DIR/sweep.toml with `parameters` and the finished runs (journals and store.h5) and
/// computes the statistics of every grid point. Throws ConfigError("dir", …) when DIR holds no
/// campaign.
CampaignStatistics collect_campaign(const std::string& dir, const ParameterRegistry& parameters);

// --- fit --------------------------------------------------------------------------------------

/// The spanning masses of one grid point pooled over its realizations [mean cell mass]: their
/// number, mean ⟨m_s⟩, smallest m_s,min, largest m_s,max and standard deviation σ_s (n − 1 in
/// the denominator). NaN without spanning masses; sigma NaN from fewer than 2.
struct SpanningMassScales {
  std::size_t n = 0;
  double mean = 0, min = 0, max = 0, sigma = 0;
};

/// The fits of the fragment masses of one grid point.
struct PointFits {
  /// τ of the non-spanning masses [mean cell mass], the window chosen above tau_min_mass.
  PowerLawWindowFit tau;
  WeibullFit weibull;  ///< spanning masses (valid from 2 of them)
  SpanningMassScales spanning;
};

/// y = A ε̇^exponent by least squares in log–log (fit_power, unit weights) over the sampled rates
/// [rate_min, rate_max] where y is defined; valid from 3 rates.
struct RatePowerFit {
  bool valid = false;
  double exponent = 0, exponent_error = 0, prefactor = 0;
  std::size_t points = 0;
  double rate_min = 0, rate_max = 0;
};

/// The fits of one thickness.
struct ThicknessFits {
  double thickness = 0;
  std::vector<PointFits> points;       ///< one per rate, as CampaignStatistics::points
  CharacteristicRates characteristic;  ///< over the rates with finished runs (from 2 of them)
  /// Their statistical errors: a bootstrap over realisations (analysis.rate_bootstrap_samples
  /// replicates, seed kRateBootstrapSeed + thickness index).
  CharacteristicRateUncertainties characteristic_uncertainty;
  /// Where the refinement (sweep.refine, refinement.hpp) stands with each bracket.
  BracketRefinement refinement_c, refinement_sc, refinement_f, refinement_s;
  double alpha = 0, alpha_error = 0;  ///< ⟨m⟩ ∝ ε̇^−α; NaN from fewer than 3 points
  std::size_t alpha_points = 0;       ///< rates of the segmentation range that entered α
  /// ⟨m⟩ = alpha_prefactor · ε̇^−α [mean cell mass] over [alpha_rate_min, alpha_rate_max]: the
  /// fitted line (NaN with α).
  double alpha_prefactor = 0, alpha_rate_min = 0, alpha_rate_max = 0;
  /// ⟨m_s⟩, m_s,min, m_s,max and σ_s against the rate, each a power law over the rates where it
  /// is defined and positive (σ_s: from 2 spanning masses).
  RatePowerFit spanning_mean, spanning_min, spanning_max, spanning_sigma;
  /// τ of the planar regime: one window fit of the non-spanning masses pooled over the sampled
  /// rates from the upper end of the ε̇_f bracket on (every rate when nothing spans at the
  /// lowest; none when ε̇_f lies above the grid: then not valid).
  PowerLawWindowFit tau_planar;
  std::size_t tau_planar_rates = 0;  ///< rates pooled into tau_planar
  /// The standard deviation of the quoted τ of tau_planar over analysis.tau_bootstrap resamples
  /// (with replacement) of the pooled realizations, each refitted with its own window: an error
  /// that counts the fragments of one run as correlated, which the Fisher error does not. NaN
  /// from fewer than 2 realizations, without resamples, or when τ sits on a bound of the
  /// truncated fit (resamples on a bound are left out).
  double tau_planar_realization_error = 0;
  std::size_t tau_planar_realizations = 0;  ///< realizations pooled (over the rates)
};

/// What the fit step hands on.
struct CampaignFits {
  std::vector<ThicknessFits> per_thickness;
  std::vector<CollapseCurve> collapse_curves;  ///< S against rate, one per thickness with ≥ 2 rates
  CollapseFit collapse;                        ///< ν of the collapse (from 2 curves)
  double nu_direct = 0, nu_direct_error = 0;  ///< ε̇_s ∝ ΔR^−ν; NaN from fewer than 2 ε̇_s
};

/// The options of the τ window of a campaign (continuous masses, the campaign's parameters,
/// seed 1).
PowerLawWindowOptions tau_window_options(const CampaignStatistics& statistics);

/// Fits every grid point and thickness, then ν over the thicknesses. Pure computation.
CampaignFits fit_campaign(const CampaignStatistics& statistics);

/// Whether the quoted τ of `f` is the truncated fit's and that ran to a bound of its search
/// interval (fits.hpp, near_tau_bound): it is then no estimate and its error means nothing. The
/// pooled estimates (α's window, the planar τ's realisation spread, the comparison) leave it
/// out; summary.json says so (`tau_at_bound`).
bool quoted_tau_at_bound(const PowerLawWindowFit& f);

// --- write ------------------------------------------------------------------------------------

/// Writes DIR/summary.json, DIR/tables/*.csv and DIR/plots/*.png; returns the summary.
nlohmann::json write_campaign(const std::string& dir, const CampaignStatistics& statistics,
                              const CampaignFits& fits);

/// collect, fit, write: reads DIR/sweep.toml (with `parameters`, the registry that declares
/// every key of a campaign file) and the finished runs, writes DIR/summary.json,
/// DIR/tables/*.csv and DIR/plots/*.png, and returns the summary. Throws ConfigError("dir", …)
/// when DIR holds no campaign.
nlohmann::json analyze_campaign(const std::string& dir, const ParameterRegistry& parameters);

}  // namespace ringfrag::compare
