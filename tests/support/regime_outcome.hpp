// SPDX-License-Identifier: GPL-3.0-or-later
// For the phenomenology tests of both solvers: the mean fragment numbers and mass fractions of a
// few runs at one rate, from their summary.json documents (the keys both methods share).
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/parameters.hpp"

namespace ringfrag::testing {

struct RegimeOutcome {
  double fragments = 0, spanning = 0, fraction_spanning = 0, fraction_powder = 0;
};

/// Runs the ring R = 30, ΔR/R = 0.1 at normalised `rate` for lattice seeds 1..seeds with
/// `run(config)` (which returns the run's summary) and averages. Every run must keep its
/// energy balance below 1 % (fragmenting runs of both methods stay below a few 1e-3).
inline RegimeOutcome mean_outcome(const ParameterRegistry& registry, double rate, int seeds,
                                  const std::function<nlohmann::json(const Config&)>& run) {
  RegimeOutcome mean;
  for (int seed = 1; seed <= seeds; ++seed) {
    const Config config = load_config(registry, std::nullopt,
                                      {"ring.R=30", "ring.thickness=0.1", "lattice.seed=" + std::to_string(seed),
                                       "load.strain_rate=" + std::to_string(rate), "run.snapshots=0"});
    const nlohmann::json s = run(config);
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

}  // namespace ringfrag::testing
