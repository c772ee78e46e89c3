// SPDX-License-Identifier: GPL-3.0-or-later
// The files of a comparison (docs/compare.md): DIR/comparison.json, DIR/comparison.md and the
// overlay plots, and the side-by-side table of single runs (`compare --point`).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/compare/comparison.hpp"
#include "ringfrag/compare/pictures.hpp"

namespace ringfrag::compare {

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
