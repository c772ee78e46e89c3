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

/// Peak memory of building a mesh: per generator of the lattice square (the Delaunay
/// triangulation covers it whatever the thickness) and per cell of the ring (the Voronoi cells,
/// the mesh). Measured with /usr/bin/time on `ringfrag mesh` of thin rings (ΔR/R = 0.05) and discs
/// at R = 300 and 600: 160 bytes per point and 1 250–1 360 per cell over the 16 MB of the
/// program (docs/performance.md); a little less here, so that only a mesh that surely cannot fit
/// is refused.
constexpr double kMeshBytesPerLatticePoint = 150.0;
constexpr double kMeshBytesPerCell = 1200.0;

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

/// A cell after the cut, before the sliver rule.
struct ClippedCell {
  std::size_t generator = 0;
  TaggedPolygon polygon;
  double area = 0.0;  // [l0²]
  enum class Fate { kept, merged, dropped } fate = Fate::kept;
  int absorbed_by = -1;  // merged: the clipped cell it was joined to
};

/// Bit-identical points (shared end points are computed once, so they compare exactly).
bool same_point(Vec2 a, Vec2 b) {
  return a.x == b.x && a.y == b.y;
}

/// Turn of a polygon at vertex b (from a to c) against the collinearity tolerance: +1 convex,
/// 0 straight, −1 reflex. Straight means |sin(turn)| ≤ 1e-12: far below any angle of the lattice
/// and far above the round-off of the coordinates (≲ 1e-14 l0 on edges ≳ 1e-9 l0 … 1 l0).
int turn_sign(Vec2 a, Vec2 b, Vec2 c) {
  const Vec2 u = b - a, w = c - b;
  const double turn = cross(u, w), scale = 1e-12 * norm(u) * norm(w);
  return turn > scale ? 1 : (turn < -scale ? -1 : 0);
}

/// The sliver rule "merge" (docs/mesh.md) on the clipped cells, in generator order: each cell
/// below min_area is joined to the neighbour across its longest shared edge (ties: edge order)
/// when their union is convex, else to the next neighbour by edge length whose union is, else
/// dropped. Only neighbours of at least min_area receive slivers, so a union never needs merging
/// again. The union keeps every vertex of both cells but the shared edge's interior; a junction
/// vertex where the union runs straight on between two edges of the same neighbour (or of the
/// same boundary) is removed, in the union and in that neighbour, so that the two still share one
/// edge with the same end points. All other vertices are untouched: shared end points stay
/// bit-identical.
class SliverMerger {
 public:
  SliverMerger(std::vector<ClippedCell>& cells, const std::vector<int>& cell_of_generator)
      : cells_(cells), cell_of_generator_(cell_of_generator) {}

  /// The clipped cell a tag now belongs to (following merges); −1 for a boundary tag or a
  /// generator whose cell is not in the mesh.
  int owner(int tag) const {
    if (tag < 0) return -1;
    int c = cell_of_generator_[static_cast<std::size_t>(tag)];
    while (c >= 0 && cells_[c].fate == ClippedCell::Fate::merged) c = cells_[c].absorbed_by;
    return c;
  }

  void run(double min_area) {
    for (std::size_t s = 0; s < cells_.size(); ++s) {
      if (!(cells_[s].area < min_area)) continue;
      if (!merge_into_a_neighbour(static_cast<int>(s), min_area))
        cells_[s].fate = ClippedCell::Fate::dropped;
    }
  }

 private:
  bool same_side(int tag_a, int tag_b) const {
    if (tag_a < 0 || tag_b < 0) return tag_a == tag_b;
    const int a = owner(tag_a);
    return a >= 0 && a == owner(tag_b);
  }

  bool merge_into_a_neighbour(int s, double min_area) {
    const TaggedPolygon& sp = cells_[s].polygon;
    struct Candidate {
      double length;
      std::size_t edge;
      int cell;
    };
    std::vector<Candidate> candidates;
    const std::size_t n = sp.vertex.size();
    for (std::size_t k = 0; k < n; ++k) {
      const int o = owner(sp.tag[k]);
      if (o < 0 || o == s || cells_[o].fate != ClippedCell::Fate::kept || cells_[o].area < min_area)
        continue;
      candidates.push_back({norm(sp.vertex[(k + 1) % n] - sp.vertex[k]), k, o});
    }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Candidate& a, const Candidate& b) { return a.length > b.length; });
    for (const Candidate& c : candidates)
      if (try_union(s, c.edge, c.cell)) return true;
    return false;
  }

  /// Joins sliver s to cell o across s's edge k if the union is convex.
  bool try_union(int s, std::size_t k, int o) {
    const TaggedPolygon& sp = cells_[s].polygon;
    const TaggedPolygon& op = cells_[o].polygon;
    const std::size_t ns = sp.vertex.size(), no = op.vertex.size();
    const Vec2 a = sp.vertex[k], b = sp.vertex[(k + 1) % ns];
    // o's copy of the edge runs b → a and is tagged with s's generator.
    std::size_t j = no;
    for (std::size_t i = 0; i < no; ++i)
      if (same_point(op.vertex[i], b) && same_point(op.vertex[(i + 1) % no], a) &&
          op.tag[i] == static_cast<int>(cells_[s].generator))
        j = i;
    if (j == no) return false;

    // s from b round to a (all of s but the shared edge), then o from after a round to before b.
    TaggedPolygon u;
    for (std::size_t i = 0; i < ns; ++i) {
      const std::size_t v = (k + 1 + i) % ns;
      u.vertex.push_back(sp.vertex[v]);
      u.tag.push_back(i + 1 < ns ? sp.tag[v] : op.tag[(j + 1) % no]);
    }
    for (std::size_t i = 0; i + 2 < no; ++i) {
      const std::size_t v = (j + 2 + i) % no;
      u.vertex.push_back(op.vertex[v]);
      u.tag.push_back(op.tag[v]);
    }
    // A second edge between s and o (an edge crossed twice by a circle) would leave a notch.
    for (int t : u.tag)
      if (t >= 0 && (owner(t) == s || owner(t) == o)) return false;

    // The two junctions: b (index 0) and a (index ns − 1). Elsewhere the union turns as s or o.
    const std::size_t m = u.vertex.size();
    std::vector<std::size_t> straight;
    for (std::size_t v : {std::size_t{0}, ns - 1}) {
      const std::size_t before = (v + m - 1) % m;
      const int sign = turn_sign(u.vertex[before], u.vertex[v], u.vertex[(v + 1) % m]);
      if (sign < 0) return false;
      if (sign == 0) {
        if (!same_side(u.tag[before], u.tag[v])) return false;
        straight.push_back(v);
      }
    }
    // Remove the straight junctions (higher index first), here and in the neighbour across.
    std::vector<std::pair<int, Vec2>> neighbour_vertices;
    std::sort(straight.rbegin(), straight.rend());
    for (std::size_t v : straight) {
      if (u.tag[v] >= 0) neighbour_vertices.emplace_back(owner(u.tag[v]), u.vertex[v]);
      u.vertex.erase(u.vertex.begin() + static_cast<std::ptrdiff_t>(v));
      u.tag.erase(u.tag.begin() + static_cast<std::ptrdiff_t>(v));
    }
    if (u.vertex.size() < 3 || !is_convex_ccw(u.vertex.data(), u.vertex.size(), 0.0)) return false;

    cells_[s].fate = ClippedCell::Fate::merged;
    cells_[s].absorbed_by = o;
    // Now that s belongs to o, the neighbour's two edges at a removed vertex face the same cell.
    for (const auto& [x, vertex] : neighbour_vertices) remove_vertex(x, vertex);
    const double area = polygon_moments(u.vertex.data(), u.vertex.size()).area;
    cells_[o].polygon = std::move(u);
    cells_[o].area = area;
    return true;
  }

  /// Removes `vertex` from cell x, where its two edges now face the same (merged) cell and run
  /// straight on; the edge before it is extended to the next vertex.
  void remove_vertex(int x, Vec2 vertex) {
    TaggedPolygon& p = cells_[x].polygon;
    for (std::size_t i = 0; i < p.vertex.size(); ++i) {
      if (!same_point(p.vertex[i], vertex)) continue;
      const std::size_t before = (i + p.vertex.size() - 1) % p.vertex.size();
      if (!same_side(p.tag[before], p.tag[i])) return;
      p.vertex.erase(p.vertex.begin() + static_cast<std::ptrdiff_t>(i));
      p.tag.erase(p.tag.begin() + static_cast<std::ptrdiff_t>(i));
      cells_[x].area = polygon_moments(p.vertex.data(), p.vertex.size()).area;
      return;
    }
  }

  std::vector<ClippedCell>& cells_;
  const std::vector<int>& cell_of_generator_;
};

/// Turns the Voronoi cells of the generators selected by `near_region` into mesh cells with
/// `cut` (which tags boundary edges kOuterChord / kInnerChord / kFreeEdge), applies the sliver
/// rule and builds the links.
template <class NearRegion, class Cut>
void assemble_cells(const Tessellation& t, const MeshParameters& p, double tolerance,
                    NearRegion near_region, Cut cut, RingMesh& mesh) {
  std::vector<Delaunay::Vertex_handle> by_index(t.points.size());
  for (auto v = t.dt.finite_vertices_begin(); v != t.dt.finite_vertices_end(); ++v)
    by_index[v->info()] = v;

  // Visit generators in index order (row-major grid: spatially coherent cell numbering).
  std::vector<int> clipped_of_generator(t.points.size(), -1);
  std::vector<ClippedCell> clipped_cells;
  TaggedPolygon voronoi, clipped;
  for (std::size_t g = 0; g < t.points.size(); ++g) {
    const Vec2 gp = t.points[g];
    if (!near_region(gp)) continue;
    if (by_index[g] == Delaunay::Vertex_handle() || !voronoi_cell(t, by_index[g], voronoi))
      throw std::logic_error("unbounded Voronoi cell near the body; lattice padding too small");
    cut(voronoi, clipped);
    remove_zero_edges(clipped, tolerance);
    if (clipped.vertex.size() < 3) continue;
    const double area = polygon_moments(clipped.vertex.data(), clipped.vertex.size()).area;
    if (!(area > 0.0)) continue;
    mesh.area_clipped += area;
    clipped_of_generator[g] = static_cast<int>(clipped_cells.size());
    clipped_cells.push_back({g, clipped, area});
  }

  SliverMerger merger(clipped_cells, clipped_of_generator);
  if (p.sliver_rule == SliverRule::merge) {
    merger.run(p.min_area);
  } else {
    for (ClippedCell& c : clipped_cells)
      if (c.area < p.min_area) c.fate = ClippedCell::Fate::dropped;
  }

  // The mesh's cells: the kept clipped cells, in generator order.
  std::vector<int> cell_of_clipped(clipped_cells.size(), -1);
  std::vector<const std::vector<int>*> edge_tags;  // per mesh cell
  mesh.vertex_offset.assign(1, 0);
  for (std::size_t i = 0; i < clipped_cells.size(); ++i) {
    const ClippedCell& c = clipped_cells[i];
    if (c.fate == ClippedCell::Fate::dropped) {
      mesh.area_dropped += c.area;
      ++mesh.n_dropped;
      continue;
    }
    if (c.fate == ClippedCell::Fate::merged) {
      mesh.area_merged += c.area;
      ++mesh.n_merged;
      continue;
    }
    const TaggedPolygon& poly = c.polygon;
    const PolygonMoments m = polygon_moments(poly.vertex.data(), poly.vertex.size());
    cell_of_clipped[i] = static_cast<int>(mesh.area.size());
    mesh.vertices.insert(mesh.vertices.end(), poly.vertex.begin(), poly.vertex.end());
    mesh.vertex_offset.push_back(mesh.vertices.size());
    mesh.area.push_back(m.area);
    mesh.centroid.push_back(m.centroid);
    mesh.polar_moment.push_back(m.polar_moment);
    const auto has = [&](int tag) {
      return std::find(poly.tag.begin(), poly.tag.end(), tag) != poly.tag.end();
    };
    mesh.on_outer_surface.push_back(has(kOuterChord));
    mesh.on_inner_surface.push_back(has(kInnerChord));
    mesh.generator.push_back(t.points[c.generator]);
    edge_tags.push_back(&poly.tag);
  }
  mesh.area_kept = mesh.area_clipped - mesh.area_dropped;

  // Links: every edge whose tag is a kept neighbour, taken once from the lower cell id.
  const double min_link_length = 1e-9;  // [l0] shorter shared edges carry no beam
  for (std::size_t c = 0; c < mesh.n_cells(); ++c) {
    const Vec2* v = mesh.cell_vertices(c);
    const std::size_t n = mesh.vertex_count(c);
    for (std::size_t k = 0; k < n; ++k) {
      const int owner = merger.owner((*edge_tags[c])[k]);
      if (owner < 0) continue;
      const int other = cell_of_clipped[owner];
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

void check_mesh_geometry(const MeshParameters& p) {
  if (!(p.outer_radius >= 2.0))
    throw ConfigError("ring.R",
                      fmt::format("R = {} l0 is too small (at least 2 l0)", p.outer_radius));
  // The lattice covers the square around the ring (build_tessellation), whatever its thickness;
  // the cells, one per l0² of the ring's area (both lattices have density 1).
  const double side = 2.0 * (std::ceil(p.outer_radius) + 8.0);
  const double r_in = p.thickness >= 1.0 ? 0.0 : p.inner_radius();
  const double cells = M_PI * (p.outer_radius * p.outer_radius - r_in * r_in);
  check_fits_in_memory(
      side * side * kMeshBytesPerLatticePoint + cells * kMeshBytesPerCell,
      fmt::format("a mesh of R = {} l0, thickness {} ({:.2g} lattice points, {:.2g} cells)",
                  p.outer_radius, p.thickness, side * side, cells),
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

RingMesh build_ring_mesh(const MeshParameters& p) {
  check_mesh_geometry(p);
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
  check_mesh_geometry(p);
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
