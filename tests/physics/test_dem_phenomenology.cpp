// SPDX-License-Identifier: GPL-3.0-or-later
// The regimes of the reference study on the small thin ring (R = 30, ΔR/R = 0.1, three seeds): no
// breakup below a threshold rate, spanning segments whose number grows with the rate, then
// non-spanning pieces, then powder. The rates come from the reference campaign at R = 30
// (docs/reproduction.md) and single runs (docs/dem.md, "Late breaks, damping and the end of a
// run").
#include <gtest/gtest.h>

#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "ringfrag/dem/dem_method.hpp"
#include "support/regime_outcome.hpp"

using namespace ringfrag;

namespace {

using Outcome = ringfrag::testing::RegimeOutcome;

/// Means over 3 lattice seeds at one normalised rate.
Outcome run_rate(double rate) {
  return ringfrag::testing::mean_outcome(dem::dem_method(), rate, 3);
}

}  // namespace

TEST(DemPhenomenology, ThinRingGoesThroughTheRegimes) {
  // The defaults (homogeneous expansion, Weibull thresholds of modulus 10). Measured means over
  // the three seeds: one piece at 0.001; 15 fragments (13.3 spanning, spanning mass 0.999) at
  // 0.003; 29 (25.7) at 0.01; 106 (65, 0.87) at 0.05; at 0.1, above ε̇_sc and ε̇_f of this ring
  // (0.079, 0.12 in docs/campaigns/reference_r30), 306 fragments, 7.7 spanning, spanning mass
  // 0.058, powder mass 0.15; at 3 every cell apart (powder mass 1). Bounds between the regimes.
  std::map<double, Outcome> r;
  for (double rate : {0.001, 0.003, 0.01, 0.05, 0.1, 3.0}) r[rate] = run_rate(rate);
  // Below the threshold (≈ 0.0018 on these lattices) the ring only oscillates.
  EXPECT_EQ(r[0.001].fragments, 1.0);
  // Segmentation: the ring falls into spanning pieces that hold most of the mass, more of
  // them at higher rates (Mott/Grady: spacing shrinks with the rate).
  EXPECT_GE(r[0.003].spanning, 5.0);
  EXPECT_GT(r[0.003].fraction_spanning, 0.7);
  EXPECT_GT(r[0.01].spanning, r[0.003].spanning);
  EXPECT_GT(r[0.05].spanning, r[0.01].spanning);
  // Crossover and 2D fragmentation: non-spanning pieces take over the mass, before the powder
  // does.
  EXPECT_LT(r[0.1].fraction_spanning, 0.3);
  EXPECT_LT(r[0.1].spanning, r[0.05].spanning);
  EXPECT_LT(r[0.1].fraction_powder, 0.5);
  // Shattering, complete: (nearly) all the mass is powder (single cells).
  EXPECT_GT(r[3.0].fraction_powder, 0.95);
}

TEST(DemPhenomenology, VerletFragmentsTheRingLikeGear) {
  // The same small thick ring (R = 16, ΔR/R = 0.3, seeds 1–3) with gear6 and with verlet at its
  // 6.45× larger step: the statistics must agree within their seed-to-seed scatter. Measured
  // (docs/dem.md): rate 0.03 fragments 140.0 vs 133.0, spanning mass 0.274 vs 0.330; rate 0.3
  // 277.7 vs 281.0, 0.024 vs 0.024. Bounds: 15 % on the fragment count and 0.1 on the spanning
  // mass fraction, about the scatter between seeds of one run (≈ 8 % and ≈ 0.09 at rate 0.03).
  for (double rate : {0.03, 0.3}) {
    const std::vector<std::string> ring = {"ring.R=16", "ring.thickness=0.3"};
    auto with = [&](const std::string& integrator) {
      std::vector<std::string> settings = ring;
      settings.push_back("run.integrator=" + integrator);
      return ringfrag::testing::mean_outcome(dem::dem_method(), rate, 3, settings);
    };
    const Outcome gear = with("gear6"), verlet = with("verlet");
    EXPECT_NEAR(verlet.fragments, gear.fragments, 0.15 * gear.fragments) << "rate " << rate;
    EXPECT_NEAR(verlet.fraction_spanning, gear.fraction_spanning, 0.1) << "rate " << rate;
  }
}

TEST(DemPhenomenology, DampedFragmentsStopBreakingAndTheRunEndsByTheQuietRule) {
  // The default ring at rate 0.004, seed 1 (docs/dem.md, "Late breaks, damping and the end of a
  // run"). Undamped, the ringing fragments keep breaking: 23 % of the breaks after 2 R/v_e, the
  // last at 11.5, the quiet rule ends the run at 12.4. With the default beam damping the
  // breaks stop: 3.3 % late, last at 2.6, the run ends by the quiet rule, and 17 of its 21
  // fragments span the ring. Bounds halfway between the two measured behaviours.
  ParameterRegistry registry;
  declare_mesh_parameters(registry);
  declare_run_parameters(registry);
  dem::dem_method().declare_parameters(registry);
  RunControl control;
  control.keep_outputs = false;
  control.communicator = Communicator::self;
  auto run = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> settings = {"ring.R=30", "ring.thickness=0.1", "lattice.seed=1",
                                         "load.strain_rate=0.004", "run.snapshots=0"};
    settings.insert(settings.end(), extra.begin(), extra.end());
    return dem::dem_method().run(load_config(registry, std::nullopt, settings), control).summary;
  };
  const RunSummary damped = run({});
  const RunSummary undamped = run({"beam.damping=0"});
  ASSERT_TRUE(damped.breaks && undamped.breaks);
  std::cout << "undamped: late " << undamped.breaks->late_break_fraction << ", last break "
            << undamped.breaks->last_break_time << ", end " << undamped.t_end_normalized
            << "; damped: late " << damped.breaks->late_break_fraction << ", last break "
            << damped.breaks->last_break_time << ", end " << damped.t_end_normalized << ", "
            << damped.fragments.spanning << " of " << damped.fragments.total << " spanning\n";
  EXPECT_GT(undamped.breaks->late_break_fraction, 0.13);
  EXPECT_GT(undamped.t_end_normalized, 9.0);
  EXPECT_EQ(damped.end_reason, "quiet");
  EXPECT_LT(damped.breaks->late_break_fraction, 0.13);
  EXPECT_LT(damped.t_end_normalized, 9.0);
  EXPECT_GT(static_cast<double>(damped.fragments.spanning),
            0.7 * static_cast<double>(damped.fragments.total));
}
