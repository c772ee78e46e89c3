// SPDX-License-Identifier: GPL-3.0-or-later
// Geometry of a contact between two rigid convex polygons (docs/dem.md, Contact): the overlap
// polygon, its area and centroid, the points where the two outlines cross and the contact
// normal. Pure functions, no heap allocation, safe to call from many threads at once.
// Lengths are in l0, areas in l0².
#pragma once

#include <cstddef>

#include "ringfrag/common/polygon.hpp"

namespace ringfrag::dem {

/// Most vertices a polygon handed to convex_overlap may have. Voronoi cells of the project's
/// lattices have at most about 12; the overlap is built in stack buffers sized from this.
inline constexpr std::size_t kMaxContactPolygonVertices = 32;

/// The intersection of two convex polygons a and b, as seen by the contact law.
struct PolygonOverlap {
  double area = 0.0;  ///< area of a ∩ b [l0²]
  Vec2 centroid;      ///< centroid of a ∩ b [l0]; the point where the contact force acts
  /// The two outline crossings that define the normal (valid when n_crossings ≥ 2). With more
  /// than two crossings these are the two that lie farthest apart.
  Vec2 crossing[2];
  /// How many points the outlines of a and b cross at (0, 2, 4, …). Where the outlines run
  /// along each other (collinear edges), the shared stretch counts as a's outline, so the
  /// crossings are the ends of the stretch where b's outline takes over.
  int n_crossings = 0;
  /// Unit contact normal, pointing from a toward b:
  ///  - n_crossings ≥ 2: perpendicular to crossing[1] − crossing[0], oriented so that
  ///    dot(normal, centroid_b − centroid_a) ≥ 0;
  ///  - otherwise (one polygon inside the other, or round-off-level touching), or when the
  ///    two crossings coincide: (centroid_b − centroid_a) / |centroid_b − centroid_a|;
  ///  - and (1, 0) if even the centroids coincide.
  Vec2 normal{1.0, 0.0};
};

/// The overlap of the convex, counter-clockwise polygons a[0..na) and b[0..nb), where
/// centroid_a and centroid_b are the polygons' centroids (the DEM's body positions).
/// 3 ≤ na, nb ≤ kMaxContactPolygonVertices (checked; std::invalid_argument otherwise).
///
/// Method: a separating-axis test on the edge of a that faces b's centroid rejects most
/// disjoint pairs at once. Then a is clipped by the inner half-plane of each edge of b
/// (Sutherland–Hodgman), starting with the edge that faces a's centroid, in fixed-size stack
/// buffers; a clipping line that leaves the current polygon wholly inside is skipped, one that
/// leaves it wholly outside ends the call. Every vertex carries whether the outline edge
/// leaving it belongs to a or to b; the crossings are the vertices where that changes. The
/// clipping, area and centroid are computed in a frame with its origin at a[0], so round-off
/// is relative to the polygons' size, not to their distance from the world origin. The
/// centroids only steer these choices and orient the normal: any interior points give the
/// same overlap up to round-off.
///
/// Returns false, with out.area = 0 and out.n_crossings = 0, when the overlap has no positive
/// area: disjoint or touching polygons, and overlaps so thin that their area is lost in
/// round-off (the fan then has negative triangles of comparable size). An overlap just above
/// round-off yields a round-off-size area (so a negligible contact force) with a finite,
/// unit normal and a centroid near the overlap: never NaN or infinity.
bool convex_overlap(const Vec2* a, std::size_t na, Vec2 centroid_a, const Vec2* b, std::size_t nb,
                    Vec2 centroid_b, PolygonOverlap& out);

/// As above, computing both centroids first (two extra passes over the vertices). Use the
/// overload with centroids when the caller tracks them, as the DEM does (body positions).
bool convex_overlap(const Vec2* a, std::size_t na, const Vec2* b, std::size_t nb,
                    PolygonOverlap& out);

/// How far apart the convex, counter-clockwise polygons a[0..na) and b[0..nb) are along the
/// best of their edge normals: the largest over those axes e of min_{v ∈ b} e·v − max_{v ∈ a} e·v
/// [l0], with that axis (unit, from a toward b) in `axis`. For convex polygons some edge normal
/// separates any two that are disjoint (the separating-axis theorem), so the result is > 0
/// exactly when they are apart (up to round-off), and it never exceeds their distance. ≤ 0 when
/// they overlap or touch (then `axis` is the edge normal of least overlap). 3 ≤ na, nb ≤
/// kMaxContactPolygonVertices (checked). Cost: (na + nb) edges times the other's vertices.
double separation_gap(const Vec2* a, std::size_t na, const Vec2* b, std::size_t nb, Vec2& axis);

/// Radius of the smallest circle about `centre` that holds every vertex v[0..n) [l0].
double bounding_radius(const Vec2* v, std::size_t n, Vec2 centre);

/// Cheap reject test for the caller: true when the circles (centre_a, radius_a) and
/// (centre_b, radius_b) overlap with positive area. Polygons inside circles that fail it
/// cannot overlap with positive area. The cell list uses this same predicate.
inline bool bounding_circles_overlap(Vec2 centre_a, double radius_a, Vec2 centre_b,
                                     double radius_b) {
  const double dx = centre_b.x - centre_a.x;
  const double dy = centre_b.y - centre_a.y;
  const double reach = radius_a + radius_b;
  return dx * dx + dy * dy < reach * reach;
}

/// Axis-aligned bounding box [l0].
struct Aabb {
  Vec2 lower;
  Vec2 upper;
};

/// Bounding box of the vertices v[0..n), n ≥ 1.
Aabb bounding_box(const Vec2* v, std::size_t n);

/// True when the open boxes intersect (boxes that only touch do not).
inline bool boxes_overlap(const Aabb& a, const Aabb& b) {
  return a.lower.x < b.upper.x && b.lower.x < a.upper.x && a.lower.y < b.upper.y &&
         b.lower.y < a.upper.y;
}

}  // namespace ringfrag::dem
