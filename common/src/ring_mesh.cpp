// SPDX-License-Identifier: GPL-3.0-or-later
// Voronoi cells from CGAL's Delaunay triangulation, cut to the annulus with chords.
//
// Why the cut is written here rather than with a polygon-clipping library: the chord rule is
// not a set operation (it replaces arcs by straight chords), and the crossing points must be
// bit-identical in the two cells that share an edge so that links are exact. Each Voronoi edge
// is therefore intersected with a circle in one canonical orientation.
#include "ringfrag/common/ring_mesh.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/lattice.hpp"
#include "ringfrag/common/memory_limit.hpp"

namespace ringfrag {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using FaceBase = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, Tds>;

constexpr int kOuterChord = -1;  // edge tag: chord on r = R (strip: the right end x = L)
constexpr int kInnerChord = -2;  // edge tag: chord on r = R_in (strip: the left end x = 0)
constexpr int kFreeEdge = -3;    // edge tag: other boundary (strip: the long sides)

/// A polygon whose edge k runs from vertex k to vertex k+1 and carries a tag: the generator
/// index of the Voronoi neighbour across it, or a chord tag.
struct TaggedPolygon {
  std::vector<Vec2> vertex;
  std::vector<int> tag;
  void clear() {
    vertex.clear();
    tag.clear();
  }
};

bool lexicographic_less(Vec2 a, Vec2 b) {
  return a.x < b.x || (a.x == b.x && a.y < b.y);
}

/// Cuts `in` to the side of the circle |x| = radius that is kept (inside the disc for the outer
/// boundary, outside for the inner one); each run of boundary outside the kept side is replaced
/// by the chord between its two crossings. The result is convex: it consists of points of the
/// convex input's boundary taken in boundary order.
void cut_with_chords(const TaggedPolygon& in, double radius, bool keep_inside, int chord_tag,
                     TaggedPolygon& out) {
  out.clear();
  const double r2 = radius * radius;
  const std::size_t n = in.vertex.size();
  auto kept = [&](Vec2 p) { return keep_inside ? dot(p, p) <= r2 : dot(p, p) >= r2; };
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 p = in.vertex[k];
    const Vec2 q = in.vertex[(k + 1) % n];
    const bool kept_p = kept(p), kept_q = kept(q);
    if (kept_p) {
      out.vertex.push_back(p);
      out.tag.push_back(in.tag[k]);
    }
    // Crossings with the circle, computed with the segment in canonical orientation so that
    // the neighbour across this edge finds bit-identical points.
    const bool swapped = lexicographic_less(q, p);
    const Vec2 a = swapped ? q : p;
    const Vec2 d = swapped ? p - q : q - p;
    const double qa = dot(d, d), qb = dot(a, d), qc = dot(a, a) - r2;
    double disc = qb * qb - qa * qc;
    if (qa == 0.0) continue;
    if (kept_p == kept_q && !(disc > 0.0)) continue;
    disc = std::sqrt(std::max(disc, 0.0));
    // Roots of qa t² + 2 qb t + qc = 0 without cancellation; t_low ≤ t_high.
    const double s = qb >= 0 ? -(qb + disc) : -(qb - disc);
    double t_low = s / qa, t_high = s != 0.0 ? qc / s : t_low;
    if (t_low > t_high) std::swap(t_low, t_high);
    const bool kept_a = swapped ? kept_q : kept_p;
    Vec2 crossing[2];
    int n_cross = 0;
    if (kept_p != kept_q) {
      // One crossing: the root where the kept status changes, clamped against round-off.
      // Along a, the segment is inside the disc between t_low and t_high.
      const bool inside_a = keep_inside ? kept_a : !kept_a;
      const double t = std::clamp(inside_a ? t_high : t_low, 0.0, 1.0);
      crossing[n_cross++] = a + t * d;
    } else if (keep_inside == !kept_p && t_low > 0.0 && t_high < 1.0) {
      // Both ends outside the disc and the segment passes through it: two crossings.
      crossing[n_cross++] = a + t_low * d;
      crossing[n_cross++] = a + t_high * d;
      if (swapped) std::swap(crossing[0], crossing[1]);
    } else {
      continue;
    }
    // Walking p → q, the kept status alternates at each crossing.
    bool status = kept_p;
    for (int c = 0; c < n_cross; ++c) {
      status = !status;
      out.vertex.push_back(crossing[c]);
      out.tag.push_back(status ? in.tag[k] : chord_tag);
    }
  }
}

/// Removes consecutive duplicate vertices (zero-length edges), keeping the tag of the edge that
/// follows, so that the remaining edges keep their neighbours.
void remove_zero_edges(TaggedPolygon& poly, double tolerance) {
  auto same = [&](Vec2 a, Vec2 b) {
    return std::abs(a.x - b.x) <= tolerance && std::abs(a.y - b.y) <= tolerance;
  };
  TaggedPolygon clean;
  for (std::size_t k = 0; k < poly.vertex.size(); ++k) {
    if (!clean.vertex.empty() && same(clean.vertex.back(), poly.vertex[k])) {
      clean.tag.back() = poly.tag[k];
      continue;
    }
    clean.vertex.push_back(poly.vertex[k]);
    clean.tag.push_back(poly.tag[k]);
  }
  while (clean.vertex.size() > 1 && same(clean.vertex.back(), clean.vertex.front())) {
    clean.vertex.pop_back();
    clean.tag.pop_back();  // the edge from the last to the first vertex had zero length
  }
  poly = std::move(clean);
}

/// Peak memory of building a mesh per generator of the lattice square (Delaunay triangulation,
/// Voronoi cells, the mesh): 580 bytes measured with /usr/bin/time on `ringfrag mesh` of discs
/// of R = 50 and 150 (docs/performance.md); a little less here, so that only a mesh that surely
/// cannot fit is refused.
constexpr double kMeshBytesPerLatticePoint = 500.0;

void check_geometry(const MeshParameters& p) {
  if (!(p.outer_radius >= 2.0))
    throw ConfigError("ring.R",
                      fmt::format("R = {} l0 is too small (at least 2 l0)", p.outer_radius));
  // The lattice covers the square around the ring (build_tessellation), whatever its thickness.
  const double side = 2.0 * (std::ceil(p.outer_radius) + 8.0);
  check_fits_in_memory(
      side * side * kMeshBytesPerLatticePoint,
      fmt::format("a mesh of R = {} l0 ({:.2g} lattice points)", p.outer_radius, side * side),
      "ring.R");
  const double dr = p.outer_radius * p.thickness;
  if (dr < 1.0)
    throw ConfigError(
        "ring.thickness",
        fmt::format("the ring is {:.3g} l0 thick (R*thickness); it must be at least one "
                    "cell (1 l0) thick",
                    dr));
  if (p.thickness < 1.0 && p.inner_radius() < 2.0)
    throw ConfigError(
        "ring.thickness",
        fmt::format("the hole (radius {:.3g} l0) would be smaller than a few cells; use "
                    "thickness = 1 for a full disc or leave a hole of at least 2 l0",
                    p.inner_radius()));
}

struct Tessellation {
  Delaunay dt;
  std::vector<Vec2> points;
  std::vector<Vec2> circumcenter;  // per finite face id
};

/// Lattice over [−h − pad, h + pad)² and its Delaunay triangulation. The padding makes every
/// cell that can reach the body (|x|, |y| ≤ h) a bounded Voronoi cell.
void build_tessellation(const MeshParameters& p, Tessellation& t, int h) {
  const int pad = p.lattice == LatticeType::poisson ? 8 : 4;
  const int half_width = h + pad;
  t.points = generate_lattice(p.lattice, p.disorder, p.seed, half_width);
  std::vector<std::pair<Kernel::Point_2, int>> input;
  input.reserve(t.points.size());
  for (std::size_t i = 0; i < t.points.size(); ++i)
    input.emplace_back(Kernel::Point_2(t.points[i].x, t.points[i].y), static_cast<int>(i));
  t.dt.insert(input.begin(), input.end());
  int id = 0;
  t.circumcenter.clear();
  for (auto f = t.dt.finite_faces_begin(); f != t.dt.finite_faces_end(); ++f) {
    f->info() = id++;
    const auto c = t.dt.circumcenter(f);
    t.circumcenter.push_back({c.x(), c.y()});
  }
}

/// The Voronoi cell of `v`, CCW, each edge tagged with the neighbouring generator. False if the
/// cell is unbounded.
bool voronoi_cell(const Tessellation& t, Delaunay::Vertex_handle v, TaggedPolygon& cell) {
  cell.clear();
  auto start = t.dt.incident_faces(v), f = start;
  do {
    if (t.dt.is_infinite(f)) return false;
    cell.vertex.push_back(t.circumcenter[f->info()]);
    // The face after f (counter-clockwise around v) shares the edge (v, f->vertex(cw(i))),
    // which is dual to the Voronoi edge from f's circumcentre to the next one.
    const int i = f->index(v);
    cell.tag.push_back(f->vertex(Delaunay::cw(i))->info());
  } while (++f != start);
  return true;
}

/// Cuts `in` to the half-plane dot(normal, x) ≤ offset; the part outside is replaced by the
/// straight piece of the line (tagged `line_tag`). Crossings are computed with the edge in
/// canonical orientation, as for the circles.
void cut_with_halfplane(const TaggedPolygon& in, Vec2 normal, double offset, int line_tag,
                        TaggedPolygon& out) {
  out.clear();
  const std::size_t n = in.vertex.size();
  auto kept = [&](Vec2 x) { return dot(normal, x) <= offset; };
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 p = in.vertex[k], q = in.vertex[(k + 1) % n];
    const bool kept_p = kept(p), kept_q = kept(q);
    if (kept_p) {
      out.vertex.push_back(p);
      out.tag.push_back(in.tag[k]);
    }
    if (kept_p == kept_q) continue;
    const bool swapped = lexicographic_less(q, p);
    const Vec2 a = swapped ? q : p, b = swapped ? p : q;
    const double fa = dot(normal, a) - offset, fb = dot(normal, b) - offset;
    const double t = std::clamp(fa / (fa - fb), 0.0, 1.0);
    out.vertex.push_back(a + t * (b - a));
    out.tag.push_back(kept_p ? line_tag : in.tag[k]);
  }
}

/// Turns the Voronoi cells of the generators selected by `near_region` into mesh cells with
/// `cut` (which tags boundary edges kOuterChord / kInnerChord / kFreeEdge), drops slivers and
/// builds the links.
template <class NearRegion, class Cut>
void assemble_cells(const Tessellation& t, const MeshParameters& p, double tolerance,
                    NearRegion near_region, Cut cut, RingMesh& mesh) {
  std::vector<Delaunay::Vertex_handle> by_index(t.points.size());
  for (auto v = t.dt.finite_vertices_begin(); v != t.dt.finite_vertices_end(); ++v)
    by_index[v->info()] = v;

  // Visit generators in index order (row-major grid: spatially coherent cell numbering).
  std::vector<int> cell_of_generator(t.points.size(), -1);
  std::vector<std::vector<int>> edge_tags;  // per kept cell
  TaggedPolygon voronoi, clipped;
  mesh.vertex_offset.assign(1, 0);
  for (std::size_t g = 0; g < t.points.size(); ++g) {
    const Vec2 gp = t.points[g];
    if (!near_region(gp)) continue;
    if (by_index[g] == Delaunay::Vertex_handle() || !voronoi_cell(t, by_index[g], voronoi))
      throw std::logic_error("unbounded Voronoi cell near the body; lattice padding too small");
    cut(voronoi, clipped);
    remove_zero_edges(clipped, tolerance);
    if (clipped.vertex.size() < 3) continue;
    const PolygonMoments m = polygon_moments(clipped.vertex.data(), clipped.vertex.size());
    if (!(m.area > 0.0)) continue;
    mesh.area_clipped += m.area;
    if (m.area < p.min_area) {
      mesh.area_dropped += m.area;
      ++mesh.n_dropped;
      continue;
    }
    cell_of_generator[g] = static_cast<int>(mesh.area.size());
    mesh.vertices.insert(mesh.vertices.end(), clipped.vertex.begin(), clipped.vertex.end());
    mesh.vertex_offset.push_back(mesh.vertices.size());
    mesh.area.push_back(m.area);
    mesh.centroid.push_back(m.centroid);
    mesh.polar_moment.push_back(m.polar_moment);
    const auto has = [&](int tag) {
      return std::find(clipped.tag.begin(), clipped.tag.end(), tag) != clipped.tag.end();
    };
    mesh.on_outer_surface.push_back(has(kOuterChord));
    mesh.on_inner_surface.push_back(has(kInnerChord));
    mesh.generator.push_back(gp);
    edge_tags.push_back(clipped.tag);
  }
  mesh.area_kept = mesh.area_clipped - mesh.area_dropped;

  // Links: every edge whose tag is a kept neighbour, taken once from the lower cell id.
  const double min_link_length = 1e-9;  // [l0] shorter shared edges carry no beam
  for (std::size_t c = 0; c < mesh.n_cells(); ++c) {
    const Vec2* v = mesh.cell_vertices(c);
    const std::size_t n = mesh.vertex_count(c);
    for (std::size_t k = 0; k < n; ++k) {
      const int tag = edge_tags[c][k];
      if (tag < 0) continue;
      const int other = cell_of_generator[tag];
      if (other <= static_cast<int>(c)) continue;  // dropped, outside, or counted already
      Link link;
      link.cell_a = static_cast<int>(c);
      link.cell_b = other;
      link.edge_begin = v[k];
      link.edge_end = v[(k + 1) % n];
      link.length = norm(link.edge_end - link.edge_begin);
      if (link.length > min_link_length) mesh.links.push_back(link);
    }
  }
}

}  // namespace

RingMesh build_ring_mesh(const MeshParameters& p) {
  check_geometry(p);
  Tessellation t;
  build_tessellation(p, t, static_cast<int>(std::ceil(p.outer_radius)));

  RingMesh mesh;
  mesh.parameters = p;
  mesh.outer_radius = p.outer_radius;
  mesh.inner_radius = p.thickness >= 1.0 ? 0.0 : p.inner_radius();
  const double r_out = mesh.outer_radius, r_in = mesh.inner_radius;
  mesh.area_ring = M_PI * (r_out * r_out - r_in * r_in);
  // A cell reaches at most ~1.6 l0 from its generator on the vectorizable lattice (a few l0 on
  // the Poisson one, beyond 3 l0 with probability ~e^(-9π)); generators farther than 3 l0 from
  // the annulus cannot contribute and are skipped to save the clipping work.
  const auto near_annulus = [&](Vec2 g) {
    const double r = norm(g);
    return r <= r_out + 3.0 && r >= r_in - 3.0;
  };
  TaggedPolygon outer_cut;
  const auto cut = [&](const TaggedPolygon& voronoi, TaggedPolygon& out) {
    if (r_in > 0.0) {
      cut_with_chords(voronoi, r_out, true, kOuterChord, outer_cut);
      cut_with_chords(outer_cut, r_in, false, kInnerChord, out);
    } else {
      cut_with_chords(voronoi, r_out, true, kOuterChord, out);
    }
  };
  assemble_cells(t, p, 1e-12 * std::max(1.0, r_out), near_annulus, cut, mesh);
  return mesh;
}

RingMesh build_strip_mesh(const MeshParameters& lattice, double length, double width) {
  if (!(length >= 2.0)) throw ConfigError("strip.length", "the strip must be at least 2 l0 long");
  if (!(width >= 1.0)) throw ConfigError("strip.width", "the strip must be at least 1 l0 wide");
  Tessellation t;
  build_tessellation(lattice, t, static_cast<int>(std::ceil(0.5 * std::max(length, width))));
  RingMesh mesh;
  mesh.parameters = lattice;
  const double hx = 0.5 * length, hy = 0.5 * width;
  mesh.area_ring = length * width;
  const auto near_strip = [&](Vec2 g) {
    return std::abs(g.x) <= hx + 3.0 && std::abs(g.y) <= hy + 3.0;
  };
  TaggedPolygon a, b, c;
  const auto cut = [&](const TaggedPolygon& voronoi, TaggedPolygon& out) {
    cut_with_halfplane(voronoi, {-1, 0}, hx, kInnerChord, a);  // x ≥ −L/2: the left end
    cut_with_halfplane(a, {1, 0}, hx, kOuterChord, b);         // x ≤ L/2: the right end
    cut_with_halfplane(b, {0, -1}, hy, kFreeEdge, c);
    cut_with_halfplane(c, {0, 1}, hy, kFreeEdge, out);
  };
  assemble_cells(t, lattice, 1e-12 * std::max(1.0, hx), near_strip, cut, mesh);
  // Centre the strip on x ∈ [0, L].
  for (Vec2& v : mesh.vertices) v.x += hx;
  for (Vec2& v : mesh.centroid) v.x += hx;
  for (Vec2& v : mesh.generator) v.x += hx;
  for (Link& l : mesh.links) {
    l.edge_begin.x += hx;
    l.edge_end.x += hx;
  }
  return mesh;
}

double chord_annulus_area(const MeshParameters& p) {
  check_geometry(p);
  Tessellation t;
  build_tessellation(p, t, static_cast<int>(std::ceil(p.outer_radius)));
  const double r_out = p.outer_radius, r_in = p.thickness >= 1.0 ? 0.0 : p.inner_radius();
  // Polygon through all crossings of Voronoi edges with the circle, in angular order.
  auto crossing_polygon_area = [&](double radius) {
    std::vector<std::pair<double, Vec2>> points;
    for (auto e = t.dt.finite_edges_begin(); e != t.dt.finite_edges_end(); ++e) {
      const auto f = e->first, g = f->neighbor(e->second);
      if (t.dt.is_infinite(f) || t.dt.is_infinite(g)) continue;
      Vec2 a = t.circumcenter[f->info()], b = t.circumcenter[g->info()];
      if (lexicographic_less(b, a)) std::swap(a, b);
      const Vec2 d = b - a;
      const double qa = dot(d, d), qb = dot(a, d), qc = dot(a, a) - radius * radius;
      const double disc = qb * qb - qa * qc;
      if (qa == 0.0 || disc <= 0.0) continue;
      const double sq = std::sqrt(disc);
      for (double tt : {(-qb - sq) / qa, (-qb + sq) / qa}) {
        if (tt >= 0.0 && tt <= 1.0) {
          const Vec2 x = a + tt * d;
          points.emplace_back(std::atan2(x.y, x.x), x);
        }
      }
    }
    std::sort(points.begin(), points.end(),
              [](const auto& l, const auto& r) { return l.first < r.first; });
    double twice = 0;
    for (std::size_t k = 0; k < points.size(); ++k)
      twice += cross(points[k].second, points[(k + 1) % points.size()].second);
    return 0.5 * twice;
  };
  return crossing_polygon_area(r_out) - (r_in > 0 ? crossing_polygon_area(r_in) : 0.0);
}

}  // namespace ringfrag
