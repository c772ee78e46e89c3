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

#include "ringfrag/common/characteristic_rates.hpp"
#include "ringfrag/common/config.hpp"
#include "ringfrag/common/directory_lock.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/common/two_sample_tests.hpp"
#include "ringfrag/compare/analysis.hpp"

namespace ringfrag::compare {

/// The open table of the arms: compare.arms.<arm>.method, .calibration, .set.<key>.
inline constexpr const char* kArmsTable = "compare.arms";
/// The open table of the one-factor changes of an arm (attribution.hpp): compare.factors.<factor>
/// .arm, .against, .set.<key>.
inline constexpr const char* kFactorsTable = "compare.factors";

/// The comparison's parameters, each declared once with default, doc and range.
struct ComparisonParameters {
  double rate_factor = 1.5;  ///< characteristic rates agree when their ratio is in [1/f, f]
  double tau_tolerance = 0.1;
  double alpha_tolerance = 0.1;
  double mu_tolerance = 0.2;  ///< relative to the mean of the two μ
  double nu_tolerance = 0.2;
  double ks_p_min = 0.01;
  std::string reference;  ///< the arm the others are compared with; empty: the first
  std::string pictures;   ///< grid points run with full outputs, "T:RATE[:REALISATION], …"

  template <class Binder>
  void bind(Binder& b) {
    const Range at_least_one{1.0, {}, false, false};
    const Range non_negative{0.0, {}, false, false};
    b.real("compare.rate_factor", rate_factor, "1",
           "characteristic rates of two arms agree when their ratio lies in [1/f, f]",
           at_least_one);
    b.real("compare.tau_tolerance", tau_tolerance, "1",
           "tau of the planar regime agrees when |difference| <= this + 2 combined errors",
           non_negative);
    b.real("compare.alpha_tolerance", alpha_tolerance, "1",
           "alpha agrees when |difference| <= this + 2 combined errors", non_negative);
    b.real("compare.mu_tolerance", mu_tolerance, "1",
           "Weibull mu agrees when |difference| <= this x their mean + 2 combined errors",
           non_negative);
    b.real("compare.nu_tolerance", nu_tolerance, "1",
           "nu (collapse and direct) agrees when |difference| <= this + 2 combined errors",
           non_negative);
    b.real("compare.ks_p_min", ks_p_min, "1",
           "fragment masses of a grid point agree when the KS p-value is at least this (0: "
           "never disagree)",
           Range{0.0, 1.0, false, false});
    b.string("compare.reference", reference,
             "the arm every other arm is compared with (empty: the first arm)");
    b.string(
        "compare.pictures", pictures,
        "grid points run once per arm with full outputs, \"THICKNESS:RATE[:REALISATION], ...\" "
        "(empty: none)");
  }
  static ComparisonParameters from_config(const Config& config);
};

/// compare.* (ComparisonParameters) and the open tables compare.arms and compare.factors.
void declare_comparison_parameters(ParameterRegistry& registry);

// --- arms ---------------------------------------------------------------------------------------

/// One parameter override of an arm, applied last.
struct ArmOverride {
  std::string key;     ///< a registered parameter, e.g. "cohesive.sigma_c"
  std::string text;    ///< its value as TOML text
  std::string source;  ///< the key the user wrote, named by errors: compare.arms.fem.set.…
};

struct Arm {
  std::string name;    ///< user-chosen; the campaign directory DIR/<name>
  std::string method;  ///< a registered method
  std::vector<ArmOverride> overrides;
};

/// The default comparison when no arm is given: `dem` (method dem) against `fem` (method fem,
/// calibrated to the DEM: fem.calibration = "dem"). The one place that knows it. Throws
/// ConfigError("compare.arms", …) saying which arms to give when this build cannot run it
/// (no fem method, or no fem.calibration parameter).
std::vector<Arm> default_arms(const MethodRegistry& methods, const ParameterRegistry& parameters);

/// The arms of `config`'s compare.arms table in the order first given, each checked: a name of
/// letters, digits, '_' and '-'; a registered method; `calibration` translated to the override
/// fem.calibration (ConfigError naming compare.arms.<arm>.calibration when that is no
/// parameter); every `set` key a registered parameter with a valid value (ConfigError naming
/// compare.arms.<arm>.set.<key>), and not one of the grid's (sweep.thicknesses, strain_rates,
/// realizations, seed, method) or the comparison's own. When no arm of the table gives a
/// method, the arms are the default ones, each with what the table gives for it (its `set`
/// overrides added, its calibration replaced; another arm name is an error naming
/// compare.arms.<arm>.method) — so `--set compare.arms.fem.set.cohesive.sigma_c=…` changes the
/// default comparison. Also checks that compare.reference names an arm and that there are at
/// least two.
std::vector<Arm> comparison_arms(const Config& config, const MethodRegistry& methods);

/// `base` with sweep.method = the arm's method and its overrides applied in order (ConfigError
/// naming the override's source key for a bad one), without the compare.arms and
/// compare.factors tables: the
/// configuration `ringfrag sweep` would run for this arm (its campaign's sweep.toml).
Config arm_config(const Config& base, const Arm& arm);
/// What an arm runs with: arm_config, with the material of a calibrated arm (fem.calibration =
/// dem: compare/calibration.hpp, from the cache or measured now) and then the arm's overrides
/// again, so that they apply last.
Config arm_run_config(const Config& base, const Arm& arm, const MethodRegistry& methods,
                      Communicator communicator,
                      const std::function<void(const std::string&)>& log = {});

/// The index of the reference arm (compare.reference, or 0).
std::size_t reference_arm(const std::vector<Arm>& arms, const ComparisonParameters& parameters);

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

// --- verdicts
// -------------------------------------------------------------------------------------

enum class Verdict {
  agree,
  disagree,
  not_bracketed,  ///< a characteristic rate outside the grid that could still agree
  not_available,  ///< a fit or a grid point without data in either arm
};
/// "agree", "disagree", "not bracketed", "not available".
const char* verdict_name(Verdict verdict);

/// A characteristic rate of one arm: its value when bracketed, where it lies, and its bootstrap
/// standard error over the realisations (NaN: unknown; ThicknessFits::characteristic_uncertainty).
struct RateEstimate {
  std::optional<double> value;
  RateBracket bracket;
  double error = std::numeric_limits<double>::quiet_NaN();
};

/// The verdict on two characteristic rates with factor f ≥ 1. Both bracketed: agree when
/// max(b/a, a/b) ≤ f. Otherwise each is known only to lie in its interval (its bracket, or the
/// side of the grid): disagree when every ratio the two intervals allow lies outside [1/f, f],
/// else not bracketed. `ratio` gets b/a (NaN unless both are bracketed).
Verdict compare_rates(const RateEstimate& a, const RateEstimate& b, double factor, double& ratio);

/// A fitted number with its standard error (NaN value: not fitted; NaN error: unknown, taken
/// as 0).
struct ValueError {
  double value = 0.0, error = 0.0;
};

/// The verdict on two fitted numbers: not available when either value is NaN; else agree when
/// |b − a| ≤ tolerance + 2 √(σ_a² + σ_b²) (`allowed` gets the right-hand side).
Verdict compare_values(const ValueError& a, const ValueError& b, double tolerance, double& allowed);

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

// --- pictures and single runs
// ---------------------------------------------------------------------

/// A grid point of compare.pictures.
struct PicturePoint {
  double thickness = 0, rate = 0;
  std::size_t realization = 0;
};

/// compare.pictures parsed and checked against the grid of `config` (ConfigError naming
/// compare.pictures for bad syntax or a point not on the grid).
std::vector<PicturePoint> picture_points(const Config& config);

/// What one run of an arm left in its directory.
struct ArmRun {
  std::string arm;
  std::optional<PicturePoint> point;  ///< the grid point (pictures); none for `compare --point`
  std::string dir;  ///< its run files (config.toml, run.h5, fragments.png, summary.json, …)
  RunSummary summary;
  double mean_cell_mass = 0;  ///< total mass / cells (0 when reused)
  bool reused = false;  ///< found finished in `dir` (not run again; summary without fragments)
};

/// One run of `arm` from `run_config` (the arm's configuration of that run) with its full
/// outputs (method.run with keep_outputs, then the run files) into `dir`, on this process
/// alone. With `reuse`, a run whose summary.json is already in `dir` is read back, not redone.
ArmRun run_arm_point(const Arm& arm, const Config& run_config, const MethodRegistry& methods,
                     const std::string& dir, bool reuse);

/// The run of `point` of the campaign of `arm_configuration` exactly as the sweep runs it (the
/// method's campaign preparation, then SweepPlan::run_config), with the base configuration's
/// run.snapshots so that run.h5 has its snapshots.
Config picture_run_config(const Config& arm_configuration, const MethodRegistry& methods,
                          const PicturePoint& point);

/// The pictures of compare.pictures: every point for every arm, DIR/pictures/<arm>/<point>/
/// (finished ones are reused). In the order point-major, arms in order.
std::vector<ArmRun> run_pictures(const Config& config, const std::vector<Arm>& arms,
                                 const MethodRegistry& methods, const std::string& dir);

// --- files
// ----------------------------------------------------------------------------------------

/// DIR/comparison.json, DIR/comparison.md and the overlay plots DIR/plots/*.png; returns the
/// JSON. `pictures` as run_pictures returns them (may be empty).
nlohmann::json write_comparison(const std::string& dir, const Comparison& comparison,
                                const std::vector<ArmResults>& arms,
                                const std::vector<ArmRun>& pictures);

/// DIR/point.json and DIR/point.md: the fragment table of the single runs of `runs` side by side
/// with their pictures; `config` is the base configuration (its ring.thickness,
/// load.strain_rate and lattice.seed name the point). Returns the JSON.
nlohmann::json write_point_comparison(const std::string& dir, const Config& config,
                                      const std::vector<ArmRun>& runs);

}  // namespace ringfrag::compare
