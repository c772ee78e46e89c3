// SPDX-License-Identifier: GPL-3.0-or-later
// Ensemble statistics of fragment data: means with standard errors, logarithmic histograms,
// the statistics of one grid point. The rules each function applies are documented in
// ensemble_statistics.hpp; the comments below say why the computation is arranged the way it is.
#include "ringfrag/common/statistics/ensemble_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "argument_checks.hpp"

namespace ringfrag {

using namespace statistics_detail;

// --- Means ------------------------------------------------------------------------------------

MeanError mean_and_error(const std::vector<double>& values) {
  MeanError r;
  r.n = values.size();
  if (r.n == 0) {
    r.mean = r.standard_error = kNaN;
    return r;
  }
  double sum = 0.0;
  for (const double v : values) sum += v;
  r.mean = sum / to_double(r.n);
  if (r.n == 1) {
    r.standard_error = 0.0;
    return r;
  }
  double squares = 0.0;  // two-pass: no cancellation for values with a large common offset
  for (const double v : values) squares += (v - r.mean) * (v - r.mean);
  r.standard_error = std::sqrt(squares / to_double(r.n - 1) / to_double(r.n));
  return r;
}

// --- Histograms -------------------------------------------------------------------------------

std::vector<std::size_t> counts_in_bins(const std::vector<double>& edges,
                                        const std::vector<double>& masses) {
  std::vector<std::size_t> counts(edges.empty() ? 0 : edges.size() - 1, 0);
  for (const double v : masses) {
    if (edges.empty() || !(v >= edges.front() && v < edges.back()))
      fail("counts_in_bins: mass " + std::to_string(v) + " outside the bin edges");
    const auto it = std::upper_bound(edges.begin(), edges.end(), v);
    ++counts[static_cast<std::size_t>(it - edges.begin()) - 1];
  }
  return counts;
}

LogHistogram log_histogram(const std::vector<double>& masses, double unit_mass,
                           double bins_per_decade) {
  constexpr const char* fn = "log_histogram";
  require_positive_finite(fn, "unit_mass", unit_mass);
  require_positive_finite(fn, "bins_per_decade", bins_per_decade);
  require_positive_finite(fn, "masses", masses);
  LogHistogram h;
  h.bins_per_decade = bins_per_decade;
  h.n = masses.size();
  if (masses.empty()) return h;

  std::vector<double> x(masses.size());
  std::transform(masses.begin(), masses.end(), x.begin(),
                 [unit_mass](double m) { return m / unit_mass; });
  const auto [min_it, max_it] = std::minmax_element(x.begin(), x.end());
  const double x_min = *min_it, x_max = *max_it;
  auto edge = [bins_per_decade](double k) { return std::pow(10.0, k / bins_per_decade); };
  // Integer edge indices, first from the logarithms, then corrected against the edges as they
  // will be computed, so that every mass falls inside [edge(k_low), edge(k_high)).
  double k_low = std::floor(std::log10(x_min) * bins_per_decade);
  double k_high = std::floor(std::log10(x_max) * bins_per_decade) + 1.0;
  while (edge(k_low) > x_min) k_low -= 1.0;
  while (edge(k_low + 1.0) <= x_min) k_low += 1.0;
  while (edge(k_high) <= x_max) k_high += 1.0;
  while (k_high - 1.0 > k_low && edge(k_high - 1.0) > x_max) k_high -= 1.0;
  const double n_bins_real = k_high - k_low;
  if (n_bins_real > 1e6) fail("log_histogram: more than 10^6 bins (bins_per_decade too large?)");
  const auto n_bins = static_cast<std::size_t>(n_bins_real);

  h.edges.resize(n_bins + 1);
  for (std::size_t i = 0; i <= n_bins; ++i) h.edges[i] = edge(k_low + to_double(i));
  h.counts = counts_in_bins(h.edges, x);
  h.centers.resize(n_bins);
  h.widths.resize(n_bins);
  h.density.resize(n_bins);
  for (std::size_t i = 0; i < n_bins; ++i) {
    h.centers[i] = std::sqrt(h.edges[i] * h.edges[i + 1]);
    h.widths[i] = h.edges[i + 1] - h.edges[i];
    h.density[i] = to_double(h.counts[i]) / (to_double(h.n) * h.widths[i]);
  }
  return h;
}

// --- Ensemble statistics ----------------------------------------------------------------------

namespace {

/// One per-realization number of the ensemble: the field of EnsembleStatistics that gets its
/// mean and standard error, and the number of one run (none: the run does not count for it,
/// e.g. the mean mass of a type the run has no fragment of).
struct EnsembleColumn {
  MeanError EnsembleStatistics::*field;
  std::optional<double> (*of_run)(const FragmentSummary& f, double unit_mass);
};

std::optional<double> mean_mass_of(double mass, std::size_t count, double unit) {
  if (count == 0) return std::nullopt;
  return mass / to_double(count) / unit;
}
std::optional<double> number_fraction(std::size_t count, const FragmentSummary& f) {
  if (f.total == 0) return std::nullopt;
  return to_double(count) / to_double(f.total);
}

/// Every per-realization number, listed once.
const std::vector<EnsembleColumn>& ensemble_columns() {
  using E = EnsembleStatistics;
  using F = FragmentSummary;
  static const std::vector<EnsembleColumn> columns = {
      {&E::total, [](const F& f, double) -> std::optional<double> { return to_double(f.total); }},
      {&E::spanning,
       [](const F& f, double) -> std::optional<double> { return to_double(f.spanning); }},
      {&E::bulk, [](const F& f, double) -> std::optional<double> { return to_double(f.bulk); }},
      {&E::inner_surface,
       [](const F& f, double) -> std::optional<double> { return to_double(f.inner_surface); }},
      {&E::outer_surface,
       [](const F& f, double) -> std::optional<double> { return to_double(f.outer_surface); }},
      {&E::powder, [](const F& f, double) -> std::optional<double> { return to_double(f.powder); }},
      {&E::non_spanning,
       [](const F& f, double) -> std::optional<double> { return to_double(f.total - f.spanning); }},
      {&E::fraction_spanning,
       [](const F& f, double) -> std::optional<double> { return f.fraction_spanning; }},
      {&E::fraction_non_spanning,
       [](const F& f, double) -> std::optional<double> {
         return f.fraction_bulk + f.fraction_inner_surface + f.fraction_outer_surface;
       }},
      {&E::fraction_bulk,
       [](const F& f, double) -> std::optional<double> { return f.fraction_bulk; }},
      {&E::fraction_inner_surface,
       [](const F& f, double) -> std::optional<double> { return f.fraction_inner_surface; }},
      {&E::fraction_outer_surface,
       [](const F& f, double) -> std::optional<double> { return f.fraction_outer_surface; }},
      {&E::fraction_powder,
       [](const F& f, double) -> std::optional<double> { return f.fraction_powder; }},
      {&E::number_fraction_spanning,
       [](const F& f, double) { return number_fraction(f.spanning, f); }},
      {&E::number_fraction_bulk, [](const F& f, double) { return number_fraction(f.bulk, f); }},
      {&E::number_fraction_inner_surface,
       [](const F& f, double) { return number_fraction(f.inner_surface, f); }},
      {&E::number_fraction_outer_surface,
       [](const F& f, double) { return number_fraction(f.outer_surface, f); }},
      {&E::number_fraction_powder, [](const F& f, double) { return number_fraction(f.powder, f); }},
      {&E::shattering_degree,
       [](const F& f, double) -> std::optional<double> { return f.shattering_degree; }},
      {&E::S, [](const F& f, double) -> std::optional<double> { return f.S; }},
      {&E::fraction_broken,
       [](const F& f, double) -> std::optional<double> { return f.total >= 2 ? 1.0 : 0.0; }},
      {&E::mean_mass, [](const F& f, double u) { return mean_mass_of(f.mass_total, f.total, u); }},
      {&E::mean_mass_spanning,
       [](const F& f, double u) { return mean_mass_of(f.mass_spanning, f.spanning, u); }},
      {&E::mean_mass_non_spanning,
       [](const F& f, double u) {
         return mean_mass_of(f.mass_bulk + f.mass_inner_surface + f.mass_outer_surface,
                             f.total - f.spanning, u);
       }},
      {&E::mean_mass_bulk,
       [](const F& f, double u) { return mean_mass_of(f.mass_bulk, f.bulk, u); }},
      {&E::mean_mass_inner_surface,
       [](const F& f, double u) { return mean_mass_of(f.mass_inner_surface, f.inner_surface, u); }},
      {&E::mean_mass_outer_surface,
       [](const F& f, double u) { return mean_mass_of(f.mass_outer_surface, f.outer_surface, u); }},
      {&E::mean_mass_powder,
       [](const F& f, double u) { return mean_mass_of(f.mass_powder, f.powder, u); }},
  };
  return columns;
}

/// The spread over the realizations of each bin of `h`: every realization binned on the pooled
/// histogram's edges (its masses, `population` of its RealizationMasses, are a contiguous run of
/// the pooled list).
template <class Population>
std::vector<MeanError> density_per_realization(const LogHistogram& h,
                                               const std::vector<double>& pooled,
                                               const std::vector<RealizationMasses>& masses,
                                               Population population) {
  const std::size_t n_bins = h.widths.size();
  std::vector<std::vector<double>> density(n_bins);
  std::size_t offset = 0;
  for (const RealizationMasses& m : masses) {
    const std::size_t size = population(m).size();
    const std::vector<double> own(pooled.begin() + static_cast<std::ptrdiff_t>(offset),
                                  pooled.begin() + static_cast<std::ptrdiff_t>(offset + size));
    offset += size;
    const std::vector<std::size_t> counts = counts_in_bins(h.edges, own);
    for (std::size_t i = 0; i < n_bins; ++i)
      density[i].push_back(to_double(counts[i]) / h.widths[i]);
  }
  std::vector<MeanError> result;
  result.reserve(density.size());
  for (const std::vector<double>& column : density) result.push_back(mean_and_error(column));
  return result;
}

}  // namespace

EnsembleStatistics ensemble_statistics(const std::vector<FragmentSummary>& runs,
                                       const std::vector<RealizationMasses>* masses,
                                       const EnsembleOptions& options) {
  constexpr const char* fn = "ensemble_statistics";
  const std::size_t n = runs.size();
  const std::vector<double>& units = options.unit_mass;
  if (units.size() > 1) require_same_size(fn, "runs", n, "options.unit_mass", units.size());
  require_positive_finite(fn, "options.unit_mass", units);
  auto unit_of = [&](std::size_t r) {
    return units.empty() ? 1.0 : units.size() == 1 ? units[0] : units[r];
  };
  if (masses) require_same_size(fn, "runs", n, "masses", masses->size());

  EnsembleStatistics e;
  e.realizations = n;
  // One column of per-realization numbers per statistic.
  const std::vector<EnsembleColumn>& columns = ensemble_columns();
  std::vector<std::vector<double>> values(columns.size());
  for (std::size_t r = 0; r < n; ++r) {
    const FragmentSummary& f = runs[r];
    const double unit = unit_of(r);
    if (f.spanning > f.total)
      fail("ensemble_statistics: runs[" + std::to_string(r) + "] has more spanning fragments (" +
           std::to_string(f.spanning) + ") than fragments (" + std::to_string(f.total) + ")");
    for (std::size_t k = 0; k < columns.size(); ++k)
      if (const std::optional<double> v = columns[k].of_run(f, unit)) values[k].push_back(*v);
    if (masses) {
      const RealizationMasses& rm = (*masses)[r];
      const std::string name = "masses[" + std::to_string(r) + "]";
      require_same_size(fn, (name + ".spanning").c_str(), rm.spanning.size(),
                        "its summary's spanning count", f.spanning);
      require_same_size(fn, (name + ".non_spanning").c_str(), rm.non_spanning.size(),
                        "its summary's total − spanning count", f.total - f.spanning);
      require_positive_finite(fn, (name + ".spanning").c_str(), rm.spanning);
      require_positive_finite(fn, (name + ".non_spanning").c_str(), rm.non_spanning);
      for (const double m : rm.spanning) e.masses_spanning.push_back(m / unit);
      for (const double m : rm.non_spanning) e.masses_non_spanning.push_back(m / unit);
    }
  }
  for (std::size_t k = 0; k < columns.size(); ++k)
    e.*(columns[k].field) = mean_and_error(values[k]);
  if (masses) {
    e.histogram_spanning = log_histogram(e.masses_spanning, 1.0, options.bins_per_decade);
    e.histogram_non_spanning = log_histogram(e.masses_non_spanning, 1.0, options.bins_per_decade);
    e.density_per_realization_spanning = density_per_realization(
        e.histogram_spanning, e.masses_spanning, *masses,
        [](const RealizationMasses& m) -> const std::vector<double>& { return m.spanning; });
    e.density_per_realization_non_spanning = density_per_realization(
        e.histogram_non_spanning, e.masses_non_spanning, *masses,
        [](const RealizationMasses& m) -> const std::vector<double>& { return m.non_spanning; });
  }
  return e;
}

}  // namespace ringfrag
