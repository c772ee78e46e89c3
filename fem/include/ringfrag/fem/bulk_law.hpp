// SPDX-License-Identifier: GPL-3.0-or-later
// The elastic bulk law of the cells (SPEC §4): isotropic, plane stress or plane strain, in
// total-Lagrangian form. Default St. Venant–Kirchhoff: Green–Lagrange strain
// E = ½(FᵀF − I), second Piola–Kirchhoff stress S = λ tr(E) I + 2μ E, first Piola–Kirchhoff
// P = F S; objective, since a rigid rotation F = Q gives E = 0. Option: small strain,
// σ = λ tr(ε) I + 2μ ε with ε = ½(H + Hᵀ), which is *not* objective (a rotation by θ gives a
// spurious strain of order θ²) and is meant for linear checks only.
// Plane stress uses the reduced λ' = 2λμ/(λ + 2μ) (the thickness change is not followed).
// Units: stresses in E, energies per unit reference area in E.
#pragma once

#include "ringfrag/common/config.hpp"

namespace ringfrag::fem {

enum class StrainMeasure { green_lagrange, small };

struct ElasticParameters {
  double young_modulus = 1.0;  ///< E [E]
  double poisson_ratio = 0.2;  ///< ν [1]
  bool plane_stress = true;    ///< plane stress (default) or plane strain
  StrainMeasure strain = StrainMeasure::green_lagrange;

  double mu() const { return young_modulus / (2.0 * (1.0 + poisson_ratio)); }
  /// λ of the 2D law (plane stress: the reduced one).
  double lambda() const {
    const double nu = poisson_ratio, e = young_modulus;
    return plane_stress ? e * nu / (1.0 - nu * nu) : e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
  }
  /// Dilatational (P) wave speed of the 2D medium, sqrt((λ + 2μ)/ρ) [l0/t].
  double p_wave_speed(double density) const;

  /// fem.young_modulus, fem.poisson_ratio, fem.plane, fem.strain: parameter_binding.hpp.
  template <class Binder>
  void bind(Binder& b) {
    const Range positive{0.0, {}, true, false};
    b.real("fem.young_modulus", young_modulus, "E",
           "Young's modulus of the bulk (the unit of stress)", positive);
    b.real("fem.poisson_ratio", poisson_ratio, "1", "Poisson's ratio of the bulk",
           Range{-1.0, 0.5, true, true});
    b.choice("fem.plane", plane_stress, "2D idealisation of the bulk",
             {{true, "stress"}, {false, "strain"}});
    b.choice("fem.strain", strain,
             "bulk law: St. Venant-Kirchhoff (objective) or small strain (linear checks only)",
             {{StrainMeasure::green_lagrange, "green_lagrange"}, {StrainMeasure::small, "small"}});
  }
};

/// First Piola–Kirchhoff stress P (row-major 2×2) and strain energy density W [E] from the
/// displacement gradient H = ∂u/∂X (row-major: H[0] = ∂ux/∂X, H[1] = ∂ux/∂Y, ...).
inline void first_piola(StrainMeasure strain, double lambda, double mu, const double H[4],
                        double P[4], double& energy_density) {
  if (strain == StrainMeasure::small) {
    const double exx = H[0], eyy = H[3], exy = 0.5 * (H[1] + H[2]);
    const double tr = exx + eyy;
    P[0] = lambda * tr + 2.0 * mu * exx;
    P[3] = lambda * tr + 2.0 * mu * eyy;
    P[1] = P[2] = 2.0 * mu * exy;
    energy_density = 0.5 * lambda * tr * tr + mu * (exx * exx + eyy * eyy + 2.0 * exy * exy);
    return;
  }
  // F = I + H; E = ½(H + Hᵀ + HᵀH).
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
