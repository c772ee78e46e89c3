// SPDX-License-Identifier: GPL-3.0-or-later
// The overlap-area contact law; the equations and the choices behind them are documented in
// contact_law.hpp.
#include "ringfrag/dem/contact_law.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace ringfrag::dem {
namespace {

constexpr double pi = 3.14159265358979323846;

// ω × r for an out-of-plane angular velocity ω.
inline Vec2 spin_velocity(double omega, Vec2 r) {
  return {-omega * r.y, omega * r.x};
}

/// k_n = E_c·w/l_c for an overlap of width w [E]: the one expression of the law's stiffness,
/// used by the force and by the time-step bound alike.
inline double normal_stiffness(const ContactParameters& parameters, double width,
                               double inv_contact_length) {
  return parameters.stiffness * width * inv_contact_length;
}

}  // namespace

double inverse_contact_length(double area_a, double area_b) {
  assert(area_a > 0.0 && area_b > 0.0);
  // 1/r = √(π/area)
  return std::sqrt(pi / area_a) + std::sqrt(pi / area_b);
}

double contact_stiffness_bound(const ContactParameters& parameters, double area_a, double area_b,
                               double max_width) {
  return normal_stiffness(parameters, max_width, inverse_contact_length(area_a, area_b));
}

double contact_stiffness_bound(const ContactParameters& parameters) {
  return 4.0 * parameters.stiffness;
}

bool contact_force(const ContactBody& a, const ContactBody& b, const ContactParameters& parameters,
                   ContactForce& force, PolygonOverlap& overlap, double residual_overlap) {
  force = ContactForce{};
  if (!convex_overlap(a.vertices, a.n_vertices, a.centroid, b.vertices, b.n_vertices, b.centroid,
                      overlap)) {
    return false;
  }
  const double excess = overlap.area - residual_overlap;
  if (!(excess > 0.0)) return true;  // within the overlap the pair had when its beam broke

  const double inv_lc = inverse_contact_length(a.area, b.area);
  const double elastic = parameters.stiffness * excess * inv_lc;  // F_e
  double width = 2.0 * std::sqrt(excess / pi);
  if (overlap.n_crossings >= 2) {
    const Vec2 chord = overlap.crossing[1] - overlap.crossing[0];
    width = std::max(width, std::sqrt(dot(chord, chord)));  // not std::hypot: slow
  }
  const double stiffness = normal_stiffness(parameters, width, inv_lc);  // k_n

  const Vec2 n = overlap.normal;
  const Vec2 p = overlap.centroid;
  const Vec2 arm_a = p - a.centroid;
  const Vec2 arm_b = p - b.centroid;

  double normal_force = elastic;
  double tangential_force = 0.0;
  double dissipation = 0.0;
  if (parameters.damping != 0.0 || parameters.friction != 0.0) {
    assert(a.mass > 0.0 && b.mass > 0.0);
    const Vec2 v_rel = (b.velocity + spin_velocity(b.angular_velocity, arm_b)) -
                       (a.velocity + spin_velocity(a.angular_velocity, arm_a));
    const Vec2 t{-n.y, n.x};
    const double v_n = dot(v_rel, n);  // > 0: separating
    const double v_t = dot(v_rel, t);
    const double m_eff = a.mass * b.mass / (a.mass + b.mass);
    const double c_critical = 2.0 * std::sqrt(stiffness * m_eff);

    normal_force = std::max(0.0, elastic - parameters.damping * c_critical * v_n);
    const double coulomb = parameters.friction * normal_force;
    tangential_force = -std::clamp(c_critical * v_t, -coulomb, coulomb);
    // Power of the non-elastic parts on the relative motion, with the sign flipped.
    dissipation = -((normal_force - elastic) * v_n + tangential_force * v_t);
  }

  const Vec2 f{normal_force * n.x - tangential_force * n.y,
               normal_force * n.y + tangential_force * n.x};
  force.force_on_b = f;
  force.torque_on_a = -cross(arm_a, f);
  force.torque_on_b = cross(arm_b, f);
  force.point = p;
  force.normal = n;
  force.normal_force = normal_force;
  force.normal_stiffness = stiffness;
  force.energy = elastic * elastic / (2.0 * stiffness);
  force.dissipation_rate = dissipation;
  return true;
}

bool contact_force(const ContactBody& a, const ContactBody& b, const ContactParameters& parameters,
                   ContactForce& force) {
  PolygonOverlap overlap;
  return contact_force(a, b, parameters, force, overlap);
}

}  // namespace ringfrag::dem
