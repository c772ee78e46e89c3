// SPDX-License-Identifier: GPL-3.0-or-later
// The Euler–Bernoulli beam law of the polygon–beam DEM (docs/dem.md) and its breaking rule, as
// structure-of-arrays kernels. This file only computes physics: it never integrates, prints or
// owns the step pipeline (the driver does: predict → forces → correct → break → observe).
//
// Model (units l0 = 1, ρ = 1, E = 1, out-of-plane thickness 1). Every link of the mesh is a beam
// joining the centroids of its two cells i < j:
//   rest length L0 = |x_j⁰ − x_i⁰|, width w = shared edge length, A = w, I = w³/12.
// In the co-rotating frame, with d = x_j − x_i, L = |d|, d0 the initial direction:
//   ε  = (L − L0)/L0,
//   β  = atan2(d0 × d, d0 · d)                 (rotation of the centroid line since t = 0),
//   Θi = wrap((φi − φi⁰) − β),  Θj = wrap((φj − φj⁰) − β),
// where wrap(·) maps an angle to [−π, π]. The wrap is what the plain formula lacks: atan2 gives
// β in (−π, π], while φ − φ⁰ of a fragment spinning as a rigid body grows without bound, so
// without it every beam of a fragment that has turned by more than π would see Θ ≈ ±2π and break
// spuriously. (The wrap is constant between its jumps at Θ = ±π, far beyond any intact beam,
// so the energy keeps its exact gradient.)
//
// Energy, forces and torques (the forces are the exact negative gradient of U):
//   U  = ½ EA L0 ε² + (2EI/L0)(Θi² + ΘiΘj + Θj²),
//   N  = EA ε,   Mi = (EI/L0)(4Θi + 2Θj),   Mj = (EI/L0)(2Θi + 4Θj),
//   e  = d/L,    n = (−e_y, e_x),
//   F_j = −N e + ((Mi + Mj)/L) n,   F_i = −F_j,   τ_i = −Mi,   τ_j = −Mj.
// Derivation: ∂ε/∂x_j = e/L0 gives the axial part; ∂β/∂x_j = n/L (the angle of d changes by
// the transverse displacement over the *current* length), so ∂Θ/∂x_j = −n/L gives the shear;
// ∂U/∂φi = ∂U/∂Θi = Mi. The torque of the pair about any point vanishes: d × F_j + τ_i + τ_j
// = (Mi + Mj)(e × n) − Mi − Mj = 0, so angular momentum is conserved; F_i = −F_j conserves
// linear momentum; U depends on d only through |d| and its rotation relative to the bodies,
// so rigid motions of a pair give no force (objectivity).
//
// Damping (beam.damping = ζ ≥ 0; off at 0): every beam is a Kelvin–Voigt element, its damping
// proportional to its own stiffness. With the rates ε̇ = L̇/L0, Θ̇i = ωi − β̇, Θ̇j = ωj − β̇
// (L̇ = e·(v_j − v_i), β̇ = (e × (v_j − v_i))/L) and one relaxation time τ_b per beam,
//   N  = EA (ε + τ_b ε̇),   Mi = (EI/L0)(4(Θi + τ_b Θ̇i) + 2(Θj + τ_b Θ̇j)),   Mj likewise,
// mapped to forces and torques by the same formulas as the elastic part. The damping forces are
// the negative velocity gradient of the Rayleigh function R = τ_b U(ε̇, Θ̇i, Θ̇j), so they dissipate
// exactly P_b = N_d L̇ + M_d,i Θ̇i + M_d,j Θ̇j = 2τ_b U(ε̇, Θ̇) ≥ 0 (no work in a rigid motion),
// and they conserve linear and angular momentum (the same pair of forces and torques). τ_b makes
// the axial two-body oscillator of the beam's pair damped at the ratio ζ:
//   τ_b = 2ζ/ω_b,   ω_b² = (EA/L0)(1/m_i + 1/m_j)
// (m ẍ + kτ_b ẋ + k x = 0 with the reduced mass m, so ζ = kτ_b/(2√(km)) = τ_b ω_b/2). A mode of
// the pair's relative rotation with frequency ω is damped at τ_b ω/2 (same τ_b), e.g. ζ·ω_rot/ω_b.
// The energy removed is reported apart from the breaking (DemModel::dissipated_by_damping).
//
// Breaking: a beam is removed for good when the breaking measure of the rule exceeds 1. The rule
// is a compile-time policy of the kernel (breaking_rule.hpp), chosen by name (beam.breaking_rule)
// from the registered rules (breaking_rule_registry.hpp); the default (docs/dem.md) is
//   (ε⁺/ε_th)² + max(|Θi|, |Θj|)/Θ_th > 1,   ε⁺ = max(ε, 0) with tension_only, ε otherwise.
// The energy it held is handed back for the driver to book as dissipated. The kernel itself,
// a template on the rule, is in beam_kernel.hpp.
//
// Determinism: compute_beam_forces writes one result per beam (no scatter, no atomics); the
// gather sums, for each body, its beams in ascending beam index through a CSR adjacency, so the
// per-body forces are bit-identical for any OpenMP thread count. The energy sum and the
// breaking pass run sequentially in ascending beam index, so they do not depend on it either.
// The kernel is vectorised and compiled for several instruction sets (AVX-512, AVX2, baseline;
// picked at load time); beam_law.cpp is built with -ffp-contract=off, so every variant does the
// same IEEE operations and gives the same bits (checked across GCC/Clang, -O0/-O3, SSE2/AVX2/
// AVX-512 builds) — results do not depend on the machine's instruction set either.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/dem/beam_set.hpp"
#include "ringfrag/dem/breaking_rule.hpp"
#include "ringfrag/dem/breaking_rule_registry.hpp"

namespace ringfrag {
struct RingMesh;
}

namespace ringfrag::dem {

/// How per-beam strain thresholds are drawn when `threshold_spread > 0`.
enum class ThresholdDistribution {
  /// ε_th,b = ε_th · (−ln(1 − u))^s / Γ(1 + s), u uniform in (0, 1): a Weibull law with shape
  /// (modulus) m = 1/s and mean exactly ε_th; coefficient of variation ≈ 1.28·s for small s.
  weibull,
  /// ε_th,b = ε_th · (1 + s·(2u − 1)): uniform on [ε_th(1 − s), ε_th(1 + s)], mean ε_th,
  /// coefficient of variation s/√3. Needs s < 1.
  uniform,
};

/// Material and breaking parameters of the beams. The defaults live only in the member
/// initialisers; bind() gives each field its configuration key, unit, doc and range.
struct BeamParameters {
  double young_modulus = 1.0;  ///< E [ρ l0² / t²]; the project's unit
  double eps_th = 0.003;       ///< axial strain threshold ε_th [–]
  double theta_th = 0.05;      ///< end-rotation threshold Θ_th [rad]
  /// The breaking rule, by its registered name (breaking_rule_registry.hpp, docs/dem.md).
  std::string breaking_rule = "strain_rotation";
  bool tension_only = false;  ///< only ε > 0 counts in the strain term of the breaking rule
  /// Spread s of the per-beam ε_th; 0 = every beam has ε_th (off). Meaning per distribution.
  /// The default, Weibull modulus 10 (s = 0.1), is the model choice of the screening in
  /// docs/reproduction.md ("Model variants").
  double threshold_spread = 0.1;
  ThresholdDistribution threshold_distribution = ThresholdDistribution::weibull;
  /// Seed of the per-beam thresholds (std::mt19937_64 through std::seed_seq, drawn in ascending
  /// beam index; only used when threshold_spread > 0). Same seed → same thresholds.
  std::uint64_t threshold_seed = 1;
  /// ζ: damping ratio of each beam's axial two-body oscillator (Kelvin–Voigt beams, see the
  /// header comment); 0 = undamped. The default is the smallest of the values measured that ends
  /// the late breaks and the chips of ringing fragments (docs/dem.md, "Damping").
  double damping = 0.03;

  /// The beam.* keys (common/include/ringfrag/common/parameter_binding.hpp), in the order
  /// `ringfrag config --defaults` prints them.
  template <class Binder>
  void bind(Binder& b) {
    b.real("beam.young_modulus", young_modulus, "E",
           "Young's modulus of the beams (the unit of stress)", material_scale());
    b.real("beam.eps_th", eps_th, "1", "axial strain threshold of the breaking rule",
           material_scale());
    b.real("beam.theta_th", theta_th, "rad", "end-rotation threshold of the breaking rule",
           material_scale());
    b.string("beam.breaking_rule", breaking_rule,
             "breaking rule of the beams, by name (see docs/dem.md, \"Breaking rules\")",
             breaking_rule_names());
    b.boolean("beam.tension_only", tension_only, "only tensile strain counts in the breaking rule");
    b.real("beam.threshold_spread", threshold_spread, "1",
           "spread of per-beam strain thresholds (0 = all equal; see docs/dem.md)",
           Range{0.0, 5.0, false, false});
    b.choice(
        "beam.threshold_distribution", threshold_distribution, "law of the per-beam thresholds",
        {{ThresholdDistribution::weibull, "weibull"}, {ThresholdDistribution::uniform, "uniform"}});
    b.integer("beam.threshold_seed", threshold_seed, "", "seed of the per-beam thresholds",
              Range{0.0, 9.007199254740992e15, false, false});
    b.real("beam.damping", damping, "1",
           "damping ratio of each beam's axial two-body oscillator (Kelvin-Voigt beams, damping "
           "proportional to the beam's stiffness; 0 = off; see docs/dem.md)",
           Range{0.0, 2.0, false, false});
  }

  /// The one check of the beam parameters: ConfigError naming the key (beam.*) when a value is
  /// out of the range bind() declares or the rule is not registered — what the registry checks
  /// when the keys are read, here also for parameters set in code.
  void validate() const;
};

/// Builds the beams of a mesh: one per link, bodies = cells, reference positions = centroids,
/// reference angles φ⁰ = 0. Throws std::invalid_argument for invalid parameters or links.
BeamSet build_beam_set(const RingMesh& mesh, const BeamParameters& parameters);

/// General builder: beam b joins bodies body_i[b] and body_j[b] (distinct, in [0, n_bodies))
/// with width[b] > 0, at the reference configuration (x0, y0, phi0) of the bodies.
BeamSet build_beam_set(std::size_t n_bodies, std::size_t n_beams, const int* body_i,
                       const int* body_j, const double* width, const double* x0, const double* y0,
                       const double* phi0, const BeamParameters& parameters);

/// Marks beam b intact or broken (e.g. to restore a saved state), keeping intact, intact_mask
/// and n_intact consistent. Its per-beam results are zeroed when it is marked broken.
void set_beam_intact(BeamSet& beams, std::size_t b, bool intact);

/// After `intact` was written as a whole (a restored state): sets intact_mask and n_intact from
/// it, zeroes the broken beams' results and makes the kernel's visit lists due for a refresh.
void beam_state_restored(BeamSet& beams);

/// Per-beam forces, torques, energies and breaking measures at the body state (x, y, phi)
/// (arrays of n_bodies), breaking measures by the set's breaking rule (beams.forces, chosen by
/// beam.breaking_rule; its kernel has the instruction-set clones). OpenMP parallel over beams,
/// static schedule, no atomics, no allocation. A rule object that is not registered runs through
/// the template overload in beam_kernel.hpp.
void compute_beam_forces(BeamSet& beams, const double* x, const double* y, const double* phi);

/// As above with the beams' damping (beam_law.hpp, "Damping") at the body velocities `v`: also
/// fills dissipation_rate. Without damping (beams.damped false) the same as the undamped call.
void compute_beam_forces(BeamSet& beams, const double* x, const double* y, const double* phi,
                         const BeamVelocities& v);

/// Sets τ_b = 2ζ/ω_b, ω_b² = (EA/L0)(1/m_i + 1/m_j), for every beam from the body masses
/// (n_bodies) [mass]; ζ = 0 switches the damping off. Throws std::invalid_argument for ζ < 0.
void set_beam_damping(BeamSet& beams, double ratio, const double* mass);

/// Σ P_b over the beams from the latest damped compute_beam_forces [energy/t], summed
/// sequentially in ascending beam index (independent of the thread count); 0 when undamped.
double total_beam_dissipation_rate(const BeamSet& beams);

/// The largest τ_b [t] (0 when undamped).
double max_beam_damping_time(const BeamSet& beams);

/// Sums the per-beam results into per-body arrays (n_bodies each) through the CSR adjacency,
/// beams in ascending index: the result is bit-identical for any thread count. With
/// accumulate = false the arrays are overwritten, otherwise the beam forces are added to them.
void gather_beam_forces(const BeamSet& beams, double* force_x, double* force_y, double* torque,
                        bool accumulate = false);

/// Breaks every intact beam whose breaking measure from the latest compute_beam_forces exceeds
/// 1, in ascending beam index (deterministic). The measure and the energy are those of the
/// configuration the forces were computed at (in the pipeline: the predicted state of this
/// step), so the energy booked is exactly the one the beam held in the force evaluation. Adds the
/// energy each held to dissipated_energy, appends their indices to *newly_broken when given, zeroes
/// their per-beam results, and returns how many broke. O(1) when no beam is over the threshold.
std::size_t apply_breaking(BeamSet& beams, double& dissipated_energy,
                           std::vector<int>* newly_broken = nullptr);

/// Σ U over the intact beams from the latest compute_beam_forces [energy], summed sequentially
/// in ascending beam index (independent of the thread count; meant for observe steps).
double total_beam_energy(const BeamSet& beams);

/// Σ U over the intact beams at the body state (x, y, phi) [energy], without touching `beams`:
/// the same per-beam arithmetic as compute_beam_forces and the same sequential sum in
/// ascending beam index, so it equals compute_beam_forces + total_beam_energy bit for bit.
/// Sequential (meant for observe steps).
double total_beam_energy(const BeamSet& beams, const double* x, const double* y, const double* phi);

/// A rigorous upper bound of the highest natural angular frequency of the intact beam network
/// linearised about the reference state [1/t]: Gershgorin's theorem on M^{-1/2} K M^{-1/2}
/// (same eigenvalues as M^{-1}K), summing the absolute entries of each beam's 6×6 stiffness
/// (axial EA/L0, the Euler–Bernoulli element 12EI/L0³, 6EI/L0², 4EI/L0, 2EI/L0, rotated to the
/// global frame). mass and inertia are per body (ρ·area, ρ·polar moment). Stress stiffening is
/// left out: it changes K by O(ε, Θ) ≤ a few per cent before a beam breaks, which the safety
/// factor of the time step covers. Contact stiffness is the contact law's business.
double beam_omega_max(const BeamSet& beams, const double* mass, const double* inertia);

/// Per body, its own highest angular frequency with its neighbours held [1/t]: the largest
/// eigenvalue's root of the body's 3×3 block of M^{-1/2} K M^{-1/2} (its intact beams' axial
/// EA/L0 and transverse 12EI/L0³ springs, the coupling 6EI/L0² and the end stiffness 4EI/L0),
/// what explicit codes call an element's own stable step. A light cell on a short, wide beam
/// carries the network's stiffest mode (docs/performance.md, "The stiffest cells"), and this
/// finds it without a global eigen-solve: what selective mass scaling (run.mass_scaling) acts on.
std::vector<double> beam_body_frequency(const BeamSet& beams, const double* mass,
                                        const double* inertia);

}  // namespace ringfrag::dem
