// SPDX-License-Identifier: GPL-3.0-or-later
// The overlap-area contact law between two rigid convex polygons (docs/dem.md, Contact).
//
// Units: l0 = 1, ρ = 1, E = 1, thickness 1. Forces are per unit thickness [E·l0], torques
// [E·l0²], energies [E·l0²], velocities in [l0/t] with t the model's time unit, masses
// [ρ·l0²].
//
// The law, for bodies a and b whose polygons overlap in A_ov > 0:
//
//   elastic normal force   F_e = E_c · A_ov / l_c,   1/l_c = 1/r_a + 1/r_b,  r = √(area/π)
//   normal stiffness       k_n = E_c · w / l_c,  w = |crossing[1] − crossing[0]| (the width of
//                          the overlap across the normal), but at least 2·√(A_ov/π), the
//                          diameter of a circle of the overlap's area, so that k_n > 0 also
//                          when the crossings coincide or are missing. For a flat face pushed
//                          a depth δ into another, A_ov = w·δ and k_n = dF_e/dδ exactly.
//   normal damping         F_d = −ζ · c_c · v_n,   c_c = 2·√(k_n · m_eff) (critical damping of
//                          the contact as a spring k_n between the masses), ζ = `damping`, the
//                          damping ratio (ζ = 1 is critical), m_eff = m_a·m_b/(m_a + m_b),
//                          v_n the normal relative velocity of b's material point against a's
//                          at the contact point (positive when they separate)
//   total normal force     F_n = max(0, F_e + F_d): damping never makes the contact pull
//   friction               F_t = −clamp(c_c · v_t, −μ·F_n, μ·F_n): a viscous force with the
//                          critical coefficient c_c, capped by Coulomb's limit μ·F_n (μ =
//                          `friction`); v_t the tangential relative velocity at the contact
//                          point. Sliding faster than μ·F_n / c_c gives full Coulomb friction;
//                          slower sliding is resisted viscously, which regularises the stick
//                          state without a spring and needs no extra parameter.
//
// The force F_n·n + F_t·t acts on b at the overlap centroid p, and its negative on a at the
// same point, n the contact normal from a toward b and t = (−n_y, n_x). Each body gets the
// torque (p − x) × F of the force on it about its own centroid x. Because both forces act at
// the same point, the pair's linear and angular momentum are conserved to round-off.
//
// Contact "energy": the law's force is not the gradient of a potential in general (its
// direction is set by the crossings, not by an energy), so no exact contact energy exists.
// `energy` reports the estimate U = F_e² / (2·k_n) = E_c·A_ov² / (2·l_c·w), the energy of the
// spring k_n compressed to F_e. It is exact (U = ∫F_e dδ) for a flat face pressed into a
// flat face, where A_ov grows linearly with depth; for a corner pressed into a face (A_ov ∝
// δ²) the exact work is 4/3 of it. Use it for diagnostics and energy bookkeeping with that
// caveat; the solver-level check of the law is the kinetic energy returned by an undamped
// collision. `dissipation_rate` is exact: the power removed by damping and friction.
#pragma once

#include <cstddef>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/polygon.hpp"
#include "ringfrag/dem/contact_geometry.hpp"

namespace ringfrag::dem {

/// Contact parameters. The defaults live only in the member initialisers; bind() gives each
/// field its configuration key, unit, doc and range.
struct ContactParameters {
  double stiffness = 1.0;  ///< E_c [E]
  double damping = 0.0;    ///< ζ, normal damping ratio relative to critical [-]
  double friction = 0.0;   ///< μ, Coulomb friction coefficient [-]

  /// contact.stiffness, contact.damping, contact.friction (parameter_binding.hpp).
  template <class Binder>
  void bind(Binder& b) {
    b.real("contact.stiffness", stiffness, "E", "contact modulus E_c of F = E_c A_ov / l_c",
           material_scale());
    b.real("contact.damping", damping, "1", "normal damping ratio of a contact (1 = critical)",
           Range{0.0, 10.0, false, false});
    b.real("contact.friction", friction, "1", "Coulomb friction coefficient",
           Range{0.0, 10.0, false, false});
  }
};

/// One body as the contact law sees it, in current world coordinates.
struct ContactBody {
  const Vec2* vertices = nullptr;  ///< convex polygon, counter-clockwise [l0]
  std::size_t n_vertices = 0;
  Vec2 centroid;                  ///< centre of mass x, the pivot of the torque [l0]
  Vec2 velocity;                  ///< of the centroid [l0/t]
  double angular_velocity = 0.0;  ///< counter-clockwise [1/t]
  double area = 0.0;              ///< polygon area, sets r = √(area/π) [l0²]; > 0
  double mass = 0.0;              ///< [ρ·l0²]; > 0, read only when damping or friction ≠ 0
};

/// What the contact law returns for one pair. The force on a is −force_on_b, exactly; it is
/// not stored so that the two can never disagree.
struct ContactForce {
  Vec2 force_on_b;                ///< F_n·n + F_t·t [E·l0]
  double torque_on_a = 0.0;       ///< (p − x_a) × (−force_on_b) [E·l0²]
  double torque_on_b = 0.0;       ///< (p − x_b) × force_on_b [E·l0²]
  Vec2 point;                     ///< p, the overlap centroid [l0]
  Vec2 normal{1.0, 0.0};          ///< n, unit, from a toward b
  double normal_force = 0.0;      ///< F_n ≥ 0 [E·l0]
  double normal_stiffness = 0.0;  ///< k_n, for the time-step estimate [E]
  double energy = 0.0;            ///< estimated elastic energy F_e²/(2·k_n), see above [E·l0²]
  double dissipation_rate = 0.0;  ///< power taken out by damping and friction, ≥ 0 [E·l0²/t]
};

/// 1/l_c = 1/r_a + 1/r_b with r = √(area/π) [1/l0]. Constant per pair: a caller may cache it.
double inverse_contact_length(double area_a, double area_b);

/// Stiffness bounds of the law, for the time step: the largest normal stiffness k_n [E] a contact
/// can present; the model combines them with the masses (reduced mass, Gershgorin, power
/// iteration). A new contact law provides its own pair of bounds.
///
/// A contact between bodies of areas area_a and area_b whose overlap is at most `max_width`
/// wide across the normal: k_n = E_c·w/l_c grows with the width w, so E_c·max_width/l_c. For
/// a bonded pair pressed back across its shared edge (the most likely contact once its beam
/// breaks), max_width is the edge length, and this is the exact dF_e/dδ of a flat face pushed
/// a depth δ into the other (A_ov = w·δ).
double contact_stiffness_bound(const ContactParameters& parameters, double area_a, double area_b,
                               double max_width);

/// Any pair whose overlap is no wider than the diameter 2r of the smaller body's equal-area
/// circle: k_n ≤ E_c·2r_min·(1/r_a + 1/r_b) ≤ E_c·2r_min·2/r_min = 4·E_c [E].
double contact_stiffness_bound(const ContactParameters& parameters);

/// The contact force between a and b (not joined by an intact beam: that is the caller's
/// test). Returns false, with `force` zeroed, when their polygons do not overlap with positive
/// area. `overlap` receives the geometry (valid when the call returns true).
/// `residual_overlap` [l0²]: overlap the pair already had when the beam joining it broke (cells
/// rotated against each other interpenetrate while bonded; the beam carried that energy and
/// it was booked as dissipated). Only the excess A_ov − residual_overlap is pushed back, with
/// k_n from the excess as well; below it the force is zero (the call still returns true and
/// fills `overlap`, so the caller can lower its residual as the pair separates).
bool contact_force(const ContactBody& a, const ContactBody& b, const ContactParameters& parameters,
                   ContactForce& force, PolygonOverlap& overlap, double residual_overlap = 0.0);

/// As above, discarding the geometry.
bool contact_force(const ContactBody& a, const ContactBody& b, const ContactParameters& parameters,
                   ContactForce& force);

}  // namespace ringfrag::dem
