// SPDX-License-Identifier: GPL-3.0-or-later
// The intrinsic, irreversible, mixed-mode cohesive law on every interface between two cells
// (SPEC §4). Per unit length of interface; openings in l0, tractions in E (stress), energies
// in E·l0 (energy per unit length, out-of-plane thickness 1).
//
// Effective opening (Camacho–Ortiz): δ = sqrt(<δn>₊² + β² δt²), with δn the normal and δt the
// tangential opening. Envelope: linear elastic t = K δ up to the peak (δ0 = σc/K, t = σc), then
// linear softening to zero at δc = 2 G_c/σc, so that the area under the envelope — the work of
// separation in mode I — is exactly G_c. Irreversible: the largest effective opening reached,
// δmax, is kept; below it the interface unloads elastically towards the origin with the secant
// stiffness S(δmax) = t(δmax)/δmax. Tractions are the gradient of φ = ½ S δ² at fixed δmax:
//   t_n = S <δn>₊ + K_p <δn>₋,   t_t = S β² δt.
// In compression (δn < 0) a penalty K_p keeps the faces apart (contact); it never damages.
// Energy at fixed δmax: reversible ½ S δ² + ½ K_p <δn>₋², dissipated
//   D(δmax) = σc δc (δmax − δ0) / (2 (δc − δ0))   for δ0 < δmax < δc,  G_c beyond δc,
// which is the work along the envelope minus the recoverable ½ t(δmax) δmax.
#pragma once

#include <algorithm>
#include <cmath>

namespace ringfrag::fem {

struct CohesiveParameters {
  double sigma_c = 0.003;           ///< peak traction σc [E]
  double G_c = 4.5e-6;              ///< mode-I fracture energy G_c [E·l0]
  double beta = 1.0;                ///< weight β of the tangential opening [1]
  double stiffness = 50.0;          ///< initial stiffness K [E/l0]
  double contact_stiffness = 50.0;  ///< penalty K_p against interpenetration [E/l0]
};

/// The law with its derived constants; validates the parameters (throws ConfigError naming
/// the cohesive.* key when the envelope is impossible).
class CohesiveLaw {
 public:
  explicit CohesiveLaw(const CohesiveParameters& parameters);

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
    t_n = s * open + p_.contact_stiffness * closed;
    t_t = s * beta2_ * delta_t;
  }

  /// Recoverable energy per unit length [E·l0] at the openings, for the given δmax.
  double reversible_energy(double delta_n, double delta_t, double delta_max) const {
    const double open = delta_n > 0.0 ? delta_n : 0.0;
    const double closed = delta_n < 0.0 ? delta_n : 0.0;
    return 0.5 * secant(delta_max) * (open * open + beta2_ * delta_t * delta_t) +
           0.5 * p_.contact_stiffness * closed * closed;
  }
  /// Of that, the part held by the contact penalty (compression) [E·l0].
  double contact_energy(double delta_n) const {
    return delta_n < 0.0 ? 0.5 * p_.contact_stiffness * delta_n * delta_n : 0.0;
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

 private:
  CohesiveParameters p_;
  double delta_0_ = 0.0, delta_c_ = 0.0;
  double beta2_ = 1.0;
  double softening_ = 0.0;  ///< σc / (δc − δ0)
};

}  // namespace ringfrag::fem
