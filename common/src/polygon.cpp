// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/polygon.hpp"

namespace ringfrag {

PolygonMoments polygon_moments(const Vec2* v, std::size_t n) {
  PolygonMoments m;
  if (n < 3) return m;
  const Vec2 origin = v[0];
  double twice_area = 0, cx = 0, cy = 0, ixx = 0, iyy = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 p = v[k] - origin;
    const Vec2 q = v[(k + 1) % n] - origin;
    const double c = cross(p, q);
    twice_area += c;
    cx += (p.x + q.x) * c;
    cy += (p.y + q.y) * c;
    ixx += (p.y * p.y + p.y * q.y + q.y * q.y) * c;  // 12 ∫ y² dA
    iyy += (p.x * p.x + p.x * q.x + q.x * q.x) * c;  // 12 ∫ x² dA
  }
  m.area = 0.5 * twice_area;
  if (m.area == 0.0) {
    m.centroid = origin;
    return m;
  }
  const Vec2 c_local{cx / (3.0 * twice_area), cy / (3.0 * twice_area)};
  m.centroid = origin + c_local;
  // Parallel-axis theorem: moment about the centroid = moment about v[0] − A |c|².
  m.polar_moment = (ixx + iyy) / 12.0 - m.area * dot(c_local, c_local);
  return m;
}

bool is_convex_ccw(const Vec2* v, std::size_t n, double tolerance) {
  if (n < 3) return false;
  double twice_area = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = v[k], b = v[(k + 1) % n], c = v[(k + 2) % n];
    if (cross(b - a, c - b) < -tolerance) return false;
    twice_area += cross(a, b);
  }
  return twice_area > 0;
}

}  // namespace ringfrag
