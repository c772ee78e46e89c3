// SPDX-License-Identifier: GPL-3.0-or-later
// The DEM as a registered method (common/method.hpp).
#pragma once

#include "ringfrag/common/method.hpp"

namespace ringfrag::dem {

/// "dem": the polygon–beam model; its campaign preparation measures the lattice's wave speed once.
Method dem_method();

}  // namespace ringfrag::dem
