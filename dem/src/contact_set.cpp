// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/dem/contact_set.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "power_iteration.hpp"

namespace ringfrag::dem {

ContactSet::ContactSet(const RingMesh& mesh, const BeamSet& beams, const std::vector<double>& mass,
                       const ContactParameters& law, double skin, ContactRebuild rebuild,
                       bool bonded_overlap)
    : mesh_(&mesh),
      n_(mesh.n_cells()),
      law_(law),
      skin_(skin),
      rebuild_(rebuild),
      bonded_overlap_(bonded_overlap),
      mass_(mass) {
  local_x_.resize(mesh.vertices.size());
  local_y_.resize(mesh.vertices.size());
  bounding_radius_.resize(n_);
  world_.resize(mesh.vertices.size());
  body_stamp_.assign(n_, 0);
  for (std::size_t b = 0; b < n_; ++b) {
    const double x0 = mesh.centroid[b].x, y0 = mesh.centroid[b].y;
    double r = 0;
    for (std::size_t k = mesh.vertex_offset[b]; k < mesh.vertex_offset[b + 1]; ++k) {
      local_x_[k] = mesh.vertices[k].x - x0;
      local_y_[k] = mesh.vertices[k].y - y0;
      r = std::max(r, std::hypot(local_x_[k], local_y_[k]));
    }
    bounding_radius_[b] = r;
    if (mesh.vertex_count(b) > kMaxContactPolygonVertices)
      throw std::invalid_argument(fmt::format("cell {} has {} vertices; contacts handle at most {}",
                                              b, mesh.vertex_count(b), kMaxContactPolygonVertices));
  }
  // The beams of each body, listed at the lower of its two bodies (CSR): a candidate pair finds
  // its beam among a handful of entries, where a hash map cost most of a contact rebuild.
  beams_at_offset_.assign(n_ + 1, 0);
  for (std::size_t k = 0; k < beams.size(); ++k)
    ++beams_at_offset_[static_cast<std::size_t>(std::min(beams.body_i[k], beams.body_j[k])) + 1];
  for (std::size_t b = 0; b < n_; ++b) beams_at_offset_[b + 1] += beams_at_offset_[b];
  beams_at_.resize(beams.size());
  {
    std::vector<std::uint32_t> fill(beams_at_offset_.begin(), beams_at_offset_.end() - 1);
    for (std::size_t k = 0; k < beams.size(); ++k) {
      const int lo = std::min(beams.body_i[k], beams.body_j[k]);
      const int hi = std::max(beams.body_i[k], beams.body_j[k]);
      beams_at_[fill[static_cast<std::size_t>(lo)]++] = {static_cast<std::uint32_t>(hi),
                                                         static_cast<int>(k)};
    }
  }
  reference_x_.assign(n_, 0.0);
  reference_y_.assign(n_, 0.0);
  reference_phi_.assign(n_, 0.0);
  residual_overlap_.assign(beams.size(), 0.0);
  displacement_.assign(n_, 0.0);
  search_radius_.assign(n_, 0.0);
}

int ContactSet::beam_between(std::size_t i, std::size_t j) const {
  const std::size_t lo = std::min(i, j), hi = std::max(i, j);
  for (std::uint32_t k = beams_at_offset_[lo]; k < beams_at_offset_[lo + 1]; ++k)
    if (beams_at_[k].other == hi) return beams_at_[k].beam;
  return -1;
}

double ContactSet::estimate_omega_max(const BeamSet& beams,
                                      const std::vector<double>& inv_mass) const {
  const RingMesh& mesh = *mesh_;
  const std::size_t n_springs = beams.size();
  std::vector<double> stiffness(n_springs), ex(n_springs), ey(n_springs), row_sum(n_, 0.0);
  for (std::size_t k = 0; k < n_springs; ++k) {
    const auto i = static_cast<std::size_t>(beams.body_i[k]),
               j = static_cast<std::size_t>(beams.body_j[k]);
    // The pair pressed back across its shared edge of width w (the beam's A = w).
    stiffness[k] = contact_stiffness_bound(law_, mesh.area[i], mesh.area[j], beams.area[k]);
    const double dx = mesh.centroid[j].x - mesh.centroid[i].x,
                 dy = mesh.centroid[j].y - mesh.centroid[i].y, l = std::hypot(dx, dy);
    ex[k] = dx / l;
    ey[k] = dy / l;
    const double cross_term = std::sqrt(inv_mass[i] * inv_mass[j]);
    row_sum[i] += stiffness[k] * (inv_mass[i] + cross_term);
    row_sum[j] += stiffness[k] * (inv_mass[j] + cross_term);
  }
  std::vector<double> inv_sqrt_mass(2 * n_);
  for (std::size_t b = 0; b < n_; ++b)
    inv_sqrt_mass[b] = inv_sqrt_mass[n_ + b] = std::sqrt(inv_mass[b]);
  const auto apply = [&](const std::vector<double>& u, std::vector<double>& f) {
    std::fill(f.begin(), f.end(), 0.0);
    for (std::size_t k = 0; k < n_springs; ++k) {
      const auto i = static_cast<std::size_t>(beams.body_i[k]),
                 j = static_cast<std::size_t>(beams.body_j[k]);
      const double stretch = ex[k] * (u[j] - u[i]) + ey[k] * (u[n_ + j] - u[n_ + i]);
      const double t = stiffness[k] * stretch;
      f[j] += t * ex[k];
      f[n_ + j] += t * ey[k];
      f[i] -= t * ex[k];
      f[n_ + i] -= t * ey[k];
    }
  };
  double gershgorin = 0;
  for (double r : row_sum) gershgorin = std::max(gershgorin, std::sqrt(r));
  double estimate =
      n_springs > 0
          ? std::min(1.1 * detail::power_iteration(2 * n_, inv_sqrt_mass, apply), gershgorin)
          : 0.0;
  // Floor for any body, bonded or not: the law's bound for any pair, against the reduced mass
  // m/2 of an equal partner.
  const double k_any_pair = contact_stiffness_bound(law_);
  for (std::size_t b = 0; b < n_; ++b)
    estimate = std::max(estimate, std::sqrt(2.0 * k_any_pair * inv_mass[b]));
  return estimate;
}

bool ContactSet::needs_rebuild(const double* q) {
  ScopedSectionTimer timer(times_, Section::search);
  if (rebuild_needed_) return true;
  // Verlet criterion: rebuild once any vertex may have moved by half the skin since the last
  // rebuild: translation (less the common motion, contact.rebuild) plus rotation times the
  // bounding radius.
  const double limit = 0.5 * skin_;
  const CommonMotion common = common_motion(q);
  bool moved = false;
  const auto n_bodies = static_cast<std::ptrdiff_t>(n_);
#pragma omp parallel for schedule(static) reduction(|| : moved)
  for (std::ptrdiff_t b = 0; b < n_bodies; ++b) {
    const double dx = q[b] - reference_x_[b] - common.tx -
                      common.expansion * (reference_x_[b] - reference_centre_x_),
                 dy = q[n_ + b] - reference_y_[b] - common.ty -
                      common.expansion * (reference_y_[b] - reference_centre_y_);
    const double turn = std::abs(q[2 * n_ + b] - reference_phi_[b]) * bounding_radius_[b];
    displacement_[b] = std::sqrt(dx * dx + dy * dy) + turn;
    moved = moved || displacement_[b] > limit;
  }
  rebuild_needed_ = moved;
  return rebuild_needed_;
}

void ContactSet::rebuild(const double* q, const BeamSet& beams) {
  ScopedSectionTimer timer(times_, Section::search);
  const RingMesh& mesh = *mesh_;
  const double half_skin = 0.5 * skin_;
  for (std::size_t b = 0; b < n_; ++b) {
    reference_x_[b] = q[b];
    reference_y_[b] = q[n_ + b];
    reference_phi_[b] = q[2 * n_ + b];
    search_radius_[b] = bounding_radius_[b] + half_skin;
  }
  update_reference_centre();
  cell_list_.update(reference_x_.data(), reference_y_.data(), search_radius_.data(), n_);
  cell_list_.candidate_pairs(candidates_);
  // Keep a pair only if it can touch before the next rebuild: it is bonded (its beam may break
  // at any step) or its polygons are less than the skin apart. Until the next rebuild no vertex
  // moves by more than half the skin (see the criterion in needs_rebuild), so a pair separated
  // by more than the skin along any axis cannot overlap before then.
  const auto n_bodies = static_cast<std::ptrdiff_t>(n_);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t b = 0; b < n_bodies; ++b)
    transform_polygon(q, static_cast<std::size_t>(b), world_.data() + mesh.vertex_offset[b]);
  std::size_t kept = 0;
  candidate_beam_.resize(candidates_.size());
  candidate_gap_.resize(candidates_.size());
  for (std::size_t p = 0; p < candidates_.size(); ++p) {
    const auto i = candidates_[p].i, j = candidates_[p].j;
    const int beam = beam_between(i, j);
    double gap = -1e300;
    if (beam < 0 || !beams.intact[beam]) {
      const Vec2 ci{q[i], q[n_ + i]}, cj{q[j], q[n_ + j]};
      const Vec2 d = cj - ci;
      const double length = std::sqrt(dot(d, d));  // not norm: std::hypot is slow
      if (length > 0) {
        const Vec2 e = (1.0 / length) * d;
        double max_i = -1e300, min_j = 1e300;
        for (std::size_t k = mesh.vertex_offset[i]; k < mesh.vertex_offset[i + 1]; ++k)
          max_i = std::max(max_i, dot(world_[k] - ci, e));
        for (std::size_t k = mesh.vertex_offset[j]; k < mesh.vertex_offset[j + 1]; ++k)
          min_j = std::min(min_j, dot(world_[k] - ci, e));
        gap = min_j - max_i;
        if (gap > skin_) continue;
      }
    }
    candidates_[kept] = candidates_[p];
    candidate_beam_[kept] = beam;
    candidate_gap_[kept] = gap;
    ++kept;
  }
  candidates_.resize(kept);
  candidate_beam_.resize(kept);
  candidate_gap_.resize(kept);
  std::fill(displacement_.begin(), displacement_.end(), 0.0);
  separation_.assign(kept, PairSeparation{});
  collect_live_pairs(beams);
  rebuild_needed_ = false;
  ++n_rebuilds_;
}

void ContactSet::update_reference_centre() {
  // In body order on one thread: the sums, and so the rebuild steps, do not depend on the
  // thread count.
  double sx = 0, sy = 0;
  for (std::size_t b = 0; b < n_; ++b) sx += reference_x_[b], sy += reference_y_[b];
  reference_centre_x_ = n_ > 0 ? sx / static_cast<double>(n_) : 0.0;
  reference_centre_y_ = n_ > 0 ? sy / static_cast<double>(n_) : 0.0;
  double spread = 0;
  for (std::size_t b = 0; b < n_; ++b) {
    const double rx = reference_x_[b] - reference_centre_x_,
                 ry = reference_y_[b] - reference_centre_y_;
    spread += rx * rx + ry * ry;
  }
  reference_spread_ = spread;
}

ContactSet::CommonMotion ContactSet::common_motion(const double* q) const {
  // The translation t and expansion λ ≥ 0 about the reference centre that fit the bodies'
  // displacements u_b since the rebuild best (least squares): t = mean u, λ = Σ (u − t)·r /
  // Σ r², r = reference − centre, where Σ (u − t)·r = Σ u·r since Σ r = 0 (to rounding, which
  // only moves λ, and any λ ≥ 0 is safe). Moving every centroid by t + λ r moves no pair closer:
  // the distance of two centroids grows by the factor 1 + λ, so a separating axis of the pair at
  // the rebuild separates it by λ|d| more. What is left, u − t − λ r, bounds how far a pair can
  // approach. One pass in body order on one thread (see update_reference_centre).
  CommonMotion m;
  if (rebuild_ == ContactRebuild::absolute || n_ == 0) return m;
  double tx = 0, ty = 0, stretch = 0;
  for (std::size_t b = 0; b < n_; ++b) {
    const double ux = q[b] - reference_x_[b], uy = q[n_ + b] - reference_y_[b];
    tx += ux, ty += uy;
    stretch +=
        ux * (reference_x_[b] - reference_centre_x_) + uy * (reference_y_[b] - reference_centre_y_);
  }
  m.tx = tx / static_cast<double>(n_);
  m.ty = ty / static_cast<double>(n_);
  if (reference_spread_ > 0) m.expansion = std::max(0.0, stretch / reference_spread_);
  return m;
}

void ContactSet::keep_separation(const double* q, std::uint32_t p, Vec2 axis, Vec2 relative,
                                 double gap) {
  separation_[p] = {axis, relative, q[2 * n_ + candidates_[p].i], q[2 * n_ + candidates_[p].j],
                    gap};
}

void ContactSet::collect_live_pairs(const BeamSet& beams) {
  pair_of_beam_.assign(beams.size(), -1);
  live_pairs_.clear();
  for (std::size_t p = 0; p < candidates_.size(); ++p) {
    const int beam = candidate_beam_[p];
    if (beam >= 0) pair_of_beam_[beam] = static_cast<std::int32_t>(p);
    if (beam < 0 || !beams.intact[beam] || bonded_overlap_)
      live_pairs_.push_back(static_cast<std::uint32_t>(p));
  }
}

void ContactSet::add_broken_pairs(const double* q, const BeamSet& beams,
                                  const std::vector<int>& newly_broken) {
  // With bonded overlap the pairs were live and pushed back while bonded: no residual overlap
  // to spare, no pair to add.
  if (bonded_overlap_) return;
  // Bonded cells that rotate against each other interpenetrate; the beam carried that energy,
  // which apply_breaking booked as dissipated. Contact must not hand it back: remember the
  // overlap each newly broken pair has now (see contact_force's residual_overlap).
  const RingMesh& mesh = *mesh_;
  Vec2 poly_i[kMaxContactPolygonVertices], poly_j[kMaxContactPolygonVertices];
  for (int beam : newly_broken) {
    const auto i = static_cast<std::size_t>(beams.body_i[beam]),
               j = static_cast<std::size_t>(beams.body_j[beam]);
    transform_polygon(q, i, poly_i);
    transform_polygon(q, j, poly_j);
    PolygonOverlap overlap;
    const Vec2 ci{q[i], q[n_ + i]}, cj{q[j], q[n_ + j]};
    residual_overlap_[beam] =
        convex_overlap(poly_i, mesh.vertex_count(i), ci, poly_j, mesh.vertex_count(j), cj, overlap)
            ? overlap.area
            : 0.0;
  }
  // Keep live_pairs_ in pair order (the order of the force sums).
  const std::size_t old_size = live_pairs_.size();
  for (int beam : newly_broken) {
    const std::int32_t p = pair_of_beam_[beam];
    if (p >= 0) live_pairs_.push_back(static_cast<std::uint32_t>(p));
  }
  std::sort(live_pairs_.begin() + static_cast<std::ptrdiff_t>(old_size), live_pairs_.end());
  std::inplace_merge(live_pairs_.begin(),
                     live_pairs_.begin() + static_cast<std::ptrdiff_t>(old_size),
                     live_pairs_.end());
}

void ContactSet::transform_polygon(const double* q, std::size_t b, Vec2* out) const {
  const double s = std::sin(q[2 * n_ + b]), c = std::cos(q[2 * n_ + b]);
  const double cx = q[b], cy = q[n_ + b];
  const std::size_t k0 = mesh_->vertex_offset[b], nv = mesh_->vertex_offset[b + 1] - k0;
  for (std::size_t k = 0; k < nv; ++k)
    out[k] = {cx + c * local_x_[k0 + k] - s * local_y_[k0 + k],
              cy + s * local_x_[k0 + k] + c * local_y_[k0 + k]};
}

void ContactSet::world_polygon(const double* q, std::size_t b, std::vector<Vec2>& out) const {
  out.resize(mesh_->vertex_count(b));
  transform_polygon(q, b, out.data());
}

ContactSet::PairAt ContactSet::pair_at(const double* q, std::uint32_t p) const {
  const std::uint32_t i = candidates_[p].i, j = candidates_[p].j;
  const Vec2 ci{q[i], q[n_ + i]}, cj{q[j], q[n_ + j]};
  return {i, j, candidate_beam_[p], ci, cj, cj - ci};
}

ContactBody ContactSet::contact_body(std::size_t body, const Vec2* polygon, std::size_t n_vertices,
                                     Vec2 centroid, ForceVelocity velocity) const {
  const double* v = velocity.values;
  const double scale = velocity.scale;
  ContactBody c;
  c.vertices = polygon;
  c.n_vertices = n_vertices;
  c.centroid = centroid;
  c.velocity = {v[body] * scale, v[n_ + body] * scale};
  c.angular_velocity = v[2 * n_ + body] * scale;
  c.area = mesh_->area[body];
  c.mass = mass_[body];
  return c;
}

void ContactSet::add_forces(const double* q, ForceVelocity velocity, double* force_x,
                            double* force_y, double* torque) {
  ScopedSectionTimer timer(times_, Section::forces);
  find_pairs_needing_geometry(q);
  transform_geometry_polygons(q);
  evaluate_pair_forces(q, velocity);
  gather_pair_forces(force_x, force_y, torque);
}

void ContactSet::find_pairs_needing_geometry(const double* q) {
  // Every pair that cannot touch is found without polygon geometry: its beam is intact, its gap
  // at the rebuild exceeds the motion since, a gap measured at an earlier step exceeds the
  // pair's relative approach since (PairSeparation), or its bounding circles are apart. A broken
  // pair found apart has no residual overlap left (see evaluate_pair_forces). Only the pairs that
  // can touch are visited (live_pairs_: without an intact beam, and the bonded ones too with
  // contact.bonded_overlap).
  const auto n_live = static_cast<std::ptrdiff_t>(live_pairs_.size());
  pair_needs_geometry_.resize(live_pairs_.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < n_live; ++k) {
    pair_needs_geometry_[k] = 0;
    const std::uint32_t p = live_pairs_[k];
    const auto [i, j, beam, ci, cj, d] = pair_at(q, p);
    bool apart = candidate_gap_[p] > displacement_[i] + displacement_[j];
    const PairSeparation& s = separation_[p];
    if (!apart && s.gap > 0.0) {
      const double turn = bounding_radius_[i] * std::abs(q[2 * n_ + i] - s.phi_i) +
                          bounding_radius_[j] * std::abs(q[2 * n_ + j] - s.phi_j);
      apart = s.gap + dot(s.axis, d - s.relative) - turn > kSeparationMargin;
    }
    if (!apart) {
      const double reach = bounding_radius_[i] + bounding_radius_[j];
      const double d2 = dot(d, d);
      if (d2 >= reach * reach) {
        const double length = std::sqrt(d2);
        keep_separation(q, p, (1.0 / length) * d, d, length - reach);
        apart = true;
      }
    }
    if (apart) {
      if (beam >= 0) residual_overlap_[beam] = 0.0;
      continue;
    }
    pair_needs_geometry_[k] = 1;
  }
}

void ContactSet::transform_geometry_polygons(const double* q) {
  // The pairs left, in pair order, and the polygons of their bodies in world coordinates, each
  // transformed once.
  geometry_pairs_.clear();
  ++geometry_stamp_;
  for (std::size_t k = 0; k < live_pairs_.size(); ++k) {
    if (!pair_needs_geometry_[k]) continue;
    const std::uint32_t p = live_pairs_[k];
    geometry_pairs_.push_back(p);
    body_stamp_[candidates_[p].i] = geometry_stamp_;
    body_stamp_[candidates_[p].j] = geometry_stamp_;
  }
  const auto n_bodies = static_cast<std::ptrdiff_t>(n_);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t b = 0; b < n_bodies; ++b) {
    if (body_stamp_[b] == geometry_stamp_)
      transform_polygon(q, static_cast<std::size_t>(b), world_.data() + mesh_->vertex_offset[b]);
  }
}

void ContactSet::evaluate_pair_forces(const double* q, ForceVelocity velocity) {
  // Their geometry and forces.
  const RingMesh& mesh = *mesh_;
  const auto n_geometry = static_cast<std::ptrdiff_t>(geometry_pairs_.size());
  if (pair_force_.size() < geometry_pairs_.size()) {
    pair_force_.resize(geometry_pairs_.size());
    pair_active_.resize(geometry_pairs_.size());
  }
#pragma omp parallel for schedule(dynamic, 64)
  for (std::ptrdiff_t k = 0; k < n_geometry; ++k) {
    pair_active_[k] = 0;
    const std::uint32_t p = geometry_pairs_[k];
    const auto [i, j, beam, ci, cj, d] = pair_at(q, p);
    const Vec2* poly_i = world_.data() + mesh.vertex_offset[i];
    const Vec2* poly_j = world_.data() + mesh.vertex_offset[j];
    const std::size_t ni = mesh.vertex_offset[i + 1] - mesh.vertex_offset[i];
    const std::size_t nj = mesh.vertex_offset[j + 1] - mesh.vertex_offset[j];
    // Separating-axis test along the centroid line: most unbonded neighbours within reach
    // (second neighbours across a third cell) and most pairs of a crack's faces are apart
    // along it. The gap it finds is kept for the next steps.
    double max_i = -1e300, min_j = 1e300;
    for (std::size_t v = 0; v < ni; ++v) max_i = std::max(max_i, dot(poly_i[v] - ci, d));
    for (std::size_t v = 0; v < nj; ++v) min_j = std::min(min_j, dot(poly_j[v] - ci, d));
    if (max_i <= min_j) {
      const double length = std::sqrt(dot(d, d));
      if (length > 0.0) keep_separation(q, p, (1.0 / length) * d, d, (min_j - max_i) / length);
      if (beam >= 0) residual_overlap_[beam] = 0.0;
      continue;
    }
    separation_[p].gap = 0.0;
    const ContactBody a = contact_body(i, poly_i, ni, ci, velocity);
    const ContactBody b = contact_body(j, poly_j, nj, cj, velocity);
    // A pair whose beam broke pushes back only beyond the overlap it had at the break, and that
    // residual shrinks as the pair separates (each beam belongs to one pair: no race).
    PolygonOverlap overlap;
    const bool touching = contact_force(a, b, law_, pair_force_[k], overlap,
                                        beam >= 0 ? residual_overlap_[beam] : 0.0);
    if (touching) {
      pair_active_[k] = 1;
      if (beam >= 0) residual_overlap_[beam] = std::min(residual_overlap_[beam], overlap.area);
      continue;
    }
    if (beam >= 0) residual_overlap_[beam] = 0.0;
    // Apart, but not along the centroid line: keep the gap along the best edge normal.
    Vec2 axis;
    const double gap = separation_gap(poly_i, ni, poly_j, nj, axis);
    if (gap > 0.0) keep_separation(q, p, axis, d, gap);
  }
}

void ContactSet::gather_pair_forces(double* force_x, double* force_y, double* torque) {
  // Sequential in pair order: the sums do not depend on the thread count.
  double energy = 0, dissipation = 0;
  std::size_t active = 0;
  for (std::size_t k = 0; k < geometry_pairs_.size(); ++k) {
    if (!pair_active_[k]) continue;
    const ContactForce& f = pair_force_[k];
    const CandidatePair& pair = candidates_[geometry_pairs_[k]];
    force_x[pair.j] += f.force_on_b.x;
    force_y[pair.j] += f.force_on_b.y;
    force_x[pair.i] -= f.force_on_b.x;
    force_y[pair.i] -= f.force_on_b.y;
    torque[pair.i] += f.torque_on_a;
    torque[pair.j] += f.torque_on_b;
    energy += f.energy;
    dissipation += f.dissipation_rate;
    ++active;
  }
  energy_ = energy;
  dissipation_rate_ = dissipation;
  n_active_ = active;
}

void ContactSet::archive(StateArchive contacts, const BeamSet& beams) {
  std::vector<std::uint32_t> pair_i(candidates_.size()), pair_j(candidates_.size());
  for (std::size_t p = 0; p < candidates_.size(); ++p)
    pair_i[p] = candidates_[p].i, pair_j[p] = candidates_[p].j;
  contacts.field("pair_i", pair_i);
  contacts.field("pair_j", pair_j);
  contacts.field("pair_beam", candidate_beam_);
  contacts.field("pair_gap", candidate_gap_);
  contacts.field("displacement", displacement_);
  contacts.field("residual_overlap", residual_overlap_);
  contacts.field("reference_x", reference_x_);
  contacts.field("reference_y", reference_y_);
  contacts.field("reference_phi", reference_phi_);
  contacts.field("search_radius", search_radius_);
  std::uint64_t n_active = n_active_;
  contacts.field("n_active", n_active);
  contacts.field("n_rebuilds", n_rebuilds_);
  contacts.field("rebuild_needed", rebuild_needed_);
  contacts.field("energy", energy_);
  contacts.field("dissipation_rate", dissipation_rate_);
  if (!contacts.is_restoring()) return;
  if (pair_j.size() != pair_i.size() || candidate_beam_.size() != pair_i.size() ||
      candidate_gap_.size() != pair_i.size() || displacement_.size() != n_ ||
      residual_overlap_.size() != beams.size() || reference_x_.size() != n_)
    throw std::runtime_error("the checkpoint's contact list is not this model's");
  candidates_.resize(pair_i.size());
  for (std::size_t p = 0; p < candidates_.size(); ++p) candidates_[p] = {pair_i[p], pair_j[p]};
  n_active_ = static_cast<std::size_t>(n_active);
  // Per-step results and the separation cache are not state: the forces do not depend on them.
  separation_.assign(candidates_.size(), PairSeparation{});
  update_reference_centre();
  collect_live_pairs(beams);
}

}  // namespace ringfrag::dem
