// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/compare/analysis.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>

#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/parameters.hpp"
#ifdef RINGFRAG_HAVE_FEM
#include "ringfrag/fem/fem_run.hpp"
#endif
#include "ringfrag/compare/plot.hpp"
#include "ringfrag/common/characteristic_rates.hpp"
#include "ringfrag/common/ensemble_statistics.hpp"
#include "ringfrag/common/fits.hpp"
#include "ringfrag/compare/sweep.hpp"
#include "ringfrag/dem/dem_run.hpp"

namespace ringfrag::compare {

const ParameterRegistry& full_registry() {
  static const ParameterRegistry all = [] {
    ParameterRegistry r;
    declare_mesh_parameters(r);
    declare_run_parameters(r);
    dem::declare_dem_parameters(r);
#ifdef RINGFRAG_HAVE_FEM
    fem::declare_fem_parameters(r);
#endif
    declare_sweep_parameters(r);
    return r;
  }();
  return all;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}
nlohmann::json finite_json(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
nlohmann::json value_error(double v, double e) { return {{"value", finite_json(v)}, {"error", finite_json(e)}}; }
std::string csv(double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : ""; }
std::string csv(const std::optional<double>& v) { return v ? csv(*v) : ""; }

/// The fragments of one run as the shared module's FragmentSummary, and its masses by type.
void summarize_run(const RunRecord& r, FragmentSummary& summary, RealizationMasses& masses) {
  std::vector<Fragment> fragments(r.fragment_mass.size());
  for (std::size_t f = 0; f < fragments.size(); ++f) {
    fragments[f].mass = r.fragment_mass[f];
    fragments[f].type = static_cast<FragmentType>(r.fragment_type[f]);
    fragments[f].powder = r.fragment_powder[f] != 0;
    (fragments[f].type == FragmentType::spanning ? masses.spanning : masses.non_spanning).push_back(fragments[f].mass);
  }
  summary = summarize_fragments(fragments);
}

struct PointResult {
  double thickness = 0, rate = 0;
  EnsembleStatistics stats;
  PowerLawCutoffFit tau;
  WeibullFit weibull;
};

/// Standard error of ln ε̇_s: the error of S where it crosses 1/2 divided by the slope
/// |dS/d ln ε̇| of the interpolation between the bracketing samples. Floored at the resolution of
/// the sampling, Δln ε̇/√(12 n) (the crossing is only located within the interval), so that a
/// grid point whose realisations all agree does not get zero error.
double log_rate_error(const std::vector<double>& rates, const std::vector<EnsembleStatistics>& points, double crossing) {
  std::size_t j = 1;
  while (j + 1 < rates.size() && rates[j] < crossing) ++j;
  const double dln = std::log(rates[j]) - std::log(rates[j - 1]);
  const double slope = std::abs(points[j].S.mean - points[j - 1].S.mean) / dln;
  const double sigma_s = std::sqrt(0.5 * (points[j].S.standard_error * points[j].S.standard_error +
                                          points[j - 1].S.standard_error * points[j - 1].S.standard_error));
  const double n = static_cast<double>(std::max<std::size_t>(points[j].realizations, 1));
  const double floor = dln / std::sqrt(12.0 * n);
  return slope > 0 ? std::max(sigma_s / slope, floor) : dln;
}

Series series(const std::string& label, const std::vector<double>& x, const std::vector<double>& y,
              const std::vector<double>& err = {}) {
  Series s;
  s.label = label;
  s.x = x;
  s.y = y;
  s.y_error = err;
  return s;
}

}  // namespace

nlohmann::json analyze_campaign(const std::string& dir) {
  const std::string sweep_file = dir + "/sweep.toml";
  if (!std::filesystem::exists(sweep_file))
    throw ConfigError(dir, "no campaign here (sweep.toml missing); run ringfrag sweep --out " + dir + " first");
  const Config config = load_config(full_registry(), sweep_file, {});
  const SweepPlan plan = SweepPlan::from_config(config);
  const double tau_min_mass = config.real("analysis.tau_min_mass");

  // The finished runs: the journals are the record; a store written by an older session may
  // hold runs whose journal was removed, so both are merged.
  std::map<std::size_t, RunRecord> runs;
  if (std::filesystem::exists(dir + "/store.h5")) runs = read_store(dir + "/store.h5");
  for (auto& [id, r] : read_journals(dir)) runs[id] = std::move(r);

  const std::size_t nt = plan.thicknesses.size(), nr = plan.rates.size();
  std::vector<std::vector<PointResult>> grid(nt, std::vector<PointResult>(nr));
  for (std::size_t t = 0; t < nt; ++t) {
    for (std::size_t q = 0; q < nr; ++q) {
      std::vector<FragmentSummary> summaries;
      std::vector<RealizationMasses> masses;
      EnsembleOptions options;
      for (std::size_t z = 0; z < plan.realizations; ++z) {
        const std::size_t id = (t * nr + q) * plan.realizations + z;
        const auto it = runs.find(id);
        if (it == runs.end()) continue;
        FragmentSummary s;
        RealizationMasses m;
        summarize_run(it->second, s, m);
        summaries.push_back(s);
        masses.push_back(std::move(m));
        options.unit_mass.push_back(it->second.mean_cell_mass);
      }
      PointResult& p = grid[t][q];
      p.thickness = plan.thicknesses[t];
      p.rate = plan.rates[q];
      p.stats = ensemble_statistics(summaries, &masses, options);
      p.tau = fit_power_law_cutoff(p.stats.masses_non_spanning, tau_min_mass);
      if (p.stats.masses_spanning.size() >= 2) p.weibull = fit_weibull(p.stats.masses_spanning);
    }
  }

  // Per thickness: the characteristic rates, α over the segmentation range.
  nlohmann::json per_thickness = nlohmann::json::array();
  std::vector<CharacteristicRates> characteristic(nt);
  std::vector<CollapseCurve> collapse_curves;
  std::vector<double> shatter_thickness, shatter_rate, shatter_error;
  for (std::size_t t = 0; t < nt; ++t) {
    std::vector<double> rates;
    std::vector<EnsembleStatistics> points;
    for (std::size_t q = 0; q < nr; ++q) {
      if (grid[t][q].stats.realizations == 0) continue;
      rates.push_back(plan.rates[q]);
      points.push_back(grid[t][q].stats);
    }
    CharacteristicRates& cr = characteristic[t];
    if (rates.size() >= 2) cr = characteristic_rates(rates, points);
    // α: ⟨m⟩ ∝ ε̇^−α over the sampled rates of the segmentation range [ε̇_c, ε̇_sc] (all rates
    // with broken rings when ε̇_sc is not reached), needing at least three points.
    std::vector<double> ax, ay, ae;
    for (std::size_t k = 0; k < rates.size(); ++k) {
      const bool above_c = cr.breakup ? rates[k] >= *cr.breakup : points[k].fraction_broken.mean >= 0.5;
      const bool below_sc = !cr.crossover_start || rates[k] <= *cr.crossover_start;
      if (above_c && below_sc && std::isfinite(points[k].mean_mass.mean) && points[k].mean_mass.mean > 0) {
        ax.push_back(rates[k]);
        ay.push_back(points[k].mean_mass.mean);
        ae.push_back(std::max(points[k].mean_mass.standard_error, 1e-3 * points[k].mean_mass.mean));
      }
    }
    double alpha = kNaN, alpha_error = kNaN;
    if (ax.size() >= 3) {
      const PowerFit fit = fit_power(ax, ay, &ae);
      alpha = -fit.exponent;
      alpha_error = fit.exponent_error;
    }
    nlohmann::json tau = nlohmann::json::array();
    for (std::size_t q = 0; q < nr; ++q) {
      const PointResult& p = grid[t][q];
      tau.push_back({{"strain_rate", p.rate},
                     {"tau", finite_json(p.tau.valid ? (p.tau.pure_power_law ? p.tau.tau_pure : p.tau.tau) : kNaN)},
                     {"tau_error", finite_json(p.tau.valid ? (p.tau.pure_power_law ? p.tau.tau_pure_error : p.tau.tau_error) : kNaN)},
                     {"m0", finite_json(p.tau.valid && !p.tau.pure_power_law ? p.tau.m0 : kNaN)},
                     {"n", p.tau.n},
                     {"tau_at_bound", p.tau.valid && p.tau.tau_at_bound},
                     {"pure_power_law", p.tau.valid && p.tau.pure_power_law},
                     {"weibull_mu", value_error(p.weibull.valid ? p.weibull.shape : kNaN, p.weibull.valid ? p.weibull.shape_error : kNaN)},
                     {"weibull_lambda", value_error(p.weibull.valid ? p.weibull.scale : kNaN, p.weibull.valid ? p.weibull.scale_error : kNaN)}});
    }
    per_thickness.push_back({{"thickness", plan.thicknesses[t]},
                             {"rate_c", optional_json(cr.breakup)},
                             {"rate_sc", optional_json(cr.crossover_start)},
                             {"rate_f", optional_json(cr.crossover_end)},
                             {"rate_s", optional_json(cr.shattering)},
                             {"alpha", value_error(alpha, alpha_error)},
                             {"alpha_points", ax.size()},
                             {"points", tau}});
    if (rates.size() >= 2) {
      CollapseCurve curve;
      curve.thickness = plan.thicknesses[t];
      curve.rates = rates;
      for (const auto& p : points) {
        curve.values.push_back(p.S.mean);
        curve.errors.push_back(p.S.standard_error);
      }
      collapse_curves.push_back(curve);
    }
    if (cr.shattering) {
      shatter_thickness.push_back(plan.thicknesses[t]);
      shatter_rate.push_back(*cr.shattering);
      shatter_error.push_back(*cr.shattering * log_rate_error(rates, points, *cr.shattering));
    }
  }

  CollapseFit collapse;
  if (collapse_curves.size() >= 2) {
    // ν may come out negative (shattering at lower rates in thinner rings); search both signs.
    CollapseOptions collapse_options;
    collapse_options.nu_min = -2.0;
    collapse_options.nu_max = 2.0;
    collapse_options.grid_points = 401;
    collapse = fit_collapse_exponent(collapse_curves, collapse_options);
  }
  double nu_direct = kNaN, nu_direct_error = kNaN;
  if (shatter_thickness.size() >= 2) {
    const PowerFit fit = fit_power(shatter_thickness, shatter_rate, &shatter_error);
    nu_direct = -fit.exponent;
    nu_direct_error = fit.exponent_error;
  }

  nlohmann::json summary = {
      {"method", plan.method},
      {"n_runs_planned", plan.points.size()},
      {"n_runs_finished", runs.size()},
      {"complete", runs.size() == plan.points.size()},
      {"thicknesses", plan.thicknesses},
      {"strain_rates", plan.rates},
      {"realizations", plan.realizations},
      {"tau_min_mass", tau_min_mass},
      {"per_thickness", per_thickness},
      {"nu_collapse", value_error(collapse.valid ? collapse.nu : kNaN, collapse.valid ? collapse.nu_error : kNaN)},
      {"nu_collapse_at_range_edge", collapse.valid && collapse.at_range_edge},
      {"nu_direct", value_error(nu_direct, nu_direct_error)},
  };
  write_json_file(dir + "/summary.json", summary);

  // Tables.
  std::filesystem::create_directories(dir + "/tables");
  std::string points_csv =
      "thickness,strain_rate,realizations,n_total,n_total_se,n_spanning,n_spanning_se,n_non_spanning,n_powder,"
      "fraction_broken,fraction_spanning,fraction_spanning_se,fraction_non_spanning,fraction_powder,fraction_powder_se,"
      "S,S_se,mean_mass,mean_mass_se,mean_mass_spanning,mean_mass_non_spanning,tau,tau_se,m0,pure_power_law,"
      "weibull_mu,weibull_mu_se,weibull_lambda\n";
  for (std::size_t t = 0; t < nt; ++t) {
    for (std::size_t q = 0; q < nr; ++q) {
      const PointResult& p = grid[t][q];
      const EnsembleStatistics& s = p.stats;
      points_csv += fmt::format(
          "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csv(p.thickness),
          csv(p.rate), s.realizations, csv(s.total.mean), csv(s.total.standard_error), csv(s.spanning.mean),
          csv(s.spanning.standard_error), csv(s.non_spanning.mean), csv(s.powder.mean), csv(s.fraction_broken.mean),
          csv(s.fraction_spanning.mean), csv(s.fraction_spanning.standard_error), csv(s.fraction_non_spanning.mean),
          csv(s.fraction_powder.mean), csv(s.fraction_powder.standard_error), csv(s.S.mean), csv(s.S.standard_error),
          csv(s.mean_mass.mean), csv(s.mean_mass.standard_error), csv(s.mean_mass_spanning.mean),
          csv(s.mean_mass_non_spanning.mean), csv(p.tau.valid ? p.tau.tau : kNaN),
          csv(p.tau.valid ? p.tau.tau_error : kNaN), csv(p.tau.valid ? p.tau.m0 : kNaN),
          p.tau.valid ? (p.tau.pure_power_law ? "1" : "0") : "", csv(p.weibull.valid ? p.weibull.shape : kNaN),
          csv(p.weibull.valid ? p.weibull.shape_error : kNaN), csv(p.weibull.valid ? p.weibull.scale : kNaN));
    }
  }
  write_text_file(dir + "/tables/points.csv", points_csv);
  std::string rates_csv = "thickness,rate_c,rate_sc,rate_f,rate_s\n";
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& cr = characteristic[t];
    rates_csv += fmt::format("{},{},{},{},{}\n", csv(plan.thicknesses[t]), csv(cr.breakup), csv(cr.crossover_start),
                             csv(cr.crossover_end), csv(cr.shattering));
  }
  write_text_file(dir + "/tables/characteristic_rates.csv", rates_csv);

  // Plots.
  std::filesystem::create_directories(dir + "/plots");
  {
    Chart c;
    c.title = "Phase diagram: characteristic strain rates";
    c.x = {"relative thickness dR/R", true, {}, {}};
    c.y = {"normalised strain rate", true, {}, {}};
    const char* names[4] = {"breakup (rate_c)", "crossover start (rate_sc)", "crossover end (rate_f)", "shattering (rate_s)"};
    for (int k = 0; k < 4; ++k) {
      std::vector<double> x, y;
      for (std::size_t t = 0; t < nt; ++t) {
        const auto& cr = characteristic[t];
        const std::optional<double> v = k == 0 ? cr.breakup : k == 1 ? cr.crossover_start : k == 2 ? cr.crossover_end : cr.shattering;
        if (v) {
          x.push_back(plan.thicknesses[t]);
          y.push_back(*v);
        }
      }
      c.series.push_back(series(names[k], x, y));
    }
    draw_chart_png(dir + "/plots/phase_diagram.png", c);
  }
  std::vector<Chart> fractions, mean_masses, distributions;
  for (std::size_t t = 0; t < nt; ++t) {
    Chart f, m, d;
    f.title = fmt::format("mass fractions, dR/R = {}", plan.thicknesses[t]);
    f.x = {"normalised strain rate", true, {}, {}};
    f.y = {"mass fraction", false, 0.0, 1.0};
    m.title = fmt::format("mean fragment mass, dR/R = {}", plan.thicknesses[t]);
    m.x = {"normalised strain rate", true, {}, {}};
    m.y = {"mean mass [cells]", true, {}, {}};
    d.title = fmt::format("non-spanning mass distributions, dR/R = {}", plan.thicknesses[t]);
    d.x = {"m [mean cell mass]", true, {}, {}};
    d.y = {"p(m)", true, {}, {}};
    std::vector<double> rates, fs, fs_e, fn, fn_e, fp, fp_e, mm, mm_e, ms, mn;
    for (std::size_t q = 0; q < nr; ++q) {
      const EnsembleStatistics& s = grid[t][q].stats;
      if (s.realizations == 0) continue;
      rates.push_back(plan.rates[q]);
      fs.push_back(s.fraction_spanning.mean);
      fs_e.push_back(s.fraction_spanning.standard_error);
      fn.push_back(s.fraction_non_spanning.mean);
      fn_e.push_back(s.fraction_non_spanning.standard_error);
      fp.push_back(s.fraction_powder.mean);
      fp_e.push_back(s.fraction_powder.standard_error);
      mm.push_back(s.mean_mass.mean);
      mm_e.push_back(s.mean_mass.standard_error);
      ms.push_back(s.mean_mass_spanning.mean);
      mn.push_back(s.mean_mass_non_spanning.mean);
      const LogHistogram& h = s.histogram_non_spanning;
      std::vector<double> x, y;
      for (std::size_t b = 0; b < h.centers.size(); ++b)
        if (h.density[b] > 0) x.push_back(h.centers[b]), y.push_back(h.density[b]);
      d.series.push_back(series(fmt::format("rate {}", plan.rates[q]), x, y));
    }
    f.series = {series("spanning", rates, fs, fs_e), series("non-spanning", rates, fn, fn_e), series("powder", rates, fp, fp_e)};
    m.series = {series("all fragments", rates, mm, mm_e), series("spanning", rates, ms), series("non-spanning", rates, mn)};
    fractions.push_back(f);
    mean_masses.push_back(m);
    distributions.push_back(d);
  }
  // Spanning masses rescaled by their mean and standard deviation: the collapse of the Weibull
  // distributions of different rates (one panel per thickness).
  std::vector<Chart> spanning_collapse;
  for (std::size_t t = 0; t < nt; ++t) {
    Chart c;
    c.title = fmt::format("spanning masses, rescaled, dR/R = {}", plan.thicknesses[t]);
    c.x = {"(m - <m>) / sigma_m", false, {}, {}};
    c.y = {"density", false, 0.0, {}};
    for (std::size_t q = 0; q < nr; ++q) {
      const std::vector<double>& m = grid[t][q].stats.masses_spanning;
      if (m.size() < 10) continue;
      const std::vector<double> z = rescale_for_collapse(m);
      const double lo = -3.0, width = 0.5;
      std::vector<double> centre(14), density(14, 0.0);
      for (std::size_t b = 0; b < centre.size(); ++b) centre[b] = lo + (static_cast<double>(b) + 0.5) * width;
      for (double v : z) {
        const double k = std::floor((v - lo) / width);
        if (k >= 0 && k < static_cast<double>(density.size())) density[static_cast<std::size_t>(k)] += 1.0 / (static_cast<double>(z.size()) * width);
      }
      c.series.push_back(series(fmt::format("rate {} (mu = {:.2f})", plan.rates[q], grid[t][q].weibull.shape), centre, density));
    }
    spanning_collapse.push_back(c);
  }
  const int columns = nt > 1 ? 2 : 1;
  draw_charts_png(dir + "/plots/spanning_collapse.png", spanning_collapse, columns);
  draw_charts_png(dir + "/plots/fractions_vs_rate.png", fractions, columns);
  draw_charts_png(dir + "/plots/mean_mass_vs_rate.png", mean_masses, columns);
  draw_charts_png(dir + "/plots/mass_distributions.png", distributions, columns);
  {
    Chart c;
    c.title = fmt::format("exponent tau of the non-spanning masses (m >= {} cells)", tau_min_mass);
    c.x = {"normalised strain rate", true, {}, {}};
    c.y = {"tau", false, {}, {}};
    for (std::size_t t = 0; t < nt; ++t) {
      std::vector<double> x, y, e;
      for (std::size_t q = 0; q < nr; ++q) {
        const PowerLawCutoffFit& fit = grid[t][q].tau;
        if (!fit.valid) continue;
        x.push_back(plan.rates[q]);
        y.push_back(fit.pure_power_law ? fit.tau_pure : fit.tau);
        e.push_back(fit.pure_power_law ? fit.tau_pure_error : fit.tau_error);
      }
      c.series.push_back(series(fmt::format("dR/R = {}", plan.thicknesses[t]), x, y, e));
    }
    draw_chart_png(dir + "/plots/tau_vs_rate.png", c);
  }
  {
    Chart c;
    const double nu = collapse.valid ? collapse.nu : 0.0;
    c.title = collapse.valid ? fmt::format("collapse of S: nu = {:.3f} +- {:.3f}", collapse.nu, collapse.nu_error)
                             : std::string("S = 1 - powder fraction (no collapse fitted)");
    c.x = {collapse.valid ? "rate * (dR/R)^nu" : "normalised strain rate", true, {}, {}};
    c.y = {"S", false, 0.0, 1.05};
    for (const CollapseCurve& curve : collapse_curves) {
      std::vector<double> x;
      for (double r : curve.rates) x.push_back(r * std::pow(curve.thickness, nu));
      c.series.push_back(series(fmt::format("dR/R = {}", curve.thickness), x, curve.values, curve.errors));
    }
    draw_chart_png(dir + "/plots/collapse.png", c);
  }
  return summary;
}

}  // namespace ringfrag::compare
