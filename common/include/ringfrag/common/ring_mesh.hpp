// SPDX-License-Identifier: GPL-3.0-or-later
// The shared discretisation (docs/mesh.md): Voronoi cells of a random lattice, cut to an annulus
// with straight chords, slivers dropped or merged. One data structure used by the DEM, the FEM and
// the fragment analysis. Lengths are in units of the lattice spacing l0.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/lattice.hpp"
#include "ringfrag/common/polygon.hpp"

namespace ringfrag {

/// What becomes of a cell clipped to an area below mesh.min_area (docs/mesh.md).
enum class SliverRule {
  drop,   ///< removed from the mesh
  merge,  ///< joined to a neighbour when their union is convex, else removed
};

/// Everything that determines a mesh. Same parameters → bit-identical mesh on every machine.
struct MeshParameters {
  double outer_radius = 30.0;  ///< R [l0]
  double thickness = 0.1;      ///< ΔR / R, in (0, 1]; 1 is a full disc
  LatticeType lattice = LatticeType::vectorizable;
  double disorder = 1.0;  ///< b: side of the generator sub-square [l0], in (0, 1]
  std::uint64_t seed = 1;
  double min_area = 0.1;  ///< cells with area below this are slivers [l0²]
  SliverRule sliver_rule = SliverRule::drop;

  double inner_radius() const { return outer_radius * (1.0 - thickness); }

  /// ring.R, ring.thickness, lattice.type, lattice.disorder, lattice.seed, mesh.min_area,
  /// mesh.sliver_rule (common/parameter_binding.hpp).
  template <class Binder>
  void bind(Binder& b) {
    b.real("ring.R", outer_radius, "l0", "outer radius R of the ring",
           Range{2.0, 5000.0, false, false});
    b.real("ring.thickness", thickness, "1",
           "relative thickness dR/R of the ring; 1 is a full disc", Range{0.0, 1.0, true, false});
    b.choice("lattice.type", lattice,
             "generator points: one per grid cell (vectorizable) or fully random",
             {{LatticeType::vectorizable, "vectorizable"}, {LatticeType::poisson, "poisson"}});
    b.real("lattice.disorder", disorder, "l0",
           "side b of the centred sub-square holding each generator (vectorizable)",
           Range{0.0, 1.0, true, false});
    b.integer("lattice.seed", seed, "", "seed of the lattice's random numbers",
              Range{0.0, 9.007199254740992e15, false, false});
    b.real("mesh.min_area", min_area, "l0^2",
           "cells clipped to an area below this are slivers (see mesh.sliver_rule)",
           Range{0.0, 1.0, false, true});
    b.choice("mesh.sliver_rule", sliver_rule,
             "slivers are dropped, or merged into the neighbour across their longest edge whose "
             "union with them is convex (dropped when there is none)",
             {{SliverRule::drop, "drop"}, {SliverRule::merge, "merge"}});
  }
  /// Reads ring.*, lattice.* and mesh.* from a resolved configuration.
  static MeshParameters from_config(const Config& config);
};

/// Throws ConfigError naming ring.R or ring.thickness for a ring that cannot be meshed (too small,
/// thinner than a cell, a hole of less than a few cells, a lattice that cannot fit in memory):
/// what build_ring_mesh refuses first, for a command to check before its expensive steps.
void check_mesh_geometry(const MeshParameters& p);

/// A link: two cells that share an edge of positive length.
struct Link {
  int cell_a = -1;
  int cell_b = -1;  ///< cell_a < cell_b
  Vec2 edge_begin;  ///< shared edge end points [l0] (lie on both cells' boundaries)
  Vec2 edge_end;
  double length = 0.0;  ///< [l0]
};

struct RingMesh {
  MeshParameters parameters;
  double outer_radius = 0.0;  ///< R [l0]
  double inner_radius = 0.0;  ///< R − ΔR [l0]; 0 for a full disc

  // Cells, structure of arrays, index c in [0, n_cells()). Vertices of cell c are
  // vertices[vertex_offset[c] .. vertex_offset[c+1]), counter-clockwise.
  std::vector<std::size_t> vertex_offset;
  std::vector<Vec2> vertices;
  std::vector<double> area;                    ///< [l0²]
  std::vector<Vec2> centroid;                  ///< [l0]
  std::vector<double> polar_moment;            ///< ∫ |x − centroid|² dA [l0⁴]
  std::vector<std::uint8_t> on_inner_surface;  ///< has an edge on the inner chord boundary
  std::vector<std::uint8_t> on_outer_surface;  ///< has an edge on the outer chord boundary
  std::vector<Vec2> generator;                 ///< the lattice point of the cell [l0]

  std::vector<Link> links;

  double area_ring = 0.0;     ///< exact annulus area π(R² − R_in²) [l0²]
  double area_clipped = 0.0;  ///< area of all chord-clipped cells, before dropping slivers
  double area_kept = 0.0;     ///< area of the kept cells
  double area_dropped = 0.0;  ///< area of the dropped slivers
  std::size_t n_dropped = 0;  ///< number of dropped slivers
  double area_merged = 0.0;   ///< area of the slivers merged into a neighbour (kept) [l0²]
  std::size_t n_merged = 0;   ///< number of slivers merged into a neighbour
  double area_dropped_fraction() const {
    return area_clipped > 0 ? area_dropped / area_clipped : 0;
  }

  std::size_t n_cells() const { return area.size(); }
  std::size_t n_links() const { return links.size(); }
  std::size_t vertex_count(std::size_t c) const { return vertex_offset[c + 1] - vertex_offset[c]; }
  const Vec2* cell_vertices(std::size_t c) const { return vertices.data() + vertex_offset[c]; }
};

/// Generates the lattice, the CGAL Voronoi tessellation, the ring cut and the sliver rule.
/// Throws ConfigError (naming the parameter) for impossible geometry.
RingMesh build_ring_mesh(const MeshParameters& parameters);

/// The same lattice and Voronoi cells cut to the rectangle [0, length] × [−width/2, width/2]
/// (straight cuts), for measurements on a strip (wave speed, static modulus, 1D fragmentation).
/// The flags are reused for the two ends: on_inner_surface marks the cells on x = 0,
/// on_outer_surface those on x = length, so a fragment "spans" when it joins both ends.
/// outer_radius and inner_radius are 0; area_ring is length × width.
RingMesh build_strip_mesh(const MeshParameters& lattice, double length, double width);

/// Area of the chord-clipped annulus computed independently of the cells: the polygon through
/// all crossings of the Voronoi edges with r = R, minus the one through the crossings with
/// r = R_in. Used by the tests to check that the cells tile it.
double chord_annulus_area(const MeshParameters& parameters);

}  // namespace ringfrag
