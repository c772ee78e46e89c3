// SPDX-License-Identifier: GPL-3.0-or-later
// DEM contact: overlap geometry against CGAL's exact Boolean operations and hand-worked cases,
// the contact law's force, torque, momentum, energy and dissipation, and the cell list against
// brute force.
#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/convex_hull_2.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include "ringfrag/dem/cell_list.hpp"
#include "ringfrag/dem/contact_geometry.hpp"
#include "ringfrag/dem/contact_law.hpp"

namespace {

using ringfrag::Vec2;
using namespace ringfrag::dem;

using Kernel = CGAL::Exact_predicates_exact_constructions_kernel;
using ExactPoint = Kernel::Point_2;
using ExactPolygon = CGAL::Polygon_2<Kernel>;
using ExactPolygonWithHoles = CGAL::Polygon_with_holes_2<Kernel>;

constexpr double pi = 3.14159265358979323846;

// Uniform doubles from a fixed-seed 64-bit Mersenne twister, built from the raw bits so the
// sequence is the same with every standard library.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) {
    const double u = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    return lo + (hi - lo) * u;
  }
  std::size_t integer(std::size_t lo, std::size_t hi) {  // in [lo, hi]
    return lo + static_cast<std::size_t>(engine_() % (hi - lo + 1));
  }

 private:
  std::mt19937_64 engine_;
};

// A random convex counter-clockwise polygon: the convex hull of random points in a disc of
// radius `size` about `centre`, with 3 to 16 vertices.
std::vector<Vec2> random_convex_polygon(Random& random, Vec2 centre, double size) {
  using InexactPoint = CGAL::Exact_predicates_inexact_constructions_kernel::Point_2;
  for (;;) {
    const std::size_t n_points = random.integer(4, 24);
    std::vector<InexactPoint> points;
    for (std::size_t k = 0; k < n_points; ++k) {
      const double r = size * std::sqrt(random.uniform(0.0, 1.0));
      const double phi = random.uniform(0.0, 2.0 * pi);
      points.emplace_back(centre.x + r * std::cos(phi), centre.y + r * std::sin(phi));
    }
    std::vector<InexactPoint> hull;
    CGAL::convex_hull_2(points.begin(), points.end(), std::back_inserter(hull));
    if (hull.size() < 3 || hull.size() > 16) continue;
    std::vector<Vec2> polygon;
    polygon.reserve(hull.size());
    for (const InexactPoint& p : hull) polygon.push_back({p.x(), p.y()});
    return polygon;
  }
}

// Rounds an exact number to the nearest double. (CGAL::to_double of a lazy number alone rounds
// its interval approximation, which can be far wider than 1e-10 after a long computation.)
double to_nearest_double(const Kernel::FT& value) {
  return CGAL::to_double(CGAL::exact(value));
}

ExactPolygon to_exact(const std::vector<Vec2>& v) {
  ExactPolygon p;
  for (const Vec2& q : v) p.push_back(ExactPoint(q.x, q.y));
  return p;
}

Vec2 centroid_of(const std::vector<Vec2>& v) {
  // Independent of the code under test: exact arithmetic.
  const ExactPolygon p = to_exact(v);
  Kernel::FT twice_area = 0, sx = 0, sy = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const ExactPoint& s = p[i];
    const ExactPoint& t = p[(i + 1) % p.size()];
    const Kernel::FT c = s.x() * t.y() - t.x() * s.y();
    twice_area += c;
    sx += c * (s.x() + t.x());
    sy += c * (s.y() + t.y());
  }
  return {to_nearest_double(sx / (3 * twice_area)), to_nearest_double(sy / (3 * twice_area))};
}

struct ExactOverlap {
  double area = 0.0;
  Vec2 centroid;
  std::vector<Vec2> crossings;  // all points where an edge of a meets an edge of b
};

ExactOverlap exact_overlap(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  ExactOverlap result;
  const ExactPolygon pa = to_exact(a);
  const ExactPolygon pb = to_exact(b);
  std::vector<ExactPolygonWithHoles> pieces;
  CGAL::intersection(pa, pb, std::back_inserter(pieces));
  Kernel::FT twice_area = 0, sx = 0, sy = 0;
  for (const ExactPolygonWithHoles& piece : pieces) {
    const ExactPolygon& p = piece.outer_boundary();
    for (std::size_t i = 0; i < p.size(); ++i) {
      const ExactPoint& s = p[i];
      const ExactPoint& t = p[(i + 1) % p.size()];
      const Kernel::FT c = s.x() * t.y() - t.x() * s.y();
      twice_area += c;
      sx += c * (s.x() + t.x());
      sy += c * (s.y() + t.y());
    }
  }
  result.area = to_nearest_double(twice_area / 2);
  if (twice_area > 0) {
    result.centroid = {to_nearest_double(sx / (3 * twice_area)),
                       to_nearest_double(sy / (3 * twice_area))};
  }
  for (std::size_t i = 0; i < pa.size(); ++i) {
    const Kernel::Segment_2 ea(pa[i], pa[(i + 1) % pa.size()]);
    for (std::size_t j = 0; j < pb.size(); ++j) {
      const Kernel::Segment_2 eb(pb[j], pb[(j + 1) % pb.size()]);
      const auto hit = CGAL::intersection(ea, eb);
      if (!hit) continue;
      if (const ExactPoint* q = boost::get<ExactPoint>(&*hit)) {
        result.crossings.push_back({to_nearest_double(q->x()), to_nearest_double(q->y())});
      }
    }
  }
  return result;
}

std::vector<Vec2> square(Vec2 lower_left, double side) {
  return {lower_left,
          {lower_left.x + side, lower_left.y},
          {lower_left.x + side, lower_left.y + side},
          {lower_left.x, lower_left.y + side}};
}

double distance(Vec2 p, Vec2 q) {
  return ringfrag::norm(p - q);
}

bool overlap(const std::vector<Vec2>& a, const std::vector<Vec2>& b, PolygonOverlap& out) {
  return convex_overlap(a.data(), a.size(), b.data(), b.size(), out);
}

// Both crossing points, in either order, to within `tolerance`.
void expect_crossings(const PolygonOverlap& o, Vec2 p, Vec2 q, double tolerance) {
  const bool direct =
      distance(o.crossing[0], p) <= tolerance && distance(o.crossing[1], q) <= tolerance;
  const bool swapped =
      distance(o.crossing[0], q) <= tolerance && distance(o.crossing[1], p) <= tolerance;
  EXPECT_TRUE(direct || swapped) << "crossings (" << o.crossing[0].x << ", " << o.crossing[0].y
                                 << ") (" << o.crossing[1].x << ", " << o.crossing[1].y << ")";
}

// --- overlap geometry: hand-worked cases -----------------------------------------------------

// Hand cases use exactly representable coordinates; the results pass through a few roundings.
constexpr double hand_tolerance = 1e-14;

TEST(ConvexOverlap, UnitSquaresOffsetByHalf) {
  // [0,1]² and [0.5,1.5]×[0,1]: overlap [0.5,1]×[0,1]. The bottom and top edges run along
  // each other; the shared stretches count as a's outline, so b's outline takes over at its
  // left edge: crossings (0.5, 0) and (0.5, 1), normal (1, 0).
  const auto a = square({0.0, 0.0}, 1.0);
  const auto b = square({0.5, 0.0}, 1.0);
  PolygonOverlap o;
  ASSERT_TRUE(overlap(a, b, o));
  EXPECT_NEAR(o.area, 0.5, hand_tolerance);
  EXPECT_NEAR(o.centroid.x, 0.75, hand_tolerance);
  EXPECT_NEAR(o.centroid.y, 0.5, hand_tolerance);
  EXPECT_EQ(o.n_crossings, 2);
  expect_crossings(o, {0.5, 0.0}, {0.5, 1.0}, hand_tolerance);
  EXPECT_NEAR(o.normal.x, 1.0, hand_tolerance);
  EXPECT_NEAR(o.normal.y, 0.0, hand_tolerance);
}

TEST(ConvexOverlap, DiamondCornerIntoSquare) {
  // Diamond with vertices (1.7,0.5), (1.2,1), (0.7,0.5), (1.2,0) pokes its left corner into
  // [0,1]²: overlap triangle (0.7,0.5), (1,0.2), (1,0.8), area ½·0.6·0.3 = 0.09, centroid
  // (0.9, 0.5); the outlines cross at (1, 0.2) and (1, 0.8), so the normal is (1, 0).
  const auto a = square({0.0, 0.0}, 1.0);
  const std::vector<Vec2> b{{1.7, 0.5}, {1.2, 1.0}, {0.7, 0.5}, {1.2, 0.0}};
  PolygonOverlap o;
  ASSERT_TRUE(overlap(a, b, o));
  EXPECT_NEAR(o.area, 0.09, hand_tolerance);
  EXPECT_NEAR(o.centroid.x, 0.9, hand_tolerance);
  EXPECT_NEAR(o.centroid.y, 0.5, hand_tolerance);
  EXPECT_EQ(o.n_crossings, 2);
  expect_crossings(o, {1.0, 0.2}, {1.0, 0.8}, hand_tolerance);
  EXPECT_NEAR(o.normal.x, 1.0, hand_tolerance);
  EXPECT_NEAR(o.normal.y, 0.0, hand_tolerance);
}

TEST(ConvexOverlap, DiagonalOffsetNormalIsPerpendicularToCrossingChord) {
  // [0,1]² and [0.5,1.5]×[0.3,1.3]: overlap [0.5,1]×[0.3,1], area 0.35, centroid
  // (0.75, 0.65); crossings (1, 0.3) and (0.5, 1); normal ∝ (0.7, 0.5).
  const auto a = square({0.0, 0.0}, 1.0);
  const auto b = square({0.5, 0.3}, 1.0);
  PolygonOverlap o;
  ASSERT_TRUE(overlap(a, b, o));
  EXPECT_NEAR(o.area, 0.35, hand_tolerance);
  EXPECT_NEAR(o.centroid.x, 0.75, hand_tolerance);
  EXPECT_NEAR(o.centroid.y, 0.65, hand_tolerance);
  EXPECT_EQ(o.n_crossings, 2);
  expect_crossings(o, {1.0, 0.3}, {0.5, 1.0}, hand_tolerance);
  const double s = std::hypot(0.7, 0.5);
  EXPECT_NEAR(o.normal.x, 0.7 / s, hand_tolerance);
  EXPECT_NEAR(o.normal.y, 0.5 / s, hand_tolerance);
}

TEST(ConvexOverlap, FourCrossingsUseTheFarthestPair) {
  // A strip with vertical ends at x = −1 and x = 2 crosses [0,1]²; its lower edge meets x = 0
  // at y = 0.35 and x = 1 at y = 0.4, its upper edge at y = 0.65 and y = 0.7. Of the four
  // crossings, (0, 0.35) and (1, 0.7) are farthest apart (√1.1225 against √1.0625). The
  // strip's centroid is (0.5, 0.525), above a's, which orients the normal ∝ (−0.35, 1).
  const auto a = square({0.0, 0.0}, 1.0);
  const std::vector<Vec2> b{{-1.0, 0.3}, {2.0, 0.45}, {2.0, 0.75}, {-1.0, 0.6}};
  PolygonOverlap o;
  ASSERT_TRUE(overlap(a, b, o));
  EXPECT_EQ(o.n_crossings, 4);
  EXPECT_NEAR(o.area, 0.3, hand_tolerance);  // a parallelogram of height 0.3 across x ∈ [0, 1]
  expect_crossings(o, {0.0, 0.35}, {1.0, 0.7}, hand_tolerance);
  const double s = std::hypot(0.35, 1.0);
  EXPECT_NEAR(o.normal.x, -0.35 / s, hand_tolerance);
  EXPECT_NEAR(o.normal.y, 1.0 / s, hand_tolerance);
}

TEST(ConvexOverlap, ContainedPolygonFallsBackToCentroidDirection) {
  // [0.2,0.5]×[0.4,0.7] lies inside [0,1]²: no crossings, overlap = the small square, normal
  // along centroid_b − centroid_a = (−0.15, 0.05).
  const auto a = square({0.0, 0.0}, 1.0);
  const auto b = square({0.2, 0.4}, 0.3);
  PolygonOverlap o;
  ASSERT_TRUE(overlap(a, b, o));
  EXPECT_EQ(o.n_crossings, 0);
  EXPECT_NEAR(o.area, 0.09, hand_tolerance);
  EXPECT_NEAR(o.centroid.x, 0.35, hand_tolerance);
  EXPECT_NEAR(o.centroid.y, 0.55, hand_tolerance);
  const double s = std::hypot(0.15, 0.05);
  EXPECT_NEAR(o.normal.x, -0.15 / s, hand_tolerance);
  EXPECT_NEAR(o.normal.y, 0.05 / s, hand_tolerance);
  // And the other way round: a inside b.
  ASSERT_TRUE(overlap(b, a, o));
  EXPECT_EQ(o.n_crossings, 0);
  EXPECT_NEAR(o.area, 0.09, hand_tolerance);
  EXPECT_NEAR(o.normal.x, 0.15 / s, hand_tolerance);
  EXPECT_NEAR(o.normal.y, -0.05 / s, hand_tolerance);
}

TEST(ConvexOverlap, IdenticalPolygonsGiveAFiniteUnitNormal) {
  // Coinciding squares: everything is collinear, the centroids coincide; the documented last
  // resort is the normal (1, 0).
  const auto a = square({0.0, 0.0}, 1.0);
  PolygonOverlap o;
  ASSERT_TRUE(overlap(a, a, o));
  EXPECT_NEAR(o.area, 1.0, hand_tolerance);
  EXPECT_EQ(o.normal.x, 1.0);
  EXPECT_EQ(o.normal.y, 0.0);
}

TEST(ConvexOverlap, NoOverlapOrTouchingReturnsFalse) {
  const auto a = square({0.0, 0.0}, 1.0);
  PolygonOverlap o;
  o.area = 7.0;
  EXPECT_FALSE(overlap(a, square({1.5, 0.2}, 1.0), o));  // apart
  EXPECT_EQ(o.area, 0.0);
  EXPECT_EQ(o.n_crossings, 0);
  EXPECT_FALSE(overlap(a, square({1.0, 0.0}, 1.0), o));    // sharing an edge
  EXPECT_FALSE(overlap(a, square({1.0, 0.5}, 1.0), o));    // sharing part of an edge
  EXPECT_FALSE(overlap(a, square({1.0, 1.0}, 1.0), o));    // sharing a corner
  EXPECT_FALSE(overlap(a, square({-1.0, -1.0}, 1.0), o));  // sharing a corner, below left
  // Bounding boxes overlap, polygons do not (a triangle beside the square's corner).
  const std::vector<Vec2> triangle{{0.9, 1.3}, {1.3, 0.9}, {1.3, 1.3}};
  EXPECT_FALSE(overlap(a, triangle, o));
}

TEST(ConvexOverlap, CentroidOverloadAgreesAndRejectsBadVertexCounts) {
  const auto a = square({0.0, 0.0}, 1.0);
  const auto b = square({0.5, 0.3}, 1.0);
  PolygonOverlap with, without;
  ASSERT_TRUE(convex_overlap(a.data(), 4, {0.5, 0.5}, b.data(), 4, {1.0, 0.8}, with));
  ASSERT_TRUE(overlap(a, b, without));
  EXPECT_EQ(with.area, without.area);
  EXPECT_EQ(with.centroid.x, without.centroid.x);
  EXPECT_EQ(with.normal.x, without.normal.x);
  EXPECT_EQ(with.normal.y, without.normal.y);
  EXPECT_THROW(convex_overlap(a.data(), 2, b.data(), 4, with), std::invalid_argument);
  std::vector<Vec2> many(kMaxContactPolygonVertices + 1);
  EXPECT_THROW(convex_overlap(a.data(), 4, many.data(), many.size(), with), std::invalid_argument);
}

TEST(ConvexOverlap, RejectHelpers) {
  const auto a = square({0.0, 0.0}, 1.0);
  EXPECT_NEAR(bounding_radius(a.data(), a.size(), {0.5, 0.5}), std::sqrt(0.5), hand_tolerance);
  EXPECT_TRUE(bounding_circles_overlap({0.0, 0.0}, 1.0, {1.9, 0.0}, 1.0));
  EXPECT_FALSE(bounding_circles_overlap({0.0, 0.0}, 1.0, {2.0, 0.0}, 1.0));  // touching
  const Aabb box = bounding_box(a.data(), a.size());
  EXPECT_EQ(box.lower.x, 0.0);
  EXPECT_EQ(box.upper.y, 1.0);
  EXPECT_TRUE(boxes_overlap(box, Aabb{{0.9, 0.9}, {2.0, 2.0}}));
  EXPECT_FALSE(boxes_overlap(box, Aabb{{1.0, 0.0}, {2.0, 1.0}}));  // touching
}

TEST(SeparationGap, SquaresApartSideBySideAndDiagonally) {
  const auto a = square({0.0, 0.0}, 1.0);
  Vec2 axis;
  // Side by side, 0.25 apart: the gap along a's right edge normal.
  EXPECT_NEAR(separation_gap(a.data(), 4, square({1.25, 0.3}, 1.0).data(), 4, axis), 0.25,
              hand_tolerance);
  EXPECT_NEAR(axis.x, 1.0, hand_tolerance);
  EXPECT_NEAR(axis.y, 0.0, hand_tolerance);
  // b to the left: the axis still points from a toward b.
  EXPECT_NEAR(separation_gap(a.data(), 4, square({-1.5, 0.0}, 1.0).data(), 4, axis), 0.5,
              hand_tolerance);
  EXPECT_NEAR(axis.x, -1.0, hand_tolerance);
  // Corner to corner, 0.5 apart in x and 0.75 in y: axis-aligned edge normals only see the
  // larger offset (the Euclidean distance, 0.901, is larger still).
  EXPECT_NEAR(separation_gap(a.data(), 4, square({1.5, 1.75}, 1.0).data(), 4, axis), 0.75,
              hand_tolerance);
  EXPECT_NEAR(axis.y, 1.0, hand_tolerance);
  // Overlapping by 0.5 along x: the least overlap, as a negative gap.
  EXPECT_NEAR(separation_gap(a.data(), 4, square({0.5, 0.0}, 1.0).data(), 4, axis), -0.5,
              hand_tolerance);
  // Sharing an edge: zero.
  EXPECT_NEAR(separation_gap(a.data(), 4, square({1.0, 0.0}, 1.0).data(), 4, axis), 0.0,
              hand_tolerance);
  std::vector<Vec2> many(kMaxContactPolygonVertices + 1);
  EXPECT_THROW(separation_gap(a.data(), 4, many.data(), many.size(), axis), std::invalid_argument);
}

TEST(SeparationGap, BoundsTheDistanceAndSeparatesAlongItsAxisOnRandomPairs) {
  // The DEM skips a pair while its approach since a measured gap stays below that gap, so the
  // gap must (1) be positive for every disjoint pair, (2) never exceed the true distance, and
  // (3) be a true separation along the axis: b moved toward a along it by 0.999·gap is still
  // disjoint. All three are checked in exact arithmetic (CGAL) on random convex pairs.
  Random random(20261218);
  std::size_t n_apart = 0, n_overlapping = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec2 origin = (trial % 2 == 0) ? Vec2{0.0, 0.0} : Vec2{137.25, -64.5};
    const double size_a = random.uniform(0.3, 1.2), size_b = random.uniform(0.3, 1.2);
    const double reach = random.uniform(0.5, 1.3 * (size_a + size_b));
    const double phi = random.uniform(0.0, 2.0 * pi);
    const auto a = random_convex_polygon(random, origin, size_a);
    const auto b =
        random_convex_polygon(random, origin + reach * Vec2{std::cos(phi), std::sin(phi)}, size_b);
    Vec2 axis;
    const double gap = separation_gap(a.data(), a.size(), b.data(), b.size(), axis);
    ASSERT_NEAR(std::hypot(axis.x, axis.y), 1.0, 1e-14);
    const ExactPolygon pa = to_exact(a), pb = to_exact(b);
    if (CGAL::do_intersect(pa, pb)) {
      ++n_overlapping;
      EXPECT_LE(gap, 1e-13) << "trial " << trial;  // round-off of a touching pair
      continue;
    }
    ++n_apart;
    EXPECT_GT(gap, 0.0) << "trial " << trial;
    Kernel::FT d2_min = -1;
    for (std::size_t i = 0; i < pa.size(); ++i) {
      for (std::size_t j = 0; j < pb.size(); ++j) {
        const Kernel::FT d2 =
            CGAL::squared_distance(pa.edge(static_cast<int>(i)), pb.edge(static_cast<int>(j)));
        if (d2_min < 0 || d2 < d2_min) d2_min = d2;
      }
    }
    EXPECT_LE(gap, std::sqrt(to_nearest_double(d2_min)) * (1 + 1e-12) + 1e-14) << "trial " << trial;
    const Kernel::Vector_2 shift(-0.999 * gap * axis.x, -0.999 * gap * axis.y);
    ExactPolygon moved;
    for (const ExactPoint& q : pb.vertices()) moved.push_back(q + shift);
    EXPECT_FALSE(CGAL::do_intersect(pa, moved)) << "trial " << trial;
  }
  std::cout << n_apart << " pairs apart, " << n_overlapping << " overlapping\n";
  EXPECT_GT(n_apart, 500u);  // both kinds were exercised
  EXPECT_GT(n_overlapping, 300u);
}

// --- overlap geometry against CGAL ---------------------------------------------------------------

TEST(ConvexOverlap, MatchesCgalExactIntersectionOnRandomPairs) {
  // 3000 pairs of random convex polygons (3–16 vertices, sizes 0.3–1.2 l0) at distances from
  // deep overlap to apart, half of them near the origin and half near (137.25, −64.5) like
  // cells of a large ring. CGAL computes the exact intersection of the same doubles.
  Random random(20240611);
  std::size_t n_overlapping = 0, n_two = 0, n_many = 0, n_none = 0;
  double worst_area = 0.0, worst_centroid = 0.0, worst_crossing = 0.0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Vec2 origin = (trial % 2 == 0) ? Vec2{0.0, 0.0} : Vec2{137.25, -64.5};
    const double size_a = random.uniform(0.3, 1.2);
    const double size_b = random.uniform(0.3, 1.2);
    const Vec2 ca = origin + Vec2{random.uniform(-0.5, 0.5), random.uniform(-0.5, 0.5)};
    const double gap = random.uniform(0.0, 1.1 * (size_a + size_b));
    const double phi = random.uniform(0.0, 2.0 * pi);
    const Vec2 cb = ca + gap * Vec2{std::cos(phi), std::sin(phi)};
    const auto a = random_convex_polygon(random, ca, size_a);
    const auto b = random_convex_polygon(random, cb, size_b);

    const ExactOverlap exact = exact_overlap(a, b);
    PolygonOverlap o;
    const bool hit = overlap(a, b, o);
    ASSERT_EQ(hit, exact.area > 0.0) << "trial " << trial << ", exact area " << exact.area;
    if (!hit) {
      ++n_none;
      continue;
    }
    ++n_overlapping;
    // Area to 1e-10 relative: every vertex of the clipped polygon is a few roundings of an
    // exact line intersection, computed in a frame at a[0] (error ~1e-16 × the polygon size,
    // wherever the pair lies), so the area error is tiny in absolute terms and 1e-10
    // relative holds for all but round-off-size overlaps. The worst case of this sample is printed
    // below (4e-14 when the test was written).
    const double area_error = std::fabs(o.area - exact.area) / exact.area;
    worst_area = std::max(worst_area, area_error);
    EXPECT_LE(area_error, 1e-10) << "trial " << trial << ", exact area " << exact.area;
    // Centroid to 1e-10 l0 absolute (1e-10 relative to the polygon size ~1 l0; relative to
    // the coordinate it would be meaningless far from the origin).
    const double centroid_error = distance(o.centroid, exact.centroid);
    worst_centroid = std::max(worst_centroid, centroid_error);
    EXPECT_LE(centroid_error, 1e-10) << "trial " << trial;

    // Crossings: the random vertices are in general position, so the exact edge–edge
    // intersections are exactly the outline crossings. Same count; the chosen pair is the
    // exact one (two crossings) or an exact pair at the largest distance (more).
    const std::size_t n_exact = exact.crossings.size();
    EXPECT_EQ(static_cast<std::size_t>(o.n_crossings), n_exact) << "trial " << trial;
    const Vec2 ref = centroid_of(b) - centroid_of(a);
    EXPECT_NEAR(ringfrag::norm(o.normal), 1.0, 1e-14);  // normalised in double
    if (n_exact == 2) {
      ++n_two;
      expect_crossings(o, exact.crossings[0], exact.crossings[1], 1e-10);
      worst_crossing =
          std::max(worst_crossing, std::min(std::max(distance(o.crossing[0], exact.crossings[0]),
                                                     distance(o.crossing[1], exact.crossings[1])),
                                            std::max(distance(o.crossing[0], exact.crossings[1]),
                                                     distance(o.crossing[1], exact.crossings[0]))));
    } else if (n_exact > 2) {
      ++n_many;
      double best = 0.0;
      for (std::size_t i = 0; i < n_exact; ++i)
        for (std::size_t j = i + 1; j < n_exact; ++j)
          best = std::max(best, distance(exact.crossings[i], exact.crossings[j]));
      EXPECT_NEAR(distance(o.crossing[0], o.crossing[1]), best, 1e-10) << "trial " << trial;
    }
    if (n_exact >= 2) {
      // Perpendicular to the chord (to 1e-9: the chord can be short, and its direction is
      // known to ~1e-13 / length) and oriented from a to b.
      const Vec2 chord = o.crossing[1] - o.crossing[0];
      EXPECT_LE(std::fabs(ringfrag::dot(o.normal, chord)) / ringfrag::norm(chord), 1e-9);
      EXPECT_GE(ringfrag::dot(o.normal, ref), 0.0);
    } else {
      // Fallback: along centroid_b − centroid_a. The code's double centroids carry round-off
      // ~eps × 150 ≈ 3e-14 l0 (they are shifted back to coordinates up to 150), so the
      // direction of their difference is known to ~1e-13 / |centroid_b − centroid_a|.
      const Vec2 u = (1.0 / ringfrag::norm(ref)) * ref;
      const double tolerance = 1e-13 / ringfrag::norm(ref) + 1e-14;
      EXPECT_NEAR(o.normal.x, u.x, tolerance);
      EXPECT_NEAR(o.normal.y, u.y, tolerance);
    }

    // Swapping a and b: the same overlap, the opposite normal (exactly opposite only up to
    // round-off: the clipping runs the other way).
    PolygonOverlap swapped;
    ASSERT_TRUE(overlap(b, a, swapped));
    EXPECT_LE(std::fabs(swapped.area - o.area), 1e-10 * o.area);
    EXPECT_LE(distance(swapped.centroid, o.centroid), 1e-10);
    if (n_exact == 2) {
      EXPECT_LE(distance(swapped.normal, -1.0 * o.normal), 1e-8);
    }
  }
  std::printf(
      "[ overlap  ] %zu overlapping (%zu with 2 crossings, %zu with more), %zu apart; "
      "worst relative area error %.2e, centroid error %.2e l0, crossing error %.2e l0\n",
      n_overlapping, n_two, n_many, n_none, worst_area, worst_centroid, worst_crossing);
  // The sample must exercise all branches.
  EXPECT_GT(n_two, 500u);
  EXPECT_GT(n_many, 5u);
  EXPECT_GT(n_overlapping - n_two - n_many, 5u);  // containment
  EXPECT_GT(n_none, 200u);
}

// --- contact law ---------------------------------------------------------------------------------

ContactBody body(const std::vector<Vec2>& v, Vec2 velocity = {}, double omega = 0.0) {
  ContactBody b;
  b.vertices = v.data();
  b.n_vertices = v.size();
  b.centroid = centroid_of(v);
  b.area = to_nearest_double(to_exact(v).area());
  b.mass = b.area;  // ρ = 1
  b.velocity = velocity;
  b.angular_velocity = omega;
  return b;
}

Vec2 spin(double omega, Vec2 r) {
  return {-omega * r.y, omega * r.x};
}

TEST(ContactLaw, ForceOfOffsetSquaresByHand) {
  // A_ov = 0.35 (see DiagonalOffset...), unit squares so r = 1/√π and 1/l_c = 2√π:
  // F = E_c · 0.35 · 2√π along (0.7, 0.5)/|·|, at (0.75, 0.65).
  const auto va = square({0.0, 0.0}, 1.0);
  const auto vb = square({0.5, 0.3}, 1.0);
  const ContactBody a = body(va), b = body(vb);
  ContactParameters parameters;
  parameters.stiffness = 2.5;
  ContactForce f;
  ASSERT_TRUE(contact_force(a, b, parameters, f));
  const double magnitude = 2.5 * 0.35 * 2.0 * std::sqrt(pi);
  const double s = std::hypot(0.7, 0.5);
  // Tolerance: a few roundings of O(1) numbers.
  EXPECT_NEAR(f.force_on_b.x, magnitude * 0.7 / s, 1e-13);
  EXPECT_NEAR(f.force_on_b.y, magnitude * 0.5 / s, 1e-13);
  EXPECT_NEAR(f.normal_force, magnitude, 1e-13);
  EXPECT_NEAR(f.point.x, 0.75, 1e-14);
  EXPECT_NEAR(f.point.y, 0.65, 1e-14);
  // Torques (p − x) × F with x_a = (0.5, 0.5), x_b = (1, 0.8).
  const Vec2 force = f.force_on_b;
  EXPECT_NEAR(f.torque_on_b, ringfrag::cross(Vec2{-0.25, -0.15}, force), 1e-13);
  EXPECT_NEAR(f.torque_on_a, -ringfrag::cross(Vec2{0.25, 0.15}, force), 1e-13);
  // Stiffness E_c·w/l_c with w the chord |(1,0.3) − (0.5,1)| = |(0.5, −0.7)|; energy F²/(2k).
  const double k = 2.5 * s * 2.0 * std::sqrt(pi);
  EXPECT_NEAR(f.normal_stiffness, k, 1e-13);
  EXPECT_NEAR(f.energy, magnitude * magnitude / (2.0 * k), 1e-13);
  EXPECT_EQ(f.dissipation_rate, 0.0);
}

TEST(ContactLaw, ResidualOverlapOfABrokenBeamIsNotPushedBack) {
  // The same pair as above with a residual overlap of 0.1 l0² (what the pair had when its
  // beam broke): the force is E_c·(0.35 − 0.1)/l_c, along the same normal at the same point;
  // k_n uses the excess too (here the chord |(0.5, −0.7)| still dominates 2√(0.25/π)). With
  // the residual at or above the overlap the call reports the touching geometry with no force.
  const auto va = square({0.0, 0.0}, 1.0);
  const auto vb = square({0.5, 0.3}, 1.0);
  ContactParameters parameters;
  parameters.stiffness = 2.5;
  ContactForce f;
  PolygonOverlap o;
  ASSERT_TRUE(contact_force(body(va), body(vb), parameters, f, o, 0.1));
  const double magnitude = 2.5 * 0.25 * 2.0 * std::sqrt(pi);
  const double s = std::hypot(0.7, 0.5);
  EXPECT_NEAR(f.force_on_b.x, magnitude * 0.7 / s, 1e-13);  // a few roundings of O(1) numbers
  EXPECT_NEAR(f.force_on_b.y, magnitude * 0.5 / s, 1e-13);
  EXPECT_NEAR(f.point.x, 0.75, 1e-14);
  EXPECT_NEAR(o.area, 0.35, 1e-14);
  const double k = 2.5 * s * 2.0 * std::sqrt(pi);
  EXPECT_NEAR(f.energy, magnitude * magnitude / (2.0 * k), 1e-13);

  ASSERT_TRUE(contact_force(body(va), body(vb), parameters, f, o, 0.35));
  EXPECT_EQ(f.normal_force, 0.0);
  EXPECT_EQ(f.force_on_b.x, 0.0);
  EXPECT_EQ(f.torque_on_b, 0.0);
  EXPECT_EQ(f.energy, 0.0);
  EXPECT_NEAR(o.area, 0.35, 1e-14);
}

TEST(ContactLaw, NoOverlapGivesNoForce) {
  const auto va = square({0.0, 0.0}, 1.0);
  const auto vb = square({1.0, 0.0}, 1.0);
  ContactForce f;
  f.normal_force = 3.0;
  EXPECT_FALSE(contact_force(body(va), body(vb), ContactParameters{}, f));
  EXPECT_EQ(f.force_on_b.x, 0.0);
  EXPECT_EQ(f.normal_force, 0.0);
  EXPECT_EQ(f.torque_on_a, 0.0);
  EXPECT_EQ(f.energy, 0.0);
}

TEST(ContactLaw, FlatContactEnergyIsTheWorkOfTheForce) {
  // A flat face pushed a depth δ into another: A_ov = δ, k_n = E_c/l_c and the reported
  // energy E_c·δ²/(2 l_c) is exactly ∫F dδ, so dU/dδ = F. Central difference with h = 1e-5:
  // U is quadratic in δ, so the truncation error vanishes and only round-off (~1e-16 / 1e-5)
  // remains; 1e-9 relative leaves a wide margin.
  const auto va = square({0.0, 0.0}, 1.0);
  ContactParameters parameters;
  parameters.stiffness = 1.7;
  for (double depth : {0.01, 0.1, 0.3}) {
    const double h = 1e-5;
    auto energy_at = [&](double d) {
      const auto vb = square({1.0 - d, 0.0}, 1.0);
      ContactForce f;
      EXPECT_TRUE(contact_force(body(va), body(vb), parameters, f));
      return f;
    };
    const ContactForce f = energy_at(depth);
    const double derivative = (energy_at(depth + h).energy - energy_at(depth - h).energy) / (2 * h);
    EXPECT_NEAR(derivative, f.normal_force, 1e-9 * f.normal_force) << "depth " << depth;
    EXPECT_NEAR(f.normal_force, 1.7 * depth * 2.0 * std::sqrt(pi), 1e-12);
  }
}

TEST(ContactLaw, StiffnessBoundCoversTheStiffnessTheLawProduces) {
  // The time step rests on contact_stiffness_bound: it must not be below the effective
  // stiffness dF_e/dδ of the force the law actually produces. Unit square a = [0, 1]² and a unit
  // square b with its centre at (1.5 − δ, 0.5 + s), turned by θ about its centre, pushed along
  // x a depth δ into a, for a grid of depths, lateral offsets and turns. Pushing along x,
  // dA_ov/dδ is the y-extent of the overlap's leading edge, at most a's height 1, so
  // dF_e/dδ ≤ E_c·1/l_c: the bound for the shared edge w = 1 of the two squares side by side,
  // reached exactly by a flat face (θ = s = 0). The bound for any pair, 4·E_c, is larger still
  // (1/l_c = 2√π ≈ 3.54 < 4 for unit areas).
  // Tolerance 1e-9 relative: F_e is linear (flat face) or quadratic (corner) in δ within ±h
  // except where the overlap changes shape, so the central difference has no truncation error
  // and its round-off is ~1e-16·F/h ≈ 1e-13 of the derivative.
  ContactParameters parameters;
  parameters.stiffness = 1.7;
  const double bound_for_shared_edge = contact_stiffness_bound(parameters, 1.0, 1.0, 1.0);
  const double bound_for_any_pair = contact_stiffness_bound(parameters);
  EXPECT_NEAR(bound_for_shared_edge, 1.7 * 2.0 * std::sqrt(pi), 1e-13);  // E_c·w/l_c by hand
  EXPECT_EQ(bound_for_any_pair, 4.0 * 1.7);
  const auto va = square({0.0, 0.0}, 1.0);
  const double h = 1e-4;
  std::size_t n_sampled = 0;
  for (const double turn : {0.0, 0.1, 0.3, 0.7}) {
    for (const double offset : {0.0, 0.3, 0.7}) {
      for (const double depth : {0.02, 0.05, 0.2}) {
        auto normal_force_at = [&](double d) {
          const Vec2 centre{1.5 - d, 0.5 + offset};
          const double c = std::cos(turn), sn = std::sin(turn);
          std::vector<Vec2> vb;
          for (const Vec2 corner :
               {Vec2{-0.5, -0.5}, Vec2{0.5, -0.5}, Vec2{0.5, 0.5}, Vec2{-0.5, 0.5}})
            vb.push_back(
                {centre.x + c * corner.x - sn * corner.y, centre.y + sn * corner.x + c * corner.y});
          ContactForce f;
          return contact_force(body(va), body(vb), parameters, f) ? f.normal_force : 0.0;
        };
        const double stiffness =
            (normal_force_at(depth + h) - normal_force_at(depth - h)) / (2.0 * h);
        if (!(normal_force_at(depth) > 0.0)) continue;  // a turned square may not reach a yet
        ++n_sampled;
        EXPECT_GE(bound_for_shared_edge * (1.0 + 1e-9), stiffness)
            << "turn " << turn << " offset " << offset << " depth " << depth;
        EXPECT_GE(bound_for_any_pair, stiffness);
        if (turn == 0.0 && offset == 0.0) {  // a flat face: the bound is the stiffness itself
          EXPECT_NEAR(stiffness, bound_for_shared_edge, 1e-9 * bound_for_shared_edge);
        }
      }
    }
  }
  EXPECT_GE(n_sampled, 30u);
}

TEST(ContactLaw, MomentumConservedForRandomContacts) {
  // Both forces act at the overlap centroid, so F_a + F_b = 0 exactly and
  // x_a×F_a + x_b×F_b + τ_a + τ_b = p×(F_a + F_b) = 0 up to round-off. Round-off scale:
  // ~1e-16 × |x| × |F| per term with |x| ≤ 150; the tolerance 1e-13 × (1 + |x|) × |F| leaves a
  // margin of ~10. Checked for the elastic law and with damping and friction switched on.
  Random random(77);
  int contacts = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Vec2 origin = (trial % 2 == 0) ? Vec2{0.0, 0.0} : Vec2{-41.0, 120.5};
    const Vec2 ca = origin + Vec2{random.uniform(-0.5, 0.5), random.uniform(-0.5, 0.5)};
    const double phi = random.uniform(0.0, 2.0 * pi);
    const Vec2 cb = ca + random.uniform(0.2, 1.2) * Vec2{std::cos(phi), std::sin(phi)};
    const auto va = random_convex_polygon(random, ca, random.uniform(0.4, 0.8));
    const auto vb = random_convex_polygon(random, cb, random.uniform(0.4, 0.8));
    const ContactBody a =
        body(va, {random.uniform(-1, 1), random.uniform(-1, 1)}, random.uniform(-2, 2));
    const ContactBody b =
        body(vb, {random.uniform(-1, 1), random.uniform(-1, 1)}, random.uniform(-2, 2));
    for (int variant = 0; variant < 2; ++variant) {
      ContactParameters parameters;
      parameters.stiffness = 3.0;
      if (variant == 1) {
        parameters.damping = 0.3;
        parameters.friction = 0.5;
      }
      ContactForce f;
      if (!contact_force(a, b, parameters, f)) continue;
      ++contacts;
      const Vec2 force_a = -1.0 * f.force_on_b;
      const double l = ringfrag::cross(a.centroid, force_a) +
                       ringfrag::cross(b.centroid, f.force_on_b) + f.torque_on_a + f.torque_on_b;
      const double scale = (1.0 + ringfrag::norm(f.point)) * ringfrag::norm(f.force_on_b);
      EXPECT_LE(std::fabs(l), 1e-13 * scale) << "trial " << trial;
      EXPECT_GE(f.normal_force, 0.0);
      EXPECT_GE(f.dissipation_rate, 0.0);

      // The power of the forces and torques on the bodies' motion equals the elastic power
      // F_e·v_n minus the dissipation, F_e = √(2·k_n·U) from the law's definition of U. This
      // checks the torque sign and the contact-point velocity (ω × r) conventions together.
      // Tolerance: every power term is at most ~(|F| + F_e)·4 (speeds |v| ≤ √2, spins ≤ 2 on
      // arms ≤ 1.6), each carrying a relative round-off of ~1e-16; F can vanish (clamped),
      // which is why F_e enters the scale.
      const Vec2 va_p = a.velocity + spin(a.angular_velocity, f.point - a.centroid);
      const Vec2 vb_p = b.velocity + spin(b.angular_velocity, f.point - b.centroid);
      const double power_bodies =
          ringfrag::dot(force_a, a.velocity) + ringfrag::dot(f.force_on_b, b.velocity) +
          f.torque_on_a * a.angular_velocity + f.torque_on_b * b.angular_velocity;
      const double elastic = std::sqrt(2.0 * f.normal_stiffness * f.energy);
      const double v_n = ringfrag::dot(vb_p - va_p, f.normal);
      const double power_scale = 4.0 * (ringfrag::norm(f.force_on_b) + elastic);
      EXPECT_NEAR(power_bodies, elastic * v_n - f.dissipation_rate, 1e-13 * power_scale)
          << "trial " << trial;
    }
  }
  EXPECT_GT(contacts, 500);
}

TEST(ContactLaw, NormalDampingByHand) {
  // a = [0,1]², b = [0.8,1.8]×[0,1]: A_ov = 0.2, flat contact w = 1, masses 1 so m_eff = ½,
  // k_n = E_c·2√π, c_c = 2√(k_n/2). Tolerances: a few roundings of O(1) numbers.
  const auto va = square({0.0, 0.0}, 1.0);
  const auto vb = square({0.8, 0.0}, 1.0);
  ContactParameters parameters;
  parameters.stiffness = 1.3;
  parameters.damping = 0.4;
  const double k = 1.3 * 2.0 * std::sqrt(pi);
  const double c = 2.0 * std::sqrt(0.5 * k);
  const double elastic = 1.3 * 0.2 * 2.0 * std::sqrt(pi);

  // Approaching at 0.1: F_n = F_e + ζ c_c 0.1, dissipation ζ c_c 0.1².
  ContactForce f;
  ASSERT_TRUE(contact_force(body(va), body(vb, {-0.1, 0.0}), parameters, f));
  EXPECT_NEAR(f.normal_force, elastic + 0.4 * c * 0.1, 1e-13);
  EXPECT_NEAR(f.force_on_b.x, elastic + 0.4 * c * 0.1, 1e-13);
  EXPECT_NEAR(f.force_on_b.y, 0.0, 1e-14);
  EXPECT_NEAR(f.dissipation_rate, 0.4 * c * 0.01, 1e-13);
  EXPECT_NEAR(f.normal_stiffness, k, 1e-13);

  // Separating slowly: the damping subtracts.
  ASSERT_TRUE(contact_force(body(va, {-0.02, 0.0}), body(vb), parameters, f));
  EXPECT_NEAR(f.normal_force, elastic - 0.4 * c * 0.02, 1e-13);

  // Separating fast: the contact would pull; it is clamped to zero and the dissipation is the
  // elastic power F_e·v_n given up.
  ASSERT_TRUE(contact_force(body(va), body(vb, {100.0, 0.0}), parameters, f));
  EXPECT_EQ(f.normal_force, 0.0);
  EXPECT_EQ(f.force_on_b.x, 0.0);
  EXPECT_NEAR(f.dissipation_rate, elastic * 100.0, 1e-11);
}

TEST(ContactLaw, RegularisedCoulombFrictionByHand) {
  // Same pair, normal (1, 0), tangent (0, 1), μ = 0.5, no normal damping.
  const auto va = square({0.0, 0.0}, 1.0);
  const auto vb = square({0.8, 0.0}, 1.0);
  ContactParameters parameters;
  parameters.friction = 0.5;
  const double k = 2.0 * std::sqrt(pi);
  const double c = 2.0 * std::sqrt(0.5 * k);
  const double elastic = 0.2 * 2.0 * std::sqrt(pi);
  ContactForce f;

  // Slow slip (c_c·v_t < μF_n): viscous, F_t = −c_c v_t.
  ASSERT_TRUE(contact_force(body(va), body(vb, {0.0, 1e-3}), parameters, f));
  EXPECT_NEAR(f.force_on_b.y, -c * 1e-3, 1e-15);
  EXPECT_NEAR(f.dissipation_rate, c * 1e-6, 1e-16);
  // Fast slip: Coulomb's limit, opposing the slip.
  ASSERT_TRUE(contact_force(body(va), body(vb, {0.0, -10.0}), parameters, f));
  EXPECT_NEAR(f.force_on_b.y, 0.5 * elastic, 1e-14);
  EXPECT_NEAR(f.force_on_b.x, elastic, 1e-14);
  EXPECT_NEAR(f.dissipation_rate, 0.5 * elastic * 10.0, 1e-12);

  // Slip from spin: b turning at ω = 20 about its centroid (1.3, 0.5) moves its material at
  // p = (0.9, 0.5) with ω × (−0.4, 0) = (0, −8). Friction on b is +μF_n along y, and its
  // torque (−0.4)·μF_n opposes the spin.
  ASSERT_TRUE(contact_force(body(va), body(vb, {}, 20.0), parameters, f));
  EXPECT_NEAR(f.force_on_b.y, 0.5 * elastic, 1e-14);
  EXPECT_NEAR(f.torque_on_b, -0.4 * 0.5 * elastic, 1e-14);
  EXPECT_NEAR(f.torque_on_a, -(0.9 - 0.5) * 0.5 * elastic, 1e-14);  // (0.4, 0) × (−F)
}

TEST(ContactLaw, InvariantUnderRigidMotionOfThePair) {
  // Rotating both bodies by θ and shifting them rotates the force and leaves the torques,
  // normal force and energy unchanged. Tolerance 1e-11 relative: the overlap is recomputed
  // from rotated (rounded) vertices, which moves the crossings by ~1e-16·|x| and the normal by
  // that over the chord length.
  Random random(5);
  const double theta = 0.7;
  const double cs = std::cos(theta), sn = std::sin(theta);
  auto move = [&](Vec2 p) { return Vec2{3.0 + cs * p.x - sn * p.y, -2.0 + sn * p.x + cs * p.y}; };
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec2 ca{random.uniform(-0.5, 0.5), random.uniform(-0.5, 0.5)};
    const double phi = random.uniform(0.0, 2.0 * pi);
    const Vec2 cb = ca + random.uniform(0.3, 1.0) * Vec2{std::cos(phi), std::sin(phi)};
    const auto va = random_convex_polygon(random, ca, 0.6);
    const auto vb = random_convex_polygon(random, cb, 0.6);
    std::vector<Vec2> wa, wb;
    for (Vec2 p : va) wa.push_back(move(p));
    for (Vec2 p : vb) wb.push_back(move(p));
    ContactParameters parameters;
    ContactForce f, g;
    const bool hit = contact_force(body(va), body(vb), parameters, f);
    if (!hit || f.normal_force < 1e-6) continue;  // skip contacts too shallow to compare
    ASSERT_TRUE(contact_force(body(wa), body(wb), parameters, g));
    ++checked;
    const double tol = 1e-11 * f.normal_force;
    const Vec2 rotated{cs * f.force_on_b.x - sn * f.force_on_b.y,
                       sn * f.force_on_b.x + cs * f.force_on_b.y};
    EXPECT_LE(distance(g.force_on_b, rotated), tol) << "trial " << trial;
    EXPECT_NEAR(g.torque_on_a, f.torque_on_a, tol);
    EXPECT_NEAR(g.torque_on_b, f.torque_on_b, tol);
    EXPECT_NEAR(g.normal_force, f.normal_force, tol);
    EXPECT_NEAR(g.energy, f.energy, 1e-11 * f.energy);
  }
  EXPECT_GT(checked, 50);
}

// --- cell list -----------------------------------------------------------------------------------

std::vector<CandidatePair> brute_force_pairs(const std::vector<Vec2>& centre,
                                             const std::vector<double>& radius) {
  std::vector<CandidatePair> pairs;
  for (std::uint32_t i = 0; i < centre.size(); ++i)
    for (std::uint32_t j = i + 1; j < centre.size(); ++j)
      if (bounding_circles_overlap(centre[i], radius[i], centre[j], radius[j]))
        pairs.push_back({i, j});
  return pairs;
}

struct Bodies {
  std::vector<Vec2> centre;
  std::vector<double> x, y, radius;
  void add(Vec2 c, double r) {
    centre.push_back(c);
    x.push_back(c.x);
    y.push_back(c.y);
    radius.push_back(r);
  }
};

// Bodies in an annulus, spaced like cells of the ring, with radii 0.3–0.9 l0.
Bodies ring_of_bodies(Random& random, std::size_t n) {
  Bodies bodies;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = std::sqrt(random.uniform(20.0 * 20.0, 26.0 * 26.0));
    const double phi = random.uniform(0.0, 2.0 * pi);
    bodies.add({r * std::cos(phi), r * std::sin(phi)}, random.uniform(0.3, 0.9));
  }
  return bodies;
}

TEST(CellList, FindsExactlyTheBruteForcePairs) {
  // Exact equality: both use the same predicate on the same doubles, and the output order is
  // the canonical (i, j) order.
  Random random(31);
  const Bodies bodies = ring_of_bodies(random, 3000);
  const auto expected = brute_force_pairs(bodies.centre, bodies.radius);
  CellList cells;
  std::vector<CandidatePair> pairs;
  cells.update(bodies.x.data(), bodies.y.data(), bodies.radius.data(), bodies.x.size());
  cells.candidate_pairs(pairs);
  EXPECT_GT(expected.size(), 3000u);
  EXPECT_TRUE(pairs == expected) << pairs.size() << " pairs, brute force " << expected.size();
  EXPECT_GE(cells.cell_size(), 2.0 * *std::max_element(bodies.radius.begin(), bodies.radius.end()));
  EXPECT_LE(cells.cells_x() * cells.cells_y(), 2 * bodies.x.size());

  // Vec2 overload, and a second update in place with moved bodies.
  Bodies moved = bodies;
  for (std::size_t k = 0; k < moved.x.size(); ++k) {
    moved.centre[k] = 1.05 * moved.centre[k];
    moved.x[k] = moved.centre[k].x;
    moved.y[k] = moved.centre[k].y;
  }
  cells.update(moved.centre.data(), moved.radius.data(), moved.centre.size());
  cells.candidate_pairs(pairs);
  EXPECT_TRUE(pairs == brute_force_pairs(moved.centre, moved.radius));
}

TEST(CellList, PredicateFiltersPairs) {
  Random random(32);
  const Bodies bodies = ring_of_bodies(random, 1000);
  auto keep = [](std::uint32_t i, std::uint32_t j) { return (i + j) % 3 != 0; };
  std::vector<CandidatePair> expected;
  for (CandidatePair p : brute_force_pairs(bodies.centre, bodies.radius))
    if (keep(p.i, p.j)) expected.push_back(p);
  CellList cells;
  cells.update(bodies.centre.data(), bodies.radius.data(), bodies.centre.size());
  std::vector<CandidatePair> pairs;
  cells.candidate_pairs(pairs, keep);
  EXPECT_TRUE(pairs == expected);
}

TEST(CellList, DegenerateAndSpreadOutInputs) {
  CellList cells;
  std::vector<CandidatePair> pairs{{0, 1}};
  cells.update(static_cast<const Vec2*>(nullptr), nullptr, 0);
  cells.candidate_pairs(pairs);
  EXPECT_TRUE(pairs.empty());

  Bodies one;
  one.add({1.0, 2.0}, 0.5);
  cells.update(one.centre.data(), one.radius.data(), 1);
  cells.candidate_pairs(pairs);
  EXPECT_TRUE(pairs.empty());

  // 40 bodies on one point: every pair. Then zero radii: none (circles must overlap with
  // positive area).
  Bodies stack;
  for (int k = 0; k < 40; ++k) stack.add({5.0, 5.0}, 0.5);
  cells.update(stack.centre.data(), stack.radius.data(), 40);
  cells.candidate_pairs(pairs);
  EXPECT_EQ(pairs.size(), 40u * 39u / 2u);
  std::fill(stack.radius.begin(), stack.radius.end(), 0.0);
  cells.update(stack.centre.data(), stack.radius.data(), 40);
  cells.candidate_pairs(pairs);
  EXPECT_TRUE(pairs.empty());

  // Two clusters 1e6 l0 apart: the grid's cell count stays capped at max(2N, 64) and the
  // pairs are still exact.
  Random random(33);
  Bodies far;
  for (int k = 0; k < 300; ++k) {
    const Vec2 base = (k % 2 == 0) ? Vec2{0.0, 0.0} : Vec2{1e6, -3e5};
    far.add(base + Vec2{random.uniform(0.0, 10.0), random.uniform(0.0, 10.0)},
            random.uniform(0.2, 0.7));
  }
  cells.update(far.centre.data(), far.radius.data(), far.centre.size());
  cells.candidate_pairs(pairs);
  EXPECT_LE(cells.cells_x() * cells.cells_y(), 600u);
  EXPECT_TRUE(pairs == brute_force_pairs(far.centre, far.radius));

  // A blown-up simulation is reported, not binned.
  far.centre[7].x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(cells.update(far.centre.data(), far.radius.data(), far.centre.size()),
               std::domain_error);
}

TEST(CellList, ReusesItsOutputBuffer) {
  // Once the pair vector is large enough, refilling it with as many pairs or fewer keeps its
  // storage (the caller's vector is cleared, not shrunk).
  Random random(34);
  const Bodies bodies = ring_of_bodies(random, 500);
  CellList cells;
  std::vector<CandidatePair> pairs;
  cells.update(bodies.centre.data(), bodies.radius.data(), bodies.centre.size());
  cells.candidate_pairs(pairs);
  const CandidatePair* storage = pairs.data();
  const auto first = pairs;
  for (int repeat = 0; repeat < 3; ++repeat) {
    cells.update(bodies.centre.data(), bodies.radius.data(), bodies.centre.size());
    cells.candidate_pairs(pairs);
    EXPECT_EQ(pairs.data(), storage);
    EXPECT_TRUE(pairs == first);  // deterministic
  }
}

// --- Voronoi cells as the DEM sees them ---------------------------------------------------------

// Voronoi cells of a disordered square lattice (each generator uniform in its unit square, as
// the default lattice of docs/mesh.md), cells at least 2 l0 inside the lattice's edge only, with
// the pairs of cells that share an edge (the Delaunay edges). Neighbours' shared vertices are the
// same doubles, as in the project's mesh.
struct VoronoiCells {
  std::vector<std::vector<Vec2>> cells;
  std::vector<CandidatePair> neighbours;
};

VoronoiCells voronoi_cells(std::size_t side, std::uint64_t seed) {
  using Triangulation = CGAL::Delaunay_triangulation_2<Kernel>;
  Random random(seed);
  std::vector<ExactPoint> generators;
  for (std::size_t i = 0; i < side; ++i)
    for (std::size_t j = 0; j < side; ++j)
      generators.emplace_back(static_cast<double>(i) + random.uniform(0, 1),
                              static_cast<double>(j) + random.uniform(0, 1));
  const Triangulation dt(generators.begin(), generators.end());
  VoronoiCells result;
  std::map<Triangulation::Vertex_handle, std::uint32_t> index;
  std::map<Triangulation::Face_handle, Vec2> circumcentre;
  const double inner = static_cast<double>(side) - 2.0;
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
    const double gx = to_nearest_double(v->point().x()), gy = to_nearest_double(v->point().y());
    if (gx < 2.0 || gy < 2.0 || gx > inner || gy > inner) continue;
    std::vector<Vec2> cell;
    auto f = dt.incident_faces(v), done = f;
    do {  // counter-clockwise around v
      auto it = circumcentre.find(f);
      if (it == circumcentre.end()) {
        const ExactPoint c = dt.circumcenter(f);
        it =
            circumcentre.emplace(f, Vec2{to_nearest_double(c.x()), to_nearest_double(c.y())}).first;
      }
      cell.push_back(it->second);
    } while (++f != done);
    if (cell.size() > kMaxContactPolygonVertices) continue;
    index[v] = static_cast<std::uint32_t>(result.cells.size());
    result.cells.push_back(cell);
  }
  for (auto e = dt.finite_edges_begin(); e != dt.finite_edges_end(); ++e) {
    const auto u = e->first->vertex(Triangulation::cw(e->second));
    const auto w = e->first->vertex(Triangulation::ccw(e->second));
    if (!index.count(u) || !index.count(w)) continue;
    const auto ij = std::minmax(index[u], index[w]);
    result.neighbours.push_back({ij.first, ij.second});
  }
  std::sort(result.neighbours.begin(), result.neighbours.end(),
            [](CandidatePair p, CandidatePair q) { return p.i != q.i ? p.i < q.i : p.j < q.j; });
  return result;
}

// Moves every cell rigidly about its centroid: a rotation and a shift, each component
// uniform in ±amplitude (rad and l0).
void move_rigidly(std::vector<std::vector<Vec2>>& cells, double amplitude, Random& random) {
  for (auto& cell : cells) {
    const Vec2 c = centroid_of(cell);
    const double t = random.uniform(-amplitude, amplitude);
    const Vec2 shift{random.uniform(-amplitude, amplitude), random.uniform(-amplitude, amplitude)};
    for (Vec2& p : cell) {
      const Vec2 r = p - c;
      p = c + shift +
          Vec2{std::cos(t) * r.x - std::sin(t) * r.y, std::sin(t) * r.x + std::cos(t) * r.y};
    }
  }
}

TEST(ConvexOverlap, NeighbouringVoronoiCellsNearContact) {
  // The DEM's hardest inputs: cells that shared an edge at t = 0 (same vertex doubles) and
  // have moved apart or into each other by 1e-12 … 3e-2 l0. Against CGAL:
  //  - sharing the edge exactly (no motion): no overlap;
  //  - area to 1e-10 relative plus 1e-15 l0² absolute: the clipped vertices carry round-off
  //    ~1e-16 l0 (relative to the cell size, see convex_overlap), so a sliver along an edge of
  //    length ≲ 1.5 l0 is off by ≲ 1e-16 × 1.5 × a few l0²;
  //  - first moment A·centroid to 1e-13 l0³: that is what sets the contact torque, and it stays
  //    accurate where the centroid alone does not (the tip of a wedge between two nearly
  //    parallel edges is ill-conditioned, ~1e-16 / angle, but carries no area);
  //  - overlaps the code misses have an exact area below 1e-15 l0²;
  //  - the normal is a finite unit vector, and for motions ≤ 1e-3 it is within 0.045 rad of the
  //    shared edge's normal (the edges tilt by ≤ 2e-3 against each other).
  const VoronoiCells lattice = voronoi_cells(14, 8);
  ASSERT_GT(lattice.neighbours.size(), 200u);
  std::size_t hits = 0, misses_below_round_off = 0;
  double worst_area = 0.0, worst_moment = 0.0;
  for (double amplitude : {0.0, 1e-12, 1e-9, 1e-6, 1e-3, 3e-2}) {
    auto cells = lattice.cells;
    Random random(static_cast<std::uint64_t>(1e12 * amplitude) + 1);
    if (amplitude > 0.0) move_rigidly(cells, amplitude, random);
    for (CandidatePair p : lattice.neighbours) {
      const auto& a = cells[p.i];
      const auto& b = cells[p.j];
      const ExactOverlap exact = exact_overlap(a, b);
      PolygonOverlap o;
      const bool hit = overlap(a, b, o);
      if (amplitude == 0.0) {
        EXPECT_FALSE(hit) << "pair " << p.i << " " << p.j;
        EXPECT_EQ(exact.area, 0.0);
        continue;
      }
      if (!hit) {
        EXPECT_LE(exact.area, 1e-15) << "amplitude " << amplitude;
        misses_below_round_off += exact.area > 0.0;
        continue;
      }
      ++hits;
      const double area_error = std::fabs(o.area - exact.area);
      const double moment_error = distance(o.area * o.centroid, exact.area * exact.centroid);
      worst_area = std::max(worst_area, area_error);
      worst_moment = std::max(worst_moment, moment_error);
      EXPECT_LE(area_error, 1e-10 * exact.area + 1e-15) << "amplitude " << amplitude;
      EXPECT_LE(moment_error, 1e-13) << "amplitude " << amplitude;
      EXPECT_TRUE(std::isfinite(o.centroid.x) && std::isfinite(o.centroid.y));
      EXPECT_NEAR(ringfrag::norm(o.normal), 1.0, 1e-14);
      if (amplitude <= 1e-3) {
        // The shared edge: the two vertices the cells had in common.
        std::vector<Vec2> shared;
        for (const Vec2& q : lattice.cells[p.i])
          for (const Vec2& r : lattice.cells[p.j])
            if (q.x == r.x && q.y == r.y) shared.push_back(q);
        ASSERT_EQ(shared.size(), 2u);
        const Vec2 edge = shared[1] - shared[0];
        const double cosine = std::fabs(ringfrag::cross(edge, o.normal)) / ringfrag::norm(edge);
        EXPECT_GE(cosine, std::cos(0.045))
            << "amplitude " << amplitude << ", pair " << p.i << " " << p.j;
      }
    }
  }
  std::printf(
      "[ overlap  ] near-contact neighbours: %zu overlaps, %zu below round-off missed; "
      "worst area error %.1e l0², first-moment error %.1e l0³\n",
      hits, misses_below_round_off, worst_area, worst_moment);
  EXPECT_GT(hits, 500u);
}

// --- throughput (not run by default: --gtest_also_run_disabled_tests) ---------------------------

// Best of `rounds` timings of `work` [s]: the minimum is the least disturbed by other load.
template <class Work>
double best_seconds(int rounds, Work&& work) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < rounds; ++r) {
    const auto start = std::chrono::steady_clock::now();
    work();
    best = std::min(
        best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return best;
}

TEST(ContactThroughput, DISABLED_OverlapsPerSecond) {
  // One thread, best of 7 rounds. "2nd-neighbours" = the candidate pairs of an intact solid
  // (few overlap); "neighbours" = the same cells' direct neighbours, as after all beams broke
  // (about half overlap a little).
  VoronoiCells voronoi = voronoi_cells(110, 123);
  Random random(124);
  move_rigidly(voronoi.cells, 0.03, random);
  std::vector<ContactBody> bodies;
  std::vector<Vec2> centre;
  std::vector<double> radius;
  for (const auto& cell : voronoi.cells) {
    bodies.push_back(body(cell));
    centre.push_back(bodies.back().centroid);
    radius.push_back(bounding_radius(cell.data(), cell.size(), centre.back()));
  }
  CellList cells;
  std::vector<CandidatePair> candidates, bonded, unbonded;
  cells.update(centre.data(), radius.data(), centre.size());
  cells.candidate_pairs(candidates);
  for (CandidatePair p : candidates) {
    const bool neighbours = std::binary_search(
        voronoi.neighbours.begin(), voronoi.neighbours.end(), p,
        [](CandidatePair x, CandidatePair y) { return x.i != y.i ? x.i < y.i : x.j < y.j; });
    (neighbours ? bonded : unbonded).push_back(p);
  }
  const int rounds = 7, repeats = 20;
  for (const auto* set : {&unbonded, &bonded}) {
    const char* name = (set == &bonded) ? "neighbours" : "2nd-neighbours";
    const auto& pairs = *set;
    const double calls = static_cast<double>(repeats) * static_cast<double>(pairs.size());
    std::size_t hits = 0;
    double seconds = best_seconds(rounds, [&] {
      hits = 0;
      PolygonOverlap o;
      for (int r = 0; r < repeats; ++r) {
        for (CandidatePair p : pairs) {
          const ContactBody& a = bodies[p.i];
          const ContactBody& b = bodies[p.j];
          hits += convex_overlap(a.vertices, a.n_vertices, a.centroid, b.vertices, b.n_vertices,
                                 b.centroid, o);
        }
      }
    });
    std::printf(
        "[ contact  ] convex_overlap, %s: %.2f M pairs/s (%.0f ns/pair, %zu pairs, %.0f%% "
        "overlap)\n",
        name, calls / seconds * 1e-6, seconds / calls * 1e9, pairs.size(),
        100.0 * static_cast<double>(hits) / calls);

    ContactParameters parameters;
    parameters.damping = 0.1;
    parameters.friction = 0.3;
    double sink = 0.0;
    seconds = best_seconds(rounds, [&] {
      ContactForce f;
      for (int r = 0; r < repeats; ++r)
        for (CandidatePair p : pairs)
          if (contact_force(bodies[p.i], bodies[p.j], parameters, f)) sink += f.normal_force;
    });
    std::printf(
        "[ contact  ] contact_force (damped, friction), %s: %.2f M pairs/s (%.0f ns/pair) [%g]\n",
        name, calls / seconds * 1e-6, seconds / calls * 1e9, sink);
  }

  std::vector<CandidatePair> pairs;
  const double seconds = best_seconds(rounds, [&] {
    for (int r = 0; r < 10; ++r) {
      cells.update(centre.data(), radius.data(), centre.size());
      cells.candidate_pairs(pairs);
    }
  });
  const double seconds_update = best_seconds(rounds, [&] {
    for (int r = 0; r < 10; ++r) cells.update(centre.data(), radius.data(), centre.size());
  });
  std::printf(
      "[ contact  ] cell list update + pairs: %.2f M bodies/s, update alone %.2f M bodies/s "
      "(%zu bodies, %zu pairs)\n",
      10.0 * static_cast<double>(centre.size()) / seconds * 1e-6,
      10.0 * static_cast<double>(centre.size()) / seconds_update * 1e-6, centre.size(),
      pairs.size());
}

}  // namespace
