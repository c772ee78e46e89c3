// SPDX-License-Identifier: GPL-3.0-or-later
// Fragment identification (docs/campaigns.md, first part). Both solvers hand the analysis the same
// thing: the shared mesh, the mass of every cell and a mask of the links that are still
// intact (plus, optionally, where the cells are and how fast they move). A fragment is a
// connected component of cells over intact links; this module finds them, classifies them by
// the free surfaces they touch and reduces them to the per-run counts, masses and shattering
// degree. It only reads solver state, it never changes it.
//
// Units: masses are in whatever mass unit the calling solver uses (the module only adds and
// divides them), lengths in l0, velocities in the solver's l0 per time unit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "ringfrag/common/polygon.hpp"
#include "ringfrag/common/ring_mesh.hpp"

namespace ringfrag {

/// Which free surfaces of the ring a fragment touches.
///
/// The classification uses only the mesh flags `on_inner_surface` / `on_outer_surface` of the
/// fragment's cells. A full disc (`RingMesh::inner_radius == 0`) has no inner surface, so no cell
/// carries the inner flag and nothing there is ever `spanning` or `inner_surface`: the pieces
/// of a disc are `outer_surface` or `bulk`.
enum class FragmentType {
  spanning,       ///< holds a cell on the inner and a cell on the outer surface
  inner_surface,  ///< holds inner-surface cells but no outer-surface cell
  outer_surface,  ///< holds outer-surface cells but no inner-surface cell
  bulk,           ///< touches neither surface
};

/// "spanning", "inner_surface", "outer_surface" or "bulk" (the spelling used in outputs).
const char* to_string(FragmentType type);

/// One connected component of cells over intact links.
struct Fragment {
  std::vector<int> cells;  ///< cell ids, ascending
  double mass = 0.0;       ///< Σ cell masses [solver mass unit]
  Vec2 center_of_mass;     ///< mass-weighted mean of the cell positions [l0]
  Vec2 velocity;           ///< mass-weighted mean of the cell velocities (= momentum / mass)
                           ///< [l0 per solver time unit]; zero when no velocities are given
  FragmentType type = FragmentType::bulk;
  bool powder = false;  ///< exactly one cell (a powder grain keeps its `type` as well)
};

/// Per-run reduction of a fragment list (docs/campaigns.md): counts, masses and mass fractions by
/// type. The four types partition the fragments, so `spanning + bulk + inner_surface +
/// outer_surface
/// == total` and the four type fractions sum to 1; powder grains are counted in their type and
/// again in `powder`. With no mass at all (an empty mesh) every fraction is 0 and `S` is 1.
struct FragmentSummary {
  // Numbers of fragments (N_t, N_s, N_b, N_in, N_out, N_powder).
  std::size_t total = 0;
  std::size_t spanning = 0;
  std::size_t bulk = 0;
  std::size_t inner_surface = 0;
  std::size_t outer_surface = 0;
  std::size_t powder = 0;

  // Summed fragment masses [solver mass unit].
  double mass_total = 0.0;
  double mass_spanning = 0.0;
  double mass_bulk = 0.0;
  double mass_inner_surface = 0.0;
  double mass_outer_surface = 0.0;
  double mass_powder = 0.0;

  // Mass fractions, each mass above divided by mass_total [1].
  double fraction_spanning = 0.0;
  double fraction_bulk = 0.0;
  double fraction_inner_surface = 0.0;
  double fraction_outer_surface = 0.0;
  double fraction_powder = 0.0;

  double shattering_degree = 0.0;  ///< s = powder mass / total mass [1]
  double S = 1.0;                  ///< S = 1 − s, the mass fraction not turned into powder [1]
};

/// The headline numbers for the JSON run summary:
/// `{"fragments": {"total", "spanning", "bulk", "inner_surface", "outer_surface", "powder"},
///   "mass_fraction": {"spanning", "bulk", "inner_surface", "outer_surface", "powder"},
///   "shattering_degree": s}`.
nlohmann::json to_json(const FragmentSummary& summary);

/// The inverse of to_json: counts, fractions, s and S from those fields of a summary. The masses
/// are not in the JSON and stay 0; mass_total is 0 too. A missing field throws
/// nlohmann::json::out_of_range naming it.
FragmentSummary fragment_summary_from_json(const nlohmann::json& json);

/// Counts, masses and fractions of an already identified fragment list.
FragmentSummary summarize_fragments(const std::vector<Fragment>& fragments);

/// Result of `identify_fragments`.
struct FragmentAnalysis {
  /// Sorted by their smallest cell id, so `fragments[0]` holds cell 0. Same inputs give the
  /// same list, element by element, on every machine.
  std::vector<Fragment> fragments;
  std::vector<int> fragment_of_cell;  ///< index into `fragments` of each cell's fragment
  FragmentSummary summary;
};

/// Connected components of the mesh cells over the intact links.
///
/// - `cell_mass[c]`: mass of cell c [solver mass unit], positive and finite; one per cell.
/// - `link_intact[i]`: state of `mesh.links[i]`, non-zero (normally 1) = intact, 0 = broken.
/// - `cell_position` (optional): current position of each cell's centre of mass [l0];
///   default: the mesh centroids (the reference configuration).
/// - `cell_velocity` (optional): velocity of each cell's centre of mass; default: zero.
///
/// Union–find with path compression and union by size, O((cells + links) α(cells)) time and
/// O(cells) extra memory. Throws std::invalid_argument, with a one-line message naming the
/// offending argument, when a vector has the wrong size, a mass is not positive and finite,
/// or a link refers to a cell that does not exist.
FragmentAnalysis identify_fragments(const RingMesh& mesh, const std::vector<double>& cell_mass,
                                    const std::vector<std::uint8_t>& link_intact,
                                    const std::vector<Vec2>* cell_position = nullptr,
                                    const std::vector<Vec2>* cell_velocity = nullptr);

}  // namespace ringfrag
