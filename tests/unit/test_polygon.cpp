// SPDX-License-Identifier: GPL-3.0-or-later
// Polygon moments against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ringfrag/common/polygon.hpp"

using ringfrag::Vec2;

// Round-off only: sums of a few products of O(1) numbers, so 1e-13 relative is generous.
constexpr double kTol = 1e-13;

TEST(PolygonMoments, UnitSquareMatchesClosedForm) {
  // Square of side a centred at (3, −2): A = a², J = a⁴/6.
  const double a = 1.7;
  const std::vector<Vec2> v{{3 - a / 2, -2 - a / 2},
                            {3 + a / 2, -2 - a / 2},
                            {3 + a / 2, -2 + a / 2},
                            {3 - a / 2, -2 + a / 2}};
  const auto m = ringfrag::polygon_moments(v.data(), v.size());
  EXPECT_NEAR(m.area, a * a, kTol * a * a);
  EXPECT_NEAR(m.centroid.x, 3.0, kTol * 3);
  EXPECT_NEAR(m.centroid.y, -2.0, kTol * 3);
  EXPECT_NEAR(m.polar_moment, std::pow(a, 4) / 6.0, kTol * std::pow(a, 4));
}

TEST(PolygonMoments, TriangleMatchesClosedForm) {
  // For a triangle, J about the centroid = A (|a|² + |b|² + |c|²)/12 … expressed with the
  // edge lengths: J = A (l1² + l2² + l3²) / 36.
  const std::vector<Vec2> v{{10.0, 10.0}, {13.0, 10.5}, {11.0, 14.0}};
  const auto m = ringfrag::polygon_moments(v.data(), v.size());
  const double area = 0.5 * ringfrag::cross(v[1] - v[0], v[2] - v[0]);
  double sum_l2 = 0;
  for (int k = 0; k < 3; ++k) {
    const Vec2 e = v[(k + 1) % 3] - v[k];
    sum_l2 += ringfrag::dot(e, e);
  }
  EXPECT_NEAR(m.area, area, kTol * area);
  EXPECT_NEAR(m.centroid.x, (10.0 + 13.0 + 11.0) / 3.0, 1e-12);
  EXPECT_NEAR(m.centroid.y, (10.0 + 10.5 + 14.0) / 3.0, 1e-12);
  const double j = area * sum_l2 / 36.0;
  EXPECT_NEAR(m.polar_moment, j, 1e-12 * j);  // vertices at ~10: a little more round-off
}

TEST(PolygonMoments, ClockwiseGivesNegativeArea) {
  const std::vector<Vec2> v{{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  EXPECT_DOUBLE_EQ(ringfrag::polygon_moments(v.data(), v.size()).area, -1.0);
  EXPECT_FALSE(ringfrag::is_convex_ccw(v.data(), v.size()));
}

TEST(PolygonConvexity, DetectsReflexVertex) {
  const std::vector<Vec2> convex{{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  const std::vector<Vec2> reflex{{0, 0}, {2, 0}, {1, 0.5}, {2, 2}, {0, 2}};
  EXPECT_TRUE(ringfrag::is_convex_ccw(convex.data(), convex.size()));
  EXPECT_FALSE(ringfrag::is_convex_ccw(reflex.data(), reflex.size()));
}
