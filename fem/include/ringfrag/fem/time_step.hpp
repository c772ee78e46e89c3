// SPDX-License-Identifier: GPL-3.0-or-later
// The stable time step of the explicit scheme (docs/fem.md): the central-difference limit 2/ω_max
// with ω_max bounded without assembling the global stiffness and with no communication but a
// max. The cohesive springs of each island (cell) are doubled and grounded
// (½k(u_a − u_b)² ≤ k u_a² + k u_b²), so the global stiffness is bounded by the block-diagonal
// one in the PSD sense and λ_max(M⁻¹K) ≤ max over islands of λ_max(M_c⁻¹(K_c + 2k_c)). Each
// island's eigenproblem is solved exactly (small dense matrix, linear small-strain stiffness =
// the tangent of every bulk law at rest). The spring stiffness is the interface law's
// stiffness bound (cohesive_law.hpp) plus the frame terms of a pair within reach
// (fem.contact_reach; pairs farther out are released), so the step holds for any state of the
// interfaces that act.
// FemModel gathers its elements and interface points and calls these once at set-up.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "ringfrag/fem/cohesive_law.hpp"

namespace ringfrag::fem {

/// The symmetric 2×2 stiffness block (xx, xy, yy) [E] of the grounded interface springs at
/// one node.
using SpringBlock = std::array<double, 3>;

/// The grounded springs one interface point of tributary length `weight` [l0] adds at each of
/// its two nodes: 2·weight·(k_n n nᵀ + k_t t tᵀ), with the frame from the reference mid-line
/// vector (sx, sy) [l0] of the point (t = s/|s|, n ⟂ t).
SpringBlock grounded_interface_spring(const InterfaceStiffness& k, double weight, double sx,
                                      double sy);

/// The frame terms of one interface point (the forces on the neighbours pa, na, pb, nb that make
/// the interface forces the exact gradient, fem_model.cpp) as grounded isotropic springs, for a
/// pair whose opening is within |Δ| ≤ ρ|s| of the span |s| of its frame (fem.contact_reach; a
/// fully separated pair farther out is released). With φ = ½ k_n δn² + ½ k_t δt² in the frame of
/// angle θ: φ_Δθ = (k_t − k_n)(δt n + δn t), φ_θθ = (k_t − k_n)(δn² − δt²),
/// φ_θ = (k_t − k_n) δn δt, |∂θ/∂s| = 1/|s|, |∂²θ/∂s²| = 1/|s|², so the Hessian blocks in
/// (Δ, s) are bounded by k (ΔΔ), kρ (Δs) and 1.5 kρ² (ss), k = max(k_n, k_t). Through
/// Δ = x_b − x_a and s = ½(x_na + x_nb − x_pa − x_pb), the block row sums (Gershgorin) give
/// 2 k w (the ΔΔ part, in grounded_interface_spring) + 2ρ k w at a and b, and
/// (ρ + 1.5ρ²) k w at each of the four neighbours.
struct FrameSprings {
  double at_pair = 0.0;       ///< isotropic stiffness added at a and at b [E]
  double at_neighbour = 0.0;  ///< at each of pa, na, pb, nb [E]
};
FrameSprings grounded_frame_springs(const InterfaceStiffness& k, double weight, double reach);

/// The same for the point of a point link (no frame): isotropic, bounded by the stiffer of the
/// two directions, 2·weight·max(k_n, k_t)·I.
SpringBlock grounded_point_link_spring(const InterfaceStiffness& k, double weight);

/// One rank's linear triangles as FemModel stores them (structure of arrays, rank-local
/// x-DoF indices): dof[a][e] the x-DoF of vertex a of element e, gradient[2a][e] and
/// gradient[2a + 1][e] = ∂N_a/∂X, ∂N_a/∂Y [1/l0], area[e] the reference area [l0²].
struct ElementArrays {
  const std::vector<int>* dof = nullptr;          ///< 3 arrays
  const std::vector<double>* gradient = nullptr;  ///< 6 arrays
  const std::vector<double>* area = nullptr;
};

/// ω² = λ_max(M_c^{-1/2} (K_c + S_c) M_c^{-1/2}) [1/t²] of one island: its elements
/// [element_begin, element_end), its DoFs [dof_begin, dof_begin + 2·n_nodes) (rank-local),
/// `springs` and `inv_mass` pointing at its first node's block and first DoF's 1/m;
/// λ, μ [E] of the 2D bulk law.
double island_omega_squared(double lambda, double mu, const ElementArrays& elements,
                            std::size_t element_begin, std::size_t element_end,
                            std::size_t dof_begin, std::size_t n_nodes, const SpringBlock* springs,
                            const double* inv_mass);

/// The step [t]: `safety` (fem.dt_safety, in (0, 1]) times the limit 2/ω_max.
inline double stable_time_step(double omega_max, double safety) {
  return safety * 2.0 / omega_max;
}

}  // namespace ringfrag::fem
