// SPDX-License-Identifier: GPL-3.0-or-later
// The comparison harness: the arms, their campaigns' analysis, the verdicts, the single runs with
// full outputs. The files are written in comparison_output.cpp. Rules: comparison.hpp and
// docs/compare.md.
#include "ringfrag/compare/comparison.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "arm_table.hpp"
#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/parameter_binding.hpp"
#include "ringfrag/common/provenance.hpp"
#include "ringfrag/common/run_files.hpp"
#include "ringfrag/compare/calibration.hpp"
#include "ringfrag/compare/campaign_store.hpp"

namespace ringfrag::compare {

using detail::reason_of;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

constexpr const char* kCalibrationKey = "fem.calibration";

/// The mean number of spanning pieces per run from which a point's Weibull μ is compared.
constexpr double kMinSegmentsForWeibull = 2.0;

std::vector<std::string> default_arm_names(const std::vector<Arm>& arms) {
  std::vector<std::string> names;
  names.reserve(arms.size());
  for (const Arm& a : arms) names.push_back(a.name);
  return names;
}

std::string arm_key(const std::string& arm, const std::string& below) {
  return std::string(kArmsTable) + "." + arm + "." + below;
}

}  // namespace

ComparisonParameters ComparisonParameters::from_config(const Config& config) {
  return read_parameters<ComparisonParameters>(config);
}

void declare_comparison_parameters(ParameterRegistry& registry) {
  declare_parameters<ComparisonParameters>(registry);
  registry.declare_open_table(
      kArmsTable,
      "the arms: [compare.arms.NAME] method = \"dem\", calibration = \"dem\" (the FEM calibrated "
      "to the DEM), and [compare.arms.NAME.set] \"key\" = value (overrides applied last)");
  registry.declare_open_table(
      kFactorsTable,
      "one-factor changes of an arm, each run as an arm of its own and attributed "
      "(attribution.md): [compare.factors.NAME] arm = \"fem\" (the arm it changes), against = "
      "\"dem\" (whose verdicts it may flip), and [compare.factors.NAME.set] \"key\" = value");
}

// --- arms ---------------------------------------------------------------------------------------

std::vector<Arm> default_arms(const MethodRegistry& methods, const ParameterRegistry& parameters) {
  // The comparison the project exists for: the DEM against the FEM calibrated to it.
  std::string missing;
  if (!methods.contains("dem") || !methods.contains("fem"))
    missing = "both the dem and the fem method (this build has: " +
              fmt::format("{}", fmt::join(methods.names(), ", ")) + ")";
  else if (!parameters.find(kCalibrationKey))
    missing = std::string("the parameter ") + kCalibrationKey + " (the FEM calibrated to the DEM)";
  if (!missing.empty())
    throw ConfigError(
        kArmsTable,
        "no arm with a method given, and the default arms (dem against fem calibrated to it) "
        "need " +
            missing +
            "; give two arms, e.g. --set compare.arms.a.method=dem --set compare.arms.b.method=dem "
            "--set compare.arms.b.set.beam.eps_th=0.006");
  Arm dem{"dem", "dem", {}};
  Arm fem{"fem", "fem", {{kCalibrationKey, "\"dem\"", arm_key("fem", "calibration")}}};
  return {dem, fem};
}

Config arm_config(const Config& base, const Arm& arm) {
  Config config = base;
  config.clear_open_table(kArmsTable);  // a plain campaign configuration: the arm's own
  config.clear_open_table(kFactorsTable);
  config.set("sweep.method", arm.method);
  for (const ArmOverride& o : arm.overrides) {
    try {
      config.set_from_string(o.key, o.text);
    } catch (const ConfigError& e) {
      throw ConfigError(o.source, reason_of(e));
    }
  }
  return config;
}

Config arm_run_config(const Config& base, const Arm& arm, const MethodRegistry& methods,
                      Communicator communicator, const CalibrationLog& log) {
  // The calibration (named by the arm's overrides) first, then the overrides once more: an
  // arm's set table is applied last, also over the calibrated parameters.
  bool from_cache = false;
  const Config configured = arm_config(base, arm);
  const Config calibrated =
      apply_calibration(configured, methods, methods.find(arm.method, arm_key(arm.name, "method")),
                        communicator, log, &from_cache);
  if (log && from_cache)
    log(fmt::format("arm {}: the calibration {} read from the cache", arm.name,
                    configured.value_text(kCalibrationKey)));
  return arm_config(calibrated, arm);
}

std::vector<Arm> comparison_arms(const Config& config, const MethodRegistry& methods) {
  const ParameterRegistry& parameters = config.registry();
  std::vector<Arm> arms;
  const std::vector<detail::NamedEntries> given =
      detail::named_entries(config, {kArmsTable,
                                     "an arm",
                                     ".method = \"dem\" (and .calibration, .set.<key>)",
                                     {"method", "calibration"},
                                     "a string",
                                     "every arm"});
  // Without any method in the table the arms are the default ones, each modified by what the
  // table gives for it (e.g. --set compare.arms.fem.set.cohesive.sigma_c=…); with one, the table
  // is the whole list and every arm gives its method.
  const bool any_method =
      std::any_of(given.begin(), given.end(), [](const auto& g) { return g.field("method"); });
  if (!any_method) arms = default_arms(methods, parameters);
  for (const detail::NamedEntries& g : given) {
    const std::string& name = g.name;
    const std::optional<std::string> method = g.field("method"),
                                     calibration = g.field("calibration");
    Arm* arm = nullptr;
    if (any_method) {
      if (!method)
        throw ConfigError(arm_key(name, "method"),
                          "missing: the method of the arm (this build has: " +
                              fmt::format("{}", fmt::join(methods.names(), ", ")) + ")");
      arm = &arms.emplace_back();
      arm->name = name;
      arm->method = methods.find(*method, arm_key(name, "method")).name;
    } else {
      const auto it =
          std::find_if(arms.begin(), arms.end(), [&](const Arm& a) { return a.name == name; });
      if (it == arms.end())
        throw ConfigError(arm_key(name, "method"),
                          "missing: no arm gives a method, so the arms are the default ones (" +
                              fmt::format("{}", fmt::join(default_arm_names(arms), ", ")) +
                              "), and this is not one of them; give every arm its method");
      arm = &*it;
    }
    if (calibration) {
      const std::string source = arm_key(name, "calibration");
      if (!parameters.find(kCalibrationKey))
        throw ConfigError(source, std::string("this build has no calibrated FEM (no parameter ") +
                                      kCalibrationKey +
                                      "); drop the key or build the calibration (ringfrag "
                                      "calibrate)");
      // Replaces the default arm's calibration.
      auto& o = arm->overrides;
      o.erase(std::remove_if(o.begin(), o.end(),
                             [](const ArmOverride& x) { return x.key == kCalibrationKey; }),
              o.end());
      arm->overrides.insert(arm->overrides.begin(),
                            {kCalibrationKey, "\"" + *calibration + "\"", source});
    }
    arm->overrides.insert(arm->overrides.end(), g.set.begin(), g.set.end());
  }
  for (const Arm& arm : arms) arm_config(config, arm);  // every override checked now
  if (arms.size() < 2)
    throw ConfigError(
        kArmsTable,
        "a comparison needs at least two arms (only " + arms.front().name +
            " given); add one, e.g. --set compare.arms.b.method=" + arms.front().method);
  reference_arm(arms, ComparisonParameters::from_config(config));
  return arms;
}

std::size_t reference_arm(const std::vector<Arm>& arms, const ComparisonParameters& parameters) {
  if (parameters.reference.empty()) return 0;
  std::string names;
  for (std::size_t k = 0; k < arms.size(); ++k) {
    if (arms[k].name == parameters.reference) return k;
    names += (k ? ", " : "") + arms[k].name;
  }
  throw ConfigError("compare.reference",
                    "no arm named '" + parameters.reference + "' (the arms: " + names + ")");
}

// --- the campaigns

DirectoryLock begin_comparison(const std::string& dir, const Config& config) {
  DirectoryLock lock = claim_output_dir(dir, OutputKind::comparison);
  write_text_file(dir + "/compare.toml",
                  provenance_toml_header(current_provenance()) + config.to_toml(true));
  return lock;
}
// --------------------------------------------------------------------------------

ArmResults analyze_arm(const Arm& arm, const std::string& dir,
                       const ParameterRegistry& parameters) {
  ArmResults results;
  results.arm = arm;
  results.dir = dir;
  results.statistics = collect_campaign(dir, parameters);
  results.fits = fit_campaign(results.statistics);
  write_campaign(dir, results.statistics, results.fits);
  return results;
}

// --- verdicts
// -------------------------------------------------------------------------------------

const char* verdict_name(Verdict verdict) {
  switch (verdict) {
    case Verdict::agree:
      return "agree";
    case Verdict::disagree:
      return "disagree";
    case Verdict::not_bracketed:
      return "not bracketed";
    case Verdict::not_available:
      return "not available";
  }
  return "?";
}

Verdict compare_rates(const RateEstimate& a, const RateEstimate& b, double factor, double& ratio) {
  ratio = kNaN;
  if (a.value && b.value) {
    ratio = *b.value / *a.value;
    return std::max(ratio, 1.0 / ratio) <= factor ? Verdict::agree : Verdict::disagree;
  }
  // Each rate lies in [low, high] (its value, its bracket, or a side of the grid); b/a then lies
  // in [low_b / high_a, high_b / low_a]. A disagreement is certain when that whole range lies
  // outside [1/f, f].
  const double inf = std::numeric_limits<double>::infinity();
  const double low_a = a.value ? *a.value : a.bracket.lower,
               high_a = a.value ? *a.value : a.bracket.upper;
  const double low_b = b.value ? *b.value : b.bracket.lower,
               high_b = b.value ? *b.value : b.bracket.upper;
  const double smallest = high_a == inf ? 0.0 : low_b / high_a;
  const double largest = low_a == 0.0 ? inf : high_b / low_a;
  if (smallest > factor || largest < 1.0 / factor) return Verdict::disagree;
  return Verdict::not_bracketed;
}

Verdict compare_values(const ValueError& a, const ValueError& b, double tolerance,
                       double& allowed) {
  allowed = kNaN;
  if (!std::isfinite(a.value) || !std::isfinite(b.value)) return Verdict::not_available;
  const double ea = std::isfinite(a.error) ? a.error : 0.0,
               eb = std::isfinite(b.error) ? b.error : 0.0;
  allowed = tolerance + 2.0 * std::sqrt(ea * ea + eb * eb);
  return std::abs(b.value - a.value) <= allowed ? Verdict::agree : Verdict::disagree;
}

// --- the comparison
// -------------------------------------------------------------------------------

namespace {

/// The four characteristic rates of one thickness with their bootstrap errors, in the order of
/// docs/campaigns.md.
std::vector<std::pair<const char*, RateEstimate>> rate_estimates(const ThicknessFits& f) {
  const CharacteristicRates& c = f.characteristic;
  const CharacteristicRateUncertainties& u = f.characteristic_uncertainty;
  return {
      {"rate_c", {c.breakup, c.breakup_bracket, u.breakup.standard_error}},
      {"rate_sc", {c.crossover_start, c.crossover_start_bracket, u.crossover_start.standard_error}},
      {"rate_f", {c.crossover_end, c.crossover_end_bracket, u.crossover_end.standard_error}},
      {"rate_s", {c.shattering, c.shattering_bracket, u.shattering.standard_error}}};
}

/// b/a's standard error from those of a and b (NaN when either is unknown or not bracketed).
double ratio_error(const RateEstimate& a, const RateEstimate& b) {
  if (!a.value || !b.value) return kNaN;
  const double ra = a.error / *a.value, rb = b.error / *b.value;
  return *b.value / *a.value * std::sqrt(ra * ra + rb * rb);
}

/// τ and its error; none (NaN: "not available") when the fit ran to the bound of its search
/// interval: two such "values" would agree, or one disagree with a real τ, by construction.
ValueError quoted_tau(const PowerLawWindowFit& f) {
  if (quoted_tau_at_bound(f)) return {kNaN, kNaN};
  return {f.tau(), f.tau_error()};
}

ValueError weibull_mu(const WeibullFit& w) {
  return w.valid ? ValueError{w.shape, w.shape_error} : ValueError{kNaN, kNaN};
}

/// Every fragment mass of a point [mean cell masses].
std::vector<double> all_masses(const EnsembleStatistics& s) {
  std::vector<double> m = s.masses_spanning;
  m.insert(m.end(), s.masses_non_spanning.begin(), s.masses_non_spanning.end());
  return m;
}

/// A fitted number of both arms with its verdict; `tolerance` is absolute, `key` and `setting`
/// the parameter it comes from.
FitComparison fit_row(const char* quantity, std::optional<double> thickness,
                      std::optional<double> rate, ValueError reference, ValueError arm,
                      const char* key, double setting, double tolerance) {
  FitComparison f;
  f.tolerance_key = key;
  f.tolerance_setting = setting;
  f.quantity = quantity;
  f.thickness = thickness;
  f.rate = rate;
  f.reference = reference;
  f.arm = arm;
  f.difference = arm.value - reference.value;
  f.tolerance = tolerance;
  f.verdict = compare_values(reference, arm, tolerance, f.allowed);
  return f;
}

/// disagree over not available, agree over not bracketed/available.
void fold(Verdict& overall, Verdict v) {
  if (v == Verdict::disagree || overall == Verdict::disagree)
    overall = Verdict::disagree;
  else if (v == Verdict::agree)
    overall = Verdict::agree;
}

bool same_grid(const SweepPlan& a, const SweepPlan& b) {
  return a.thicknesses == b.thicknesses && a.rates == b.rates && a.realizations == b.realizations &&
         a.base_seed == b.base_seed;
}

}  // namespace

ArmComparison compare_arm(const ArmResults& ref, const ArmResults& arm,
                          const ComparisonParameters& p) {
  ArmComparison c;
  c.reference = ref.arm.name;
  c.arm = arm.arm.name;
  const SweepPlan& plan = ref.statistics.plan;
  for (std::size_t t = 0; t < plan.thicknesses.size(); ++t) {
    const ThicknessFits& fr = ref.fits.per_thickness[t];
    const ThicknessFits& fa = arm.fits.per_thickness[t];
    const auto er = rate_estimates(fr), ea = rate_estimates(fa);
    for (std::size_t k = 0; k < er.size(); ++k) {
      RateComparison r;
      r.quantity = er[k].first;
      r.thickness = plan.thicknesses[t];
      r.reference = er[k].second;
      r.arm = ea[k].second;
      r.tolerance = p.rate_factor;
      r.verdict = compare_rates(r.reference, r.arm, p.rate_factor, r.ratio);
      r.ratio_error = ratio_error(r.reference, r.arm);
      c.rates.push_back(r);
    }
    c.fits.push_back(fit_row("tau_planar", plan.thicknesses[t], std::nullopt,
                             quoted_tau(fr.tau_planar), quoted_tau(fa.tau_planar),
                             "compare.tau_tolerance", p.tau_tolerance, p.tau_tolerance));
    c.fits.push_back(fit_row("alpha", plan.thicknesses[t], std::nullopt, {fr.alpha, fr.alpha_error},
                             {fa.alpha, fa.alpha_error}, "compare.alpha_tolerance",
                             p.alpha_tolerance, p.alpha_tolerance));
    for (std::size_t q = 0; q < plan.rates.size(); ++q) {
      // μ describes the masses of the segments of a ring in pieces: at a point where an arm's
      // rings stay whole (fewer than two spanning pieces per run on average), its μ is that of
      // nearly equal whole-ring masses and means nothing.
      const auto segments_mu = [&](const ArmResults& a, const ThicknessFits& f) {
        return a.statistics.points[t][q].stats.spanning.mean >= kMinSegmentsForWeibull
                   ? weibull_mu(f.points[q].weibull)
                   : ValueError{kNaN, kNaN};
      };
      const ValueError mr = segments_mu(ref, fr), ma = segments_mu(arm, fa);
      if (!std::isfinite(mr.value) && !std::isfinite(ma.value)) continue;  // no segments
      const double mean = 0.5 * (std::abs(mr.value) + std::abs(ma.value));
      c.fits.push_back(fit_row("weibull_mu", plan.thicknesses[t], plan.rates[q], mr, ma,
                               "compare.mu_tolerance", p.mu_tolerance,
                               p.mu_tolerance * mean));  // NaN when either is not fitted
    }
  }
  const CollapseFit& cr = ref.fits.collapse;
  const CollapseFit& ca = arm.fits.collapse;
  c.fits.push_back(fit_row("nu_collapse", std::nullopt, std::nullopt,
                           cr.valid ? ValueError{cr.nu, cr.nu_error} : ValueError{kNaN, kNaN},
                           ca.valid ? ValueError{ca.nu, ca.nu_error} : ValueError{kNaN, kNaN},
                           "compare.nu_tolerance", p.nu_tolerance, p.nu_tolerance));
  c.fits.push_back(fit_row("nu_direct", std::nullopt, std::nullopt,
                           {ref.fits.nu_direct, ref.fits.nu_direct_error},
                           {arm.fits.nu_direct, arm.fits.nu_direct_error}, "compare.nu_tolerance",
                           p.nu_tolerance, p.nu_tolerance));

  for (std::size_t t = 0; t < plan.thicknesses.size(); ++t)
    for (std::size_t q = 0; q < plan.rates.size(); ++q) {
      const EnsembleStatistics& sr = ref.statistics.points[t][q].stats;
      const EnsembleStatistics& sa = arm.statistics.points[t][q].stats;
      PointComparison pc;
      pc.thickness = plan.thicknesses[t];
      pc.rate = plan.rates[q];
      pc.realizations_reference = sr.realizations;
      pc.realizations_arm = sa.realizations;
      pc.mean_fragments_reference = sr.total.mean;
      pc.mean_fragments_arm = sa.total.mean;
      pc.count_ratio = sa.total.mean / sr.total.mean;
      pc.tolerance = p.ks_p_min;
      pc.ks = kolmogorov_smirnov(all_masses(sr), all_masses(sa));
      pc.verdict = !pc.ks.valid                  ? Verdict::not_available
                   : pc.ks.p_value >= p.ks_p_min ? Verdict::agree
                                                 : Verdict::disagree;
      c.points.push_back(pc);
    }
  for (const auto& r : c.rates) fold(c.overall, r.verdict);
  for (const auto& f : c.fits) fold(c.overall, f.verdict);
  for (const auto& pc : c.points) fold(c.overall, pc.verdict);
  return c;
}

namespace {

std::string format_rate(const RateEstimate& r) {
  if (r.value)
    return fmt::format("{:.4g} (between {:.4g} and {:.4g})", *r.value, r.bracket.lower,
                       r.bracket.upper);
  if (r.bracket.below_grid()) return fmt::format("below {:.4g} (not bracketed)", r.bracket.upper);
  if (r.bracket.above_grid()) return fmt::format("above {:.4g} (not bracketed)", r.bracket.lower);
  return "not determined";
}

std::string format_value_error(const ValueError& v) {
  if (!std::isfinite(v.value)) return "not fitted";
  return std::isfinite(v.error) ? fmt::format("{:.4g} ± {:.2g}", v.value, v.error)
                                : fmt::format("{:.4g}", v.value);
}

}  // namespace

Comparison compare_arms(const std::vector<ArmResults>& arms, std::size_t reference,
                        const ComparisonParameters& parameters) {
  if (reference >= arms.size()) throw std::invalid_argument("compare_arms: reference out of range");
  Comparison comparison;
  comparison.reference = reference;
  comparison.parameters = parameters;
  const ArmResults& ref = arms[reference];
  for (const ArmResults& a : arms) {
    comparison.arms.push_back(a.arm.name);
    if (!same_grid(a.statistics.plan, ref.statistics.plan))
      throw ConfigError(kArmsTable, fmt::format("arm {} ({}) ran another grid than arm {} ({})",
                                                a.arm.name, a.dir, ref.arm.name, ref.dir));
  }
  for (std::size_t k = 0; k < arms.size(); ++k) {
    if (k == reference) continue;
    comparison.against_reference.push_back(compare_arm(ref, arms[k], parameters));
    fold(comparison.overall, comparison.against_reference.back().overall);
  }
  return comparison;
}

std::vector<std::string> disagreements(const Comparison& comparison) {
  std::vector<std::string> lines;
  for (const ArmComparison& c : comparison.against_reference) {
    for (const RateComparison& r : c.rates) {
      if (r.verdict != Verdict::disagree) continue;
      lines.push_back(fmt::format(
          "{} at dR/R = {}: {} {}, {} {}; {} (compare.rate_factor = {})", r.quantity, r.thickness,
          c.reference, format_rate(r.reference), c.arm, format_rate(r.arm),
          std::isfinite(r.ratio)
              ? fmt::format("ratio {:.3g} outside [1/{}, {}]", r.ratio, r.tolerance, r.tolerance)
              : fmt::format("no ratio within [1/{}, {}] possible", r.tolerance, r.tolerance),
          r.tolerance));
    }
    for (const FitComparison& f : c.fits) {
      if (f.verdict != Verdict::disagree) continue;
      std::string where = f.thickness ? fmt::format(" at dR/R = {}", *f.thickness) : "";
      if (f.rate) where += fmt::format(", rate {}", *f.rate);
      lines.push_back(fmt::format(
          "{}{}: {} {}, {} {}; |difference| {:.3g} > tolerance {:.3g} + 2 errors = {:.3g} ({} = "
          "{})",
          f.quantity, where, c.reference, format_value_error(f.reference), c.arm,
          format_value_error(f.arm), std::abs(f.difference), f.tolerance, f.allowed,
          f.tolerance_key, f.tolerance_setting));
    }
    for (const PointComparison& pc : c.points) {
      if (pc.verdict != Verdict::disagree) continue;
      lines.push_back(
          fmt::format("fragment masses at dR/R = {}, rate {}: {} {} fragments, {} {} (pooled over "
                      "the runs); KS "
                      "distance {:.3g}, p = {:.3g} < {} (compare.ks_p_min)",
                      pc.thickness, pc.rate, c.reference, pc.ks.n_a, c.arm, pc.ks.n_b,
                      pc.ks.distance, pc.ks.p_value, pc.tolerance));
    }
  }
  for (std::string& line : lines) line.insert(0, "disagree: ");
  return lines;
}

// --- pictures and single runs
// ---------------------------------------------------------------------

std::vector<PicturePoint> picture_points(const Config& config) {
  const std::string text = config.string("compare.pictures");
  std::vector<PicturePoint> points;
  if (text.find_first_not_of(" \t") == std::string::npos) return points;
  const SweepPlan plan = SweepPlan::from_config(config);
  const auto on_grid = [](const std::vector<double>& grid, double v) {
    for (double g : grid)
      if (std::abs(g - v) <= 1e-9 * std::abs(g)) return std::optional<double>(g);
    return std::optional<double>();
  };
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    std::stringstream fields(item);
    std::vector<std::string> parts;
    std::string part;
    while (std::getline(fields, part, ':')) parts.push_back(part);
    const auto bad = [&](const std::string& why) {
      return ConfigError("compare.pictures", fmt::format("'{}': {}", item, why));
    };
    if (parts.size() < 2 || parts.size() > 3)
      throw bad("expected THICKNESS:RATE or THICKNESS:RATE:REALISATION, e.g. \"0.3:0.03\"");
    std::vector<double> numbers;
    for (const std::string& p : parts) {
      std::size_t used = 0;
      double v = 0;
      try {
        v = std::stod(p, &used);
      } catch (const std::exception&) {
        throw bad("'" + p + "' is not a number");
      }
      if (p.find_first_not_of(" \t", used) != std::string::npos)
        throw bad("'" + p + "' is not a number");
      numbers.push_back(v);
    }
    PicturePoint point;
    const auto t = on_grid(plan.thicknesses, numbers[0]);
    const auto r = on_grid(plan.rates, numbers[1]);
    if (!t) throw bad("the thickness is not one of sweep.thicknesses");
    if (!r) throw bad("the rate is not one of sweep.strain_rates");
    point.thickness = *t;
    point.rate = *r;
    if (numbers.size() == 3) {
      if (numbers[2] < 0 || numbers[2] != std::floor(numbers[2]) ||
          numbers[2] >= static_cast<double>(plan.realizations))
        throw bad(fmt::format("the realisation must be an integer in [0, {})", plan.realizations));
      point.realization = static_cast<std::size_t>(numbers[2]);
    }
    points.push_back(point);
  }
  return points;
}

Config picture_run_config(const Config& arm_configuration, const MethodRegistry& methods,
                          const PicturePoint& point) {
  const Method& method = methods.find(arm_configuration.string("sweep.method"));
  const Config prepared =
      method.prepare_campaign ? method.prepare_campaign(arm_configuration) : arm_configuration;
  const SweepPlan plan = SweepPlan::from_config(prepared);
  SweepPoint p;
  p.thickness = point.thickness;
  p.rate = point.rate;
  p.realization = point.realization;
  p.seed = plan.base_seed + point.realization;
  Config run = plan.run_config(prepared, p);
  run.set("run.snapshots", arm_configuration.integer("run.snapshots"));
  return run;
}

ArmRun run_arm_point(const Arm& arm, const Config& run_config, const MethodRegistry& methods,
                     const std::string& dir, bool reuse) {
  ArmRun run;
  run.arm = arm.name;
  run.dir = dir;
  if (reuse && std::filesystem::exists(dir + "/summary.json")) {
    std::ifstream in(dir + "/summary.json");
    run.summary = run_summary_from_json(nlohmann::json::parse(in));
    run.reused = true;
    return run;
  }
  const Method& method = methods.find(arm.method, arm_key(arm.name, "method"));
  const DirectoryLock lock = begin_run_files(dir);
  RunControl control;
  control.keep_outputs = true;
  control.communicator = Communicator::self;
  const RunResult result = method.run(run_config, control);
  write_run_files(dir, run_config, result);
  run.summary = result.summary;
  run.mean_cell_mass = make_record(SweepPoint{}, result).mean_cell_mass;
  return run;
}

std::vector<ArmRun> run_pictures(const Config& config, const std::vector<Arm>& arms,
                                 const MethodRegistry& methods, const std::string& dir) {
  std::vector<ArmRun> runs;
  for (const PicturePoint& point : picture_points(config))
    for (const Arm& arm : arms) {
      const std::string run_dir = fmt::format("{}/pictures/{}/t{}_rate{}_r{}", dir, arm.name,
                                              point.thickness, point.rate, point.realization);
      // The arm's configuration as its campaign ran it: the calibration, then the arm's set
      // once more (a picture used to show the calibrated values where the set overrode them).
      runs.push_back(run_arm_point(
          arm,
          picture_run_config(arm_run_config(config, arm, methods, Communicator::self, {}), methods,
                             point),
          methods, run_dir, true));
      runs.back().point = point;
    }
  return runs;
}

}  // namespace ringfrag::compare
