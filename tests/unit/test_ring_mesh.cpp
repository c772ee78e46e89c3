// SPDX-License-Identifier: GPL-3.0-or-later
// The shared Voronoi ring mesh (docs/mesh.md) against geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <set>
#include <string>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/ring_mesh.hpp"

using namespace ringfrag;

namespace {

MeshParameters params(double R, double thickness, std::uint64_t seed = 1,
                      LatticeType type = LatticeType::vectorizable) {
  MeshParameters p;
  p.outer_radius = R;
  p.thickness = thickness;
  p.seed = seed;
  p.lattice = type;
  return p;
}

/// Distance from point x to the segment [a, b].
double segment_distance(Vec2 x, Vec2 a, Vec2 b) {
  const Vec2 d = b - a;
  const double t = std::clamp(dot(x - a, d) / dot(d, d), 0.0, 1.0);
  return norm(x - (a + t * d));
}

double boundary_distance(const RingMesh& m, std::size_t c, Vec2 x) {
  const Vec2* v = m.cell_vertices(c);
  const std::size_t n = m.vertex_count(c);
  double best = 1e300;
  for (std::size_t k = 0; k < n; ++k)
    best = std::min(best, segment_distance(x, v[k], v[(k + 1) % n]));
  return best;
}

/// True if the cell has an edge with both ends on the circle of the given radius.
bool has_edge_on_circle(const RingMesh& m, std::size_t c, double radius) {
  const Vec2* v = m.cell_vertices(c);
  const std::size_t n = m.vertex_count(c);
  for (std::size_t k = 0; k < n; ++k)
    if (std::abs(norm(v[k]) - radius) < 1e-9 && std::abs(norm(v[(k + 1) % n]) - radius) < 1e-9)
      return true;
  return false;
}

class RingMeshCases : public ::testing::TestWithParam<MeshParameters> {};

}  // namespace

TEST_P(RingMeshCases, KeptPlusDroppedAreaTilesTheChordClippedAnnulus) {
  const MeshParameters p = GetParam();
  const RingMesh m = build_ring_mesh(p);
  const double reference = chord_annulus_area(p);
  // Independent computation (polygon through all circle crossings): only round-off differs.
  EXPECT_NEAR(m.area_kept + m.area_dropped, reference, 1e-9 * reference);
  EXPECT_NEAR(m.area_clipped, m.area_kept + m.area_dropped, 1e-12 * reference);
  double sum = 0;
  for (double a : m.area) sum += a;
  EXPECT_NEAR(sum, m.area_kept, 1e-12 * reference);
  // Each chord of length c on a circle of radius r moves a circular segment of area ≈ c³/(12 r)
  // (outer chords remove it, inner chords add it). With chords ≤ 2 l0 the total per circle is
  // at most Σ c·c²/(12 r) ≤ 2πr·4/(12r) ≈ 2.1 l0², whatever the radius.
  EXPECT_LT(std::abs(reference - m.area_ring), 2 * 2.1);
  EXPECT_LT(reference, m.area_ring + (m.inner_radius > 0 ? 2.1 : 0.0));
  for (double a : m.area) EXPECT_GE(a, p.min_area);
  EXPECT_GT(m.area_dropped_fraction(), 0.0);
  EXPECT_LT(m.area_dropped_fraction(), 0.02);
}

TEST_P(RingMeshCases, EveryCellIsConvexCounterClockwiseWithConsistentMoments) {
  const RingMesh m = build_ring_mesh(GetParam());
  for (std::size_t c = 0; c < m.n_cells(); ++c) {
    ASSERT_TRUE(is_convex_ccw(m.cell_vertices(c), m.vertex_count(c), 1e-12)) << "cell " << c;
    const auto moments = polygon_moments(m.cell_vertices(c), m.vertex_count(c));
    EXPECT_DOUBLE_EQ(moments.area, m.area[c]);
    EXPECT_GT(m.polar_moment[c], 0.0);
    // Every vertex lies within the annulus (up to round-off).
    for (std::size_t k = 0; k < m.vertex_count(c); ++k) {
      const double r = norm(m.cell_vertices(c)[k]);
      EXPECT_LE(r, m.outer_radius * (1 + 1e-12));
      if (m.inner_radius > 0) {
        EXPECT_GE(r, m.inner_radius * (1 - 1e-12) - 1e-12);
      }
    }
  }
}

TEST_P(RingMeshCases, LinksAreUniqueAndTheirEdgesLieOnBothCells) {
  const RingMesh m = build_ring_mesh(GetParam());
  std::set<std::pair<int, int>> seen;
  for (const Link& l : m.links) {
    ASSERT_LT(l.cell_a, l.cell_b);
    ASSERT_TRUE(seen.insert({l.cell_a, l.cell_b}).second) << "duplicate link";
    EXPECT_NEAR(l.length, norm(l.edge_end - l.edge_begin), 1e-14);
    EXPECT_GT(l.length, 0.0);
    for (int c : {l.cell_a, l.cell_b}) {
      // End points and the midpoint on the boundary of both cells: 1e-10 l0 allows the
      // round-off of the clipped coordinates (|x| ≤ R ~ 1e2).
      EXPECT_LT(boundary_distance(m, c, l.edge_begin), 1e-10);
      EXPECT_LT(boundary_distance(m, c, l.edge_end), 1e-10);
      EXPECT_LT(boundary_distance(m, c, 0.5 * (l.edge_begin + l.edge_end)), 1e-10);
    }
  }
  // Symmetry: the adjacency built from the links is symmetric, and each interior cell (away
  // from the surfaces) is surrounded by links: the link edges cover its whole perimeter.
  std::vector<double> covered(m.n_cells(), 0.0);
  std::map<int, std::set<int>> adjacency;
  for (const Link& l : m.links) {
    covered[l.cell_a] += l.length;
    covered[l.cell_b] += l.length;
    adjacency[l.cell_a].insert(l.cell_b);
    adjacency[l.cell_b].insert(l.cell_a);
  }
  for (const auto& [a, neighbours] : adjacency)
    for (int b : neighbours) EXPECT_TRUE(adjacency[b].count(a));
  std::size_t interior_checked = 0;
  for (std::size_t c = 0; c < m.n_cells(); ++c) {
    const double r = norm(m.centroid[c]);
    if (r > m.outer_radius - 3 || (m.inner_radius > 0 && r < m.inner_radius + 3)) continue;
    double perimeter = 0;
    for (std::size_t k = 0; k < m.vertex_count(c); ++k)
      perimeter += norm(m.cell_vertices(c)[(k + 1) % m.vertex_count(c)] - m.cell_vertices(c)[k]);
    EXPECT_NEAR(covered[c], perimeter, 1e-8) << "cell " << c;  // only sub-1e-9 edges are skipped
    ++interior_checked;
  }
  if (m.outer_radius * m.parameters.thickness > 7) {
    EXPECT_GT(interior_checked, 0u);
  }
}

TEST_P(RingMeshCases, SurfaceFlagsAreExactlyTheCellsOnTheBoundaryCircles) {
  const RingMesh m = build_ring_mesh(GetParam());
  std::size_t n_outer = 0, n_inner = 0;
  for (std::size_t c = 0; c < m.n_cells(); ++c) {
    EXPECT_EQ(bool(m.on_outer_surface[c]), has_edge_on_circle(m, c, m.outer_radius)) << c;
    if (m.inner_radius > 0) {
      EXPECT_EQ(bool(m.on_inner_surface[c]), has_edge_on_circle(m, c, m.inner_radius)) << c;
    } else {
      EXPECT_FALSE(m.on_inner_surface[c]);
    }
    n_outer += m.on_outer_surface[c];
    n_inner += m.on_inner_surface[c];
  }
  // About one surface cell per l0 of circumference (cells of size ~l0).
  const double circumference = 2 * M_PI * m.outer_radius;
  EXPECT_GT(static_cast<double>(n_outer), 0.6 * circumference);
  EXPECT_LT(static_cast<double>(n_outer), 1.6 * circumference);
  if (m.inner_radius > 0) {
    EXPECT_GT(n_inner, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(Rings, RingMeshCases,
                         ::testing::Values(params(30, 0.1), params(20, 0.5, 7), params(25, 1.0, 3),
                                           params(30, 0.2, 5, LatticeType::poisson),
                                           params(40, 0.05, 11)),
                         [](const ::testing::TestParamInfo<MeshParameters>& case_info) {
                           // A readable name: the printed bytes of the struct would include
                           // its padding.
                           const MeshParameters& p = case_info.param;
                           return "R" + std::to_string(static_cast<int>(p.outer_radius)) + "_t" +
                                  std::to_string(static_cast<int>(p.thickness * 100 + 0.5)) +
                                  "_seed" + std::to_string(p.seed) +
                                  (p.lattice == LatticeType::poisson ? "_poisson" : "");
                         });

TEST(RingMesh, MeanCellAreaAwayFromTheBoundaryIsOne) {
  // Vectorizable lattice: exactly one generator per unit grid cell, so the mean area of the
  // ~4 400 interior cells of a disc of R = 40 deviates from l0² only by the cell-area
  // fluctuations (std ≈ 0.2, error of the mean < 0.5 %): 2 % is the required bound.
  // Poisson lattice: the number of points itself fluctuates (relative 1/√N), so use three discs
  // of R = 60 (N ≈ 3·10⁴ interior cells, σ ≈ 0.7 %): 2 % is about a 3σ bound.
  struct Case {
    LatticeType type;
    double radius;
    std::vector<std::uint64_t> seeds;
  };
  for (const Case& k :
       {Case{LatticeType::vectorizable, 40, {2}}, Case{LatticeType::poisson, 60, {2, 3, 4}}}) {
    double sum = 0;
    std::size_t n = 0;
    for (std::uint64_t seed : k.seeds) {
      const RingMesh m = build_ring_mesh(params(k.radius, 1.0, seed, k.type));
      for (std::size_t c = 0; c < m.n_cells(); ++c) {
        if (norm(m.centroid[c]) > m.outer_radius - 3) continue;
        sum += m.area[c];
        ++n;
      }
    }
    EXPECT_NEAR(sum / static_cast<double>(n), 1.0, 0.02)
        << (k.type == LatticeType::poisson ? "poisson" : "vectorizable");
  }
}

TEST(RingMesh, SameSeedSameMeshOtherSeedOtherMesh) {
  const RingMesh a = build_ring_mesh(params(30, 0.3, 42));
  const RingMesh b = build_ring_mesh(params(30, 0.3, 42));
  const RingMesh c = build_ring_mesh(params(30, 0.3, 43));
  ASSERT_EQ(a.n_cells(), b.n_cells());
  ASSERT_EQ(a.n_links(), b.n_links());
  for (std::size_t k = 0; k < a.vertices.size(); ++k) {
    ASSERT_EQ(a.vertices[k].x, b.vertices[k].x);  // bit-identical
    ASSERT_EQ(a.vertices[k].y, b.vertices[k].y);
  }
  bool differs = a.n_cells() != c.n_cells();
  for (std::size_t k = 0; !differs && k < a.centroid.size(); ++k)
    differs = a.centroid[k].x != c.centroid[k].x;
  EXPECT_TRUE(differs);
}

TEST(RingMesh, FullDiscHasNoInnerSurface) {
  const RingMesh m = build_ring_mesh(params(20, 1.0));
  EXPECT_EQ(m.inner_radius, 0.0);
  for (auto flag : m.on_inner_surface) EXPECT_EQ(flag, 0);
  EXPECT_NEAR(m.area_ring, M_PI * 400.0, 1e-9);
}

TEST(RingMesh, DisorderZeroGivesTheSquareGrid) {
  MeshParameters p = params(20, 1.0);
  p.disorder = 1e-9;  // b → 0: generators at the grid centres, unit square cells
  const RingMesh m = build_ring_mesh(p);
  for (std::size_t c = 0; c < m.n_cells(); ++c) {
    if (m.on_outer_surface[c]) continue;
    EXPECT_NEAR(m.area[c], 1.0, 1e-8);
    EXPECT_NEAR(m.polar_moment[c], 1.0 / 6.0, 1e-8);  // unit square: J = 1/6
  }
}

TEST(RingMesh, ImpossibleGeometryNamesTheParameter) {
  auto key_of = [](const MeshParameters& p) {
    try {
      build_ring_mesh(p);
    } catch (const ConfigError& e) {
      return e.key();
    }
    return std::string("<no error>");
  };
  EXPECT_EQ(key_of(params(30, 0.01)), "ring.thickness");  // 0.3 l0 thick
  EXPECT_EQ(key_of(params(30, 0.95)), "ring.thickness");  // hole of 1.5 l0
  EXPECT_EQ(key_of(params(1.5, 1.0)), "ring.R");
}

TEST(StripMesh, TilesTheRectangleAndFlagsItsEnds) {
  const RingMesh m = build_strip_mesh(params(30, 0.1, 4), 40.0, 6.0);
  // Straight cuts lose nothing: kept + dropped is the rectangle's area up to round-off.
  EXPECT_NEAR(m.area_kept + m.area_dropped, 240.0, 1e-9 * 240.0);
  std::size_t left = 0, right = 0;
  for (std::size_t c = 0; c < m.n_cells(); ++c) {
    ASSERT_TRUE(is_convex_ccw(m.cell_vertices(c), m.vertex_count(c), 1e-12));
    bool on_left = false, on_right = false;
    const Vec2* v = m.cell_vertices(c);
    const std::size_t n = m.vertex_count(c);
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 a = v[k], b = v[(k + 1) % n];
      on_left = on_left || (std::abs(a.x) < 1e-12 && std::abs(b.x) < 1e-12);
      on_right = on_right || (std::abs(a.x - 40) < 1e-11 && std::abs(b.x - 40) < 1e-11);
      EXPECT_GE(a.x, -1e-12);
      EXPECT_LE(a.x, 40 + 1e-11);
      EXPECT_LE(std::abs(a.y), 3 + 1e-12);
    }
    EXPECT_EQ(bool(m.on_inner_surface[c]), on_left);
    EXPECT_EQ(bool(m.on_outer_surface[c]), on_right);
    left += on_left;
    right += on_right;
  }
  // About one end cell per l0 of the 6 l0 wide ends.
  EXPECT_GE(left, 4u);
  EXPECT_LE(left, 10u);
  EXPECT_GE(right, 4u);
  EXPECT_LE(right, 10u);
}

namespace {

/// Every link end point is a vertex of both of its cells, bit for bit (the FEM meshes the cells
/// conformingly along shared edges and matches the nodes exactly).
bool is_vertex_of(const RingMesh& m, int c, Vec2 x) {
  const Vec2* v = m.cell_vertices(static_cast<std::size_t>(c));
  for (std::size_t k = 0; k < m.vertex_count(static_cast<std::size_t>(c)); ++k)
    if (v[k].x == x.x && v[k].y == x.y) return true;
  return false;
}

/// The invariants of a mesh after the sliver rule: areas conserved, cells convex and CCW and at
/// least min_area, links unique with bit-identical end points on both cells.
void expect_consistent_after_sliver_rule(const RingMesh& m) {
  const double scale = m.area_clipped;
  EXPECT_NEAR(m.area_kept, m.area_clipped - m.area_dropped, 1e-12 * scale);
  double sum = 0;
  for (std::size_t c = 0; c < m.n_cells(); ++c) {
    ASSERT_TRUE(is_convex_ccw(m.cell_vertices(c), m.vertex_count(c), 1e-12)) << "cell " << c;
    EXPECT_GE(m.area[c], m.parameters.min_area) << "cell " << c;
    sum += m.area[c];
  }
  // Only the summation order differs from the running sums of the mesh.
  EXPECT_NEAR(sum, m.area_kept, 1e-12 * scale);
  std::set<std::pair<int, int>> seen;
  for (const Link& l : m.links) {
    ASSERT_LT(l.cell_a, l.cell_b);
    ASSERT_TRUE(seen.insert({l.cell_a, l.cell_b}).second) << "duplicate link";
    for (int c : {l.cell_a, l.cell_b}) {
      EXPECT_TRUE(is_vertex_of(m, c, l.edge_begin)) << "cell " << c;
      EXPECT_TRUE(is_vertex_of(m, c, l.edge_end)) << "cell " << c;
    }
  }
}

}  // namespace

TEST(SliverRule, MergeJoinsStripSliversWhoseUnionIsConvexAndConservesArea) {
  std::size_t merged_in_all = 0;
  for (std::uint64_t seed : {1, 2, 3, 4, 5, 6}) {
    for (double width : {1.0, 1.3, 6.0}) {
      MeshParameters p = params(30, 0.1, seed);
      const RingMesh dropped = build_strip_mesh(p, 30.0, width);
      p.sliver_rule = SliverRule::merge;
      const RingMesh merged = build_strip_mesh(p, 30.0, width);
      expect_consistent_after_sliver_rule(merged);
      // The same clipped cells: every sliver of the drop rule is merged or dropped.
      EXPECT_EQ(merged.area_clipped, dropped.area_clipped);
      EXPECT_EQ(merged.n_merged + merged.n_dropped, dropped.n_dropped);
      EXPECT_NEAR(merged.area_merged + merged.area_dropped, dropped.area_dropped, 1e-12);
      EXPECT_EQ(merged.n_cells(), dropped.n_cells());
      // Straight cuts lose nothing: kept + dropped is the rectangle (round-off only).
      EXPECT_NEAR(merged.area_kept + merged.area_dropped, 30.0 * width, 1e-9 * 30.0 * width);
      merged_in_all += merged.n_merged;
    }
  }
  std::cout << "strip slivers merged: " << merged_in_all << "\n";
  EXPECT_GT(merged_in_all, 0u);
}

// Why no sliver of a ring can be merged: a shared edge ends at a Voronoi vertex inside the body
// (three cells meet there: the union's angle is 360° minus the third cell's angle, more than
// 180°), at an inner chord (the kept side of two inner chords is reflex) or at an outer chord
// (convex). A convex union needs both ends on outer chords, i.e. an edge crossed twice by the
// circle, whose cell then has no area inside it. So the merge rule must find no union on a ring
// and leave the drop rule's mesh, bit for bit; a merge accepted here would be a reflex body.
TEST(SliverRule, NoRingSliverHasAConvexUnionSoMergeKeepsTheDropMesh) {
  for (MeshParameters p : {params(30, 0.1), params(20, 0.5, 7), params(25, 1.0, 3),
                           params(30, 0.2, 5, LatticeType::poisson), params(30, 0.034, 2)}) {
    for (double min_area : {0.1, 0.3}) {
      p.min_area = min_area;
      p.sliver_rule = SliverRule::drop;
      const RingMesh dropped = build_ring_mesh(p);
      p.sliver_rule = SliverRule::merge;
      const RingMesh merged = build_ring_mesh(p);
      expect_consistent_after_sliver_rule(merged);
      EXPECT_GT(dropped.n_dropped, 0u);
      EXPECT_EQ(merged.n_merged, 0u);
      EXPECT_EQ(merged.n_dropped, dropped.n_dropped);
      ASSERT_EQ(merged.vertices.size(), dropped.vertices.size());
      for (std::size_t k = 0; k < merged.vertices.size(); ++k) {
        ASSERT_EQ(merged.vertices[k].x, dropped.vertices[k].x);
        ASSERT_EQ(merged.vertices[k].y, dropped.vertices[k].y);
      }
      EXPECT_EQ(merged.n_links(), dropped.n_links());
    }
  }
}
