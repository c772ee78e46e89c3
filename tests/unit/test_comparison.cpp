// SPDX-License-Identifier: GPL-3.0-or-later
// The comparison harness (compare/comparison.hpp, docs/compare.md): the arms and their errors,
// the verdict rules, the comparison of synthetic campaigns with known characteristic rates and
// fragment masses (agree, disagree, not bracketed), and `ringfrag compare` end to end on a tiny
// ring: the DEM against itself (exit 0) and against the DEM with a ten times larger strain
// threshold (--check exits 3 naming rate_c), resumed without redoing a run, and --point. The
// attribution (compare/attribution.hpp): the factors and their errors, the effects and flips of
// synthetic factor arms, and `ringfrag compare` with factors end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ringfrag/app/program_parameters.hpp"
#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/compare/attribution.hpp"
#include "ringfrag/compare/comparison.hpp"
#include "ringfrag/compare/comparison_output.hpp"
#include "ringfrag/compare/sweep.hpp"
#include "ringfrag/dem/dem_method.hpp"
#include "support/ringfrag_cli.hpp"

using namespace ringfrag;
using namespace ringfrag::compare;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// A stand-in for the FEM of a build with the calibration: only its name and the parameter
/// fem.calibration (which the calibration work adds to the real FEM); it never runs here.
Method toy_fem() {
  Method m;
  m.name = "fem";
  m.description = "toy FEM with a calibration key";
  m.declare_parameters = [](ParameterRegistry& r) {
    r.declare_string("fem.calibration", "", "toy: the material the FEM is calibrated to",
                     {"", "dem"});
  };
  m.run = [](const Config&, const RunControl&) -> RunResult {
    throw std::logic_error("the toy FEM does not run");
  };
  return m;
}

struct Program {
  MethodRegistry methods;
  ParameterRegistry parameters;
  explicit Program(bool with_fem)
      : methods([with_fem] {
          MethodRegistry r;
          r.add(dem::dem_method());
          if (with_fem) r.add(toy_fem());
          return r;
        }()),
        parameters(ringfrag::app::program_parameters(methods)) {}
  Config config(const std::vector<std::string>& settings) const {
    return load_config(parameters, std::nullopt, settings);
  }
  std::vector<Arm> arms(const std::vector<std::string>& settings) const {
    return comparison_arms(config(settings), methods);
  }
};

/// The key of the ConfigError that `f` throws, and its message.
template <class F>
std::pair<std::string, std::string> config_error(F f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return {e.key(), e.what()};
  }
  return {"<no error>", ""};
}

}  // namespace

// --- arms -------------------------------------------------------------------------------------

TEST(ComparisonArms, FromSetInTheOrderGivenWithTheirOverrides) {
  const Program p(false);
  const std::vector<Arm> arms =
      p.arms({"compare.arms.verlet.method=dem", "compare.arms.verlet.set.run.integrator=verlet",
              "compare.arms.gear.method=dem", "compare.arms.verlet.set.beam.eps_th=0.006"});
  ASSERT_EQ(arms.size(), 2u);
  EXPECT_EQ(arms[0].name, "verlet");
  EXPECT_EQ(arms[1].name, "gear");
  ASSERT_EQ(arms[0].overrides.size(), 2u);
  EXPECT_EQ(arms[0].overrides[0].key, "run.integrator");
  EXPECT_EQ(arms[0].overrides[0].source, "compare.arms.verlet.set.run.integrator");
  EXPECT_TRUE(arms[1].overrides.empty());
  const Config c = arm_config(p.config({}), arms[0]);
  EXPECT_EQ(c.string("run.integrator"), "verlet");
  EXPECT_EQ(c.real("beam.eps_th"), 0.006);
  EXPECT_EQ(c.string("sweep.method"), "dem");
  EXPECT_TRUE(c.open_table("compare.arms").empty());  // an arm's campaign keeps no arms
  EXPECT_EQ(reference_arm(arms, ComparisonParameters::from_config(p.config({}))), 0u);
  EXPECT_EQ(
      reference_arm(arms, ComparisonParameters::from_config(p.config({"compare.reference=gear"}))),
      1u);
}

TEST(ComparisonArms, FromATomlFile) {
  const Program p(false);
  const std::string file = ringfrag::testing::scratch_dir("comparison", "arms.toml");
  // "weak" first: the arms keep the order of the file (the first is the reference), not the
  // sorted order of the TOML table.
  std::ofstream(file) << "[compare.arms.weak]\nmethod = \"dem\"\n[compare.arms.weak.set]\n"
                         "\"beam.eps_th\" = 0.001\n[compare.arms.dem]\nmethod = \"dem\"\n";
  const std::vector<Arm> arms = comparison_arms(load_config(p.parameters, file, {}), p.methods);
  std::filesystem::remove(file);
  ASSERT_EQ(arms.size(), 2u);
  EXPECT_EQ(arms[0].name, "weak");
  EXPECT_EQ(arms[1].name, "dem");
  ASSERT_EQ(arms[0].overrides.size(), 1u);
  EXPECT_EQ(arm_config(Config(p.parameters), arms[0]).real("beam.eps_th"), 0.001);
}

TEST(ComparisonArms, EveryBadArmNamesItsKey) {
  const Program p(false);
  const std::vector<std::string> two = {"compare.arms.a.method=dem", "compare.arms.b.method=dem"};
  const auto error = [&](std::vector<std::string> extra) {
    extra.insert(extra.begin(), two.begin(), two.end());
    return config_error([&] { p.arms(extra); });
  };
  // An unknown parameter in a set table: the key as the user wrote it, and the registry's reason.
  auto [key, what] = error({"compare.arms.b.set.beam.eps=0.1"});
  EXPECT_EQ(key, "compare.arms.b.set.beam.eps");
  EXPECT_NE(what.find("compare.arms.b.set.beam.eps: unknown parameter"), std::string::npos);
  EXPECT_EQ(error({"compare.arms.b.set.beam.eps_th=-1"}).first, "compare.arms.b.set.beam.eps_th");
  EXPECT_EQ(error({"compare.arms.b.set.sweep.strain_rates=[1]"}).first,
            "compare.arms.b.set.sweep.strain_rates");  // the grid is every arm's
  EXPECT_EQ(error({"compare.arms.b.set.compare.rate_factor=2"}).first,
            "compare.arms.b.set.compare.rate_factor");
  EXPECT_EQ(error({"compare.arms.b.methd=dem"}).first, "compare.arms.b.methd");
  EXPECT_EQ(error({"compare.arms.c.set.beam.eps_th=0.01"}).first, "compare.arms.c.method");
  EXPECT_EQ(error({"compare.arms.b.method=fem"}).first, "compare.arms.b.method");  // no fem here
  EXPECT_EQ(error({"compare.arms.b.calibration=dem"}).first, "compare.arms.b.calibration");
  EXPECT_EQ(error({"compare.arms.x/y.method=dem"}).first, "compare.arms.x/y.method");
  EXPECT_EQ(error({"compare.reference=c"}).first, "compare.reference");
  EXPECT_EQ(config_error([&] { p.arms({"compare.arms.a.method=dem"}); }).first, "compare.arms");
  // No arms in a build without the FEM: the error says which arms to give.
  auto [default_key, default_what] = config_error([&] { p.arms({}); });
  EXPECT_EQ(default_key, "compare.arms");
  EXPECT_NE(default_what.find("give two arms"), std::string::npos);
}

TEST(ComparisonArms, CalibrationBecomesTheFemCalibrationOverride) {
  const Program p(true);  // with a method named fem that declares fem.calibration
  // The default arms: the DEM against the FEM calibrated to it.
  const std::vector<Arm> defaults = p.arms({});
  ASSERT_EQ(defaults.size(), 2u);
  EXPECT_EQ(defaults[0].name, "dem");
  EXPECT_EQ(defaults[0].method, "dem");
  EXPECT_EQ(defaults[1].method, "fem");
  ASSERT_EQ(defaults[1].overrides.size(), 1u);
  EXPECT_EQ(defaults[1].overrides[0].key, "fem.calibration");
  EXPECT_EQ(arm_config(p.config({}), defaults[1]).string("fem.calibration"), "dem");
  EXPECT_EQ(arm_config(p.config({}), defaults[1]).string("sweep.method"), "fem");
  // Given explicitly, and checked by the registry like any value.
  const std::vector<Arm> arms = p.arms(
      {"compare.arms.d.method=dem", "compare.arms.f.method=fem", "compare.arms.f.calibration=dem"});
  EXPECT_EQ(arm_config(p.config({}), arms[1]).string("fem.calibration"), "dem");
  EXPECT_EQ(config_error([&] {
              p.arms({"compare.arms.d.method=dem", "compare.arms.f.method=fem",
                      "compare.arms.f.calibration=granite"});
            }).first,
            "compare.arms.f.calibration");
}

TEST(ComparisonArms, WithoutAnyMethodTheTableChangesTheDefaultArms) {
  // The "FEM arm made ten times stronger": an override of the default fem arm alone.
  const Program p(true);
  const std::vector<Arm> arms = p.arms({"compare.arms.fem.set.run.t_max=3"});
  ASSERT_EQ(arms.size(), 2u);
  EXPECT_EQ(arms[0].name, "dem");
  EXPECT_TRUE(arms[0].overrides.empty());
  ASSERT_EQ(arms[1].overrides.size(), 2u);
  EXPECT_EQ(arms[1].overrides[0].key, "fem.calibration");  // the default's, kept
  EXPECT_EQ(arms[1].overrides[1].key, "run.t_max");
  const Config fem = arm_config(p.config({}), arms[1]);
  EXPECT_EQ(fem.real("run.t_max"), 3.0);
  EXPECT_EQ(fem.string("fem.calibration"), "dem");
  EXPECT_EQ(arm_config(p.config({}), arms[0]).real("run.t_max"), 20.0);  // the dem arm: default
  // An arm that is not a default one needs its method.
  EXPECT_EQ(config_error([&] { p.arms({"compare.arms.other.set.run.t_max=3"}); }).first,
            "compare.arms.other.method");
  // Without the FEM there are no default arms to change.
  EXPECT_EQ(config_error([&] { Program(false).arms({"compare.arms.fem.set.run.t_max=3"}); }).first,
            "compare.arms");
}

TEST(ComparisonArms, PicturePointsMustLieOnTheGrid) {
  const Program p(false);
  const std::vector<std::string> grid = {"sweep.thicknesses=[0.1,0.3]",
                                         "sweep.strain_rates=[0.01,0.1]", "sweep.realizations=2"};
  auto with = [&](const std::string& pictures) {
    std::vector<std::string> s = grid;
    s.push_back("compare.pictures=" + pictures);
    return p.config(s);
  };
  const std::vector<PicturePoint> points = picture_points(with("0.3:0.01, 0.1:0.1:1"));
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].thickness, 0.3);
  EXPECT_EQ(points[0].rate, 0.01);
  EXPECT_EQ(points[0].realization, 0u);
  EXPECT_EQ(points[1].realization, 1u);
  EXPECT_TRUE(picture_points(p.config(grid)).empty());
  for (const char* bad : {"0.2:0.01", "0.3:0.02", "0.3:0.01:2", "0.3", "0.3:x", "0.3:0.01:0.5"})
    EXPECT_EQ(config_error([&] { picture_points(with(bad)); }).first, "compare.pictures") << bad;
}

// --- factors ----------------------------------------------------------------------------------

TEST(ComparisonFactors, EachChangesItsArmAndIsJudgedAgainstTheOtherSide) {
  const Program p(false);
  const std::vector<std::string> settings = {
      "compare.arms.a.method=dem",
      "compare.arms.b.method=dem",
      "compare.arms.b.set.run.integrator=verlet",
      "compare.factors.strong.set.beam.eps_th=0.03",
      "compare.factors.ref_strong.arm=a",
      "compare.factors.ref_strong.set.beam.eps_th=0.03",
      "compare.factors.ref_strong.set.beam.threshold_spread=0"};
  const Config config = p.config(settings);
  const std::vector<Arm> arms = comparison_arms(config, p.methods);
  const std::vector<Factor> factors = comparison_factors(config, arms, 0);
  ASSERT_EQ(factors.size(), 2u);
  // A factor without `arm` changes the first arm that is not the reference, and is judged
  // against the reference; one on the reference, against the first other arm.
  EXPECT_EQ(factors[0].name, "strong");
  EXPECT_EQ(factors[0].base, "b");
  EXPECT_EQ(factors[0].against, "a");
  EXPECT_EQ(factors[1].base, "a");
  EXPECT_EQ(factors[1].against, "b");
  ASSERT_EQ(factors[1].overrides.size(), 2u);
  EXPECT_EQ(factors[1].overrides[1].source, "compare.factors.ref_strong.set.beam.threshold_spread");
  // The factor arm: the base arm's method and overrides, then the factor's.
  const Arm strong = factor_arm(factors[0], arms);
  EXPECT_EQ(strong.name, "strong");
  const Config c = arm_config(config, strong);
  EXPECT_EQ(c.string("run.integrator"), "verlet");
  EXPECT_EQ(c.real("beam.eps_th"), 0.03);
  EXPECT_TRUE(c.open_table("compare.factors").empty());  // a campaign keeps no factors
  EXPECT_TRUE(comparison_factors(
                  p.config({"compare.arms.a.method=dem", "compare.arms.b.method=dem"}), arms, 0)
                  .empty());
}

TEST(ComparisonFactors, EveryBadFactorNamesItsKey) {
  const Program p(false);
  const auto error = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> settings = {"compare.arms.a.method=dem", "compare.arms.b.method=dem"};
    settings.insert(settings.end(), extra.begin(), extra.end());
    return config_error([&] {
      const Config config = p.config(settings);
      comparison_factors(config, comparison_arms(config, p.methods), 0);
    });
  };
  auto [key, what] = error({"compare.factors.f.set.beam.eps=0.1"});
  EXPECT_EQ(key, "compare.factors.f.set.beam.eps");
  EXPECT_NE(what.find("unknown parameter"), std::string::npos) << what;
  EXPECT_EQ(error({"compare.factors.f.set.beam.eps_th=-1"}).first,
            "compare.factors.f.set.beam.eps_th");
  EXPECT_EQ(error({"compare.factors.f.set.sweep.realizations=9"}).first,
            "compare.factors.f.set.sweep.realizations");  // the grid is every arm's
  EXPECT_EQ(error({"compare.factors.f.arm=c", "compare.factors.f.set.beam.eps_th=0.1"}).first,
            "compare.factors.f.arm");
  EXPECT_EQ(error({"compare.factors.f.against=b", "compare.factors.f.set.beam.eps_th=0.1"}).first,
            "compare.factors.f.against");  // b is the arm it changes
  EXPECT_EQ(error({"compare.factors.b.set.beam.eps_th=0.1"}).first,
            "compare.factors.b.arm");  // the name of an arm
  EXPECT_EQ(error({"compare.factors.f.arm=a"}).first, "compare.factors.f.set");  // no change
  EXPECT_EQ(error({"compare.factors.f.sett.beam.eps_th=0.1"}).first,
            "compare.factors.f.sett.beam.eps_th");
  EXPECT_EQ(error({"compare.factors.f=1"}).first, "compare.factors.f");
}

// --- verdict rules ----------------------------------------------------------------------------

TEST(ComparisonVerdicts, RatesByTheirRatioOrTheirIntervals) {
  double ratio = 0;
  const RateEstimate a{0.1, {0.05, 0.2}};
  EXPECT_EQ(compare_rates(a, {0.14, {0.05, 0.2}}, 1.5, ratio), Verdict::agree);
  EXPECT_NEAR(ratio, 1.4, 1e-12);
  EXPECT_EQ(compare_rates(a, {0.16, {0.05, 0.2}}, 1.5, ratio), Verdict::disagree);
  EXPECT_EQ(compare_rates(a, {0.07, {0.05, 0.2}}, 1.5, ratio), Verdict::agree);  // 1/1.43
  EXPECT_EQ(compare_rates(a, {0.06, {0.05, 0.2}}, 1.5, ratio), Verdict::disagree);
  // One above the grid [2, ∞): at least 20 times a, certainly outside the factor.
  EXPECT_EQ(compare_rates(a, {std::nullopt, {2.0, kInf}}, 1.5, ratio), Verdict::disagree);
  EXPECT_TRUE(std::isnan(ratio));
  // Above [0.12, ∞): could be 0.12–0.15, within the factor: not decided.
  EXPECT_EQ(compare_rates(a, {std::nullopt, {0.12, kInf}}, 1.5, ratio), Verdict::not_bracketed);
  // Below the grid (0, 0.01]: at most a tenth of a.
  EXPECT_EQ(compare_rates(a, {std::nullopt, {0.0, 0.01}}, 1.5, ratio), Verdict::disagree);
  EXPECT_EQ(compare_rates(a, {std::nullopt, {0.0, 0.09}}, 1.5, ratio), Verdict::not_bracketed);
  // Both on the same side of the grid: nothing to say; on opposite sides: disagree.
  const RateEstimate above{std::nullopt, {10.0, kInf}}, below{std::nullopt, {0.0, 0.001}};
  EXPECT_EQ(compare_rates(above, above, 1.5, ratio), Verdict::not_bracketed);
  EXPECT_EQ(compare_rates(below, below, 1.5, ratio), Verdict::not_bracketed);
  EXPECT_EQ(compare_rates(below, above, 1.5, ratio), Verdict::disagree);
  EXPECT_EQ(compare_rates(above, below, 1.5, ratio), Verdict::disagree);
  // Nothing known (fewer than two rates ran): (0, ∞).
  EXPECT_EQ(compare_rates(RateEstimate{}, a, 1.5, ratio), Verdict::not_bracketed);
}

TEST(ComparisonVerdicts, FittedNumbersByTheirDifferenceToleranceAndErrors) {
  double allowed = 0;
  // 0.1 + 2·√(0.03² + 0.04²) = 0.2.
  EXPECT_EQ(compare_values({1.5, 0.03}, {1.69, 0.04}, 0.1, allowed), Verdict::agree);
  EXPECT_NEAR(allowed, 0.2, 1e-12);
  EXPECT_EQ(compare_values({1.5, 0.03}, {1.71, 0.04}, 0.1, allowed), Verdict::disagree);
  EXPECT_EQ(compare_values({1.5, 0.03}, {1.29, 0.04}, 0.1, allowed), Verdict::disagree);
  // An unknown error counts as none; a value that is not fitted decides nothing.
  EXPECT_EQ(compare_values({1.5, kNaN}, {1.65, kNaN}, 0.1, allowed), Verdict::disagree);
  EXPECT_NEAR(allowed, 0.1, 1e-15);
  EXPECT_EQ(compare_values({kNaN, kNaN}, {1.5, 0.1}, 0.1, allowed), Verdict::not_available);
}

// --- synthetic campaigns ----------------------------------------------------------------------

namespace {

const std::vector<double> kRates = {0.01, 0.1, 1.0, 10.0};

/// One arm of one thickness (0.3) over kRates: the fraction of broken realisations and S at each
/// rate as given (nothing non-spanning, one spanning piece: ε̇_sc and ε̇_f lie above the grid),
/// and at each rate the same `masses` (non-spanning, in cell masses) scaled by `mass_scale`.
ArmResults synthetic_arm(const std::string& name, const std::vector<double>& broken,
                         const std::vector<double>& big_s, double mass_scale = 1.0) {
  ArmResults a;
  a.arm = {name, "dem", {}};
  a.dir = "synthetic/" + name;
  CampaignStatistics& s = a.statistics;
  s.plan.method = "dem";
  s.plan.thicknesses = {0.3};
  s.plan.rates = kRates;
  s.plan.realizations = 4;
  s.analysis.tau_min_mass = 2;
  s.analysis.rate_bootstrap_samples = 0;
  s.points.assign(1, std::vector<PointStatistics>(kRates.size()));
  for (std::size_t q = 0; q < kRates.size(); ++q) {
    PointStatistics& p = s.points[0][q];
    p.thickness = 0.3;
    p.rate = kRates[q];
    p.complete = true;
    p.stats.realizations = 4;
    p.stats.fraction_broken.mean = broken[q];
    p.stats.fraction_non_spanning.mean = 0.0;
    p.stats.spanning.mean = 1.0;
    p.stats.S.mean = big_s[q];
    p.stats.total.mean = 10.0 * mass_scale;
    for (int k = 1; k <= 200; ++k)
      p.stats.masses_non_spanning.push_back(mass_scale * (1.0 + 0.05 * k));
  }
  a.fits = fit_campaign(s);
  return a;
}

const RateComparison& rate_row(const ArmComparison& c, const std::string& quantity) {
  for (const RateComparison& r : c.rates)
    if (r.quantity == quantity) return r;
  throw std::logic_error("no row " + quantity);
}

}  // namespace

TEST(ComparisonOfCampaigns, AgreeDisagreeAndNotBracketed) {
  const ComparisonParameters parameters;  // the defaults: factor 1.5, p_min 0.01
  // Breakup: ε̇_c = 10^−1.5 in the reference (broken 0 → 1 between 0.01 and 0.1), 10^−1.375 in
  // "close" (0 → 0.8: 5/8 of the way), ratio 10^0.125 = 1.33; 10^−0.5 in "strong" (0 → 1
  // between 0.1 and 1), ratio 10. Shattering: never in the reference (S = 1: above the grid);
  // "close" crosses between 1 and 10 at 10^(0.5/0.55) = 8.1, which the reference's > 10 allows
  // within 1.5 (not bracketed); "strong" at 10^0.5 = 3.2, more than 1.5 below 10 (disagree).
  const std::vector<ArmResults> arms = {
      synthetic_arm("ref", {0, 1, 1, 1}, {1, 1, 1, 1}),
      synthetic_arm("close", {0, 0.8, 1, 1}, {1, 1, 1, 0.45}),
      synthetic_arm("strong", {0, 0, 1, 1}, {1, 1, 1, 0}, 3.0),
  };
  EXPECT_NEAR(*arms[0].fits.per_thickness[0].characteristic.breakup, std::pow(10.0, -1.5), 1e-12);
  const Comparison c = compare_arms(arms, 0, parameters);
  ASSERT_EQ(c.against_reference.size(), 2u);
  const ArmComparison& close = c.against_reference[0];
  const ArmComparison& strong = c.against_reference[1];
  EXPECT_EQ(close.arm, "close");

  EXPECT_EQ(rate_row(close, "rate_c").verdict, Verdict::agree);
  EXPECT_NEAR(rate_row(close, "rate_c").ratio, std::pow(10.0, 0.125), 1e-9);
  EXPECT_EQ(rate_row(close, "rate_s").verdict, Verdict::not_bracketed);
  EXPECT_EQ(rate_row(close, "rate_sc").verdict, Verdict::not_bracketed);  // both above the grid
  EXPECT_EQ(rate_row(strong, "rate_c").verdict, Verdict::disagree);
  EXPECT_NEAR(rate_row(strong, "rate_c").ratio, 10.0, 1e-9);
  EXPECT_EQ(rate_row(strong, "rate_s").verdict, Verdict::disagree);

  // The fragment masses: the same in "close" (D = 0), three times larger in "strong".
  ASSERT_EQ(close.points.size(), kRates.size());
  EXPECT_EQ(close.points[1].ks.distance, 0.0);
  EXPECT_EQ(close.points[1].verdict, Verdict::agree);
  EXPECT_EQ(strong.points[1].verdict, Verdict::disagree);
  EXPECT_LT(strong.points[1].ks.p_value, 1e-10);
  EXPECT_NEAR(strong.points[1].count_ratio, 3.0, 1e-12);
  EXPECT_EQ(close.overall, Verdict::agree);
  EXPECT_EQ(strong.overall, Verdict::disagree);
  EXPECT_EQ(c.overall, Verdict::disagree);

  // One line per disagreement, naming the quantity, where, both values and the tolerance.
  const std::vector<std::string> lines = disagreements(c);
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines[0].find("rate_c at dR/R = 0.3: ref 0.03162"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("strong 0.3162"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("compare.rate_factor = 1.5"), std::string::npos) << lines[0];
  bool ks_line = false;
  for (const std::string& l : lines)
    ks_line = ks_line || (l.find("fragment masses at dR/R = 0.3, rate 0.1:") != std::string::npos &&
                          l.find("compare.ks_p_min") != std::string::npos);
  EXPECT_TRUE(ks_line);
  for (const std::string& l : lines) EXPECT_EQ(l.find("close"), std::string::npos) << l;

  // A tighter factor turns the close breakup rates (ratio 1.33) into a disagreement.
  ComparisonParameters tight;
  tight.rate_factor = 1.3;
  EXPECT_EQ(rate_row(compare_arms(arms, 0, tight).against_reference[0], "rate_c").verdict,
            Verdict::disagree);
  // The same arm against itself agrees everywhere it can be compared.
  const Comparison self = compare_arms({arms[1], arms[1]}, 0, parameters);
  EXPECT_EQ(self.overall, Verdict::agree);
  EXPECT_TRUE(disagreements(self).empty());
}

TEST(ComparisonOfCampaigns, WeibullMuOnlyWhereTheRingsAreInSegments) {
  // At rate 0.1 both arms have segments (3 spanning pieces per run) with the same masses, the
  // second arm's rings stay whole at rate 10 (one spanning piece), and neither has segments
  // at the other rates: one row that agrees, one "not available", no others.
  std::vector<ArmResults> arms = {synthetic_arm("a", {0, 1, 1, 1}, {1, 1, 1, 1}),
                                  synthetic_arm("b", {0, 1, 1, 1}, {1, 1, 1, 1})};
  for (std::size_t k = 0; k < arms.size(); ++k) {
    for (std::size_t q : {1u, 3u}) {
      EnsembleStatistics& s = arms[k].statistics.points[0][q].stats;
      s.spanning.mean = (q == 3 && k == 1) ? 1.0 : 3.0;
      for (int i = 1; i <= 12; ++i) s.masses_spanning.push_back(10.0 + i * (i % 3 + 1));
    }
    arms[k].fits = fit_campaign(arms[k].statistics);
  }
  const ArmComparison c = compare_arms(arms, 0, {}).against_reference[0];
  std::vector<const FitComparison*> mu;
  for (const FitComparison& f : c.fits)
    if (f.quantity == "weibull_mu") mu.push_back(&f);
  ASSERT_EQ(mu.size(), 2u);
  EXPECT_EQ(*mu[0]->rate, 0.1);
  EXPECT_EQ(mu[0]->verdict, Verdict::agree);
  EXPECT_EQ(mu[0]->difference, 0.0);
  EXPECT_EQ(*mu[1]->rate, 10.0);
  EXPECT_EQ(mu[1]->verdict, Verdict::not_available);
  EXPECT_TRUE(std::isnan(mu[1]->arm.value));
}

TEST(ComparisonOfCampaigns, FitsByTheirToleranceAndErrors) {
  // α and τ of the planar regime set directly on the fits: α 0.50 ± 0.02 against 0.60 ± 0.02
  // (allowed 0.1 + 2·0.028 = 0.157: agree) and against 0.70 ± 0.02 (disagree).
  std::vector<ArmResults> arms = {synthetic_arm("a", {0, 1, 1, 1}, {1, 1, 1, 1}),
                                  synthetic_arm("b", {0, 1, 1, 1}, {1, 1, 1, 1}),
                                  synthetic_arm("c", {0, 1, 1, 1}, {1, 1, 1, 1})};
  const double alpha[] = {0.5, 0.6, 0.7};
  for (std::size_t k = 0; k < 3; ++k) {
    arms[k].fits.per_thickness[0].alpha = alpha[k];
    arms[k].fits.per_thickness[0].alpha_error = 0.02;
  }
  const Comparison c = compare_arms(arms, 0, {});
  const auto alpha_row = [](const ArmComparison& a) {
    for (const FitComparison& f : a.fits)
      if (f.quantity == "alpha") return f;
    throw std::logic_error("no alpha row");
  };
  EXPECT_EQ(alpha_row(c.against_reference[0]).verdict, Verdict::agree);
  const FitComparison far = alpha_row(c.against_reference[1]);
  EXPECT_EQ(far.verdict, Verdict::disagree);
  EXPECT_NEAR(far.allowed, 0.1 + 2 * std::sqrt(2.0) * 0.02, 1e-12);
  EXPECT_EQ(far.tolerance_key, "compare.alpha_tolerance");
  const std::vector<std::string> lines = disagreements(c);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("alpha at dR/R = 0.3: a 0.5 ± 0.02, c 0.7 ± 0.02"), std::string::npos)
      << lines[0];
  EXPECT_NE(lines[0].find("compare.alpha_tolerance = 0.1"), std::string::npos) << lines[0];
}

// A τ that ran to the bound of the fit's search interval is no value: against a real τ, or
// against another τ at the bound, the verdict is "not available" — not a disagreement (nor an
// agreement) that the search interval made.
TEST(ComparisonOfCampaigns, ATauAtTheBoundOfItsFitIsNotCompared) {
  std::vector<ArmResults> arms = {synthetic_arm("a", {0, 1, 1, 1}, {1, 1, 1, 1}),
                                  synthetic_arm("b", {0, 1, 1, 1}, {1, 1, 1, 1}),
                                  synthetic_arm("c", {0, 1, 1, 1}, {1, 1, 1, 1})};
  const auto set_tau = [](ArmResults& arm, double tau, bool at_bound) {
    PowerLawWindowFit& f = arm.fits.per_thickness[0].tau_planar;
    f.valid = true;
    f.cutoff.valid = true;
    f.cutoff.pure_power_law = false;
    f.cutoff.tau = tau;
    f.cutoff.tau_error = 0.05;
    f.cutoff.tau_at_bound = at_bound;
  };
  set_tau(arms[0], 1.5, false);
  set_tau(arms[1], 4.0 - 1e-3, true);
  set_tau(arms[2], 1.55, false);
  const auto tau_row = [](const ArmComparison& a) {
    for (const FitComparison& f : a.fits)
      if (f.quantity == "tau_planar") return f;
    throw std::logic_error("no tau_planar row");
  };
  const Comparison c = compare_arms(arms, 0, {});
  const FitComparison bound = tau_row(c.against_reference[0]);
  EXPECT_EQ(bound.verdict, Verdict::not_available);
  EXPECT_TRUE(std::isnan(bound.arm.value));
  EXPECT_EQ(bound.reference.value, 1.5);
  EXPECT_EQ(tau_row(c.against_reference[1]).verdict, Verdict::agree);  // 1.55 against 1.5
  // Both at the bound: not an agreement either.
  set_tau(arms[0], 4.0 - 1e-3, true);
  EXPECT_EQ(tau_row(compare_arms(arms, 0, {}).against_reference[0]).verdict,
            Verdict::not_available);
}

TEST(ComparisonOfCampaigns, ArmsMustShareTheGrid) {
  ArmResults other = synthetic_arm("other", {0, 1, 1, 1}, {1, 1, 1, 1});
  other.statistics.plan.base_seed = 7;
  EXPECT_EQ(config_error([&] {
              compare_arms({synthetic_arm("ref", {0, 1, 1, 1}, {1, 1, 1, 1}), other}, 0, {});
            }).first,
            "compare.arms");
}

// A factor that moves the breakup tenfold (the rings break only from rate 1 on instead of 0.1)
// flips the verdict on ε̇_c and shows the ratio 10 as its effect; a factor arm the same as its
// base flips nothing and has the ratio 1 everywhere. On the reference arm, the factor arm takes
// the reference's place: the other arm is judged against it.
TEST(Attribution, AFactorThatMovesBreakupFlipsItsVerdictAndOneWithoutEffectFlipsNone) {
  const std::vector<double> s = {1, 1, 1, 1};
  const std::vector<ArmResults> results = {synthetic_arm("a", {0, 1, 1, 1}, s),
                                           synthetic_arm("b", {0, 1, 1, 1}, s)};
  const std::vector<ArmResults> factor_results = {synthetic_arm("strong", {0, 0, 1, 1}, s),
                                                  synthetic_arm("inert", {0, 1, 1, 1}, s),
                                                  synthetic_arm("ref_strong", {0, 0, 1, 1}, s)};
  const std::vector<Factor> factors = {{"strong", "b", "a", {{"beam.eps_th", "0.03", "x"}}},
                                       {"inert", "b", "a", {{"run.log_interval", "5", "y"}}},
                                       {"ref_strong", "a", "b", {{"beam.eps_th", "0.03", "z"}}}};
  const ComparisonParameters parameters;
  const Attribution attribution = attribute(factors, results, factor_results, 0, parameters);
  ASSERT_EQ(attribution.factors.size(), 3u);

  const FactorAttribution& strong = attribution.factors[0];
  const RateComparison& moved = rate_row(strong.effect, "rate_c");
  EXPECT_NEAR(moved.ratio, 10.0, 1e-9);  // both crossings halfway between their sampled rates
  EXPECT_EQ(moved.verdict, Verdict::disagree);  // beyond compare.rate_factor
  EXPECT_EQ(strong.before.reference, "a");
  EXPECT_EQ(strong.after.arm, "strong");
  ASSERT_FALSE(strong.flips.empty());
  EXPECT_EQ(strong.flips[0].quantity, "rate_c");
  EXPECT_EQ(strong.flips[0].thickness, 0.3);
  EXPECT_EQ(strong.flips[0].before, Verdict::agree);
  EXPECT_EQ(strong.flips[0].after, Verdict::disagree);
  EXPECT_EQ(strong.after.overall, Verdict::disagree);

  const FactorAttribution& inert = attribution.factors[1];
  EXPECT_TRUE(inert.flips.empty());
  EXPECT_DOUBLE_EQ(rate_row(inert.effect, "rate_c").ratio, 1.0);
  EXPECT_EQ(rate_row(inert.effect, "rate_c").verdict, Verdict::agree);
  for (const PointComparison& p : inert.effect.points) EXPECT_DOUBLE_EQ(p.count_ratio, 1.0);

  const FactorAttribution& on_reference = attribution.factors[2];
  EXPECT_EQ(on_reference.before.reference, "a");
  EXPECT_EQ(on_reference.after.reference, "ref_strong");  // it stands in for the reference
  EXPECT_EQ(on_reference.after.arm, "b");
  ASSERT_FALSE(on_reference.flips.empty());
  EXPECT_EQ(on_reference.flips[0].quantity, "rate_c");
  EXPECT_NEAR(rate_row(on_reference.after, "rate_c").ratio, 0.1, 1e-9);

  const std::string dir = ringfrag::testing::scratch_dir("comparison", "attribution");
  std::filesystem::create_directories(dir);
  const nlohmann::json j = write_attribution(dir, attribution);
  EXPECT_EQ(j["factors"][0]["flips"][0]["after"], "disagree");
  EXPECT_EQ(j["factors"][1]["flips"].size(), 0u);
  EXPECT_TRUE(std::filesystem::exists(dir + "/attribution.md"));
  std::filesystem::remove_all(dir);
}

// --- `ringfrag compare` end to end ------------------------------------------------------------

namespace {

/// A tiny grid: R = 8 (≈ 135 cells), ΔR/R = 0.3, rates 0.001 (intact), 0.01, 0.1, 1, two
/// realisations, runs of at most 4 R/v_e: 8 runs per arm, a few seconds in all.
const std::string kTinyGrid =
    "--set ring.R=8 --set 'sweep.thicknesses=[0.3]' --set 'sweep.strain_rates=[0.001,0.01,0.1,1]' "
    "--set sweep.realizations=2 --set run.t_max=4 --set sweep.workers=1";

nlohmann::json read_json(const std::string& path) {
  nlohmann::json j;
  std::ifstream(path) >> j;
  return j;
}

}  // namespace

TEST(CompareCommand, TenTimesTheStrainThresholdFailsTheCheckOnBreakup) {
  const std::string dir = ringfrag::testing::scratch_dir("compare", "threshold");
  // beam.eps_th 0.003 (the default) against 0.03: the ring breaks at ≈ ten times the rate.
  const std::string args = "compare " + kTinyGrid +
                           " --set compare.arms.dem.method=dem --set compare.arms.strong.method=dem"
                           " --set compare.arms.strong.set.beam.eps_th=0.03"
                           " --set compare.pictures=0.3:0.1 --check --out " +
                           dir;
  const auto r = ringfrag::testing::run_ringfrag_captured(args);
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("disagree: rate_c at dR/R = 0.3: dem "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("compare.rate_factor = 1.5"), std::string::npos) << r.output;
  const nlohmann::json c = read_json(dir + "/comparison.json");
  EXPECT_EQ(c["overall"], "disagree");
  EXPECT_EQ(c["reference"], "dem");
  const nlohmann::json& rate_c = c["comparisons"][0]["characteristic_rates"][0];
  EXPECT_EQ(rate_c["quantity"], "rate_c");
  EXPECT_EQ(rate_c["verdict"], "disagree");
  EXPECT_GT(rate_c["ratio"].get<double>(), 1.5);
  for (const char* f :
       {"comparison.md", "compare.toml", "dem/summary.json", "dem/tables/points.csv",
        "strong/summary.json", "pictures/dem/t0.3_rate0.1_r0/fragments.png",
        "pictures/strong/t0.3_rate0.1_r0/run.h5"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;

  // Resumed into the same directory: nothing is run again (a session that runs something
  // rewrites timing.json; one that runs nothing keeps the timing of the one that did the work),
  // the verdicts are the same.
  std::vector<nlohmann::json> timing;
  for (const char* arm : {"dem", "strong"}) {
    timing.push_back(read_json(dir + "/" + arm + "/timing.json"));
    EXPECT_EQ(timing.back()["runs_this_session"], 8) << arm;  // 4 rates × 2 realisations
  }
  const auto again = ringfrag::testing::run_ringfrag_captured(args);
  EXPECT_EQ(again.status, 3) << again.output;
  EXPECT_EQ(read_json(dir + "/dem/timing.json"), timing[0]);
  EXPECT_EQ(read_json(dir + "/strong/timing.json"), timing[1]);
  EXPECT_EQ(read_json(dir + "/comparison.json")["comparisons"], c["comparisons"]);
  std::filesystem::remove_all(dir);
}

TEST(CompareCommand, TheSameArmTwiceAgrees) {
  const std::string dir = ringfrag::testing::scratch_dir("compare", "same");
  const auto r = ringfrag::testing::run_ringfrag_captured(
      "compare " + kTinyGrid +
      " --set compare.arms.a.method=dem --set compare.arms.b.method=dem --check --out " + dir);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("a, b against a: agree (0 disagreements)"), std::string::npos)
      << r.output;
  const nlohmann::json c = read_json(dir + "/comparison.json");
  EXPECT_EQ(c["overall"], "agree");
  for (const auto& point : c["comparisons"][0]["points"]) EXPECT_EQ(point["ks_distance"], 0.0);
  std::filesystem::remove_all(dir);
}

// compare.factors end to end: each factor runs as an arm of its own on the grid, and
// attribution.json says what it does. Ten times the strength (the FEM's σ_c with G_c a hundred
// times, so that the softening keeps its shape; in a build without the FEM the DEM's strain
// threshold) flips the verdict on ε̇_c; a key the method does not read flips none.
TEST(CompareCommand, FactorsRunAsArmsAndTheAttributionNamesWhatFlips) {
  const std::string dir = ringfrag::testing::scratch_dir("compare", "factors");
#ifdef RINGFRAG_HAVE_FEM
  const std::string method = "fem",
                    strong =
                        " --set compare.factors.strong.set.cohesive.sigma_c=0.03"
                        " --set compare.factors.strong.set.cohesive.G_c=4.5e-4",
                    inert = " --set compare.factors.inert.set.beam.eps_th=0.03";
#else
  const std::string method = "dem", strong = " --set compare.factors.strong.set.beam.eps_th=0.03",
                    inert = " --set compare.factors.inert.set.run.fragment_colours=\"fragment\"";
#endif
  const auto r = ringfrag::testing::run_ringfrag_captured(
      "compare --set ring.R=8 --set 'sweep.thicknesses=[0.3]'"
      " --set 'sweep.strain_rates=[0.0001,0.001,0.01,0.1,1]' --set sweep.realizations=2"
      " --set run.t_max=4 --set sweep.workers=1 --set compare.arms.a.method=" +
      method + " --set compare.arms.b.method=" + method + strong + inert + " --check --out " + dir);
  // The arms agree (--check passes): the factors change the attribution, not the comparison.
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("attribution of 2 factors"), std::string::npos) << r.output;
  for (const char* f : {"strong/summary.json", "inert/summary.json", "attribution.md"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  const nlohmann::json a = read_json(dir + "/attribution.json");
  ASSERT_EQ(a["factors"].size(), 2u);
  const nlohmann::json& s = a["factors"][0];
  EXPECT_EQ(s["name"], "strong");
  EXPECT_EQ(s["arm"], "b");
  EXPECT_EQ(s["against"], "a");
  const nlohmann::json& rate_c = s["effect"]["characteristic_rates"][0];
  EXPECT_EQ(rate_c["quantity"], "rate_c");
  EXPECT_GT(rate_c["ratio"].get<double>(), 5.0) << rate_c;  // the rings break at ≈ 10 × the rate
  bool flipped = false;
  for (const auto& f : s["flips"])
    flipped |= f["quantity"] == "rate_c" && f["before"] == "agree" && f["after"] == "disagree";
  EXPECT_TRUE(flipped) << s["flips"];
  EXPECT_EQ(a["factors"][1]["name"], "inert");
  EXPECT_EQ(a["factors"][1]["flips"].size(), 0u) << a["factors"][1]["flips"];
  // The comparison holds the arms only.
  EXPECT_EQ(read_json(dir + "/comparison.json")["arms"].size(), 2u);
  std::filesystem::remove_all(dir);
}

TEST(CompareCommand, OnePointPerArmSideBySide) {
  const std::string dir = ringfrag::testing::scratch_dir("compare", "point");
  const auto r = ringfrag::testing::run_ringfrag_captured(
      "compare --point --set ring.R=8 --set ring.thickness=0.3 --set load.strain_rate=0.1 "
      "--set run.t_max=3 --set compare.arms.dem.method=dem --set compare.arms.strong.method=dem "
      "--set compare.arms.strong.set.beam.eps_th=0.03 --out " +
      dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json p = read_json(dir + "/point.json");
  ASSERT_EQ(p["runs"].size(), 2u);
  EXPECT_EQ(p["runs"][0]["arm"], "dem");
  // The stronger lattice breaks fewer links at the same rate.
  EXPECT_LT(p["runs"][1]["n_links_broken"].get<int>(), p["runs"][0]["n_links_broken"].get<int>());
  for (const char* f : {"point.md", "point/dem/fragments.png", "point/strong/fragments.png"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  std::filesystem::remove_all(dir);
}

TEST(CompareCommand, ABadSetKeyIsOneLineNamingIt) {
  const std::string dir = ringfrag::testing::scratch_dir("compare", "bad");
  const auto r = ringfrag::testing::run_ringfrag_captured(
      "compare --set compare.arms.a.method=dem --set compare.arms.b.method=dem "
      "--set compare.arms.b.set.beam.epsth=0.1 --out " +
      dir);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("compare.arms.b.set.beam.epsth: unknown parameter"), std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/a"));  // refused before any campaign
  std::filesystem::remove_all(dir);
}
