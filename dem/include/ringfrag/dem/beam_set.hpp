// SPDX-License-Identifier: GPL-3.0-or-later
// The beams of a network as data (docs/dem.md, "Beams"): BeamSet, the body velocities the damped
// kernel reads, the signature of a breaking rule's forces function, and the branch-free atan2 of
// the kernel. What the beam law (beam_law.hpp), the kernel (beam_kernel.hpp) and the rules'
// registry (breaking_rule_registry.hpp) share, below all three.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace ringfrag::dem {

struct BeamSet;
struct BeamVelocities;

/// The beam forces with one breaking rule (a registered rule's entry point, see
/// breaking_rule_registry.hpp): per-beam forces, torques, energies and breaking measures at the
/// body state (x, y, phi); with the beams' damping at the body velocities `v` when v is not null.
using BeamForcesFunction = void (*)(BeamSet& beams, const double* x, const double* y,
                                    const double* phi, const BeamVelocities* v);

/// All beams of a network, structure of arrays, beam index b in [0, size()).
/// Geometry and stiffness are set by build_beam_set and never change; the beam state changes
/// only in apply_breaking and set_beam_intact; the output arrays are overwritten by every
/// compute_beam_forces. Everything is allocated by the builder: no kernel allocates.
struct BeamSet {
  std::size_t n_bodies = 0;

  // Topology and reference state.
  std::vector<int> body_i;                ///< first body (the lower cell id for a mesh link)
  std::vector<int> body_j;                ///< second body
  std::vector<double> rest_length;        ///< L0 [l0]
  std::vector<double> inv_rest_length;    ///< 1/L0 [1/l0]
  std::vector<double> area;               ///< A = w·1 [l0²]
  std::vector<double> second_moment;      ///< I = w³/12 [l0⁴]
  std::vector<double> axial_stiffness;    ///< EA [force]
  std::vector<double> bending_stiffness;  ///< EI/L0 [moment/rad]
  std::vector<double> half_axial_energy;  ///< ½ EA L0, so that U_axial = this·ε² [energy]
  std::vector<double> dir0_x;             ///< initial unit direction d0/|d0| of x_j − x_i
  std::vector<double> dir0_y;
  std::vector<double> phi0_i;  ///< φi⁰, φj⁰ at construction [rad]
  std::vector<double> phi0_j;
  std::vector<double> eps_th;      ///< per-beam ε_th [–]
  std::vector<double> inv_eps_th;  ///< 1/ε_th,b
  double theta_th = 0.05;          ///< Θ_th [rad], same for every beam
  double inv_theta_th = 20.0;
  bool tension_only = false;
  /// The breaking rule's forces function (breaking_rule_registry.hpp), set by the builder from
  /// BeamParameters::breaking_rule; compute_beam_forces calls it.
  BeamForcesFunction forces = nullptr;
  /// Kelvin–Voigt relaxation time τ_b of each beam [t] (set_beam_damping); all 0 when undamped.
  std::vector<double> damping_time;
  bool damped = false;  ///< some τ_b > 0: the forces need the body velocities

  // Beam state. Change it only through apply_breaking or set_beam_intact, which keep the
  // three in step.
  std::vector<std::uint8_t> intact;        ///< 1 = intact, 0 = broken for good
  std::vector<std::uint64_t> intact_mask;  ///< all bits set = intact, 0 = broken (for the kernel)
  std::size_t n_intact = 0;

  // Per-beam results of the latest compute_beam_forces (zero for broken beams).
  std::vector<double> force_x_j;  ///< force on body j [force]; body i gets the opposite
  std::vector<double> force_y_j;
  std::vector<double> torque_i;          ///< torque on body i, −Mi [moment]
  std::vector<double> torque_j;          ///< torque on body j, −Mj [moment]
  std::vector<double> energy;            ///< U [energy]
  std::vector<double> breaking_measure;  ///< the breaking rule's measure, > 1: breaks [–]
  /// Power dissipated by the beam's damping, P_b ≥ 0 [energy/t] (only written when damped).
  std::vector<double> dissipation_rate;
  std::size_t n_over_threshold = 0;  ///< intact beams with breaking_measure > 1

  // Body → beams adjacency (CSR). The beams of body k are the entries
  // adjacency_entry[adjacency_offset[k] .. adjacency_offset[k+1]), in ascending beam index, each
  // encoded as 2·beam + end, end = 1 where k is the beam's body_j (force +force_*_j, torque_j)
  // and 0 where it is body_i (−force_*_j, torque_i). One 32-bit word per entry keeps the
  // gather's index stream small.
  std::vector<std::size_t> adjacency_offset;
  std::vector<std::int32_t> adjacency_entry;

  // What the kernel and the gather visit (refresh_live_beams): the blocks of kBeamBlock beams
  // that held an intact beam, and the adjacency less the beams that were broken, at the last
  // refresh. Beams broken since are still visited (their results are exact zeros), so a refresh
  // is only due when a tenth of the intact beams have broken since, or when a beam was made
  // intact again or a state restored (live_current false). Sized by the builder.
  std::vector<std::uint32_t> live_blocks;  ///< ascending block indices (beams 8k .. 8k + 7)
  std::vector<std::size_t> live_adjacency_offset;
  std::vector<std::int32_t> live_adjacency_entry;
  std::size_t n_intact_at_refresh = 0;
  bool live_current = false;

  std::size_t size() const { return body_i.size(); }
};

/// Beams per block of the kernel's visit list: a multiple of every SIMD width of the kernel,
/// and the boundary of the threads' chunks.
inline constexpr std::size_t kBeamBlock = 8;

/// Rebuilds live_blocks and the live adjacency from the beams' state when due (see BeamSet);
/// compute_beam_forces calls it. Allocation-free: the builder sized the lists.
void refresh_live_beams(BeamSet& beams);

/// The body velocities the damped beam kernel reads: (vx, vy, ω)[k] · scale [l0/t, 1/t]. The
/// scale lets a Gear integrator hand its scaled derivative r1 with 1/dt.
struct BeamVelocities {
  const double* vx = nullptr;
  const double* vy = nullptr;
  const double* omega = nullptr;
  double scale = 1.0;
};

/// atan2(y, x) in [−π, π] to full double precision (≤ 2 ulp measured against std::atan2 in
/// test_beam_law, ≤ 4 asserted), written with selects instead of branches and one division so that
/// the beam loop vectorises: std::atan2 alone costs about as much as the rest of a beam (≈10 ns).
/// Reduction: t = min/max(|x|,|y|) ∈ [0,1], then atan t = kπ/8 + atan z with
/// z = (t − tan(kπ/8))/(1 + t·tan(kπ/8)), k ∈ {0,1,2} the nearest, so |z| ≤ tan(π/16) ≈ 0.199,
/// where the Taylor series to z²¹ leaves a relative truncation error below 2·10⁻¹⁷ (the series
/// alternates, so the error is bounded by the first omitted term z²³/23). atan2(0, 0) = 0;
/// infinities are not handled (positions are finite).
inline double atan2_branchless(double y, double x) {
  constexpr double pi = 3.14159265358979323846264338327950288;
  constexpr double tan_pi_16 = 0.19891236737965800691159762264467240;
  constexpr double tan_pi_8 = 0.41421356237309504880168872420969808;
  constexpr double tan_3pi_16 = 0.66817863791929891999775768652308076;
  const double ax = std::abs(x);
  const double ay = std::abs(y);
  // min/max and selects of already computed values only: with the default -ftrapping-math an
  // arithmetic operation inside a conditional would keep GCC from if-converting the loop.
  const double num = std::min(ax, ay);
  const double den = std::max(std::max(ax, ay), std::numeric_limits<double>::min());
  const double k1 = num > tan_pi_16 * den ? 1.0 : 0.0;   // nearest kπ/8 is at least π/8
  const double k2 = num > tan_3pi_16 * den ? 1.0 : 0.0;  // nearest kπ/8 is π/4
  const double c_low = k1 * tan_pi_8;
  const double c = k2 > 0.0 ? 1.0 : c_low;  // tan(kπ/8)
  const double offset = (k1 + k2) * (0.125 * pi);
  const double z = (num - c * den) / (den + c * num);
  const double z2 = z * z;
  // Σ_{k=1}^{10} (−1)^k z^{2k}/(2k+1), Horner in z².
  double series = 1.0 / 21.0;
  series = series * z2 - 1.0 / 19.0;
  series = series * z2 + 1.0 / 17.0;
  series = series * z2 - 1.0 / 15.0;
  series = series * z2 + 1.0 / 13.0;
  series = series * z2 - 1.0 / 11.0;
  series = series * z2 + 1.0 / 9.0;
  series = series * z2 - 1.0 / 7.0;
  series = series * z2 + 1.0 / 5.0;
  series = series * z2 - 1.0 / 3.0;
  const double reduced = offset + (z + z * (z2 * series));  // atan(num/den) ∈ [0, π/4]
  const double complemented = 0.5 * pi - reduced;
  const double first_quadrant = ay > ax ? complemented : reduced;  // atan(|y|/|x|) ∈ [0, π/2]
  const double reflected = pi - first_quadrant;
  const double angle = x < 0.0 ? reflected : first_quadrant;
  return std::copysign(angle, y);
}

}  // namespace ringfrag::dem
