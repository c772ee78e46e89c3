// SPDX-License-Identifier: GPL-3.0-or-later
// The contacts of the polygon–beam DEM (docs/dem.md, "Contact" and "Candidates"): the bodies'
// polygons, the Verlet list of candidate pairs from a cell list and when it is rebuilt
// (contact.rebuild), the pairs' forces by the contact law (contact_law.hpp), their energy, the
// residual overlaps of broken pairs, the contacts' share of the time-step bound and of a
// checkpoint. DemModel owns one and calls it in its step: the positions and velocities are the
// model's integrator's, and the forces are added to the model's per-body sums. Pairs are visited
// and their forces summed in pair order ((i, j) order) on one thread, so the forces do not
// depend on the thread count.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ringfrag/common/checkpoint.hpp"
#include "ringfrag/common/polygon.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/common/section_timer.hpp"
#include "ringfrag/dem/beam_law.hpp"
#include "ringfrag/dem/cell_list.hpp"
#include "ringfrag/dem/contact_law.hpp"

namespace ringfrag::dem {

/// When the contact candidate list is rebuilt (docs/dem.md, "Candidates"): once a body may
/// have moved by half the skin since the last rebuild, measured absolutely or relative to the
/// common motion of all bodies (the translation and expansion that fit it best, which bring no
/// pair closer).
enum class ContactRebuild { relative, absolute };

/// The body velocities the forces see, as values · scale, dofs x[0..n), y[n..2n), φ[2n..3n):
/// Gear's predicted r1 with 1/dt, Verlet's v* with 1 (DemModel::force_velocity,
/// verlet_integrator.hpp).
struct ForceVelocity {
  const double* values;
  double scale;
};

/// The contacts between the cells of a ring. Positions q are the model's dofs: x[0..n),
/// y[n..2n), φ[2n..3n) [l0, rad].
class ContactSet {
 public:
  /// Its sections of the timing table (section_times()).
  enum Section : std::size_t { search, forces };

  ContactSet() = default;
  /// The contacts between the cells of `mesh` (which must outlive the set), with the beams
  /// `beams` (built from the mesh), the bodies' masses, the law's parameters, the Verlet skin
  /// [l0] (contact.skin), the rebuild criterion (contact.rebuild) and whether bonded pairs touch
  /// too (contact.bonded_overlap). std::invalid_argument for a cell of more than
  /// kMaxContactPolygonVertices vertices.
  ContactSet(const RingMesh& mesh, const BeamSet& beams, const std::vector<double>& mass,
             const ContactParameters& law, double skin, ContactRebuild rebuild,
             bool bonded_overlap);

  /// The highest natural frequency of the contact springs that the most likely contacts form
  /// [1/t], for the time step: every bonded neighbour pressed back across its shared edge of
  /// width w at once, with the law's stiffness bound for that width (contact_stiffness_bound)
  /// along the centroid line of the rest state, by power iteration and capped by Gershgorin's
  /// bound; at least the law's bound for any pair against the reduced mass m/2 of an equal
  /// partner. `inv_mass` per body [1/(ρ·l0²)].
  double estimate_omega_max(const BeamSet& beams, const std::vector<double>& inv_mass) const;

  // --- the step: needs_rebuild, rebuild when due, add_forces; add_broken_pairs after breaking ---
  /// The candidate list is rebuilt at the next force evaluation, however far the bodies moved
  /// (a state set anew: DemModel::set_velocity).
  void request_rebuild() { rebuild_needed_ = true; }
  /// Whether the candidate list must be rebuilt before the forces at positions q: once any
  /// vertex may have moved by half the skin since the last rebuild, its translation (less the
  /// common motion with contact.rebuild = relative) plus its rotation times the bounding radius.
  /// Keeps that bound of each body's motion for the pair tests: once per force evaluation.
  bool needs_rebuild(const double* q);
  /// The candidate pairs at positions q (finite: the cell list refuses others), their beams
  /// (intact or not, `beams`) and the state that later motion is measured from.
  void rebuild(const double* q, const BeamSet& beams);
  /// Adds the forces and torques of the touching pairs at positions q and `velocity` to
  /// force_x, force_y and torque (per body), in pair order; energy(), dissipation_rate() and
  /// n_active() are this evaluation's.
  void add_forces(const double* q, ForceVelocity velocity, double* force_x, double* force_y,
                  double* torque);
  /// The pairs of the beams that broke this step (`newly_broken`, at positions q) start to
  /// touch: the overlap each has now is kept as its residual overlap, not pushed back, and the
  /// pairs join the ones visited. Nothing with bonded overlap (their pairs were visited and
  /// pushed back while bonded).
  void add_broken_pairs(const double* q, const BeamSet& beams,
                        const std::vector<int>& newly_broken);

  /// The contacts' part of a checkpoint (the group "contacts" of DemModel::archive): the
  /// candidate list as last built with its beams, gaps and reference state, the motion bounds,
  /// the residual overlaps and the latest evaluation's results. Restoring needs `beams` restored
  /// already (the pairs visited follow from their state).
  void archive(StateArchive contacts, const BeamSet& beams);

  // --- observation ---
  /// The pairs in contact at the latest force evaluation.
  std::size_t n_active() const { return n_active_; }
  std::uint64_t n_rebuilds() const { return n_rebuilds_; }
  /// Estimated elastic energy of the contacts of the latest force evaluation (see contact_law)
  /// [E·l0²].
  double energy() const { return energy_; }
  /// Power taken out by the contacts' damping and friction at the latest evaluation [E·l0²/t].
  double dissipation_rate() const { return dissipation_rate_; }
  /// Wall time of the search and the forces so far by Section [s].
  const SectionTimes& section_times() const { return times_; }
  /// Body b's polygon in world coordinates at positions q.
  void world_polygon(const double* q, std::size_t b, std::vector<Vec2>& out) const;

 private:
  /// The mean and spread of the reference positions (after a rebuild or a restore).
  void update_reference_centre();
  /// The common translation and expansion of all bodies since the last rebuild
  /// (contact.rebuild = relative; zero for absolute).
  struct CommonMotion {
    double tx = 0, ty = 0, expansion = 0;
  };
  CommonMotion common_motion(const double* q) const;
  /// The beam joining bodies i and j, or −1.
  int beam_between(std::size_t i, std::size_t j) const;
  /// live_pairs_ and pair_of_beam_ from the candidate list and the beams' state.
  void collect_live_pairs(const BeamSet& beams);
  // The steps of add_forces.
  /// 1. pair_needs_geometry_: which live pairs may touch, found without polygon geometry.
  void find_pairs_needing_geometry(const double* q);
  /// 2. geometry_pairs_, and the world polygons of their bodies.
  void transform_geometry_polygons(const double* q);
  /// 3. pair_force_ and pair_active_ of geometry_pairs_.
  void evaluate_pair_forces(const double* q, ForceVelocity velocity);
  /// 4. The sums, in pair order.
  void gather_pair_forces(double* force_x, double* force_y, double* torque);
  /// Pair p is apart by `gap` along the unit `axis` (from i toward j) with the centroid
  /// separation `relative` now: kept, with the bodies' angles, in separation_[p].
  void keep_separation(const double* q, std::uint32_t p, Vec2 axis, Vec2 relative, double gap);
  /// Candidate pair p at positions q: its bodies, their beam (−1: none), their centroids and
  /// d = c_j − c_i.
  struct PairAt {
    std::uint32_t i = 0, j = 0;
    int beam = -1;
    Vec2 ci, cj, d;
  };
  PairAt pair_at(const double* q, std::uint32_t p) const;
  /// The contact law's view of a body.
  ContactBody contact_body(std::size_t body, const Vec2* polygon, std::size_t n_vertices,
                           Vec2 centroid, ForceVelocity velocity) const;
  /// Body b's polygon in world coordinates at positions q.
  void transform_polygon(const double* q, std::size_t b, Vec2* out) const;

  const RingMesh* mesh_ = nullptr;
  std::size_t n_ = 0;
  ContactParameters law_;
  double skin_ = 0.0;  // [l0]
  ContactRebuild rebuild_ = ContactRebuild::relative;
  bool bonded_overlap_ = false;
  std::vector<double> mass_;
  // Body polygons relative to the centroid at φ = 0, CSR like the mesh.
  std::vector<double> local_x_, local_y_;
  std::vector<double> bounding_radius_;
  // Polygons in world coordinates: every body's at the last rebuild, and this step's for the
  // bodies of pairs whose geometry is needed (body_stamp_).
  std::vector<Vec2> world_;

  // Verlet list of candidate pairs with the beam that joins them (−1: none).
  CellList cell_list_;
  std::vector<CandidatePair> candidates_;
  std::vector<int> candidate_beam_;
  std::vector<double> candidate_gap_;  // separation along the centroid line at the rebuild [l0]
  std::vector<double> displacement_;   // bound of each body's vertex motion since the rebuild [l0]
  std::vector<double> residual_overlap_;  // per beam: overlap at its break, not pushed back [l0²]
  std::vector<double> reference_x_, reference_y_, reference_phi_;  // state at the last rebuild
  // Their mean (the centre of the common expansion) and Σ|reference − mean|² (contact.rebuild).
  double reference_centre_x_ = 0, reference_centre_y_ = 0, reference_spread_ = 0;
  std::vector<double> search_radius_;
  // The beams of body b to bodies of higher index: beams_at_[beams_at_offset_[b] ..
  // beams_at_offset_[b + 1]).
  struct BeamTo {
    std::uint32_t other;  // the other body
    int beam;
  };
  std::vector<std::uint32_t> beams_at_offset_;
  std::vector<BeamTo> beams_at_;
  // A gap between the polygons of a pair, measured at an earlier step along `axis` (unit, from
  // i toward j) when the centroid separation was `relative` and the angles phi_i, phi_j. Until
  // the pair's approach along the axis plus each body's rotation times its bounding radius
  // exceeds the gap, the polygons cannot touch. A cache that only spares geometry of pairs
  // that are apart: the results do not depend on it, and it is not checkpointed.
  struct PairSeparation {
    Vec2 axis;
    Vec2 relative;
    double phi_i = 0.0, phi_j = 0.0;
    double gap = 0.0;  // [l0]; ≤ 0: none known
  };
  // A gap this much larger than the bound of the approach proves the pair apart: far above the
  // round-off of coordinates of a few hundred l0, far below any contact's depth [l0].
  static constexpr double kSeparationMargin = 1e-9;
  std::vector<PairSeparation> separation_;  // per candidate pair
  // The candidate pairs that can touch, in pair order: those without an intact beam, and with
  // contact.bonded_overlap the bonded ones as well.
  std::vector<std::uint32_t> live_pairs_;
  std::vector<std::int32_t> pair_of_beam_;         // per beam: its candidate pair, or −1
  std::vector<std::uint8_t> pair_needs_geometry_;  // per live pair, this step
  std::vector<std::uint32_t> geometry_pairs_;      // the pairs that do, in pair order
  std::vector<std::uint32_t> body_stamp_;          // == geometry_stamp_: polygon in world_ now
  std::uint32_t geometry_stamp_ = 0;
  std::vector<ContactForce> pair_force_;   // per entry of geometry_pairs_
  std::vector<std::uint8_t> pair_active_;  // per entry of geometry_pairs_
  std::size_t n_active_ = 0;
  std::uint64_t n_rebuilds_ = 0;
  bool rebuild_needed_ = true;
  double energy_ = 0.0;
  double dissipation_rate_ = 0.0;
  SectionTimes times_{std::vector<std::string>{"contact search", "contact forces"}};
};

}  // namespace ringfrag::dem
