// SPDX-License-Identifier: GPL-3.0-or-later
// A mesh the FEM tests build by hand: a bar one cell wide of convex quadrilaterals.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "ringfrag/common/polygon.hpp"
#include "ringfrag/common/ring_mesh.hpp"

namespace ringfrag::testing {

/// A chain of convex quadrilateral cells side by side along x (a bar one cell wide): the
/// interface k runs from (x_k + s_k, 0) to (x_k − s_k, 1), so the interfaces are tilted; with
/// tilt 0 the cells are the unit squares [k, k + 1] × [0, 1].
inline RingMesh chain_mesh(int n_cells, double tilt, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-tilt, tilt);
  std::vector<double> s(static_cast<std::size_t>(n_cells) + 1, 0.0);
  for (int k = 1; k < n_cells; ++k) s[static_cast<std::size_t>(k)] = u(rng);
  RingMesh m;
  m.vertex_offset.assign(1, 0);
  for (int c = 0; c < n_cells; ++c) {
    const auto k = static_cast<std::size_t>(c);
    const Vec2 v[4] = {
        {c + s[k], 0.0}, {c + 1 + s[k + 1], 0.0}, {c + 1 - s[k + 1], 1.0}, {c - s[k], 1.0}};
    m.vertices.insert(m.vertices.end(), v, v + 4);
    m.vertex_offset.push_back(m.vertices.size());
    const PolygonMoments pm = polygon_moments(v, 4);
    m.area.push_back(pm.area);
    m.centroid.push_back(pm.centroid);
    m.polar_moment.push_back(pm.polar_moment);
    m.on_inner_surface.push_back(c == 0);
    m.on_outer_surface.push_back(c == n_cells - 1);
    m.generator.push_back(pm.centroid);
    m.area_kept += pm.area;
    if (c > 0) {
      Link l;
      l.cell_a = c - 1;
      l.cell_b = c;
      l.edge_begin = v[0];
      l.edge_end = v[3];
      l.length = norm(v[3] - v[0]);
      m.links.push_back(l);
    }
  }
  m.area_clipped = m.area_ring = m.area_kept;
  return m;
}

}  // namespace ringfrag::testing
