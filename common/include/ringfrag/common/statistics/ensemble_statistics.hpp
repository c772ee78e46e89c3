// SPDX-License-Identifier: GPL-3.0-or-later
// Ensemble statistics of fragment data (docs/campaigns.md): means with standard errors over
// realizations
// (`mean_and_error`, `ensemble_statistics`) and logarithmically binned, normalised mass
// histograms (`log_histogram`). Pure computation: no I/O, no global state; every function may
// be called from several threads at once. The fits of these data are in fits.hpp, the
// characteristic strain rates in characteristic_rates.hpp.
//
// Error handling: arguments a caller can get wrong (sizes that do not match, masses that are
// not positive and finite) throw std::invalid_argument with a one-line message naming the
// argument.
#pragma once

#include <cstddef>
#include <vector>

#include "ringfrag/common/fragments.hpp"

namespace ringfrag {

// --- Means ------------------------------------------------------------------------------------

/// Sample mean of n values with its standard error.
struct MeanError {
  double mean = 0.0;            ///< (1/n) Σ v_i; NaN when n = 0
  double standard_error = 0.0;  ///< sample standard deviation (n − 1 in the denominator) / √n
  std::size_t n = 0;            ///< number of values
};

/// Mean and standard error of `values`.
///
/// n = 0: mean and standard_error are NaN. n = 1: mean = the value and standard_error = 0 —
/// one realization carries no estimate of its scatter; 0 (not NaN) keeps such a point usable in
/// tables and unweighted fits, and `n == 1` tells a caller who needs to know. NaN values are
/// not filtered: they propagate into the mean.
MeanError mean_and_error(const std::vector<double>& values);

// --- Histograms -------------------------------------------------------------------------------

/// A histogram with logarithmic bins, normalised as a probability density.
///
/// Bin i is the half-open interval [edges[i], edges[i+1]). The edges lie on a fixed grid,
/// edges[i] = 10^((k0 + i) / bins_per_decade) for an integer k0 (so on the decades when
/// bins_per_decade is an integer), and histograms of different ensemble points with the same
/// `bins_per_decade` share their edges. The bins run from the one
/// holding the smallest mass to the one holding the largest; bins in between that hold nothing
/// are kept, with count and density 0 (a log-scale plot should skip them).
struct LogHistogram {
  std::vector<double> edges;        ///< n_bins + 1 bin edges, ascending [unit mass]
  std::vector<double> centers;      ///< geometric bin centres √(edges[i]·edges[i+1]) [unit mass]
  std::vector<double> widths;       ///< edges[i+1] − edges[i] [unit mass]
  std::vector<double> density;      ///< p(m) = counts[i] / (n · widths[i]) [1 / unit mass],
                                    ///< so Σ density·widths = 1
  std::vector<std::size_t> counts;  ///< masses in each bin; Σ counts = n
  std::size_t n = 0;                ///< number of masses histogrammed
  double bins_per_decade = 0.0;
};

/// The number of `masses` [unit mass] in each bin [edges[i], edges[i+1]) of `edges`
/// (ascending): the one binning rule of log_histogram, for masses binned on the edges of a
/// histogram made before. Throws std::invalid_argument when a mass lies outside the edges.
std::vector<std::size_t> counts_in_bins(const std::vector<double>& edges,
                                        const std::vector<double>& masses);

/// Histogram of `masses` [solver mass unit] in units of `unit_mass` (normally the mean cell
/// mass): every mass is divided by `unit_mass` before binning. Empty `masses` give an empty
/// histogram (no edges, n = 0). Throws std::invalid_argument when `unit_mass` or
/// `bins_per_decade` is not positive and finite or a mass is not positive and finite.
LogHistogram log_histogram(const std::vector<double>& masses, double unit_mass,
                           double bins_per_decade = 5.0);

// --- Ensemble statistics of one grid point ----------------------------------------------------

/// The fragment masses of one realization [solver mass unit], split as in docs/campaigns.md.
struct RealizationMasses {
  std::vector<double> spanning;      ///< masses of the spanning fragments
  std::vector<double> non_spanning;  ///< masses of all other fragments (bulk, inner, outer)
};

struct EnsembleOptions {
  /// Mass unit of the mean fragment masses and of the histograms [solver mass unit], normally
  /// the mean cell mass of each realization: empty = 1 for every realization, one value = the
  /// same unit for all, or one value per realization.
  std::vector<double> unit_mass;
  double bins_per_decade = 5.0;  ///< of the two histograms
};

/// Means and standard errors over the realizations of one (thickness, rate) point
/// (docs/campaigns.md). Every `MeanError` is `mean_and_error` of one per-realization number, so `n`
/// is the number of realizations that have that number.
struct EnsembleStatistics {
  std::size_t realizations = 0;

  // Numbers of fragments per realization (N_t, N_s, N_b, N_in, N_out, N_powder, N_t − N_s).
  MeanError total, spanning, bulk, inner_surface, outer_surface, powder, non_spanning;

  // Mass fractions per realization: the FragmentSummary fractions; fraction_non_spanning is
  // fraction_bulk + fraction_inner_surface + fraction_outer_surface (= 1 − fraction_spanning
  // whenever the realization has mass).
  MeanError fraction_spanning, fraction_non_spanning, fraction_bulk, fraction_inner_surface,
      fraction_outer_surface, fraction_powder;

  // Number fractions per realization: N_type / N_t, for each realization with a fragment (n
  // counts them). The four types partition the fragments, so the spanning, bulk, inner- and
  // outer-surface fractions of one realization sum to 1; powder grains keep their type, so
  // number_fraction_powder overlaps the other four.
  MeanError number_fraction_spanning, number_fraction_bulk, number_fraction_inner_surface,
      number_fraction_outer_surface, number_fraction_powder;

  MeanError shattering_degree;  ///< s
  MeanError S;                  ///< S = 1 − s

  /// Fraction of realizations that end in ≥ 2 fragments (mean of the indicator N_t ≥ 2; its
  /// standard error is that of the indicator, √(p(1−p)/(n−1))).
  MeanError fraction_broken;

  // Mean fragment mass per type [unit mass]: for each realization that has at least one
  // fragment of the type, (mass of the type) / (number of the type) / unit; then the mean over
  // those realizations (so n counts only them, and is 0 — mean NaN — when none has one).
  // `mean_mass` is over all fragments (mass_total / N_t), the ⟨m⟩ of docs/campaigns.md.
  MeanError mean_mass, mean_mass_spanning, mean_mass_non_spanning, mean_mass_bulk,
      mean_mass_inner_surface, mean_mass_outer_surface, mean_mass_powder;

  // Only when fragment masses were given: every realization's masses divided by its unit and
  // pooled, in realization order, and their histograms.
  std::vector<double> masses_spanning, masses_non_spanning;  ///< [unit mass]
  LogHistogram histogram_spanning, histogram_non_spanning;
  /// Per bin of histogram_spanning / histogram_non_spanning: the fragments of one realization
  /// in that bin per unit mass, count_r[i] / widths[i] [1 / unit mass], as mean and standard
  /// error over every realization (those without a fragment of the population count 0), so
  /// that the mean is counts[i] / (realizations · widths[i]) and the error is the spread of the
  /// realizations. One entry per bin.
  std::vector<MeanError> density_per_realization_spanning, density_per_realization_non_spanning;
};

/// Statistics of the realizations `runs` of one grid point.
///
/// `masses` (optional): the fragment masses of each realization, in the same order as `runs`;
/// realization r must have `runs[r].spanning` spanning and `runs[r].total − runs[r].spanning`
/// non-spanning masses (checked, to catch misaligned inputs). Throws std::invalid_argument on
/// a size mismatch, a summary with more spanning fragments than fragments, a unit that is not
/// positive and finite, or a bad mass (see log_histogram).
/// An empty `runs` gives realizations = 0 and NaN means.
EnsembleStatistics ensemble_statistics(const std::vector<FragmentSummary>& runs,
                                       const std::vector<RealizationMasses>* masses = nullptr,
                                       const EnsembleOptions& options = {});

}  // namespace ringfrag
