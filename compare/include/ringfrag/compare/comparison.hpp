// SPDX-License-Identifier: GPL-3.0-or-later
// The comparison harness (docs/compare.md): two or more *arms*, each a registered method
// plus parameter overrides, run the same campaign grid with the same seeds (one resumable sweep
// per arm, sweep.hpp), are analysed each on its own (analysis.hpp), and compared quantity by
// quantity against a reference arm, each with a tolerance and a verdict.
//
//   comparison_arms     the compare.arms table (or the default arms) → Arm, checked
//   arm_config          the base configuration with an arm's method and overrides
//   arm_run_config      … and a calibrated arm's material, overrides applied last
//   analyze_arm         an arm's campaign directory → ArmResults (collect, fit, write)
//   compare_arms        ArmResults → Comparison (pure computation)
//   write_comparison    → DIR/comparison.json, DIR/comparison.md, DIR/plots/*.png
//   run_arm_point       one run of an arm with its full outputs (pictures, `compare --point`)
//
// Like the rest of compare/, this knows methods only through common/method.hpp.
#pragma once

#include <cstddef>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/directory_lock.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/common/statistics/characteristic_rates.hpp"
#include "ringfrag/common/statistics/two_sample_tests.hpp"
#include "ringfrag/compare/analysis.hpp"
#include "ringfrag/compare/arms.hpp"
#include "ringfrag/compare/comparison_parameters.hpp"
#include "ringfrag/compare/verdicts.hpp"

namespace ringfrag::compare {

// --- the campaigns

/// Creates DIR and takes it (claim_output_dir: ConfigError("--out", …) if impossible or while
/// another process writes it) and writes DIR/compare.toml, the resolved configuration of the
/// comparison (the base of every arm and the arms as given): the command
/// `ringfrag compare DIR/compare.toml --out DIR` resumes it. Hold the returned lock until the
/// comparison's products are written.
[[nodiscard]] DirectoryLock begin_comparison(const std::string& dir, const Config& config);
// --------------------------------------------------------------------------------

/// An arm with its analysed campaign.
struct ArmResults {
  Arm arm;
  std::string dir;  ///< its campaign directory
  CampaignStatistics statistics;
  CampaignFits fits;
};

/// collect, fit and write (summary.json, tables, plots) of the campaign of `arm` in `dir`.
ArmResults analyze_arm(const Arm& arm, const std::string& dir, const ParameterRegistry& parameters);

// --- the comparison
// -------------------------------------------------------------------------------

/// A characteristic rate of one thickness in the reference arm and the other arm.
struct RateComparison {
  std::string quantity;  ///< "rate_c", "rate_sc", "rate_f", "rate_s"
  double thickness = 0;
  RateEstimate reference, arm;
  double ratio = 0;  ///< arm / reference (NaN unless both bracketed)
  /// Its standard error from the two rates' bootstrap errors, ratio · √((σ_a/a)² + (σ_r/r)²)
  /// (NaN when either is unknown).
  double ratio_error = std::numeric_limits<double>::quiet_NaN();
  double tolerance = 0;
  Verdict verdict = Verdict::not_available;
};

/// A fitted number of both arms.
struct FitComparison {
  std::string quantity;  ///< "tau_planar", "alpha", "weibull_mu", "nu_collapse", "nu_direct"
  std::optional<double> thickness, rate;  ///< where it was fitted (ν: over every thickness)
  ValueError reference, arm;
  double difference = 0;  ///< arm − reference
  double tolerance = 0;  ///< the absolute tolerance used (μ: compare.mu_tolerance × mean μ, NaN if
                         ///< one is not fitted)
  double allowed = 0;            ///< tolerance + 2 combined errors
  std::string tolerance_key;     ///< the parameter of the tolerance, e.g. compare.tau_tolerance
  double tolerance_setting = 0;  ///< its value (μ: the relative one)
  Verdict verdict = Verdict::not_available;
};

/// One grid point: the fragment masses (every fragment, in mean cell masses, pooled over the
/// finished realisations) and the fragment counts of both arms.
struct PointComparison {
  double thickness = 0, rate = 0;
  std::size_t realizations_reference = 0, realizations_arm = 0;
  KolmogorovSmirnovTest ks;
  double mean_fragments_reference = 0, mean_fragments_arm = 0;
  double count_ratio = 0;  ///< mean N_t of the arm / of the reference
  double tolerance = 0;    ///< compare.ks_p_min
  Verdict verdict = Verdict::not_available;
};

/// One arm against the reference arm. `fits` holds, per thickness, tau_planar and alpha, then
/// weibull_mu at every rate where an arm's rings are in segments (≥ 2 spanning pieces per run
/// on average; the other arm's μ is "not fitted" there if its rings are not); then nu_collapse
/// and nu_direct.
struct ArmComparison {
  std::string reference, arm;
  std::vector<RateComparison> rates;  ///< thickness-major, then rate_c, rate_sc, rate_f, rate_s
  std::vector<FitComparison> fits;
  std::vector<PointComparison> points;  ///< thickness-major, as the grid
  Verdict overall = Verdict::not_available;
};

struct Comparison {
  std::vector<std::string> arms;  ///< in order
  std::size_t reference = 0;
  ComparisonParameters parameters;
  std::vector<ArmComparison> against_reference;  ///< every arm but the reference, in order
  /// disagree when any verdict is; agree when none is and at least one agrees; else not
  /// available.
  Verdict overall = Verdict::not_available;
};

/// One arm against another taken as the reference: every verdict above. Pure computation; the
/// two must share the grid (not checked here: compare_arms checks it).
ArmComparison compare_arm(const ArmResults& reference, const ArmResults& arm,
                          const ComparisonParameters& parameters);

/// Every arm against arms[reference]. The arms must share the grid (ConfigError("compare.arms",
/// …) otherwise: a campaign directory of another grid). Pure computation.
Comparison compare_arms(const std::vector<ArmResults>& arms, std::size_t reference,
                        const ComparisonParameters& parameters);

/// One line per "disagree" verdict, naming the quantity, where, both values and the tolerance.
std::vector<std::string> disagreements(const Comparison& comparison);

}  // namespace ringfrag::compare
