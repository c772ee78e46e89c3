// SPDX-License-Identifier: GPL-3.0-or-later
// The elastic bulk law of the cells (docs/fem.md): isotropic, plane stress or plane strain, in
// total-Lagrangian form, with F = I + H, J = det F. Three laws (fem.bulk_law), all with the
// same tangent at rest (λ, μ), hence the same wave speeds and small-strain response:
// - neo_hookean (default), compressible: W = μ/2 (|F|² − 2) − μ ln J + λ/2 (ln J)²,
//   P = μ (F − F⁻ᵀ) + λ ln J F⁻ᵀ. W → ∞ as J → 0: the law resists any compression and an
//   element cannot invert without infinite energy, and it stays stable (its stiffness grows)
//   under the crushing of a collision.
// - saint_venant_kirchhoff: E = ½(FᵀF − I), S = λ tr(E) I + 2μ E, P = F S. Objective, but it
//   softens under compression (uniaxial: the stress peaks at a stretch of 1/√3 and falls to 0
//   at J = 0), so a crushed element can collapse and invert at finite energy.
// - small_strain: σ = λ tr(ε) I + 2μ ε with ε = ½(H + Hᵀ), *not* objective (a rotation by θ
//   gives a spurious strain of order θ²); for linear checks only.
// An element with J ≤ 0 under the two finite-strain laws is inverted: FemModel reports it.
// Plane stress uses the reduced λ' = 2λμ/(λ + 2μ) (the thickness change is not followed).
// Units: stresses in E, energies per unit reference area in E.
#pragma once

#include <cmath>

#include "ringfrag/common/config.hpp"

namespace ringfrag::fem {

enum class BulkLaw { neo_hookean, saint_venant_kirchhoff, small_strain };

/// The fem.bulk_law value of a law ("neo_hookean", ...).
inline const char* to_string(BulkLaw law) {
  switch (law) {
    case BulkLaw::neo_hookean:
      return "neo_hookean";
    case BulkLaw::saint_venant_kirchhoff:
      return "saint_venant_kirchhoff";
    case BulkLaw::small_strain:
      return "small_strain";
  }
  return "?";
}

struct ElasticParameters {
  double young_modulus = 1.0;  ///< E [E]
  double poisson_ratio = 0.2;  ///< ν [1]
  bool plane_stress = true;    ///< plane stress (default) or plane strain
  BulkLaw law = BulkLaw::neo_hookean;

  double mu() const { return young_modulus / (2.0 * (1.0 + poisson_ratio)); }
  /// λ of the 2D law (plane stress: the reduced one).
  double lambda() const {
    const double nu = poisson_ratio, e = young_modulus;
    return plane_stress ? e * nu / (1.0 - nu * nu) : e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
  }
  /// Dilatational (P) wave speed of the 2D medium, sqrt((λ + 2μ)/ρ) [l0/t].
  double p_wave_speed(double density) const;

  /// fem.young_modulus, fem.poisson_ratio, fem.plane, fem.bulk_law: parameter_binding.hpp.
  template <class Binder>
  void bind(Binder& b) {
    b.real("fem.young_modulus", young_modulus, "E",
           "Young's modulus of the bulk (the unit of stress)", material_scale());
    b.real("fem.poisson_ratio", poisson_ratio, "1", "Poisson's ratio of the bulk",
           Range{-1.0, 0.5, true, true});
    b.choice("fem.plane", plane_stress, "2D idealisation of the bulk",
             {{true, "stress"}, {false, "strain"}});
    b.choice("fem.bulk_law", law,
             "bulk law: compressible neo-Hookean (stable under compression), St. Venant-Kirchhoff, "
             "or small strain (linear checks only)",
             {{BulkLaw::neo_hookean, "neo_hookean"},
              {BulkLaw::saint_venant_kirchhoff, "saint_venant_kirchhoff"},
              {BulkLaw::small_strain, "small_strain"}});
  }
};

/// J − 1 of F = I + H, without the cancellation of det(I + H) − 1 at small strain.
inline double jacobian_minus_one(const double H[4]) {
  return H[0] + H[3] + H[0] * H[3] - H[1] * H[2];
}

/// First Piola–Kirchhoff stress P (row-major 2×2) and strain energy density W [E] from the
/// displacement gradient H = ∂u/∂X (row-major: H[0] = ∂ux/∂X, H[1] = ∂ux/∂Y, ...). For the
/// neo-Hookean law the caller guarantees J > 0 (otherwise P and W are not finite).
inline void first_piola(BulkLaw law, double lambda, double mu, const double H[4], double P[4],
                        double& energy_density) {
  if (law == BulkLaw::small_strain) {
    const double exx = H[0], eyy = H[3], exy = 0.5 * (H[1] + H[2]);
    const double tr = exx + eyy;
    P[0] = lambda * tr + 2.0 * mu * exx;
    P[3] = lambda * tr + 2.0 * mu * eyy;
    P[1] = P[2] = 2.0 * mu * exy;
    energy_density = 0.5 * lambda * tr * tr + mu * (exx * exx + eyy * eyy + 2.0 * exy * exy);
    return;
  }
  if (law == BulkLaw::neo_hookean) {
    // Written in H and j = J − 1 so that the O(1) parts cancel exactly at small strain:
    // J (F − F⁻ᵀ) = [[H0 − H3 + (1 + H0) j, H1 J + H2], [H2 J + H1, H3 − H0 + (1 + H3) j]],
    // J F⁻ᵀ = [[1 + H3, −H2], [−H1, 1 + H0]].
    const double j = jacobian_minus_one(H), J = 1.0 + j, inv_J = 1.0 / J;
    const double ln_J = std::log1p(j);
    const double a = 1.0 + H[0], d = 1.0 + H[3];
    const double m = mu * inv_J, l = lambda * ln_J * inv_J;
    P[0] = m * (H[0] - H[3] + a * j) + l * d;
    P[1] = m * (H[1] * J + H[2]) - l * H[2];
    P[2] = m * (H[2] * J + H[1]) - l * H[1];
    P[3] = m * (H[3] - H[0] + d * j) + l * a;
    // |F|² − 2 = 2 tr H + |H|².
    const double f2 = 2.0 * (H[0] + H[3]) + H[0] * H[0] + H[1] * H[1] + H[2] * H[2] + H[3] * H[3];
    energy_density = 0.5 * mu * f2 - mu * ln_J + 0.5 * lambda * ln_J * ln_J;
    return;
  }
  // St. Venant–Kirchhoff: F = I + H; E = ½(H + Hᵀ + HᵀH).
  const double Exx = H[0] + 0.5 * (H[0] * H[0] + H[2] * H[2]);
  const double Eyy = H[3] + 0.5 * (H[1] * H[1] + H[3] * H[3]);
  const double Exy = 0.5 * (H[1] + H[2] + H[0] * H[1] + H[2] * H[3]);
  const double tr = Exx + Eyy;
  const double Sxx = lambda * tr + 2.0 * mu * Exx;
  const double Syy = lambda * tr + 2.0 * mu * Eyy;
  const double Sxy = 2.0 * mu * Exy;
  const double Fxx = 1.0 + H[0], Fxy = H[1], Fyx = H[2], Fyy = 1.0 + H[3];
  P[0] = Fxx * Sxx + Fxy * Sxy;
  P[1] = Fxx * Sxy + Fxy * Syy;
  P[2] = Fyx * Sxx + Fyy * Sxy;
  P[3] = Fyx * Sxy + Fyy * Syy;
  energy_density = 0.5 * lambda * tr * tr + mu * (Exx * Exx + Eyy * Eyy + 2.0 * Exy * Exy);
}

}  // namespace ringfrag::fem
