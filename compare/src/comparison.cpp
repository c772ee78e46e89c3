// SPDX-License-Identifier: GPL-3.0-or-later
// The comparison harness: the arms' campaigns analysed and compared quantity by quantity (the
// arms: arms.cpp; the verdict rules: verdicts.cpp; the single runs: pictures.cpp; the files:
// comparison_output.cpp). Rules: comparison.hpp and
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

#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/parameter_binding.hpp"
#include "ringfrag/common/provenance.hpp"
#include "ringfrag/common/run_files.hpp"
#include "ringfrag/compare/calibration.hpp"
#include "ringfrag/compare/campaign_store.hpp"

namespace ringfrag::compare {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The mean number of spanning pieces per run from which a point's Weibull μ is compared.
constexpr double kMinSegmentsForWeibull = 2.0;

}  // namespace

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

}  // namespace ringfrag::compare
