// SPDX-License-Identifier: GPL-3.0-or-later
// Unit tests of the fragment identification (docs/campaigns.md). The meshes are built by hand here
// — an annulus of quadrilateral cells, a disc whose centre cells are triangles, and a straight bar
// — so that every expected fragment, mass and type follows from the construction and the tests do
// not depend on the Voronoi generator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iostream>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "ringfrag/common/fragments.hpp"

namespace {

using ringfrag::Fragment;
using ringfrag::FragmentAnalysis;
using ringfrag::FragmentType;
using ringfrag::Link;
using ringfrag::RingMesh;
using ringfrag::Vec2;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDensity = 2.5;  // any positive value; cell mass = kDensity × area

// --- Hand-built meshes --------------------------------------------------------------------

/// Appends a cell with CCW vertices, computing its area and centroid with the shoelace sums
/// (independently of common/polygon.cpp).
int add_cell(RingMesh& mesh, const std::vector<Vec2>& vertices, bool on_inner, bool on_outer) {
  const std::size_t n = vertices.size();
  double twice_area = 0.0;
  Vec2 moment;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 p = vertices[i];
    const Vec2 q = vertices[(i + 1) % n];
    const double w = p.x * q.y - q.x * p.y;
    twice_area += w;
    moment.x += (p.x + q.x) * w;
    moment.y += (p.y + q.y) * w;
  }
  const double area = 0.5 * twice_area;
  EXPECT_GT(area, 0.0) << "test mesh cell is not counter-clockwise";
  if (mesh.vertex_offset.empty()) mesh.vertex_offset.push_back(0);
  mesh.vertices.insert(mesh.vertices.end(), vertices.begin(), vertices.end());
  mesh.vertex_offset.push_back(mesh.vertices.size());
  mesh.area.push_back(area);
  mesh.centroid.push_back({moment.x / (6.0 * area), moment.y / (6.0 * area)});
  mesh.polar_moment.push_back(0.0);  // not used by the fragment analysis
  mesh.on_inner_surface.push_back(on_inner ? 1 : 0);
  mesh.on_outer_surface.push_back(on_outer ? 1 : 0);
  mesh.generator.push_back(mesh.centroid.back());
  return static_cast<int>(mesh.area.size()) - 1;
}

void add_link(RingMesh& mesh, int a, int b, Vec2 edge_begin, Vec2 edge_end) {
  Link link;
  link.cell_a = std::min(a, b);
  link.cell_b = std::max(a, b);
  link.edge_begin = edge_begin;
  link.edge_end = edge_end;
  link.length = ringfrag::norm(edge_end - edge_begin);
  mesh.links.push_back(link);
}

/// An annulus of n_sectors × n_layers cells between radii r_in and r_out, cell id
/// sector·n_layers + layer. Sector j lies between the angles 2πj/N and 2π(j+1)/N; layer k between
/// the radii r_k and r_(k+1). Edges are straight chords (as in the real ring cut). Layer 0 carries
/// the inner-surface flag, layer K−1 the outer one. With r_in = 0 it is a full disc: the cells of
/// layer 0 are triangles meeting at the origin and no cell has the inner flag.
struct Annulus {
  RingMesh mesh;
  int n_sectors = 0;
  int n_layers = 0;

  int cell(int sector, int layer) const {
    return ((sector % n_sectors + n_sectors) % n_sectors) * n_layers + layer;
  }
  int sector_of(int cell_id) const { return cell_id / n_layers; }
  int layer_of(int cell_id) const { return cell_id % n_layers; }
  std::size_t n_cells() const { return mesh.n_cells(); }
};

Annulus make_annulus(int n_sectors, int n_layers, double r_in, double r_out) {
  Annulus ring;
  ring.n_sectors = n_sectors;
  ring.n_layers = n_layers;
  RingMesh& mesh = ring.mesh;
  mesh.outer_radius = r_out;
  mesh.inner_radius = r_in;
  mesh.parameters.outer_radius = r_out;
  mesh.parameters.thickness = (r_out - r_in) / r_out;

  const auto radius = [&](int k) { return r_in + (r_out - r_in) * k / n_layers; };
  const auto point = [&](int k, int j) {
    const double angle = 2.0 * kPi * j / n_sectors;
    return Vec2{radius(k) * std::cos(angle), radius(k) * std::sin(angle)};
  };
  const bool disc = r_in == 0.0;
  for (int j = 0; j < n_sectors; ++j) {
    for (int k = 0; k < n_layers; ++k) {
      const bool inner = !disc && k == 0;
      const bool outer = k == n_layers - 1;
      std::vector<Vec2> vertices;
      if (disc && k == 0) {
        vertices = {Vec2{0.0, 0.0}, point(1, j), point(1, j + 1)};
      } else {
        vertices = {point(k, j), point(k + 1, j), point(k + 1, j + 1), point(k, j + 1)};
      }
      const int id = add_cell(mesh, vertices, inner, outer);
      EXPECT_EQ(id, ring.cell(j, k));
    }
  }
  for (int j = 0; j < n_sectors; ++j) {
    for (int k = 0; k < n_layers; ++k) {
      // Across the radial line at angle 2π(j+1)/N, to the next sector (the ring closes).
      add_link(mesh, ring.cell(j, k), ring.cell(j + 1, k), point(k, j + 1), point(k + 1, j + 1));
      // Across the chord at r_(k+1), to the next layer out.
      if (k + 1 < n_layers) {
        add_link(mesh, ring.cell(j, k), ring.cell(j, k + 1), point(k + 1, j), point(k + 1, j + 1));
      }
    }
  }
  return ring;
}

/// A straight bar of n unit squares along x, linked to their neighbours. Each cell carries both
/// surface flags (bottom edge "inner", top edge "outer", like an unrolled one-cell-thick ring),
/// so every piece of the bar is spanning.
RingMesh make_bar(int n) {
  RingMesh mesh;
  for (int i = 0; i < n; ++i) {
    const double x = i;
    add_cell(mesh, {Vec2{x, 0.0}, Vec2{x + 1, 0.0}, Vec2{x + 1, 1.0}, Vec2{x, 1.0}}, true, true);
  }
  for (int i = 0; i + 1 < n; ++i) {
    add_link(mesh, i, i + 1, Vec2{i + 1.0, 0.0}, Vec2{i + 1.0, 1.0});
  }
  mesh.outer_radius = 1.0;
  return mesh;
}

std::vector<double> masses_from_area(const RingMesh& mesh) {
  std::vector<double> mass(mesh.n_cells());
  for (std::size_t c = 0; c < mass.size(); ++c) mass[c] = kDensity * mesh.area[c];
  return mass;
}

std::vector<std::uint8_t> all_intact(const RingMesh& mesh) {
  return std::vector<std::uint8_t>(mesh.n_links(), 1);
}

/// Breaks every link for which `crosses(cell_a, cell_b)` is true.
void break_links(const RingMesh& mesh, std::vector<std::uint8_t>& intact,
                 const std::function<bool(int, int)>& crosses) {
  for (std::size_t i = 0; i < mesh.n_links(); ++i) {
    if (crosses(mesh.links[i].cell_a, mesh.links[i].cell_b)) intact[i] = 0;
  }
}

/// Breaks the links across the radial line at angle 2π·line/N, in layers [layer_begin, layer_end).
void cut_radial_line(const Annulus& ring, std::vector<std::uint8_t>& intact, int line,
                     int layer_begin, int layer_end) {
  const int before = (line - 1 + ring.n_sectors) % ring.n_sectors;
  const int after = line % ring.n_sectors;
  break_links(ring.mesh, intact, [&](int a, int b) {
    const int layer = ring.layer_of(a);
    if (ring.layer_of(b) != layer || layer < layer_begin || layer >= layer_end) return false;
    const int sa = ring.sector_of(a);
    const int sb = ring.sector_of(b);
    return (sa == before && sb == after) || (sa == after && sb == before);
  });
}
void cut_radial_line(const Annulus& ring, std::vector<std::uint8_t>& intact, int line) {
  cut_radial_line(ring, intact, line, 0, ring.n_layers);
}

/// Breaks the links between layer `layer` and `layer + 1` in sectors [sector_begin, sector_end).
void cut_circumferential(const Annulus& ring, std::vector<std::uint8_t>& intact, int layer,
                         int sector_begin, int sector_end) {
  break_links(ring.mesh, intact, [&](int a, int b) {
    const int sector = ring.sector_of(a);
    return ring.sector_of(b) == sector && sector >= sector_begin && sector < sector_end &&
           std::min(ring.layer_of(a), ring.layer_of(b)) == layer &&
           std::max(ring.layer_of(a), ring.layer_of(b)) == layer + 1;
  });
}

/// Breaks every link between a cell of `block` and a cell outside it.
void isolate(const RingMesh& mesh, std::vector<std::uint8_t>& intact,
             const std::vector<int>& block) {
  std::vector<char> inside(mesh.n_cells(), 0);
  for (int c : block) inside[c] = 1;
  break_links(mesh, intact, [&](int a, int b) { return inside[a] != inside[b]; });
}

double sum_mass(const std::vector<double>& mass, const std::vector<int>& cells) {
  double total = 0.0;
  for (int c : cells) total += mass[c];
  return total;
}

std::vector<int> cells_of_sectors(const Annulus& ring, const std::vector<int>& sectors,
                                  int layer_begin, int layer_end) {
  std::vector<int> cells;
  for (int s : sectors) {
    for (int k = layer_begin; k < layer_end; ++k) cells.push_back(ring.cell(s, k));
  }
  std::sort(cells.begin(), cells.end());
  return cells;
}

/// Uniform in [0, 1) from the raw engine output, which (unlike std::*_distribution) is the
/// same with every standard library.
double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

std::vector<std::uint8_t> random_mask(std::size_t n_links, double p_broken, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::uint8_t> intact(n_links);
  for (auto& state : intact) state = uniform01(rng) < p_broken ? 0 : 1;
  return intact;
}

/// Reference components by breadth-first search, labelled in ascending order of their
/// smallest cell — an implementation independent of the union–find under test.
std::vector<int> reference_components(const RingMesh& mesh,
                                      const std::vector<std::uint8_t>& intact) {
  std::vector<std::vector<int>> neighbours(mesh.n_cells());
  for (std::size_t i = 0; i < mesh.n_links(); ++i) {
    if (!intact[i]) continue;
    neighbours[mesh.links[i].cell_a].push_back(mesh.links[i].cell_b);
    neighbours[mesh.links[i].cell_b].push_back(mesh.links[i].cell_a);
  }
  std::vector<int> label(mesh.n_cells(), -1);
  int next = 0;
  for (std::size_t start = 0; start < mesh.n_cells(); ++start) {
    if (label[start] >= 0) continue;
    std::vector<int> queue{static_cast<int>(start)};
    label[start] = next;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      for (int n : neighbours[queue[head]]) {
        if (label[n] < 0) {
          label[n] = next;
          queue.push_back(n);
        }
      }
    }
    ++next;
  }
  return label;
}

/// Structural invariants every analysis must satisfy, checked against the inputs.
void expect_consistent(const RingMesh& mesh, const std::vector<double>& mass,
                       const FragmentAnalysis& analysis) {
  ASSERT_EQ(analysis.fragment_of_cell.size(), mesh.n_cells());
  std::size_t cells_seen = 0;
  int previous_first = -1;
  for (std::size_t f = 0; f < analysis.fragments.size(); ++f) {
    const Fragment& fragment = analysis.fragments[f];
    ASSERT_FALSE(fragment.cells.empty());
    EXPECT_TRUE(std::is_sorted(fragment.cells.begin(), fragment.cells.end()));
    EXPECT_GT(fragment.cells.front(), previous_first) << "fragments not sorted by smallest cell";
    previous_first = fragment.cells.front();
    bool inner = false;
    bool outer = false;
    for (int c : fragment.cells) {
      EXPECT_EQ(analysis.fragment_of_cell[c], static_cast<int>(f));
      inner = inner || mesh.on_inner_surface[c] != 0;
      outer = outer || mesh.on_outer_surface[c] != 0;
    }
    const FragmentType expected_type = inner && outer ? FragmentType::spanning
                                       : inner        ? FragmentType::inner_surface
                                       : outer        ? FragmentType::outer_surface
                                                      : FragmentType::bulk;
    EXPECT_EQ(fragment.type, expected_type);
    EXPECT_EQ(fragment.powder, fragment.cells.size() == 1);
    // Same cells summed in the same (ascending) order as the module does: bitwise equal.
    EXPECT_EQ(fragment.mass, sum_mass(mass, fragment.cells));
    cells_seen += fragment.cells.size();
  }
  EXPECT_EQ(cells_seen, mesh.n_cells());
  const auto& s = analysis.summary;
  EXPECT_EQ(s.total, analysis.fragments.size());
  EXPECT_EQ(s.spanning + s.bulk + s.inner_surface + s.outer_surface, s.total);
}

// --- Tests -------------------------------------------------------------------------------

TEST(FragmentType, Names) {
  EXPECT_STREQ(ringfrag::to_string(FragmentType::spanning), "spanning");
  EXPECT_STREQ(ringfrag::to_string(FragmentType::inner_surface), "inner_surface");
  EXPECT_STREQ(ringfrag::to_string(FragmentType::outer_surface), "outer_surface");
  EXPECT_STREQ(ringfrag::to_string(FragmentType::bulk), "bulk");
}

TEST(IdentifyFragments, IntactRingIsOneSpanningFragmentWithAllTheMass) {
  const Annulus ring = make_annulus(24, 3, 10.0, 13.0);
  const auto mass = masses_from_area(ring.mesh);
  const auto analysis = ringfrag::identify_fragments(ring.mesh, mass, all_intact(ring.mesh));
  expect_consistent(ring.mesh, mass, analysis);

  ASSERT_EQ(analysis.fragments.size(), 1u);
  const Fragment& ring_piece = analysis.fragments[0];
  std::vector<int> every_cell(ring.n_cells());
  std::iota(every_cell.begin(), every_cell.end(), 0);
  EXPECT_EQ(ring_piece.cells, every_cell);
  EXPECT_EQ(ring_piece.type, FragmentType::spanning);
  EXPECT_FALSE(ring_piece.powder);
  // Exact: the same masses summed in the same order.
  EXPECT_EQ(ring_piece.mass, sum_mass(mass, every_cell));
  // The ring is symmetric about the origin; the residue is round-off of Σ m·x with |x| ≤ 13
  // over 72 cells, far below 1e-12 · R.
  EXPECT_NEAR(ring_piece.center_of_mass.x, 0.0, 1e-12 * 13.0);
  EXPECT_NEAR(ring_piece.center_of_mass.y, 0.0, 1e-12 * 13.0);
  // No velocities given → exactly zero.
  EXPECT_EQ(ring_piece.velocity.x, 0.0);
  EXPECT_EQ(ring_piece.velocity.y, 0.0);

  const auto& s = analysis.summary;
  EXPECT_EQ(s.total, 1u);
  EXPECT_EQ(s.spanning, 1u);
  EXPECT_EQ(s.powder, 0u);
  EXPECT_EQ(s.mass_total, ring_piece.mass);
  EXPECT_EQ(s.mass_spanning, ring_piece.mass);
  EXPECT_EQ(s.fraction_spanning, 1.0);  // x / x is exactly 1 in IEEE arithmetic
  EXPECT_EQ(s.shattering_degree, 0.0);
  EXPECT_EQ(s.S, 1.0);
}

TEST(IdentifyFragments, OneRadialCutOpensTheRingButKeepsItWhole) {
  const Annulus ring = make_annulus(12, 3, 10.0, 13.0);
  auto intact = all_intact(ring.mesh);
  cut_radial_line(ring, intact, 5);
  const auto analysis =
      ringfrag::identify_fragments(ring.mesh, masses_from_area(ring.mesh), intact);
  EXPECT_EQ(analysis.fragments.size(), 1u);
  EXPECT_EQ(analysis.summary.spanning, 1u);
}

TEST(IdentifyFragments, TwoRadialCutsGiveTwoSpanningSectors) {
  const int n_sectors = 12;
  const Annulus ring = make_annulus(n_sectors, 3, 10.0, 13.0);
  const auto mass = masses_from_area(ring.mesh);
  auto intact = all_intact(ring.mesh);
  cut_radial_line(ring, intact, 2);  // between sectors 1 and 2
  cut_radial_line(ring, intact, 7);  // between sectors 6 and 7
  const auto analysis = ringfrag::identify_fragments(ring.mesh, mass, intact);
  expect_consistent(ring.mesh, mass, analysis);

  ASSERT_EQ(analysis.fragments.size(), 2u);
  // Fragment 0 holds cell 0: sectors 7..11 and 0..1 (7 sectors); fragment 1: sectors 2..6.
  const auto big = cells_of_sectors(ring, {7, 8, 9, 10, 11, 0, 1}, 0, 3);
  const auto small = cells_of_sectors(ring, {2, 3, 4, 5, 6}, 0, 3);
  EXPECT_EQ(analysis.fragments[0].cells, big);
  EXPECT_EQ(analysis.fragments[1].cells, small);
  EXPECT_EQ(analysis.fragments[0].type, FragmentType::spanning);
  EXPECT_EQ(analysis.fragments[1].type, FragmentType::spanning);
  EXPECT_EQ(analysis.fragments[0].mass, sum_mass(mass, big));
  EXPECT_EQ(analysis.fragments[1].mass, sum_mass(mass, small));

  // Against the geometry: all sectors are congruent, so the pieces hold 7/12 and 5/12 of the
  // mass. The sector areas differ only by the round-off of the rotated vertex coordinates
  // (~1e-15 relative), hence 1e-12.
  const double total = std::accumulate(mass.begin(), mass.end(), 0.0);
  EXPECT_NEAR(analysis.fragments[0].mass, total * 7.0 / n_sectors, 1e-12 * total);
  EXPECT_NEAR(analysis.fragments[1].mass, total * 5.0 / n_sectors, 1e-12 * total);
  EXPECT_EQ(analysis.summary.spanning, 2u);
  EXPECT_EQ(analysis.summary.bulk, 0u);
  EXPECT_EQ(analysis.summary.inner_surface, 0u);
  EXPECT_EQ(analysis.summary.outer_surface, 0u);
}

TEST(IdentifyFragments, IsolatedCellIsPowderAndKeepsItsType) {
  const Annulus ring = make_annulus(12, 3, 10.0, 13.0);
  const auto mass = masses_from_area(ring.mesh);
  const FragmentType expected[] = {FragmentType::inner_surface, FragmentType::bulk,
                                   FragmentType::outer_surface};
  for (int layer = 0; layer < 3; ++layer) {
    SCOPED_TRACE("layer " + std::to_string(layer));
    const int grain = ring.cell(4, layer);
    auto intact = all_intact(ring.mesh);
    isolate(ring.mesh, intact, {grain});
    const auto analysis = ringfrag::identify_fragments(ring.mesh, mass, intact);
    expect_consistent(ring.mesh, mass, analysis);

    ASSERT_EQ(analysis.fragments.size(), 2u);
    const Fragment& rest = analysis.fragments[0];  // holds cell 0
    const Fragment& powder = analysis.fragments[1];
    EXPECT_EQ(rest.type, FragmentType::spanning);
    EXPECT_FALSE(rest.powder);
    EXPECT_EQ(powder.cells, std::vector<int>{grain});
    EXPECT_TRUE(powder.powder);
    EXPECT_EQ(powder.type, expected[layer]);
    EXPECT_EQ(powder.mass, mass[grain]);
    // A single cell: its centre of mass is its centroid, bit for bit (m·x / m).
    EXPECT_DOUBLE_EQ(powder.center_of_mass.x, ring.mesh.centroid[grain].x);
    EXPECT_DOUBLE_EQ(powder.center_of_mass.y, ring.mesh.centroid[grain].y);

    const auto& s = analysis.summary;
    EXPECT_EQ(s.total, 2u);
    EXPECT_EQ(s.powder, 1u);
    EXPECT_EQ(s.spanning, 1u);
    EXPECT_EQ(s.mass_powder, mass[grain]);
    // The module divides by Σ fragment masses, the test by Σ cell masses: the two sums differ
    // by round-off of 36 additions (< 1e-14 relative).
    const double total = std::accumulate(mass.begin(), mass.end(), 0.0);
    EXPECT_NEAR(s.shattering_degree, mass[grain] / total, 1e-14 * s.shattering_degree);
    EXPECT_EQ(s.fraction_powder, s.shattering_degree);
    EXPECT_EQ(s.S, 1.0 - s.shattering_degree);
  }
}

TEST(IdentifyFragments, CircumferentialCutSeparatesInnerAndOuterPieces) {
  const Annulus ring = make_annulus(12, 2, 10.0, 12.0);
  const auto mass = masses_from_area(ring.mesh);
  auto intact = all_intact(ring.mesh);
  cut_circumferential(ring, intact, 0, 0, 12);  // all the way round between layers 0 and 1
  cut_radial_line(ring, intact, 0);
  cut_radial_line(ring, intact, 6);
  const auto analysis = ringfrag::identify_fragments(ring.mesh, mass, intact);
  expect_consistent(ring.mesh, mass, analysis);

  ASSERT_EQ(analysis.fragments.size(), 4u);
  const std::vector<int> first_half{0, 1, 2, 3, 4, 5};
  const std::vector<int> second_half{6, 7, 8, 9, 10, 11};
  // Ordered by smallest cell: (0,0)=0, (0,1)=1, (6,0)=12, (6,1)=13.
  EXPECT_EQ(analysis.fragments[0].cells, cells_of_sectors(ring, first_half, 0, 1));
  EXPECT_EQ(analysis.fragments[1].cells, cells_of_sectors(ring, first_half, 1, 2));
  EXPECT_EQ(analysis.fragments[2].cells, cells_of_sectors(ring, second_half, 0, 1));
  EXPECT_EQ(analysis.fragments[3].cells, cells_of_sectors(ring, second_half, 1, 2));
  EXPECT_EQ(analysis.fragments[0].type, FragmentType::inner_surface);
  EXPECT_EQ(analysis.fragments[1].type, FragmentType::outer_surface);
  EXPECT_EQ(analysis.fragments[2].type, FragmentType::inner_surface);
  EXPECT_EQ(analysis.fragments[3].type, FragmentType::outer_surface);

  const auto& s = analysis.summary;
  EXPECT_EQ(s.spanning, 0u);
  EXPECT_EQ(s.inner_surface, 2u);
  EXPECT_EQ(s.outer_surface, 2u);
  const double inner_layer = sum_mass(mass, cells_of_sectors(ring, first_half, 0, 1)) +
                             sum_mass(mass, cells_of_sectors(ring, second_half, 0, 1));
  const double outer_layer = sum_mass(mass, cells_of_sectors(ring, first_half, 1, 2)) +
                             sum_mass(mass, cells_of_sectors(ring, second_half, 1, 2));
  // Same cells, summed in a different grouping: round-off only (1e-14 relative).
  EXPECT_NEAR(s.mass_inner_surface, inner_layer, 1e-14 * inner_layer);
  EXPECT_NEAR(s.mass_outer_surface, outer_layer, 1e-14 * outer_layer);
  // Analytic: layer areas are the chord annuli (N/2)·sin(2π/N)·(r_(k+1)² − r_k²); the ratio of
  // the two layer masses is (12² − 11²)/(11² − 10²) = 23/21 up to round-off.
  EXPECT_NEAR(outer_layer / inner_layer, 23.0 / 21.0, 1e-13);
  EXPECT_NEAR(s.fraction_inner_surface + s.fraction_outer_surface, 1.0, 1e-15);
}

TEST(IdentifyFragments, OuterFlakeNextToSpanningRemainder) {
  // The crossover picture: two radial cracks through the outer layer only, joined by a crack
  // along the ring between layers 1 and 2, free an outer-surface piece; the rest still spans.
  const Annulus ring = make_annulus(12, 3, 10.0, 13.0);
  const auto mass = masses_from_area(ring.mesh);
  auto intact = all_intact(ring.mesh);
  cut_radial_line(ring, intact, 2, 2, 3);
  cut_radial_line(ring, intact, 6, 2, 3);
  cut_circumferential(ring, intact, 1, 2, 6);
  const auto analysis = ringfrag::identify_fragments(ring.mesh, mass, intact);
  expect_consistent(ring.mesh, mass, analysis);

  ASSERT_EQ(analysis.fragments.size(), 2u);
  EXPECT_EQ(analysis.fragments[0].type, FragmentType::spanning);
  const auto flake = cells_of_sectors(ring, {2, 3, 4, 5}, 2, 3);
  EXPECT_EQ(analysis.fragments[1].cells, flake);
  EXPECT_EQ(analysis.fragments[1].type, FragmentType::outer_surface);
  EXPECT_EQ(analysis.summary.outer_surface, 1u);
  EXPECT_EQ(analysis.summary.mass_outer_surface, sum_mass(mass, flake));
}

TEST(IdentifyFragments, BlockCutFromTheMiddleLayerIsBulk) {
  const Annulus ring = make_annulus(12, 3, 10.0, 13.0);
  const auto mass = masses_from_area(ring.mesh);
  const std::vector<int> block = cells_of_sectors(ring, {3, 4, 5}, 1, 2);  // {10, 13, 16}
  auto intact = all_intact(ring.mesh);
  isolate(ring.mesh, intact, block);
  const auto analysis = ringfrag::identify_fragments(ring.mesh, mass, intact);
  expect_consistent(ring.mesh, mass, analysis);

  ASSERT_EQ(analysis.fragments.size(), 2u);
  EXPECT_EQ(analysis.fragments[0].type, FragmentType::spanning);  // inner and outer layers, whole
  EXPECT_EQ(analysis.fragments[1].cells, (std::vector<int>{10, 13, 16}));
  EXPECT_EQ(analysis.fragments[1].type, FragmentType::bulk);
  EXPECT_FALSE(analysis.fragments[1].powder);
  for (int c : block) EXPECT_EQ(analysis.fragment_of_cell[c], 1);

  const auto& s = analysis.summary;
  EXPECT_EQ(s.bulk, 1u);
  EXPECT_EQ(s.spanning, 1u);
  EXPECT_EQ(s.mass_bulk, sum_mass(mass, block));  // same three cells, same order: exact
  const double total = std::accumulate(mass.begin(), mass.end(), 0.0);
  // Round-off of two 36-term sums (< 1e-14 relative).
  EXPECT_NEAR(s.fraction_bulk, sum_mass(mass, block) / total, 1e-14);
  EXPECT_NEAR(s.fraction_bulk + s.fraction_spanning, 1.0, 1e-15);
}

TEST(IdentifyFragments, FullDiscHasNoSpanningFragments) {
  const Annulus disc = make_annulus(16, 4, 0.0, 4.0);
  ASSERT_EQ(disc.mesh.inner_radius, 0.0);
  for (auto flag : disc.mesh.on_inner_surface) ASSERT_EQ(flag, 0);
  const auto mass = masses_from_area(disc.mesh);

  // Whole: the disc touches only the outer surface.
  auto analysis = ringfrag::identify_fragments(disc.mesh, mass, all_intact(disc.mesh));
  ASSERT_EQ(analysis.fragments.size(), 1u);
  EXPECT_EQ(analysis.fragments[0].type, FragmentType::outer_surface);

  // A crack all round between layers 1 and 2: a bulk core inside an outer ring.
  auto intact = all_intact(disc.mesh);
  cut_circumferential(disc, intact, 1, 0, 16);
  analysis = ringfrag::identify_fragments(disc.mesh, mass, intact);
  expect_consistent(disc.mesh, mass, analysis);
  ASSERT_EQ(analysis.fragments.size(), 2u);
  EXPECT_EQ(analysis.fragments[0].type, FragmentType::bulk);  // holds cell 0 (a centre triangle)
  EXPECT_EQ(analysis.fragments[0].cells.size(), 32u);         // layers 0 and 1 of 16 sectors
  EXPECT_EQ(analysis.fragments[1].type, FragmentType::outer_surface);

  // Random breakage: never spanning nor inner-surface.
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    intact = random_mask(disc.mesh.n_links(), 0.4, seed);
    analysis = ringfrag::identify_fragments(disc.mesh, mass, intact);
    expect_consistent(disc.mesh, mass, analysis);
    EXPECT_EQ(analysis.summary.spanning, 0u);
    EXPECT_EQ(analysis.summary.inner_surface, 0u);
    EXPECT_EQ(analysis.summary.fraction_spanning, 0.0);
  }
}

TEST(IdentifyFragments, RandomBreakageConservesMassAndMatchesReferenceComponents) {
  const Annulus ring = make_annulus(40, 5, 20.0, 25.0);
  // Heterogeneous cells: densities in [0.5, 1.5), fixed seed.
  std::mt19937_64 rng(20240601);
  std::vector<double> mass(ring.n_cells());
  for (std::size_t c = 0; c < mass.size(); ++c) {
    mass[c] = (0.5 + uniform01(rng)) * ring.mesh.area[c];
  }
  const double cell_total = std::accumulate(mass.begin(), mass.end(), 0.0);

  for (std::uint64_t seed : {1u, 2u, 3u, 42u, 1234u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const auto intact = random_mask(ring.mesh.n_links(), 0.35, seed);
    const auto analysis = ringfrag::identify_fragments(ring.mesh, mass, intact);
    expect_consistent(ring.mesh, mass, analysis);
    // Same partition, same labels as an independent breadth-first search.
    EXPECT_EQ(analysis.fragment_of_cell, reference_components(ring.mesh, intact));

    // Mass conservation. 200 positive terms summed in two groupings: the difference is bounded
    // by ~200 · 1.1e-16 relative, so 1e-12 leaves a wide margin without hiding real losses.
    double fragment_total = 0.0;
    for (const Fragment& f : analysis.fragments) fragment_total += f.mass;
    EXPECT_NEAR(fragment_total, cell_total, 1e-12 * cell_total);
    const auto& s = analysis.summary;
    EXPECT_NEAR(s.mass_total, cell_total, 1e-12 * cell_total);
    EXPECT_NEAR(s.mass_spanning + s.mass_bulk + s.mass_inner_surface + s.mass_outer_surface,
                s.mass_total, 1e-12 * cell_total);
    EXPECT_NEAR(
        s.fraction_spanning + s.fraction_bulk + s.fraction_inner_surface + s.fraction_outer_surface,
        1.0, 1e-12);
    EXPECT_GT(s.total, 1u);  // p = 0.35 on 200 cells: many pieces, certainly more than one
  }
}

TEST(IdentifyFragments, BarFragmentCountIsBrokenLinksPlusOne) {
  const int n = 50;
  const RingMesh bar = make_bar(n);
  const auto mass = masses_from_area(bar);
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 30; ++trial) {
    const auto intact = random_mask(bar.n_links(), uniform01(rng), rng());
    const auto broken = static_cast<std::size_t>(std::count(intact.begin(), intact.end(), 0));
    const auto analysis = ringfrag::identify_fragments(bar, mass, intact);
    expect_consistent(bar, mass, analysis);
    EXPECT_EQ(analysis.fragments.size(), broken + 1);
    EXPECT_EQ(analysis.summary.spanning, broken + 1);
    // Each piece runs from one broken link to the next: consecutive cells.
    for (const Fragment& f : analysis.fragments) {
      EXPECT_EQ(f.cells.back() - f.cells.front() + 1, static_cast<int>(f.cells.size()));
    }
  }
  // Everything broken: n powder grains, s = 1.
  const auto analysis =
      ringfrag::identify_fragments(bar, mass, std::vector<std::uint8_t>(bar.n_links(), 0));
  EXPECT_EQ(analysis.summary.total, static_cast<std::size_t>(n));
  EXPECT_EQ(analysis.summary.powder, static_cast<std::size_t>(n));
  EXPECT_EQ(analysis.summary.shattering_degree, 1.0);  // mass_powder and mass_total: same sum
  EXPECT_EQ(analysis.summary.S, 0.0);
}

TEST(IdentifyFragments, CentreOfMassAndVelocityMatchHandComputation) {
  const RingMesh bar = make_bar(3);
  const std::vector<double> mass{1.0, 2.0, 3.0};
  const std::vector<Vec2> position{{0.0, 0.0}, {3.0, 0.0}, {1.0, 4.0}};
  const std::vector<Vec2> velocity{{1.0, 0.0}, {0.0, 1.0}, {-1.0, 2.0}};
  // Tolerances: each expected value is a short sum of small integers (exact in binary)
  // divided once; EXPECT_DOUBLE_EQ (4 ulp) allows the module to round differently.

  // Whole bar: M = 6, Σm·x = (9, 12), Σm·v = (−2, 8).
  auto analysis = ringfrag::identify_fragments(bar, mass, all_intact(bar), &position, &velocity);
  ASSERT_EQ(analysis.fragments.size(), 1u);
  EXPECT_EQ(analysis.fragments[0].mass, 6.0);
  EXPECT_DOUBLE_EQ(analysis.fragments[0].center_of_mass.x, 1.5);
  EXPECT_DOUBLE_EQ(analysis.fragments[0].center_of_mass.y, 2.0);
  EXPECT_DOUBLE_EQ(analysis.fragments[0].velocity.x, -1.0 / 3.0);
  EXPECT_DOUBLE_EQ(analysis.fragments[0].velocity.y, 4.0 / 3.0);

  // Link 1–2 broken: {0, 1} with M = 3, Σm·x = (6, 0), Σm·v = (1, 2); {2} alone.
  analysis = ringfrag::identify_fragments(bar, mass, {1, 0}, &position, &velocity);
  ASSERT_EQ(analysis.fragments.size(), 2u);
  EXPECT_EQ(analysis.fragments[0].mass, 3.0);
  EXPECT_DOUBLE_EQ(analysis.fragments[0].center_of_mass.x, 2.0);
  EXPECT_DOUBLE_EQ(analysis.fragments[0].center_of_mass.y, 0.0);
  EXPECT_DOUBLE_EQ(analysis.fragments[0].velocity.x, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(analysis.fragments[0].velocity.y, 2.0 / 3.0);
  EXPECT_EQ(analysis.fragments[1].mass, 3.0);
  EXPECT_DOUBLE_EQ(analysis.fragments[1].center_of_mass.x, 1.0);
  EXPECT_DOUBLE_EQ(analysis.fragments[1].center_of_mass.y, 4.0);
  EXPECT_DOUBLE_EQ(analysis.fragments[1].velocity.x, -1.0);
  EXPECT_DOUBLE_EQ(analysis.fragments[1].velocity.y, 2.0);

  // Defaults: positions are the mesh centroids (0.5, 0.5), (1.5, 0.5), (2.5, 0.5), velocities
  // zero. Σm·x = (11, 3) over M = 6.
  analysis = ringfrag::identify_fragments(bar, mass, all_intact(bar));
  EXPECT_DOUBLE_EQ(analysis.fragments[0].center_of_mass.x, 11.0 / 6.0);
  EXPECT_DOUBLE_EQ(analysis.fragments[0].center_of_mass.y, 0.5);
  EXPECT_EQ(analysis.fragments[0].velocity.x, 0.0);
  EXPECT_EQ(analysis.fragments[0].velocity.y, 0.0);
}

/// Runs `call`, expects std::invalid_argument with a one-line message containing `name`.
void expect_invalid_argument_naming(const std::function<void()>& call, const std::string& name) {
  try {
    call();
    ADD_FAILURE() << "no exception; expected one naming " << name;
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(name), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "message is not one line: " << message;
  }
}

TEST(IdentifyFragments, BadInputThrowsNamingTheArgument) {
  const RingMesh bar = make_bar(4);
  const auto mass = masses_from_area(bar);
  const auto intact = all_intact(bar);
  const std::vector<Vec2> three_points(3);
  const std::vector<Vec2> four_points(4);
  using ringfrag::identify_fragments;

  expect_invalid_argument_naming(
      [&] {
        identify_fragments(bar, {1.0, 1.0, 1.0}, intact);
      },
      "cell_mass");
  expect_invalid_argument_naming([&] { identify_fragments(bar, mass, {1, 1}); }, "link_intact");
  expect_invalid_argument_naming(
      [&] {
        identify_fragments(bar, mass, {1, 1, 1, 1});
      },
      "link_intact");
  expect_invalid_argument_naming([&] { identify_fragments(bar, mass, intact, &three_points); },
                                 "cell_position");
  expect_invalid_argument_naming(
      [&] { identify_fragments(bar, mass, intact, &four_points, &three_points); }, "cell_velocity");
  expect_invalid_argument_naming(
      [&] { identify_fragments(bar, mass, intact, nullptr, &three_points); }, "cell_velocity");
  expect_invalid_argument_naming(
      [&] {
        identify_fragments(bar, {1.0, -1.0, 1.0, 1.0}, intact);
      },
      "cell_mass[1]");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_invalid_argument_naming(
      [&] {
        identify_fragments(bar, {1.0, 1.0, nan, 1.0}, intact);
      },
      "cell_mass[2]");
  expect_invalid_argument_naming(
      [&] {
        identify_fragments(bar, {0.0, 1.0, 1.0, 1.0}, intact);
      },
      "cell_mass[0]");
  RingMesh broken_mesh = bar;
  broken_mesh.links[1].cell_b = 7;
  expect_invalid_argument_naming([&] { identify_fragments(broken_mesh, mass, intact); },
                                 "mesh.links[1]");
  // Correct sizes pass.
  EXPECT_NO_THROW(identify_fragments(bar, mass, intact, &four_points, &four_points));
}

TEST(FragmentSummary, JsonLayout) {
  // Ring with one bulk block, one inner powder grain, one outer powder grain.
  const Annulus ring = make_annulus(12, 3, 10.0, 13.0);
  const auto mass = masses_from_area(ring.mesh);
  auto intact = all_intact(ring.mesh);
  isolate(ring.mesh, intact, cells_of_sectors(ring, {3, 4, 5}, 1, 2));
  isolate(ring.mesh, intact, {ring.cell(8, 0)});
  isolate(ring.mesh, intact, {ring.cell(9, 2)});
  const auto analysis = ringfrag::identify_fragments(ring.mesh, mass, intact);
  const auto& s = analysis.summary;
  ASSERT_EQ(s.total, 4u);
  EXPECT_EQ(s.spanning, 1u);
  EXPECT_EQ(s.bulk, 1u);
  EXPECT_EQ(s.inner_surface, 1u);
  EXPECT_EQ(s.outer_surface, 1u);
  EXPECT_EQ(s.powder, 2u);
  EXPECT_EQ(s.mass_powder, mass[ring.cell(8, 0)] + mass[ring.cell(9, 2)]);

  const nlohmann::json json = ringfrag::to_json(s);
  ASSERT_EQ(json.size(), 3u);
  ASSERT_EQ(json.at("fragments").size(), 6u);
  EXPECT_EQ(json.at("fragments").at("total").get<std::size_t>(), 4u);
  EXPECT_EQ(json.at("fragments").at("spanning").get<std::size_t>(), 1u);
  EXPECT_EQ(json.at("fragments").at("bulk").get<std::size_t>(), 1u);
  EXPECT_EQ(json.at("fragments").at("inner_surface").get<std::size_t>(), 1u);
  EXPECT_EQ(json.at("fragments").at("outer_surface").get<std::size_t>(), 1u);
  EXPECT_EQ(json.at("fragments").at("powder").get<std::size_t>(), 2u);
  ASSERT_EQ(json.at("mass_fraction").size(), 5u);
  // Stored doubles come back bit for bit.
  EXPECT_EQ(json.at("mass_fraction").at("spanning").get<double>(), s.fraction_spanning);
  EXPECT_EQ(json.at("mass_fraction").at("bulk").get<double>(), s.fraction_bulk);
  EXPECT_EQ(json.at("mass_fraction").at("inner_surface").get<double>(), s.fraction_inner_surface);
  EXPECT_EQ(json.at("mass_fraction").at("outer_surface").get<double>(), s.fraction_outer_surface);
  EXPECT_EQ(json.at("mass_fraction").at("powder").get<double>(), s.fraction_powder);
  EXPECT_EQ(json.at("shattering_degree").get<double>(), s.shattering_degree);
  EXPECT_GT(s.shattering_degree, 0.0);
  // Also through text, as scripts read it (nlohmann writes doubles round-trippably).
  const auto reparsed = nlohmann::json::parse(json.dump());
  EXPECT_EQ(reparsed.at("shattering_degree").get<double>(), s.shattering_degree);
}

TEST(FragmentSummary, EmptyMeshHasNoFragmentsAndNoPowder) {
  const RingMesh empty{};
  const auto analysis = ringfrag::identify_fragments(empty, {}, {});
  EXPECT_TRUE(analysis.fragments.empty());
  EXPECT_TRUE(analysis.fragment_of_cell.empty());
  EXPECT_EQ(analysis.summary.total, 0u);
  EXPECT_EQ(analysis.summary.mass_total, 0.0);
  EXPECT_EQ(analysis.summary.shattering_degree, 0.0);
  EXPECT_EQ(analysis.summary.S, 1.0);
}

TEST(IdentifyFragments, ReferenceSizeRingMatchesBreadthFirstSearch) {
  // 300 sectors × 150 layers = 45 000 cells and 89 700 links, the size of the R = 120 reference
  // disc. Speed is measured by bench/ (timings are not asserted in tests); here the labels at
  // that size must equal an independent breadth-first search.
  const Annulus ring = make_annulus(300, 150, 60.0, 210.0);
  const auto mass = masses_from_area(ring.mesh);
  const auto intact = random_mask(ring.mesh.n_links(), 0.45, 99);
  const FragmentAnalysis analysis = ringfrag::identify_fragments(ring.mesh, mass, intact);
  expect_consistent(ring.mesh, mass, analysis);
  EXPECT_EQ(analysis.fragment_of_cell, reference_components(ring.mesh, intact));
}

}  // namespace
