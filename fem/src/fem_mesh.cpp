// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/fem/fem_mesh.hpp"

#include <fmt/format.h>
#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <mutex>
#include <stdexcept>
#include <tuple>
#include <unordered_map>
#include <utility>

#include "ringfrag/common/config.hpp"

namespace ringfrag::fem {

namespace {

/// The cell vertices as shared geometric points: vertices of neighbouring cells that coincide
/// (they are computed bit-identically by the ring cut, but a Voronoi vertex dropped as a
/// zero-length edge by one cell may survive as a near-copy in another) are merged within
/// `tolerance`, using a hash grid of that cell size.
class PointTable {
 public:
  explicit PointTable(double tolerance) : tolerance_(tolerance) {}

  int insert(Vec2 p) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x / tolerance_));
    const auto iy = static_cast<std::int64_t>(std::floor(p.y / tolerance_));
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        auto it = grid_.find(key(ix + dx, iy + dy));
        if (it == grid_.end()) continue;
        for (int id : it->second)
          if (std::abs(points_[static_cast<std::size_t>(id)].x - p.x) <= tolerance_ &&
              std::abs(points_[static_cast<std::size_t>(id)].y - p.y) <= tolerance_)
            return id;
      }
    const int id = static_cast<int>(points_.size());
    points_.push_back(p);
    grid_[key(ix, iy)].push_back(id);
    return id;
  }
  const std::vector<Vec2>& points() const { return points_; }

 private:
  static std::uint64_t key(std::int64_t ix, std::int64_t iy) {
    return (static_cast<std::uint64_t>(ix) * 0x9E3779B97F4A7C15ull) ^
           static_cast<std::uint64_t>(iy);
  }
  double tolerance_;
  std::vector<Vec2> points_;
  std::unordered_map<std::uint64_t, std::vector<int>> grid_;
};

/// gmsh is one global instance: one mesh at a time in a process.
std::mutex gmsh_mutex;

struct GmshSession {
  GmshSession() {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.Verbosity", 1);
    gmsh::option::setNumber("General.NumThreads", 1);
    gmsh::option::setNumber("Mesh.MaxNumThreads2D", 1);
    gmsh::option::setNumber("Geometry.AutoCoherence", 0);
  }
  ~GmshSession() { gmsh::finalize(); }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
};

/// The cells as loops of shared lines between shared points, after the short edges collapsed
/// (stage 1). gmsh tags are 1-based: point i is tag i + 1, line i is tag i + 1, cell c's
/// surface is tag c + 1.
struct CellGeometry {
  std::vector<Vec2> points;                 ///< shared points [l0]
  std::vector<std::pair<int, int>> lines;   ///< end points (lower id first) of each shared line
  std::vector<std::vector<int>> cell_loop;  ///< per cell: its boundary as signed line tags
  std::vector<int> line_of_link;            ///< per link: its line, −1 where the edge collapsed
  /// Per link whose edge collapsed: the points its two edge ends became (the same point, or
  /// the link lost its edge — reported when the interface points are made).
  std::vector<std::pair<int, int>> link_corners;
};

/// Stage 1 — collapse short edges. Cell corners that coincide (bit-identical from the ring cut,
/// or within round-off where a Voronoi vertex dropped as a zero-length edge by one cell
/// survives as a near-copy in another) become one point; then the end points of every edge
/// shorter than `min_edge` [l0] are merged (union–find, shortest edge first, the lowest id —
/// first inserted — keeps its position). Only edges are collapsed, never two corners that are
/// merely close, so thin cells survive; an edge is collapsed only if every cell at its two
/// points stays valid. Gives each cell's loop of shared lines and the line of each link.
/// Which line each link is: the one line both of its cells use (`line_cells`: the cells of each
/// line); −1 for a link whose edge collapsed.
std::vector<int> line_of_each_link(const RingMesh& mesh,
                                   const std::vector<std::vector<int>>& line_cells) {
  std::map<std::pair<int, int>, int> link_of_cells;
  for (std::size_t l = 0; l < mesh.n_links(); ++l)
    link_of_cells[{mesh.links[l].cell_a, mesh.links[l].cell_b}] = static_cast<int>(l);
  std::vector<int> line_of_link(mesh.n_links(), -1);
  for (std::size_t i = 0; i < line_cells.size(); ++i) {
    const auto& cells = line_cells[i];
    if (cells.size() > 2)
      throw std::runtime_error("fem mesh: an edge is shared by more than two cells");
    if (cells.size() != 2) continue;
    auto it = link_of_cells.find({std::min(cells[0], cells[1]), std::max(cells[0], cells[1])});
    if (it != link_of_cells.end())
      line_of_link[static_cast<std::size_t>(it->second)] = static_cast<int>(i);
  }
  return line_of_link;
}

CellGeometry collapse_short_edges(const RingMesh& mesh, double min_edge) {
  const std::size_t n_cells = mesh.n_cells();
  PointTable table(1e-9 * std::max(1.0, mesh.outer_radius));
  std::vector<std::vector<int>> corner_ids(n_cells);
  for (std::size_t c = 0; c < n_cells; ++c) {
    const Vec2* v = mesh.cell_vertices(c);
    for (std::size_t k = 0; k < mesh.vertex_count(c); ++k)
      corner_ids[c].push_back(table.insert(v[k]));
  }
  std::vector<int> parent(table.points().size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  const auto find = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] != i)
      i = parent[static_cast<std::size_t>(i)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    return i;
  };
  // The corners of a cell under a point map, consecutive repeats removed; a valid cell keeps
  // at least three distinct corners and no corner twice.
  const auto loop_of = [&](std::size_t c, const auto& representative) {
    std::vector<int> ids;
    for (int corner : corner_ids[c]) {
      const int id = representative(corner);
      if (ids.empty() || ids.back() != id) ids.push_back(id);
    }
    while (ids.size() > 1 && ids.front() == ids.back()) ids.pop_back();
    return ids;
  };
  const auto valid = [](std::vector<int> ids) {
    if (ids.size() < 3) return false;
    std::sort(ids.begin(), ids.end());
    return std::adjacent_find(ids.begin(), ids.end()) == ids.end();
  };
  // Short edges, shortest first; an edge is collapsed only if every cell at its two points
  // stays valid (two corners of one cell never merge through a chain of other cells' edges).
  struct ShortEdge {
    double length;
    int p, q;
  };
  std::vector<ShortEdge> short_edges;
  std::vector<std::vector<int>> point_cells(table.points().size());
  for (std::size_t c = 0; c < n_cells; ++c) {
    const auto& ids = corner_ids[c];
    for (std::size_t k = 0; k < ids.size(); ++k) {
      point_cells[static_cast<std::size_t>(ids[k])].push_back(static_cast<int>(c));
      const int p = ids[k], q = ids[(k + 1) % ids.size()];
      const double length = norm(table.points()[static_cast<std::size_t>(p)] -
                                 table.points()[static_cast<std::size_t>(q)]);
      if (p != q && length < min_edge)
        short_edges.push_back({length, std::min(p, q), std::max(p, q)});
    }
  }
  std::sort(short_edges.begin(), short_edges.end(), [](const ShortEdge& x, const ShortEdge& y) {
    return std::tie(x.length, x.p, x.q) < std::tie(y.length, y.p, y.q);
  });
  std::vector<std::vector<int>> class_cells = point_cells;  // cells touching each class
  for (const ShortEdge& e : short_edges) {
    const int rp = find(e.p), rq = find(e.q);
    if (rp == rq) continue;
    const int keep = std::min(rp, rq), drop = std::max(rp, rq);
    const auto merged = [&](int i) {
      const int r = find(i);
      return r == drop ? keep : r;
    };
    bool ok = true;
    for (const auto* list : {&class_cells[static_cast<std::size_t>(keep)],
                             &class_cells[static_cast<std::size_t>(drop)]})
      for (int c : *list) ok = ok && valid(loop_of(static_cast<std::size_t>(c), merged));
    if (!ok) continue;
    parent[static_cast<std::size_t>(drop)] = keep;
    auto& cells = class_cells[static_cast<std::size_t>(keep)];
    cells.insert(cells.end(), class_cells[static_cast<std::size_t>(drop)].begin(),
                 class_cells[static_cast<std::size_t>(drop)].end());
  }
  CellGeometry g;
  std::map<std::pair<int, int>, int> line_of;
  std::vector<std::vector<int>> line_cells;
  g.cell_loop.resize(n_cells);
  for (std::size_t c = 0; c < n_cells; ++c) {
    const std::vector<int> ids = loop_of(c, find);
    if (!valid(ids)) throw std::logic_error(fmt::format("fem mesh: cell {} degenerated", c));
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const int p = ids[k], q = ids[(k + 1) % ids.size()];
      const auto key = std::minmax(p, q);
      auto [it, inserted] =
          line_of.try_emplace({key.first, key.second}, static_cast<int>(g.lines.size()));
      if (inserted) {
        g.lines.emplace_back(key.first, key.second);
        line_cells.emplace_back();
      }
      line_cells[static_cast<std::size_t>(it->second)].push_back(static_cast<int>(c));
      g.cell_loop[c].push_back(p == key.first ? it->second + 1 : -(it->second + 1));
    }
  }

  g.line_of_link = line_of_each_link(mesh, line_cells);

  g.points = table.points();
  // The shared corner of each link whose edge collapsed (its edge ends are cell corners, so
  // the table finds them; a point it would have to add is a class of its own).
  const auto corner_of = [&](Vec2 x) {
    const int id = table.insert(x);
    return static_cast<std::size_t>(id) < parent.size() ? find(id) : id;
  };
  g.link_corners.assign(mesh.n_links(), {-1, -1});
  for (std::size_t l = 0; l < mesh.n_links(); ++l)
    if (g.line_of_link[l] < 0)
      g.link_corners[l] = {corner_of(mesh.links[l].edge_begin), corner_of(mesh.links[l].edge_end)};
  return g;
}

/// gmsh's nodes by tag: reference coordinates [l0] (entries without a node stay 0).
struct GmshNodes {
  std::vector<double> x, y;
  std::size_t max_tag = 0;
};

/// Stage 2 — gmsh geometry and mesh, in the open GmshSession: one point per shared point, one
/// transfinite curve per shared line with max(1, round(L/h)) segments (so both cells of an
/// edge get the same nodes on it), one plane surface per cell; Frontal-Delaunay with target
/// size `h` [l0]. Returns the coordinates of every node.
GmshNodes mesh_cells_with_gmsh(const CellGeometry& g, double h) {
  gmsh::model::add("cells");
  const auto& points = g.points;
  for (std::size_t i = 0; i < points.size(); ++i)
    gmsh::model::geo::addPoint(points[i].x, points[i].y, 0.0, h, static_cast<int>(i + 1));
  for (std::size_t i = 0; i < g.lines.size(); ++i) {
    const int tag = static_cast<int>(i + 1);
    gmsh::model::geo::addLine(g.lines[i].first + 1, g.lines[i].second + 1, tag);
    const Vec2 d = points[static_cast<std::size_t>(g.lines[i].second)] -
                   points[static_cast<std::size_t>(g.lines[i].first)];
    const int segments = std::max(1, static_cast<int>(std::lround(norm(d) / h)));
    gmsh::model::geo::mesh::setTransfiniteCurve(tag, segments + 1);
  }
  for (std::size_t c = 0; c < g.cell_loop.size(); ++c) {
    const int tag = static_cast<int>(c + 1);
    gmsh::model::geo::addCurveLoop(g.cell_loop[c], tag);
    gmsh::model::geo::addPlaneSurface({tag}, tag);
  }
  gmsh::model::geo::synchronize();
  gmsh::option::setNumber("Mesh.MeshSizeMax", h);
  gmsh::option::setNumber("Mesh.Algorithm", 6);  // Frontal-Delaunay
  gmsh::model::mesh::generate(2);

  std::vector<std::size_t> node_tags;
  std::vector<double> coords, parametric;
  gmsh::model::mesh::getNodes(node_tags, coords, parametric, -1, -1, true, false);
  GmshNodes nodes;
  for (std::size_t t : node_tags) nodes.max_tag = std::max(nodes.max_tag, t);
  nodes.x.assign(nodes.max_tag + 1, 0.0);
  nodes.y.assign(nodes.max_tag + 1, 0.0);
  for (std::size_t i = 0; i < node_tags.size(); ++i) {
    nodes.x[node_tags[i]] = coords[3 * i];
    nodes.y[node_tags[i]] = coords[3 * i + 1];
  }
  return nodes;
}

/// Per cell: gmsh node tag → our (duplicated) node, sorted by tag.
class CellNodeCopies {
 public:
  explicit CellNodeCopies(std::size_t n_cells) : copies_(n_cells) {}
  std::vector<std::pair<std::size_t, int>>& of(std::size_t cell) { return copies_[cell]; }
  /// Our copy of gmsh node `gmsh_node` in `cell`; throws if the cell has none (a
  /// non-conforming mesh).
  int copy_in(int cell, std::size_t gmsh_node) const {
    const auto& list = copies_[static_cast<std::size_t>(cell)];
    auto it = std::lower_bound(list.begin(), list.end(), std::make_pair(gmsh_node, -1));
    if (it == list.end() || it->first != gmsh_node)
      throw std::runtime_error(
          fmt::format("fem mesh: the mesh of cell {} is not conforming", cell));
    return it->second;
  }

 private:
  std::vector<std::vector<std::pair<std::size_t, int>>> copies_;
};

/// Stage 3 — nodes per cell: for each cell's surface, its triangles with a copy of every
/// node they use, so that the cells are islands; triangles counter-clockwise; nodes and
/// triangles grouped by cell (FemMesh's offsets). Returns which copy each cell has of a gmsh
/// node, for the interfaces.
CellNodeCopies duplicate_nodes_per_cell(std::size_t n_cells, const GmshNodes& nodes, FemMesh& fm) {
  fm.cell_node_offset.assign(1, 0);
  fm.cell_triangle_offset.assign(1, 0);
  CellNodeCopies copies(n_cells);
  std::vector<int> stamp(nodes.max_tag + 1, -1), local(nodes.max_tag + 1, -1);
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> element_tags, element_nodes;
  for (std::size_t c = 0; c < n_cells; ++c) {
    gmsh::model::mesh::getElements(types, element_tags, element_nodes, 2, static_cast<int>(c + 1));
    std::size_t n_tri = 0;
    for (std::size_t k = 0; k < types.size(); ++k) {
      if (types[k] != 2) throw std::runtime_error("fem mesh: gmsh produced a non-triangle element");
      const auto& en = element_nodes[k];
      for (std::size_t e = 0; e + 2 < en.size(); e += 3) {
        int tri[3];
        for (int a = 0; a < 3; ++a) {
          const std::size_t g = en[e + static_cast<std::size_t>(a)];
          if (stamp[g] != static_cast<int>(c)) {
            stamp[g] = static_cast<int>(c);
            local[g] = static_cast<int>(fm.node_cell.size());
            fm.node_x.push_back(nodes.x[g]);
            fm.node_y.push_back(nodes.y[g]);
            fm.node_cell.push_back(static_cast<int>(c));
            copies.of(c).emplace_back(g, local[g]);
          }
          tri[a] = local[g];
        }
        const auto X = [&](int n) {
          return Vec2{fm.node_x[static_cast<std::size_t>(n)],
                      fm.node_y[static_cast<std::size_t>(n)]};
        };
        if (cross(X(tri[1]) - X(tri[0]), X(tri[2]) - X(tri[0])) < 0) std::swap(tri[1], tri[2]);
        fm.triangle_nodes.insert(fm.triangle_nodes.end(), {tri[0], tri[1], tri[2]});
        fm.triangle_cell.push_back(static_cast<int>(c));
        ++n_tri;
      }
    }
    if (n_tri == 0)
      throw std::runtime_error(fmt::format("fem mesh: gmsh left cell {} without elements", c));
    std::sort(copies.of(c).begin(), copies.of(c).end());
    fm.cell_node_offset.push_back(fm.node_cell.size());
    fm.cell_triangle_offset.push_back(fm.triangle_cell.size());
  }
  return copies;
}

/// Stage 4 — interface points: for each link, walk the segments of its line from one end to
/// the other and pair the two cells' copies of every node on it (tributary length by the
/// trapezoidal rule, neighbours along the edge for the frame, the normal from cell_a into
/// cell_b); a link whose edge collapsed becomes a point link at the shared corner.
void add_interface_points(const RingMesh& mesh, const CellGeometry& geometry,
                          const GmshNodes& nodes, const CellNodeCopies& copies, FemMesh& fm) {
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> element_tags, element_nodes;
  fm.link_point_offset.assign(1, 0);
  fm.link_has_interface.assign(mesh.n_links(), 0);
  for (std::size_t l = 0; l < mesh.n_links(); ++l) {
    const Link& link = mesh.links[l];
    fm.link_has_interface[l] = 1;
    if (geometry.line_of_link[l] < 0) {
      // Its edge was shorter than min_edge and collapsed: the two cells share one corner. The
      // link becomes a point link — one cohesive point pairing the two copies of that corner,
      // weighted by the original edge length (as weak as the DEM's beam of that width).
      const auto [p, q] = geometry.link_corners[l];
      if (p != q)
        throw std::runtime_error(fmt::format("fem mesh: link {} lost its shared edge", l));
      std::vector<std::size_t> corner;
      std::vector<double> xyz, parametric_coords;
      gmsh::model::mesh::getNodes(corner, xyz, parametric_coords, 0, p + 1);
      if (corner.size() != 1)
        throw std::runtime_error(fmt::format("fem mesh: no node at the corner of link {}", l));
      CohesivePoint point;
      point.link = static_cast<int>(l);
      point.node_a = point.prev_a = point.next_a = copies.copy_in(link.cell_a, corner[0]);
      point.node_b = point.prev_b = point.next_b = copies.copy_in(link.cell_b, corner[0]);
      point.weight = link.length;
      point.normal_sign = 0.0;  // marks a point link: no interface frame
      fm.points.push_back(point);
      fm.link_point_offset.push_back(fm.points.size());
      continue;
    }
    gmsh::model::mesh::getElements(types, element_tags, element_nodes, 1,
                                   geometry.line_of_link[l] + 1);
    std::map<std::size_t, std::vector<std::size_t>> adjacent;
    for (std::size_t k = 0; k < types.size(); ++k)
      for (std::size_t e = 0; e + 1 < element_nodes[k].size(); e += 2) {
        adjacent[element_nodes[k][e]].push_back(element_nodes[k][e + 1]);
        adjacent[element_nodes[k][e + 1]].push_back(element_nodes[k][e]);
      }
    std::size_t start = 0;
    for (const auto& [node, next] : adjacent)
      if (next.size() == 1) {
        start = node;
        break;
      }
    std::vector<std::size_t> chain{start};
    std::size_t previous = SIZE_MAX;
    while (chain.size() < adjacent.size()) {
      std::size_t next = SIZE_MAX;
      for (std::size_t candidate : adjacent[chain.back()])
        if (candidate != previous) next = candidate;
      if (next == SIZE_MAX || adjacent[chain.back()].size() > 2)
        throw std::runtime_error(
            fmt::format("fem mesh: the edge of link {} is not a chain of segments", l));
      previous = chain.back();
      chain.push_back(next);
    }
    const Vec2 da = mesh.centroid[static_cast<std::size_t>(link.cell_b)] -
                    mesh.centroid[static_cast<std::size_t>(link.cell_a)];
    const std::size_t m = chain.size();
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t prev = chain[k > 0 ? k - 1 : k], next = chain[k + 1 < m ? k + 1 : k];
      CohesivePoint p;
      p.link = static_cast<int>(l);
      p.node_a = copies.copy_in(link.cell_a, chain[k]);
      p.node_b = copies.copy_in(link.cell_b, chain[k]);
      p.prev_a = copies.copy_in(link.cell_a, prev);
      p.prev_b = copies.copy_in(link.cell_b, prev);
      p.next_a = copies.copy_in(link.cell_a, next);
      p.next_b = copies.copy_in(link.cell_b, next);
      const auto G = [&](std::size_t g) { return Vec2{nodes.x[g], nodes.y[g]}; };
      if (k > 0) p.weight += 0.5 * norm(G(chain[k]) - G(chain[k - 1]));
      if (k + 1 < m) p.weight += 0.5 * norm(G(chain[k + 1]) - G(chain[k]));
      const Vec2 s = G(next) - G(prev);
      p.normal_sign = dot(Vec2{-s.y, s.x}, da) >= 0 ? 1.0 : -1.0;
      fm.points.push_back(p);
    }
    fm.link_point_offset.push_back(fm.points.size());
  }
}

}  // namespace

FemMesh build_fem_mesh(const RingMesh& mesh, int elements_per_edge, double min_edge) {
  if (elements_per_edge < 1) throw ConfigError("fem.elements_per_edge", "must be at least 1");
  if (!(min_edge >= 0.0 && min_edge < 0.5))
    throw ConfigError("fem.min_edge", "must lie in [0, 0.5)");
  const double h = 1.0 / elements_per_edge;
  const CellGeometry geometry = collapse_short_edges(mesh, min_edge);

  std::lock_guard<std::mutex> lock(gmsh_mutex);
  GmshSession session;
  const GmshNodes nodes = mesh_cells_with_gmsh(geometry, h);
  FemMesh fm;
  fm.element_size = h;
  const CellNodeCopies copies = duplicate_nodes_per_cell(mesh.n_cells(), nodes, fm);
  add_interface_points(mesh, geometry, nodes, copies, fm);
  return fm;
}

}  // namespace ringfrag::fem
