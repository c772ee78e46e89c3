// SPDX-License-Identifier: GPL-3.0-or-later
// The FEM as a registered method (common/method.hpp).
#pragma once

#include "ringfrag/common/method.hpp"

namespace ringfrag::fem {

/// "fem": the explicit cohesive FEM; its campaign preparation measures the strip wave speed once.
Method fem_method();

}  // namespace ringfrag::fem
