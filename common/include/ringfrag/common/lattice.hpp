// SPDX-License-Identifier: GPL-3.0-or-later
// Generator points of the Voronoi tessellation (docs/mesh.md), density one point per l0².
#pragma once

#include <cstdint>
#include <vector>

#include "ringfrag/common/polygon.hpp"

namespace ringfrag {

/// The generator lattice (lattice.type): a disordered square lattice, or a Poisson process.
enum class LatticeType { vectorizable, poisson };

/// Points covering the square [−h, h)², h = half_width [l0], visited grid cell by grid cell
/// (row-major, so neighbouring indices are neighbours in space).
/// - vectorizable: one point per unit grid cell, uniform in its centred sub-square of side b;
/// - poisson: a Poisson(1) number of points per unit grid cell, each uniform in the cell —
///   a homogeneous Poisson process of density 1.
/// Random numbers: std::mt19937_64 (fully specified by the C++ standard) turned into doubles
/// with our own 53-bit conversion, so the same seed gives the same points on every machine.
std::vector<Vec2> generate_lattice(LatticeType type, double disorder, std::uint64_t seed,
                                   int half_width);

}  // namespace ringfrag
