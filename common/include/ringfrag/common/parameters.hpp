// SPDX-License-Identifier: GPL-3.0-or-later
// Declarations of the parameters owned by common/ (ring, lattice, mesh, output).
#pragma once

#include "ringfrag/common/config.hpp"

namespace ringfrag {

/// ring.R, ring.thickness, lattice.type, lattice.disorder, lattice.seed, mesh.min_area.
void declare_mesh_parameters(ParameterRegistry& registry);

}  // namespace ringfrag
