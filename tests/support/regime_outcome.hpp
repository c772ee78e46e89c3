// SPDX-License-Identifier: GPL-3.0-or-later
// For the phenomenology tests of both solvers: the mean fragment numbers and mass fractions of a
// few runs at one rate, from their typed run summaries (the fields both methods share).
#pragma once

#include <gtest/gtest.h>

#include <iostream>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/common/parameters.hpp"
#include "ringfrag/common/run_result.hpp"

namespace ringfrag::testing {

struct RegimeOutcome {
  double fragments = 0, spanning = 0, fraction_spanning = 0, fraction_powder = 0;
};

/// Runs the ring R = 30, ΔR/R = 0.1 at normalised `rate` for lattice seeds 1..seeds with the
/// registered `method` (on this process alone, no outputs kept) and averages; `extra` "key=value"
/// settings come last and override these. Every run must keep its energy balance below 1 %
/// (fragmenting runs of both methods stay below a few 1e-3).
inline RegimeOutcome mean_outcome(const Method& method, double rate, int seeds,
                                  const std::vector<std::string>& extra = {}) {
  ParameterRegistry registry;
  declare_mesh_parameters(registry);
  declare_run_parameters(registry);
  method.declare_parameters(registry);
  RunControl control;
  control.keep_outputs = false;
  control.communicator = Communicator::self;
  RegimeOutcome mean;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::vector<std::string> settings = {
        "ring.R=30", "ring.thickness=0.1", "lattice.seed=" + std::to_string(seed),
        "load.strain_rate=" + std::to_string(rate), "run.snapshots=0"};
    settings.insert(settings.end(), extra.begin(), extra.end());
    const Config config = load_config(registry, std::nullopt, settings);
    const RunSummary s = method.run(config, control).summary;
    EXPECT_LT(s.energy.balance_error, 0.01) << "rate " << rate;
    mean.fragments += static_cast<double>(s.fragments.total) / seeds;
    mean.spanning += static_cast<double>(s.fragments.spanning) / seeds;
    mean.fraction_spanning += s.fragments.fraction_spanning / seeds;
    mean.fraction_powder += s.fragments.fraction_powder / seeds;
  }
  for (const auto& setting : extra) std::cout << setting << " ";
  std::cout << "rate " << rate << ": fragments " << mean.fragments << ", spanning " << mean.spanning
            << ", spanning mass " << mean.fraction_spanning << ", powder mass "
            << mean.fraction_powder << "\n";
  return mean;
}

}  // namespace ringfrag::testing
