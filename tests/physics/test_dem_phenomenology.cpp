// SPDX-License-Identifier: GPL-3.0-or-later
// The regimes of SPEC §1 on the small thin ring (R = 30, ΔR/R = 0.1, three seeds): no breakup
// below a threshold rate, spanning segments whose number grows with the rate, then non-spanning
// pieces, then mostly powder. The rates were found by scanning (docs/dem.md, "Phenomenology").
#include <gtest/gtest.h>

#include <iostream>
#include <map>

#include "ringfrag/common/parameters.hpp"
#include "ringfrag/dem/dem_run.hpp"

using namespace ringfrag;

namespace {

struct Outcome {
  double fragments = 0, spanning = 0, fraction_spanning = 0, fraction_powder = 0;
};

/// Means over three lattice seeds at one normalised rate.
Outcome run_rate(double rate) {
  ParameterRegistry registry;
  declare_mesh_parameters(registry);
  declare_run_parameters(registry);
  dem::declare_dem_parameters(registry);
  Outcome mean;
  const int seeds = 3;
  for (int seed = 1; seed <= seeds; ++seed) {
    const Config config = load_config(registry, std::nullopt,
                                      {"ring.R=30", "ring.thickness=0.1", "lattice.seed=" + std::to_string(seed),
                                       "load.strain_rate=" + std::to_string(rate), "run.snapshots=0"});
    dem::DemRunOptions options;
    options.write_files = false;
    options.timing_table = false;
    const nlohmann::json s = dem::run_dem(config, "", options);
    EXPECT_LT(s["energy"]["balance_error"].get<double>(), 0.01) << "rate " << rate;
    mean.fragments += s["fragments"]["total"].get<double>() / seeds;
    mean.spanning += s["fragments"]["spanning"].get<double>() / seeds;
    mean.fraction_spanning += s["mass_fraction"]["spanning"].get<double>() / seeds;
    mean.fraction_powder += s["mass_fraction"]["powder"].get<double>() / seeds;
  }
  std::cout << "rate " << rate << ": fragments " << mean.fragments << ", spanning " << mean.spanning
            << ", spanning mass " << mean.fraction_spanning << ", powder mass " << mean.fraction_powder << "\n";
  return mean;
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
