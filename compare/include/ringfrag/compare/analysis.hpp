// SPDX-License-Identifier: GPL-3.0-or-later
// Campaign analysis (SPEC §5): statistics per grid point, fits, characteristic rates, the
// phase diagram, tables and plots — recomputed from the finished runs of a sweep directory
// without simulating anything (also for a sweep that is only partly done).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "ringfrag/common/config.hpp"

namespace ringfrag::compare {

/// Reads DIR/sweep.toml (with `parameters`, the registry of the program that ran the campaign) and the finished runs (journals and store.h5), writes DIR/summary.json,
/// DIR/tables/*.csv and DIR/plots/*.png, and returns the summary. Throws ConfigError("dir", …)
/// when DIR holds no campaign.
nlohmann::json analyze_campaign(const std::string& dir, const ParameterRegistry& parameters);

}  // namespace ringfrag::compare
