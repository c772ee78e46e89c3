// SPDX-License-Identifier: GPL-3.0-or-later
// Plane geometry shared by the mesh, the solvers and the analysis: 2D vectors and the
// area, centroid and polar moment of simple polygons.
#pragma once

#include <cmath>
#include <cstddef>

namespace ringfrag {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

inline Vec2 operator+(Vec2 a, Vec2 b) {
  return {a.x + b.x, a.y + b.y};
}
inline Vec2 operator-(Vec2 a, Vec2 b) {
  return {a.x - b.x, a.y - b.y};
}
inline Vec2 operator*(double s, Vec2 a) {
  return {s * a.x, s * a.y};
}
inline double dot(Vec2 a, Vec2 b) {
  return a.x * b.x + a.y * b.y;
}
/// z-component of the cross product a × b.
inline double cross(Vec2 a, Vec2 b) {
  return a.x * b.y - a.y * b.x;
}
inline double norm(Vec2 a) {
  return std::hypot(a.x, a.y);
}

/// Area, centroid and polar moment of a polygon, per unit areal density.
struct PolygonMoments {
  double area = 0.0;          ///< signed area [l0²], positive for counter-clockwise vertices
  Vec2 centroid;              ///< [l0]
  double polar_moment = 0.0;  ///< ∫ |x − centroid|² dA [l0⁴]; moment of inertia for ρ = 1
};

/// Moments of the polygon with vertices v[0..n-1] (closed implicitly). The shoelace sums are
/// taken relative to v[0] to keep round-off small for cells far from the origin.
PolygonMoments polygon_moments(const Vec2* v, std::size_t n);

/// True when the polygon is convex and counter-clockwise: every turn is a left turn up to
/// `tolerance` (a cross product, in l0², so collinear vertices are allowed).
bool is_convex_ccw(const Vec2* v, std::size_t n, double tolerance = 1e-12);

}  // namespace ringfrag
