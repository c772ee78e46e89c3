// SPDX-License-Identifier: GPL-3.0-or-later
// The refinement of the characteristic rates (sweep.refine, compare/refinement.hpp) and their
// bootstrap errors (common/statistics/characteristic_rates.hpp) on synthetic responses with known
// boundaries: the bisection reaches the resolution in the number of rounds that bisection in
// ln ε̇ needs, a boundary outside the grid is left alone, a campaign plan grows by whole rounds
// of every realisation; the bootstrap interval holds the estimate and narrows with more
// realisations. The refined sweep end to end (resumed, over MPI ranks) is in tests/cli/test_sweep.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "ringfrag/app/program_parameters.hpp"
#include "ringfrag/common/statistics/characteristic_rates.hpp"
#include "ringfrag/compare/refinement.hpp"
#include "ringfrag/compare/sweep.hpp"

using namespace ringfrag;
using namespace ringfrag::compare;

namespace {

/// A smooth step in ln ε̇ from 0 to 1 centred at `centre` (value 1/2 there).
double step(double rate, double centre, double width) {
  return 1.0 / (1.0 + std::exp(-(std::log(rate) - std::log(centre)) / width));
}

/// A synthetic thickness: ε̇_c, ε̇_sc, ε̇_f, ε̇_s at known rates, each a smooth step of the
/// quantity its rule reads (characteristic_rates.hpp).
struct SyntheticResponse {
  double rate_c, rate_sc, rate_f, rate_s, width = 0.4;
  EnsembleStatistics at(double rate) const {
    EnsembleStatistics e;
    e.realizations = 1;
    e.fraction_broken.mean = step(rate, rate_c, width);
    e.fraction_non_spanning.mean = step(rate, rate_sc, width);
    e.spanning.mean = 1.0 - step(rate, rate_f, width);
    e.S.mean = 1.0 - step(rate, rate_s, width);
    return e;
  }
};

CharacteristicRates rates_of(const SyntheticResponse& response, const std::vector<double>& rates) {
  std::vector<EnsembleStatistics> points;
  for (const double r : rates) points.push_back(response.at(r));
  return characteristic_rates(rates, points);
}

std::vector<std::pair<std::optional<double>, RateBracket>> brackets_of(
    const CharacteristicRates& c) {
  return {{c.breakup, c.breakup_bracket},
          {c.crossover_start, c.crossover_start_bracket},
          {c.crossover_end, c.crossover_end_bracket},
          {c.shattering, c.shattering_bracket}};
}

}  // namespace

TEST(Refinement, BisectionFindsKnownBoundariesToTheResolutionInTheDerivedNumberOfRounds) {
  const SyntheticResponse response{0.0037, 0.061, 0.83, 0.29};
  const double truth[] = {response.rate_c, response.rate_sc, response.rate_f, response.rate_s};
  std::vector<double> rates = {0.001, 0.01, 0.1, 1.0, 10.0};
  const double resolution = 1.15;

  // The bound: each bracket's ratio B halves in ln per round, so ⌈log₂(ln B / ln 1.15)⌉ rounds;
  // here every grid bracket is a factor 10: ⌈log₂(2.3026 / 0.13976)⌉ = ⌈4.04⌉ = 5.
  std::size_t bound = 0;
  for (const auto& [rate, bracket] : brackets_of(rates_of(response, rates))) {
    ASSERT_TRUE(rate.has_value());
    bound = std::max(bound, bisection_rounds(bracket.upper / bracket.lower, resolution));
  }
  EXPECT_EQ(bound, 5u);

  std::size_t rounds = 0, runs_added = 0;
  while (true) {
    const std::vector<double> added = rates_to_add(rates_of(response, rates), resolution, rates);
    if (added.empty()) break;
    ASSERT_LT(rounds, 64u) << "the bisection does not terminate";
    ++rounds;
    runs_added += added.size();
    EXPECT_LE(added.size(), 4u) << "at most one midpoint per characteristic rate";
    rates.insert(rates.end(), added.begin(), added.end());
    std::sort(rates.begin(), rates.end());
    ASSERT_TRUE(std::adjacent_find(rates.begin(), rates.end()) == rates.end()) << "a rate twice";
  }
  EXPECT_EQ(rounds, bound);
  EXPECT_LE(runs_added, 4 * bound) << "a bounded number of runs: 4 boundaries, one rate a round";

  const auto final_brackets = brackets_of(rates_of(response, rates));
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& [rate, bracket] = final_brackets[k];
    ASSERT_TRUE(rate.has_value());
    EXPECT_LE(bracket.upper / bracket.lower, resolution * (1 + 1e-12)) << k;
    // The response is monotone, so the true boundary lies in the final bracket; the interpolated
    // rate lies there by construction.
    EXPECT_GE(truth[k], bracket.lower) << k;
    EXPECT_LE(truth[k], bracket.upper) << k;
    EXPECT_EQ(refine_bracket(rate, bracket, resolution, rates).state, BracketState::resolved);
    // A smooth step interpolated linearly in ln ε̇ over a bracket of 1.15 (Δln = 0.14, a third of
    // the step's width 0.4): the crossing is within 1 % of the true one (the error of the
    // interpolation of a logistic curve near its centre is third order in Δln/width).
    EXPECT_NEAR(*rate / truth[k], 1.0, 0.01) << k;
  }
}

TEST(Refinement, ABoundaryOutsideTheGridIsNotRefined) {
  // ε̇_c below the grid, ε̇_s above it: neither bracketed, neither refined; the two inside are.
  const SyntheticResponse response{1e-5, 0.03, 0.3, 1e3};
  const std::vector<double> rates = {0.001, 0.01, 0.1, 1.0, 10.0};
  const CharacteristicRates c = rates_of(response, rates);
  EXPECT_EQ(refine_bracket(c.breakup, c.breakup_bracket, 1.15, rates).state,
            BracketState::below_grid);
  EXPECT_EQ(refine_bracket(c.shattering, c.shattering_bracket, 1.15, rates).state,
            BracketState::above_grid);
  const std::vector<double> added = rates_to_add(c, 1.15, rates);
  ASSERT_EQ(added.size(), 2u);
  EXPECT_DOUBLE_EQ(added[0], std::sqrt(0.01 * 0.1));  // ε̇_sc = 0.03 in [0.01, 0.1]
  EXPECT_DOUBLE_EQ(added[1], std::sqrt(0.1 * 1.0));   // ε̇_f = 0.3 in [0.1, 1]
  // A midpoint that was run without a finished run (every realisation failed) is not asked for
  // again, so the campaign ends.
  std::vector<double> with_failed = rates;
  with_failed.push_back(added[0]);
  EXPECT_EQ(refine_bracket(c.crossover_start, c.crossover_start_bracket, 1.15, with_failed).state,
            BracketState::midpoint_failed);
  EXPECT_EQ(rates_to_add(c, 1.15, with_failed).size(), 1u);
}

TEST(Refinement, BisectionRoundsIsTheCeilingOfTheLogOfTheLogRatio) {
  EXPECT_EQ(bisection_rounds(1.1, 1.15), 0u);
  EXPECT_EQ(bisection_rounds(1.15 * 1.15, 1.15), 1u);  // exactly one halving
  EXPECT_EQ(bisection_rounds(1.15 * 1.15 * 1.001, 1.15), 2u);
  EXPECT_EQ(bisection_rounds(10.0, 1.15), 5u);
  EXPECT_EQ(bisection_rounds(2.0, 1.15), 3u);  // ln 2 / ln 1.15 = 4.96
}

namespace {

/// A finished run whose ring broke (2 fragments, one spanning) or did not (1, spanning).
RunRecord record_of(const SweepPoint& point, bool broken) {
  RunRecord r;
  r.point = point;
  FragmentSummary& f = r.summary.fragments;
  f.total = broken ? 2 : 1;
  f.spanning = 1;
  f.fraction_spanning = 1.0;
  f.S = 1.0;
  return r;
}

/// Realisation z breaks at rates ≥ threshold · (1 + z): a known ε̇_c between the thresholds.
void finish_all(const SweepPlan& plan, CampaignRuns& runs, double threshold) {
  for (const SweepPoint& p : plan.points)
    if (!runs.finished.count(p.run_id))
      runs.add(record_of(p, p.rate >= threshold * static_cast<double>(1 + p.realization)));
}

SweepPlan small_plan(std::size_t max_rounds) {
  SweepPlan plan;
  plan.method = "dem";
  plan.thicknesses = {0.1, 0.3};
  plan.rates = {0.001, 0.1, 10.0};
  plan.realizations = 2;
  plan.base_seed = 7;
  for (std::size_t t = 0; t < 2; ++t)
    for (std::size_t q = 0; q < 3; ++q)
      for (std::size_t z = 0; z < 2; ++z) {
        SweepPoint p;
        p.run_id = plan.points.size();
        p.thickness_index = t;
        p.rate_index = q;
        p.realization = z;
        p.thickness = plan.thicknesses[t];
        p.rate = plan.rates[q];
        p.seed = plan.base_seed + z;
        plan.points.push_back(p);
      }
  plan.refine = true;
  plan.rate_resolution = 1.5;
  plan.refine_max_rounds = max_rounds;
  plan.added.assign(2, {});
  return plan;
}

}  // namespace

TEST(Refinement, APlanGrowsByWholeRoundsOfEveryRealisationOnceEveryRunIsDone) {
  SweepPlan plan = small_plan(3);
  CampaignRuns runs;
  // Nothing is added while a run of the plan has not ended.
  finish_all(plan, runs, 0.02);
  runs.finished.erase(plan.points.back().run_id);
  EXPECT_FALSE(add_refinement_round(plan, runs));
  EXPECT_EQ(plan.rounds, 0u);
  // A failed run counts as done.
  FailedRun failed;
  failed.point = plan.points.back();
  runs.add(failed);
  ASSERT_TRUE(add_refinement_round(plan, runs));
  EXPECT_EQ(plan.rounds, 1u);
  // ε̇_c (fraction broken rises to 1/2 between 0.001 and 0.1 at both thicknesses): √(10⁻⁴) = 0.01
  // added at each thickness, for both realisations, with the grid's seeds, after the grid.
  ASSERT_EQ(plan.points.size(), plan.grid_runs() + 4);
  for (std::size_t t = 0; t < 2; ++t) {
    ASSERT_EQ(plan.added[t].size(), 1u);
    EXPECT_DOUBLE_EQ(plan.added[t][0].rate, 0.01);
    EXPECT_EQ(plan.added[t][0].round, 1u);
    EXPECT_EQ(plan.n_rates(t), 4u);
    EXPECT_EQ(plan.rate_order(t), (std::vector<std::size_t>{0, 3, 1, 2}));
    for (std::size_t z = 0; z < 2; ++z) {
      const SweepPoint& p = plan.points[plan.run_id(t, 3, z)];
      EXPECT_EQ(p.thickness_index, t);
      EXPECT_EQ(p.rate_index, 3u);
      EXPECT_EQ(p.realization, z);
      EXPECT_EQ(p.seed, plan.base_seed + z) << "the same lattices as the grid";
      EXPECT_EQ(p.rate, plan.rate(t, 3));
      EXPECT_FALSE(plan.keeps_state(p)) << "kept states are the grid's";
    }
  }
  // Until the new runs are done, no further round.
  EXPECT_FALSE(add_refinement_round(plan, runs));

  // Rebuilding from the same finished runs gives the same plan (a resumed campaign, any rank).
  finish_all(plan, runs, 0.02);
  SweepPlan forward = plan;
  while (add_refinement_round(forward, runs)) finish_all(forward, runs, 0.02);
  ASSERT_EQ(forward.rounds, 3u) << "sweep.refine_max_rounds caps the rounds";
  SweepPlan rebuilt = small_plan(3);
  while (add_refinement_round(rebuilt, runs)) {
  }
  ASSERT_EQ(rebuilt.points.size(), forward.points.size());
  for (std::size_t k = 0; k < rebuilt.points.size(); ++k) {
    EXPECT_EQ(rebuilt.points[k].rate, forward.points[k].rate) << k;  // bit for bit
    EXPECT_EQ(rebuilt.points[k].thickness_index, forward.points[k].thickness_index) << k;
    EXPECT_EQ(rebuilt.points[k].rate_index, forward.points[k].rate_index) << k;
  }
  // ε̇_c is where the mean of the two realisations' indicators reaches 1/2: at the first
  // threshold, 0.02; after 3 rounds from a bracket of 100 the bracket is 100^(1/8) = 1.78 wide.
  const ThicknessResponse response = thickness_response(forward, 0, runs);
  const CharacteristicRates c = characteristic_rates(response.rates, response.points);
  EXPECT_NEAR(c.breakup_bracket.upper / c.breakup_bracket.lower, std::pow(100.0, 1.0 / 8), 1e-9);
  EXPECT_GE(0.02, c.breakup_bracket.lower);
  EXPECT_LE(0.02, c.breakup_bracket.upper);
}

namespace {

/// `n` realisations with a breakup threshold each, log-normal around ε̇ = 0.05 (σ = 0.5 in ln,
/// fixed seed), sampled on a log grid of 41 rates over [0.005, 0.5]: runs[k][z] says whether
/// realisation z breaks at rates[k].
struct SyntheticEnsemble {
  std::vector<double> rates;
  std::vector<std::vector<FragmentSummary>> runs;
};

SyntheticEnsemble synthetic_ensemble(std::size_t n, std::uint64_t seed) {
  SyntheticEnsemble e;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<double> threshold(n);
  for (double& r : threshold) r = 0.05 * std::exp(0.5 * normal(rng));
  for (int k = 0; k <= 40; ++k) e.rates.push_back(0.005 * std::pow(100.0, k / 40.0));
  for (const double rate : e.rates) {
    std::vector<FragmentSummary>& at = e.runs.emplace_back(n);
    for (std::size_t z = 0; z < n; ++z) {
      at[z].total = rate >= threshold[z] ? 2 : 1;
      at[z].spanning = 1;
      at[z].fraction_spanning = 1.0;
      at[z].S = 1.0;
    }
  }
  return e;
}

struct Estimate {
  double rate;
  RateUncertainty error;
};

Estimate breakup_with_error(const SyntheticEnsemble& e, std::size_t samples) {
  std::vector<EnsembleStatistics> points;
  std::vector<std::vector<const FragmentSummary*>> runs;
  for (const auto& at : e.runs) {
    points.push_back(ensemble_statistics(at));
    std::vector<const FragmentSummary*>& pointers = runs.emplace_back();
    for (const FragmentSummary& f : at) pointers.push_back(&f);
  }
  const CharacteristicRates c = characteristic_rates(e.rates, points);
  return {c.breakup.value(), bootstrap_characteristic_rates(e.rates, runs, samples, 5).breakup};
}

}  // namespace

TEST(Refinement, BootstrapIntervalHoldsTheEstimateAndNarrowsWithMoreRealisations) {
  const Estimate few = breakup_with_error(synthetic_ensemble(8, 11), 400);
  const Estimate many = breakup_with_error(synthetic_ensemble(128, 11), 400);
  for (const Estimate* e : {&few, &many}) {
    EXPECT_EQ(e->error.samples, 400u);
    EXPECT_GE(e->error.bracketed, 390u) << "the grid brackets ε̇_c in (almost) every replicate";
    EXPECT_LE(e->error.low, e->rate);
    EXPECT_GE(e->error.high, e->rate);
    EXPECT_GT(e->error.standard_error, 0.0);
  }
  // The median of the thresholds is estimated with an error ∝ 1/√n: 16× the realisations, a 4×
  // narrower interval. Asserted at 2× (the bootstrap's own scatter with 400 replicates and the
  // discreteness of 8 realisations make the ratio uncertain by tens of per cent).
  const double few_width = few.error.high - few.error.low;
  const double many_width = many.error.high - many.error.low;
  EXPECT_LT(many_width, 0.5 * few_width) << few_width << " " << many_width;
  EXPECT_LT(many.error.standard_error, 0.5 * few.error.standard_error);
  // The error of the median of a log-normal of σ = 0.5: σ_ln ≈ 1.2533 · 0.5 / √128 = 0.055, so
  // about 5.5 % of the rate; within a factor 2 (bootstrap of a step response on a grid of Δln =
  // 0.115, half a σ_ln: the interpolation coarsens the distribution).
  const double relative = many.error.standard_error / many.rate;
  EXPECT_GT(relative, 0.055 / 2);
  EXPECT_LT(relative, 0.055 * 2);
  // Deterministic: the same seed, the same interval.
  const Estimate again = breakup_with_error(synthetic_ensemble(8, 11), 400);
  EXPECT_EQ(again.error.low, few.error.low);
  EXPECT_EQ(again.error.high, few.error.high);
}

// The resolution, the switch and the cap decide which runs a campaign holds: part of its
// identity. The added rates are derived from finished runs (no key holds them), and the bootstrap
// is analysis: not part of it.
TEST(Refinement, TheResolutionIsPartOfTheCampaignIdentityTheBootstrapIsNot) {
  MethodRegistry methods;
  Method toy;
  toy.name = "toy";
  methods.add(toy);
  const ParameterRegistry registry = ringfrag::app::program_parameters(methods);
  const CampaignIdentity identity = campaign_identity(Config(registry), methods.find("toy"));
  const auto has = [&](const std::string& key) {
    return std::any_of(identity.begin(), identity.end(),
                       [&](const auto& entry) { return entry.first == key; });
  };
  EXPECT_TRUE(has("sweep.refine"));
  EXPECT_TRUE(has("sweep.rate_resolution"));
  EXPECT_TRUE(has("sweep.refine_max_rounds"));
  EXPECT_FALSE(has("analysis.rate_bootstrap_samples"));
}

// Realisations that agree at every rate: every replicate gives the same rate, so the bootstrap
// error is exactly 0 and the interval is the estimate (the bracket is then all the uncertainty).
TEST(Refinement, BootstrapOfAgreeingRealisationsHasNoSpread) {
  const std::vector<double> rates = {0.01, 0.1, 1.0};
  std::vector<std::vector<FragmentSummary>> runs(3, std::vector<FragmentSummary>(5));
  for (std::size_t k = 0; k < 3; ++k)
    for (FragmentSummary& f : runs[k]) {
      f.total = k >= 1 ? 2 : 1;
      f.spanning = 1;
      f.fraction_spanning = 1.0;
      f.S = 1.0;
    }
  std::vector<std::vector<const FragmentSummary*>> pointers(3);
  for (std::size_t k = 0; k < 3; ++k)
    for (const FragmentSummary& f : runs[k]) pointers[k].push_back(&f);
  const RateUncertainty u = bootstrap_characteristic_rates(rates, pointers, 50, 3).breakup;
  EXPECT_EQ(u.bracketed, 50u);
  EXPECT_EQ(u.standard_error, 0.0);
  EXPECT_EQ(u.low, u.high);
  EXPECT_NEAR(u.low, std::sqrt(0.01 * 0.1), 1e-15);  // 0 → 1 at the next rate: half-way in ln
  // Without realisations a rate has no error at all.
  const std::vector<std::vector<const FragmentSummary*>> none(3);
  EXPECT_EQ(bootstrap_characteristic_rates(rates, none, 50, 3).breakup.bracketed, 0u);
  EXPECT_TRUE(std::isnan(bootstrap_characteristic_rates(rates, none, 50, 3).breakup.low));
}
