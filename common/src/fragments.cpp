// SPDX-License-Identifier: GPL-3.0-or-later
// Fragment identification: connected components over intact links (union–find), then one
// labelling pass in ascending cell order, which makes the fragment order and every per-fragment
// sum independent of how the union–find happened to pick its roots.
#include "ringfrag/common/fragments.hpp"

#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace ringfrag {

namespace {

/// Disjoint sets over cell ids: path compression in `find`, union by size in `unite`, so a
/// sequence of m operations on n cells costs O(m α(n)).
class DisjointCells {
 public:
  explicit DisjointCells(std::size_t n_cells) : parent_(n_cells), size_(n_cells, 1) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }

  int find(int cell) {
    int root = cell;
    while (parent_[root] != root) root = parent_[root];
    // Second sweep: point every cell on the path straight at the root.
    while (parent_[cell] != root) {
      const int next = parent_[cell];
      parent_[cell] = root;
      cell = next;
    }
    return root;
  }

  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
  }

 private:
  std::vector<int> parent_;
  std::vector<int> size_;  ///< number of cells in the set; meaningful at roots only
};

[[noreturn]] void throw_bad_size(const char* argument, std::size_t actual, std::size_t expected,
                                 const char* per_what) {
  std::ostringstream message;
  message << "identify_fragments: " << argument << " has " << actual << " entries, expected "
          << expected << " (one per " << per_what << ")";
  throw std::invalid_argument(message.str());
}

void check_size(const char* argument, std::size_t actual, std::size_t expected,
                const char* per_what) {
  if (actual != expected) throw_bad_size(argument, actual, expected, per_what);
}

FragmentType classify(bool touches_inner, bool touches_outer) {
  if (touches_inner && touches_outer) return FragmentType::spanning;
  if (touches_inner) return FragmentType::inner_surface;
  if (touches_outer) return FragmentType::outer_surface;
  return FragmentType::bulk;
}

/// Per-fragment running sums, filled in the labelling pass (structure of arrays, one entry per
/// fragment, grown only when a new fragment is met).
struct FragmentSums {
  std::vector<int> n_cells;
  std::vector<double> mass;
  std::vector<Vec2> mass_moment;  ///< Σ m·x [mass unit · l0]
  std::vector<Vec2> momentum;     ///< Σ m·v
  std::vector<std::uint8_t> touches_inner;
  std::vector<std::uint8_t> touches_outer;

  void add_fragment() {
    n_cells.push_back(0);
    mass.push_back(0.0);
    mass_moment.push_back({});
    momentum.push_back({});
    touches_inner.push_back(0);
    touches_outer.push_back(0);
  }
};

}  // namespace

const char* to_string(FragmentType type) {
  switch (type) {
    case FragmentType::spanning:
      return "spanning";
    case FragmentType::inner_surface:
      return "inner_surface";
    case FragmentType::outer_surface:
      return "outer_surface";
    case FragmentType::bulk:
      return "bulk";
  }
  return "unknown";
}

FragmentSummary summarize_fragments(const std::vector<Fragment>& fragments) {
  FragmentSummary summary;
  summary.total = fragments.size();
  for (const Fragment& fragment : fragments) {
    summary.mass_total += fragment.mass;
    if (fragment.powder) {
      ++summary.powder;
      summary.mass_powder += fragment.mass;
    }
    switch (fragment.type) {
      case FragmentType::spanning:
        ++summary.spanning;
        summary.mass_spanning += fragment.mass;
        break;
      case FragmentType::inner_surface:
        ++summary.inner_surface;
        summary.mass_inner_surface += fragment.mass;
        break;
      case FragmentType::outer_surface:
        ++summary.outer_surface;
        summary.mass_outer_surface += fragment.mass;
        break;
      case FragmentType::bulk:
        ++summary.bulk;
        summary.mass_bulk += fragment.mass;
        break;
    }
  }
  if (summary.mass_total > 0.0) {
    const double inverse_total = 1.0 / summary.mass_total;
    summary.fraction_spanning = summary.mass_spanning * inverse_total;
    summary.fraction_bulk = summary.mass_bulk * inverse_total;
    summary.fraction_inner_surface = summary.mass_inner_surface * inverse_total;
    summary.fraction_outer_surface = summary.mass_outer_surface * inverse_total;
    summary.fraction_powder = summary.mass_powder * inverse_total;
  }
  summary.shattering_degree = summary.fraction_powder;
  summary.S = 1.0 - summary.shattering_degree;
  return summary;
}

nlohmann::json to_json(const FragmentSummary& summary) {
  nlohmann::json counts;
  counts["total"] = summary.total;
  counts["spanning"] = summary.spanning;
  counts["bulk"] = summary.bulk;
  counts["inner_surface"] = summary.inner_surface;
  counts["outer_surface"] = summary.outer_surface;
  counts["powder"] = summary.powder;

  nlohmann::json fractions;
  fractions["spanning"] = summary.fraction_spanning;
  fractions["bulk"] = summary.fraction_bulk;
  fractions["inner_surface"] = summary.fraction_inner_surface;
  fractions["outer_surface"] = summary.fraction_outer_surface;
  fractions["powder"] = summary.fraction_powder;

  nlohmann::json result;
  result["fragments"] = std::move(counts);
  result["mass_fraction"] = std::move(fractions);
  result["shattering_degree"] = summary.shattering_degree;
  return result;
}

FragmentSummary fragment_summary_from_json(const nlohmann::json& json) {
  const nlohmann::json& counts = json.at("fragments");
  const nlohmann::json& fractions = json.at("mass_fraction");
  FragmentSummary s;
  s.total = counts.at("total").get<std::size_t>();
  s.spanning = counts.at("spanning").get<std::size_t>();
  s.bulk = counts.at("bulk").get<std::size_t>();
  s.inner_surface = counts.at("inner_surface").get<std::size_t>();
  s.outer_surface = counts.at("outer_surface").get<std::size_t>();
  s.powder = counts.at("powder").get<std::size_t>();
  s.fraction_spanning = fractions.at("spanning").get<double>();
  s.fraction_bulk = fractions.at("bulk").get<double>();
  s.fraction_inner_surface = fractions.at("inner_surface").get<double>();
  s.fraction_outer_surface = fractions.at("outer_surface").get<double>();
  s.fraction_powder = fractions.at("powder").get<double>();
  s.shattering_degree = json.at("shattering_degree").get<double>();
  s.S = 1.0 - s.shattering_degree;
  return s;
}

FragmentAnalysis identify_fragments(const RingMesh& mesh, const std::vector<double>& cell_mass,
                                    const std::vector<std::uint8_t>& link_intact,
                                    const std::vector<Vec2>* cell_position,
                                    const std::vector<Vec2>* cell_velocity) {
  // --- Validate: sizes first, then values; every message names the argument. ---------------
  const std::size_t n_cells = mesh.n_cells();
  const std::size_t n_links = mesh.n_links();
  if (n_cells > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw std::invalid_argument("identify_fragments: mesh has " + std::to_string(n_cells) +
                                " cells, more than int cell ids can address");
  }
  check_size("cell_mass", cell_mass.size(), n_cells, "mesh cell");
  check_size("link_intact", link_intact.size(), n_links, "mesh link");
  if (cell_position) check_size("cell_position", cell_position->size(), n_cells, "mesh cell");
  if (cell_velocity) check_size("cell_velocity", cell_velocity->size(), n_cells, "mesh cell");
  check_size("mesh.on_inner_surface", mesh.on_inner_surface.size(), n_cells, "mesh cell");
  check_size("mesh.on_outer_surface", mesh.on_outer_surface.size(), n_cells, "mesh cell");
  if (!cell_position) check_size("mesh.centroid", mesh.centroid.size(), n_cells, "mesh cell");
  const std::vector<Vec2>& position = cell_position ? *cell_position : mesh.centroid;

  for (std::size_t c = 0; c < n_cells; ++c) {
    const double m = cell_mass[c];
    if (!(m > 0.0) || !std::isfinite(m)) {
      std::ostringstream message;
      message << "identify_fragments: cell_mass[" << c << "] = " << m
              << " is not a positive finite mass";
      throw std::invalid_argument(message.str());
    }
  }

  // --- Components over intact links. -------------------------------------------------------
  const int n_cells_int = static_cast<int>(n_cells);
  DisjointCells components(n_cells);
  for (std::size_t i = 0; i < n_links; ++i) {
    const Link& link = mesh.links[i];
    if (link.cell_a < 0 || link.cell_a >= n_cells_int || link.cell_b < 0 ||
        link.cell_b >= n_cells_int) {
      throw std::invalid_argument("identify_fragments: mesh.links[" + std::to_string(i) +
                                  "] joins cells " + std::to_string(link.cell_a) + " and " +
                                  std::to_string(link.cell_b) + ", outside [0, " +
                                  std::to_string(n_cells) + ")");
    }
    if (link_intact[i] != 0) components.unite(link.cell_a, link.cell_b);
  }

  // --- Label in ascending cell order: a fragment's id is given when its smallest cell is met,
  // so fragments come out sorted by smallest cell id and the sums run in cell order. ---------
  FragmentAnalysis analysis;
  analysis.fragment_of_cell.assign(n_cells, -1);
  std::vector<int> fragment_of_root(n_cells, -1);
  FragmentSums sums;
  for (int c = 0; c < n_cells_int; ++c) {
    const int root = components.find(c);
    int fragment = fragment_of_root[root];
    if (fragment < 0) {
      fragment = static_cast<int>(sums.mass.size());
      fragment_of_root[root] = fragment;
      sums.add_fragment();
    }
    analysis.fragment_of_cell[c] = fragment;

    const double m = cell_mass[c];
    const Vec2 x = position[c];
    ++sums.n_cells[fragment];
    sums.mass[fragment] += m;
    sums.mass_moment[fragment] = sums.mass_moment[fragment] + m * x;
    if (cell_velocity) sums.momentum[fragment] = sums.momentum[fragment] + m * (*cell_velocity)[c];
    if (mesh.on_inner_surface[c] != 0) sums.touches_inner[fragment] = 1;
    if (mesh.on_outer_surface[c] != 0) sums.touches_outer[fragment] = 1;
  }

  // --- Cell lists by counting sort: each list is allocated once at its final size and filled
  // in ascending cell order. ---------------------------------------------------------------
  const std::size_t n_fragments = sums.mass.size();
  analysis.fragments.resize(n_fragments);
  for (std::size_t f = 0; f < n_fragments; ++f) {
    Fragment& fragment = analysis.fragments[f];
    fragment.cells.reserve(static_cast<std::size_t>(sums.n_cells[f]));
    fragment.mass = sums.mass[f];
    const double mass = sums.mass[f];  // > 0: every cell mass is positive
    fragment.center_of_mass = {sums.mass_moment[f].x / mass, sums.mass_moment[f].y / mass};
    fragment.velocity = {sums.momentum[f].x / mass, sums.momentum[f].y / mass};
    fragment.type = classify(sums.touches_inner[f] != 0, sums.touches_outer[f] != 0);
    fragment.powder = sums.n_cells[f] == 1;
  }
  for (int c = 0; c < n_cells_int; ++c) {
    analysis.fragments[analysis.fragment_of_cell[c]].cells.push_back(c);
  }

  analysis.summary = summarize_fragments(analysis.fragments);
  return analysis;
}

}  // namespace ringfrag
