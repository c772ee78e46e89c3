// SPDX-License-Identifier: GPL-3.0-or-later
// The finite element mesh of the shared Voronoi cells (docs/fem.md): gmsh meshes every cell with
// triangles, conformingly along the edges two cells share (one gmsh curve per shared edge, so
// both sides get the same nodes); the nodes are then duplicated per cell, so that each cell is
// an island and the cells hold together only through the cohesive interfaces. The interface
// integration points across every link are found from the shared curves — by topology, not by
// a geometric search — once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "ringfrag/common/ring_mesh.hpp"

namespace ringfrag::fem {

/// One nodal integration point of a cohesive interface: the two copies (node_a in the link's
/// cell_a, node_b in cell_b) of one gmsh node on the shared edge. The interface tangent there
/// is taken along the edge from the pair (prev_a, prev_b) to the pair (next_a, next_b), the
/// neighbouring points on the edge (the point itself at the edge's ends).
struct CohesivePoint {
  int link = -1;  ///< index into RingMesh::links
  int node_a = -1, node_b = -1;
  int prev_a = -1, prev_b = -1;
  int next_a = -1, next_b = -1;
  double weight = 0.0;       ///< tributary length [l0] (trapezoidal rule: the weights of a link
                             ///< sum to the length of its meshed edge, which differs from
                             ///< Link::length where a neighbouring short edge collapsed)
  double normal_sign = 1.0;  ///< n = normal_sign · (−s_y, s_x) points from cell_a into cell_b;
                             ///< 0 for the single point of a point link (see link_has_interface)
};

struct FemMesh {
  // Nodes (duplicated per cell): reference position [l0] and cell. The nodes of cell c are
  // [cell_node_offset[c], cell_node_offset[c+1]), so a contiguous range of cells owns a
  // contiguous range of nodes (this is how the cells are shared out over MPI ranks).
  std::vector<double> node_x, node_y;
  std::vector<int> node_cell;
  std::vector<std::size_t> cell_node_offset;
  // Linear triangles, counter-clockwise, grouped by cell like the nodes.
  std::vector<int> triangle_nodes;  ///< 3 per triangle
  std::vector<int> triangle_cell;
  std::vector<std::size_t> cell_triangle_offset;
  // Cohesive integration points, grouped by link: points of link l are
  // [link_point_offset[l], link_point_offset[l+1]).
  std::vector<CohesivePoint> points;
  std::vector<std::size_t> link_point_offset;
  /// 1 for every link (kept for layouts that may drop links). A link whose shared edge was
  /// shorter than min_edge collapsed to a shared corner and is a *point link*: one cohesive
  /// point (normal_sign = 0) pairing the two copies of that corner, weight = the original edge
  /// length, evaluated with an isotropic opening |x_b − x_a| (there is no edge to give a frame).
  std::vector<std::uint8_t> link_has_interface;
  double element_size = 0.0;  ///< target element size h = l0 / elements_per_edge [l0]

  std::size_t n_nodes() const { return node_cell.size(); }
  std::size_t n_triangles() const { return triangle_cell.size(); }
  std::size_t n_cells() const { return cell_node_offset.empty() ? 0 : cell_node_offset.size() - 1; }
};

/// Meshes the cells of `mesh` with gmsh: each edge of length L gets max(1, round(L·n)) element
/// edges, n = elements_per_edge (≥ 1), and the interior a target size 1/n. Cell edges shorter
/// than `min_edge` [l0] are collapsed first (their end points merged): the Voronoi tessellation
/// has edges of any length, and a short one would force elements of its size and a time step
/// as small (one edge of 10⁻³ l0 set dt = 10⁻³ instead of 1.6·10⁻²). Deterministic (one gmsh
/// thread); throws ConfigError naming fem.elements_per_edge / fem.min_edge for bad values and
/// std::runtime_error when gmsh fails.
FemMesh build_fem_mesh(const RingMesh& mesh, int elements_per_edge, double min_edge = 0.1);

}  // namespace ringfrag::fem
