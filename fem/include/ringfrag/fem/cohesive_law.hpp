// SPDX-License-Identifier: GPL-3.0-or-later
// The laws of the interfaces between two cells (docs/fem.md), one class each: `CohesiveLaw`, the
// intrinsic, irreversible, mixed-mode traction–separation law with contact penalty, and
// `WeldedLaw`, its elastic branch alone (cohesive.enabled = false; the wave probe). FemModel
// holds one of them, chosen at construction, and runs its kernels for that type (compile-time
// policy: no virtual call per interface point). Both answer the same questions: tractions,
// energies, damage, whether faces can separate, the stiffness bound for the time step and the
// cache key. Per unit length of interface; openings in l0, tractions in E (stress), energies
// in E·l0 (energy per unit length, out-of-plane thickness 1).
//
// Effective opening (Camacho–Ortiz): δ = sqrt(<δn>₊² + β² δt²), with δn the normal and δt the
// tangential opening. Envelope: linear elastic t = K δ up to the peak (δ0 = σc/K, t = σc), then
// linear softening to zero at δc = 2 G_c/σc, so that the area under the envelope — the work of
// separation in mode I — is exactly G_c. Irreversible: the largest effective opening reached,
// δmax, is kept; below it the interface unloads elastically towards the origin with the secant
// stiffness S(δmax) = t(δmax)/δmax. Tractions are the gradient of φ = ½ S δ² at fixed δmax:
//   t_n = S <δn>₊ + K_c <δn>₋,   t_t = S β² δt.
// In compression (δn < 0) the interface pushes back with K_c and is never damaged by it: an
// interface not yet fully separated (δmax < δc; a closing crack) with its elastic stiffness
// K_c = K, as in tension, and two fully separated faces in contact with the penalty K_c = K_p.
// K_p is softer than K by default (5 against 50 E/l0, of the order of the elements' own
// stiffness E/h): the impact of two fragments then lasts several steps and conserves energy
// to ~0.5 % (with K_p = K = 50 an impact lasted ~2 steps and gained ~10 %; docs/fem.md).
// Energy at fixed δmax: reversible ½ S δ² + ½ K_c <δn>₋², dissipated
//   D(δmax) = σc δc (δmax − δ0) / (2 (δc − δ0))   for δ0 < δmax < δc,  G_c beyond δc,
// which is the work along the envelope minus the recoverable ½ t(δmax) δmax.
//
// The hot members (traction, energies) are inline here: they are compiled into the kernels of
// fem_model.cpp (no FMA contraction); the constructors, the stiffness bound and the cache key
// live in cohesive_law.cpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "ringfrag/common/config.hpp"

namespace ringfrag::fem {

struct CohesiveParameters {
  double sigma_c = 0.003;          ///< peak traction σc [E]
  double G_c = 4.5e-6;             ///< mode-I fracture energy G_c [E·l0]
  double beta = 1.0;               ///< weight β of the tangential opening [1]
  double stiffness = 50.0;         ///< initial stiffness K [E/l0]
  double contact_stiffness = 5.0;  ///< penalty K_p between fully separated faces [E/l0]

  /// The cohesive.* keys (except cohesive.enabled, which FemParameters binds):
  /// parameter_binding.hpp.
  template <class Binder>
  void bind(Binder& b) {
    b.real("cohesive.sigma_c", sigma_c, "E", "peak traction of the cohesive law", material_scale());
    b.real("cohesive.G_c", G_c, "E l0",
           "mode-I fracture energy (area under the traction-separation curve)", material_scale());
    // β² scales the tangential stiffness, hence the time step: 10 is already 100 times stiffer.
    b.real("cohesive.beta", beta, "1", "weight of the tangential opening in the effective opening",
           Range{0.0, 10.0, true, false});
    b.real("cohesive.stiffness", stiffness, "E/l0", "initial (elastic) stiffness of the interfaces",
           material_scale());
    b.real("cohesive.contact_stiffness", contact_stiffness, "E/l0",
           "penalty stiffness against the interpenetration of fully separated faces (an interface "
           "not yet separated resists compression with cohesive.stiffness)",
           material_scale(true));
  }

  /// The one check of a law's parameters (ConfigError naming the key): each positive (the
  /// contact stiffness not negative) — what the ranges above check when the keys are read, here
  /// also for parameters set in code — and the softening possible: 2 G_c / σc > σc / K. The
  /// configuration's reader (fem_parameters_from_config) and the law's constructor call it.
  void check() const;
};

/// The largest stiffness per unit length [E/l0] an interface point can present, in the normal
/// and the tangential direction of its frame: what the stable time step is bounded with.
struct InterfaceStiffness {
  double normal = 0.0;
  double tangential = 0.0;
};

/// The law with its derived constants; validates the parameters (throws ConfigError naming
/// the cohesive.* key when the envelope is impossible).
class CohesiveLaw {
 public:
  explicit CohesiveLaw(const CohesiveParameters& parameters);

  /// The faces can part (damage, separation, contact): the model keeps the bookkeeping of
  /// far-separated pairs, degenerate frames and disarmed contact for this law.
  static constexpr bool can_separate = true;

  const CohesiveParameters& parameters() const { return p_; }
  double delta_0() const { return delta_0_; }  ///< opening at the peak [l0]
  double delta_c() const { return delta_c_; }  ///< opening of full separation [l0]

  /// Secant stiffness S(δmax) [E/l0]: K on the elastic branch, 0 once fully separated.
  double secant(double delta_max) const {
    if (delta_max <= delta_0_) return p_.stiffness;
    if (delta_max >= delta_c_) return 0.0;
    return softening_ * (delta_c_ - delta_max) / delta_max;
  }

  /// Tractions (normal, tangential) [E] for the openings (δn, δt) [l0]; raises δmax first.
  void traction(double delta_n, double delta_t, double& delta_max, double& t_n, double& t_t) const {
    const double open = delta_n > 0.0 ? delta_n : 0.0;
    const double closed = delta_n < 0.0 ? delta_n : 0.0;
    const double effective = std::sqrt(open * open + beta2_ * delta_t * delta_t);
    delta_max = std::max(delta_max, effective);
    const double s = secant(delta_max);
    t_n = s * open + compression_stiffness(delta_max) * closed;
    t_t = s * beta2_ * delta_t;
  }

  /// K_c [E/l0]: K while the interface holds (δmax < δc), the contact penalty K_p once the
  /// faces are fully separated.
  double compression_stiffness(double delta_max) const {
    return delta_max < delta_c_ ? p_.stiffness : p_.contact_stiffness;
  }

  /// Recoverable energy per unit length [E·l0] at the openings, for the given δmax.
  double reversible_energy(double delta_n, double delta_t, double delta_max) const {
    const double open = delta_n > 0.0 ? delta_n : 0.0;
    const double closed = delta_n < 0.0 ? delta_n : 0.0;
    return 0.5 * secant(delta_max) * (open * open + beta2_ * delta_t * delta_t) +
           0.5 * compression_stiffness(delta_max) * closed * closed;
  }
  /// Recoverable energy [E·l0²] of a point of tributary length `weight` [l0].
  double point_reversible_energy(double weight, double delta_n, double delta_t,
                                 double delta_max) const {
    return weight * reversible_energy(delta_n, delta_t, delta_max);
  }
  /// Of that, the part held in compression (δn < 0: a closed interface or faces in contact)
  /// [E·l0].
  double contact_energy(double delta_n, double delta_max) const {
    return delta_n < 0.0 ? 0.5 * compression_stiffness(delta_max) * delta_n * delta_n : 0.0;
  }

  /// Energy dissipated per unit length [E·l0] once δmax has been reached.
  double dissipated_energy(double delta_max) const {
    if (delta_max <= delta_0_) return 0.0;
    if (delta_max >= delta_c_) return p_.G_c;
    return p_.sigma_c * delta_c_ * (delta_max - delta_0_) / (2.0 * (delta_c_ - delta_0_));
  }

  /// Damage in [0, 1]: the fraction of G_c dissipated, D(δmax)/G_c (1 = fully separated).
  double damage(double delta_max) const { return dissipated_energy(delta_max) / p_.G_c; }
  bool fully_damaged(double delta_max) const { return delta_max >= delta_c_; }

  /// Bound for the time step: max(K, K_p) normal (opening or compression), K β² tangential.
  InterfaceStiffness stiffness_bound() const;
  /// The law and every parameter it uses, printed exactly.
  std::string cache_key() const;

 private:
  CohesiveParameters p_;
  double delta_0_ = 0.0, delta_c_ = 0.0;
  double beta2_ = 1.0;
  double softening_ = 0.0;  ///< σc / (δc − δ0)
};

/// Welded links: the two copies of each interface node are tied by the (undamageable) elastic
/// branch alone, t_n = K δn (in tension and in compression alike), t_t = K β² δt. Never
/// damages, never separates, dissipates nothing.
class WeldedLaw {
 public:
  /// Accepts exactly the parameters CohesiveLaw accepts (it validates them with it), so that
  /// cohesive.enabled switches the law without changing which inputs are valid.
  explicit WeldedLaw(const CohesiveParameters& parameters);

  static constexpr bool can_separate = false;

  const CohesiveParameters& parameters() const { return p_; }
  /// Full separation is never reached [l0].
  double delta_c() const { return std::numeric_limits<double>::infinity(); }

  /// Tractions (normal, tangential) [E] for the openings (δn, δt) [l0]; δmax stays as it is.
  void traction(double delta_n, double delta_t, double& /*delta_max*/, double& t_n,
                double& t_t) const {
    t_n = p_.stiffness * delta_n;
    t_t = tangential_ * delta_t;
  }

  /// Recoverable energy per unit length [E·l0]: ½ K (δn² + β² δt²).
  double reversible_energy(double delta_n, double delta_t, double /*delta_max*/) const {
    return 0.5 * p_.stiffness * (delta_n * delta_n + beta2_ * delta_t * delta_t);
  }
  /// Recoverable energy [E·l0²] of a point of tributary length `weight` [l0], multiplied in
  /// the order w·½·K·(…) (the order the model used before the law was a class of its own).
  double point_reversible_energy(double weight, double delta_n, double delta_t,
                                 double /*delta_max*/) const {
    return weight * 0.5 * p_.stiffness * (delta_n * delta_n + beta2_ * delta_t * delta_t);
  }
  double contact_energy(double /*delta_n*/, double /*delta_max*/) const { return 0.0; }
  double dissipated_energy(double /*delta_max*/) const { return 0.0; }
  double damage(double /*delta_max*/) const { return 0.0; }
  bool fully_damaged(double /*delta_max*/) const { return false; }

  /// Bound for the time step: the cohesive law's bound for the same parameters, max(K, K_p)
  /// normal and K β² tangential. K_p does not act on a welded link, so this is conservative
  /// where K_p > K; it keeps the step — and the measured wave speed, which is cached under
  /// parameters that do not include K_p — what it was before the welded law was a class.
  InterfaceStiffness stiffness_bound() const;
  /// "K=… beta=…": what the welded law depends on (part of the wave-speed cache key).
  std::string cache_key() const;

 private:
  CohesiveParameters p_;
  double tangential_ = 0.0;  ///< K β² [E/l0], computed as (K β) β
  double beta2_ = 1.0;       ///< β²
};

}  // namespace ringfrag::fem
