// SPDX-License-Identifier: GPL-3.0-or-later
// The regimes of docs/reproduction.md with the FEM on the small thin ring (R = 30, ΔR/R = 0.1, two
// seeds): no breakup below a threshold rate, spanning segments whose number grows with the rate,
// non-spanning pieces and powder, then shattering. Rates from the scan in docs/fem.md
// ("Phenomenology").
#include <gtest/gtest.h>

#include <iostream>
#include <map>

#include "ringfrag/fem/fem_method.hpp"
#include "support/regime_outcome.hpp"

using namespace ringfrag;

namespace {

using Outcome = ringfrag::testing::RegimeOutcome;

/// Means over 2 lattice seeds at one normalised rate.
Outcome run_rate(double rate) {
  return ringfrag::testing::mean_outcome(fem::fem_method(), rate, 2);
}

}  // namespace

TEST(FemPhenomenology, ThinRingGoesThroughTheRegimes) {
  std::map<double, Outcome> r;
  for (double rate : {0.0015, 0.003, 0.01, 0.05, 0.3}) r[rate] = run_rate(rate);
  // Below the threshold (between 0.0015 and 0.002 on these lattices) the ring only oscillates.
  EXPECT_EQ(r[0.0015].fragments, 1.0);
  // Segmentation: spanning pieces hold most of the mass, more of them at a higher rate.
  EXPECT_GE(r[0.003].spanning, 10.0);
  EXPECT_GT(r[0.003].fraction_spanning, 0.8);
  EXPECT_GT(r[0.01].spanning, r[0.003].spanning);
  // Non-spanning pieces and powder appear; spanning segments get fewer again.
  EXPECT_GT(r[0.01].fragments - r[0.01].spanning, 20.0);
  EXPECT_LT(r[0.05].spanning, r[0.01].spanning);
  EXPECT_GT(r[0.05].fraction_powder, 0.2);
  // Shattered: nothing spans, nearly everything is powder.
  EXPECT_EQ(r[0.3].spanning, 0.0);
  EXPECT_GT(r[0.3].fraction_powder, 0.95);
}
