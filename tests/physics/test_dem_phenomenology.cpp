// SPDX-License-Identifier: GPL-3.0-or-later
// The regimes of SPEC §1 on the small thin ring (R = 30, ΔR/R = 0.1, three seeds): no breakup
// below a threshold rate, spanning segments whose number grows with the rate, then non-spanning
// pieces, then mostly powder. The rates were found by scanning (docs/dem.md, "Phenomenology").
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
  std::map<double, Outcome> r;
  for (double rate : {0.001, 0.003, 0.01, 0.05, 1.0, 3.0}) r[rate] = run_rate(rate);
  // Below the threshold (≈ 0.0017 on these lattices) the ring only oscillates.
  EXPECT_EQ(r[0.001].fragments, 1.0);
  // Segmentation: the ring falls into spanning pieces that hold most of the mass, more of
  // them at higher rates (Mott/Grady: spacing shrinks with the rate).
  EXPECT_GE(r[0.003].spanning, 5.0);
  EXPECT_GT(r[0.003].fraction_spanning, 0.7);
  EXPECT_GT(r[0.01].spanning, r[0.003].spanning);
  EXPECT_GT(r[0.05].spanning, r[0.01].spanning);
  // Crossover and 2D fragmentation: non-spanning pieces take over the mass.
  EXPECT_LT(r[1.0].fraction_spanning, 0.3);
  EXPECT_LT(r[1.0].spanning, r[0.05].spanning);
  // Shattering: most of the mass is powder (single cells).
  EXPECT_GT(r[3.0].fraction_powder, 0.5);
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
