// SPDX-License-Identifier: GPL-3.0-or-later
// The FEM as a material for the shared material probe (common/material_probe.hpp): the
// linearised cohesive FEM of a strip (small-strain stiffness of the linear triangles plus the
// interfaces' elastic branch, K in the normal and β²K in the tangential direction, the same
// nodes and weights as FemModel), and the pulled strip run by FemModel itself.
#pragma once

#include <mpi.h>

#include "ringfrag/common/material_probe.hpp"
#include "ringfrag/fem/fem_parameters.hpp"

namespace ringfrag::fem {

/// The FEM's ElasticSample (two DoFs per node, interleaved x, y; each rank assembles a share
/// of the elements and interface points) and PullSample (collective over `communicator`).
MaterialModel fem_material_model(const FemParameters& parameters,
                                 MPI_Comm communicator = MPI_COMM_WORLD);

}  // namespace ringfrag::fem
