// SPDX-License-Identifier: GPL-3.0-or-later
// The beam kernel as a template on the breaking rule (breaking_rule.hpp): the vectorised loop
// over beams, the per-beam arithmetic it shares with the energy observer, and the static split
// of the beam range over OpenMP threads. The model of beam_law.hpp is written out there.
//
// This is an implementation header. The registered rules' files (src/breaking_rules/) include it
// to build their kernels with RINGFRAG_DEFINE_BEAM_FORCES (instruction-set clones,
// -ffp-contract=off: bit-identical on every machine), beam_law.cpp for the per-beam arithmetic
// of the energy observer; code that brings a rule object of its own may call the template
// compute_beam_forces below, which is then compiled with that code's flags. Keep the floating-point
// operations and their order as they are: the regression summary and the bit-identity tests depend
// on them.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "ringfrag/dem/beam_set.hpp"
#include "ringfrag/dem/breaking_rule.hpp"

#if defined(__GNUC__) || defined(__clang__)
#define RINGFRAG_BEAM_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define RINGFRAG_BEAM_ALWAYS_INLINE inline
#endif

// The beam loop is compiled for several instruction sets and the best one the CPU has is picked
// at load time (GCC/Clang function multiversioning): the kernel is compute bound, and AVX2 /
// AVX-512 run it 2–3× faster than the x86-64 baseline a portable build targets. Every clone
// does the same IEEE operations in the same order — the registered rules' files are compiled
// with -ffp-contract=off (no FMA contraction; see dem/CMakeLists.txt) — so all of them, and the
// vector body and scalar remainder of each, give bit-identical per-beam results.
#if defined(__x86_64__) && defined(__linux__) && !defined(RINGFRAG_NO_MULTIVERSIONING) && \
    ((defined(__GNUC__) && !defined(__clang__)) || (defined(__clang__) && __clang_major__ >= 14))
#define RINGFRAG_BEAM_KERNEL_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define RINGFRAG_BEAM_KERNEL_CLONES
#endif

namespace ringfrag::dem {

namespace detail {

#ifdef _OPENMP
/// Below this many beams a parallel region costs more than it saves (results do not depend on it).
constexpr std::ptrdiff_t parallel_threshold_beams = 2048;
#endif

/// Nearest integer of t for |t| < 2^51, by the add-and-subtract-1.5·2^52 rounding of IEEE
/// doubles (round-to-nearest mode). Branch-free and vectorisable without SSE4.1 round
/// instructions; exact and identical in scalar and vector code.
RINGFRAG_BEAM_ALWAYS_INLINE double round_to_integer(double t) {
  constexpr double shifter = 6755399441055744.0;  // 1.5 · 2^52
  return (t + shifter) - shifter;
}

/// Maps an angle [rad] to [−π, π] (up to the rounding of the 2π multiple).
RINGFRAG_BEAM_ALWAYS_INLINE double wrap_angle(double angle) {
  constexpr double two_pi = 6.283185307179586476925286766559;
  constexpr double inv_two_pi = 0.15915494309189533576888376337251;
  return angle - two_pi * round_to_integer(angle * inv_two_pi);
}

/// value where mask is all ones, +0 where it is zero: a bitwise select. Unlike `alive ? v : 0`
/// it never lets the compiler move the beam computation under a branch (which, with the default
/// -ftrapping-math, blocks vectorisation), and unlike `alive * v` it turns a NaN into 0.
RINGFRAG_BEAM_ALWAYS_INLINE double keep_if(double value, std::uint64_t mask) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  bits &= mask;
  double kept = 0.0;
  std::memcpy(&kept, &bits, sizeof kept);
  return kept;
}

// The per-beam arithmetic, shared by the kernel and the energy observer. Each helper returns one
// double: in an `omp simd` loop, GCC turns every local whose address is taken (a struct returned
// through memory, an output reference) into a per-lane array before inlining, which stops the
// vectoriser (measured: 5× slower). Scalar results stay in registers.

/// ε = (L − L0)/L0 at the current length L [–].
RINGFRAG_BEAM_ALWAYS_INLINE double axial_strain(double length, double rest_length,
                                                double inv_rest_length) {
  return (length - rest_length) * inv_rest_length;
}

/// β, the rotation of the centroid line d = (dx, dy) since t = 0 from its initial unit
/// direction (dir0_x, dir0_y) [rad], robust for any angle.
RINGFRAG_BEAM_ALWAYS_INLINE double centroid_line_rotation(double dir0_x, double dir0_y, double dx,
                                                          double dy) {
  return atan2_branchless(dir0_x * dy - dir0_y * dx, dir0_x * dx + dir0_y * dy);
}

/// Θ = wrap((φ − φ⁰) − β) of one end, turned = φ − φ⁰ [rad].
RINGFRAG_BEAM_ALWAYS_INLINE double end_rotation(double turned, double beta) {
  return wrap_angle(turned - beta);
}

/// End moment (EI/L0)(4Θ_near + 2Θ_far), k = EI/L0: Mi = end_moment(k, Θi, Θj) and
/// Mj = end_moment(k, Θj, Θi) = (EI/L0)(2Θi + 4Θj) (IEEE addition commutes) [moment].
RINGFRAG_BEAM_ALWAYS_INLINE double end_moment(double k, double theta_near, double theta_far) {
  return k * (4.0 * theta_near + 2.0 * theta_far);
}

/// U = ½EA L0 ε² + (2EI/L0)(Θi² + ΘiΘj + Θj²); the bending part equals ½(Mi Θi + Mj Θj).
RINGFRAG_BEAM_ALWAYS_INLINE double beam_energy(double half_axial_energy, double strain,
                                               double moment_i, double moment_j, double theta_i,
                                               double theta_j) {
  return half_axial_energy * strain * strain + 0.5 * (moment_i * theta_i + moment_j * theta_j);
}

/// The beam kernel on beams [begin, end): one result per beam, written to the beam's own
/// slots. Broken beams in the range are evaluated as well (keeps the loop branch-free and
/// vectorised) and their results masked to zero; blocks of broken beams alone are not visited
/// (run_on_live_beam_blocks). Returns how many intact beams have a breaking measure > 1.
/// The rule is taken by value: a local copy lives in registers, where a reference could alias
/// the stores of the loop.
///
/// With Damped, the beam is a Kelvin–Voigt element (beam_law.hpp, "Damping"): the generalised
/// forces N, Mi, Mj get τ_b times the same stiffness applied to the rates ε̇, Θ̇i, Θ̇j from the
/// body velocities `v`, and the power they dissipate is stored per beam. Without it the loop is
/// the undamped one, operation for operation (the velocities are not read).
template <class BreakingRule, bool Damped = false>
RINGFRAG_BEAM_ALWAYS_INLINE std::size_t beam_kernel(BeamSet& beams, const double* x,
                                                    const double* y, const double* phi,
                                                    const BreakingRule rule, std::ptrdiff_t begin,
                                                    std::ptrdiff_t end,
                                                    const BeamVelocities v = {}) {
  const int* body_i = beams.body_i.data();
  const int* body_j = beams.body_j.data();
  const double* rest_length = beams.rest_length.data();
  const double* inv_rest_length = beams.inv_rest_length.data();
  const double* axial_stiffness = beams.axial_stiffness.data();
  const double* bending_stiffness = beams.bending_stiffness.data();
  const double* half_axial_energy = beams.half_axial_energy.data();
  const double* dir0_x = beams.dir0_x.data();
  const double* dir0_y = beams.dir0_y.data();
  const double* phi0_i = beams.phi0_i.data();
  const double* phi0_j = beams.phi0_j.data();
  // 64-bit mask, not the 8-bit flag: a narrow type in the loop would make the vectoriser use
  // 8–64 lanes and spill.
  const std::uint64_t* intact_mask = beams.intact_mask.data();
  double* force_x_j = beams.force_x_j.data();
  double* force_y_j = beams.force_y_j.data();
  double* torque_i = beams.torque_i.data();
  double* torque_j = beams.torque_j.data();
  double* energy = beams.energy.data();
  double* breaking_measure = beams.breaking_measure.data();
  const double* damping_time = beams.damping_time.data();
  double* dissipation_rate = beams.dissipation_rate.data();
  const double* vx = v.vx;
  const double* vy = v.vy;
  const double* omega = v.omega;
  const double v_scale = v.scale;

  // A count, not a max: an integer sum reduction vectorises with every compiler, a floating-point
  // max (NaN semantics) does not with Clang.
  std::size_t n_over = 0;
#pragma omp simd reduction(+ : n_over)
  for (std::ptrdiff_t b = begin; b < end; ++b) {
    const int i = body_i[b];
    const int j = body_j[b];
    const double dx = x[j] - x[i];
    const double dy = y[j] - y[i];
    const double length = std::sqrt(dx * dx + dy * dy);
    const double inv_length = 1.0 / length;
    const double ex = dx * inv_length;
    const double ey = dy * inv_length;
    const double beta = centroid_line_rotation(dir0_x[b], dir0_y[b], dx, dy);
    const double theta_i = end_rotation(phi[i] - phi0_i[b], beta);
    const double theta_j = end_rotation(phi[j] - phi0_j[b], beta);
    const double strain = axial_strain(length, rest_length[b], inv_rest_length[b]);

    const double axial_force = axial_stiffness[b] * strain;  // N = EA ε, > 0 in tension
    const double k = bending_stiffness[b];                   // EI/L0
    const double moment_i = end_moment(k, theta_i, theta_j);
    const double moment_j = end_moment(k, theta_j, theta_i);
    const double u =
        beam_energy(half_axial_energy[b], strain, moment_i, moment_j, theta_i, theta_j);
    double total_axial = axial_force;
    double total_moment_i = moment_i;
    double total_moment_j = moment_j;
    double power = 0.0;
    if constexpr (Damped) {
      // Rates of the beam's coordinates: L̇ = e·Δv, β̇ = (e × Δv)/L, Θ̇ = ω − β̇.
      const double dvx = (vx[j] - vx[i]) * v_scale;
      const double dvy = (vy[j] - vy[i]) * v_scale;
      const double length_rate = ex * dvx + ey * dvy;
      const double beta_rate = (ex * dvy - ey * dvx) * inv_length;
      const double theta_rate_i = omega[i] * v_scale - beta_rate;
      const double theta_rate_j = omega[j] * v_scale - beta_rate;
      const double tau = damping_time[b];
      const double axial_damping =
          axial_stiffness[b] * (tau * (length_rate * inv_rest_length[b]));  // EA τ ε̇
      const double damping_moment_i = end_moment(k, tau * theta_rate_i, tau * theta_rate_j);
      const double damping_moment_j = end_moment(k, tau * theta_rate_j, tau * theta_rate_i);
      total_axial = axial_force + axial_damping;
      total_moment_i = moment_i + damping_moment_i;
      total_moment_j = moment_j + damping_moment_j;
      // −(power of the damping forces on the bodies) = N_d L̇ + M_d,i Θ̇i + M_d,j Θ̇j ≥ 0.
      power = axial_damping * length_rate + damping_moment_i * theta_rate_i +
              damping_moment_j * theta_rate_j;
    }
    const double shear = (total_moment_i + total_moment_j) * inv_length;
    // F_j = −N e + shear n with n = (−e_y, e_x).
    const double fx = -total_axial * ex - shear * ey;
    const double fy = -total_axial * ey + shear * ex;
    const double measure = rule.measure(b, strain, theta_i, theta_j);

    const std::uint64_t alive = intact_mask[b];
    force_x_j[b] = keep_if(fx, alive);
    force_y_j[b] = keep_if(fy, alive);
    torque_i[b] = keep_if(-total_moment_i, alive);
    torque_j[b] = keep_if(-total_moment_j, alive);
    energy[b] = keep_if(u, alive);
    if constexpr (Damped) dissipation_rate[b] = keep_if(power, alive);
    const double live_measure = keep_if(measure, alive);
    breaking_measure[b] = live_measure;
    n_over += live_measure > 1.0 ? 1 : 0;
  }
  return n_over;
}

/// Runs kernel_on_range(begin, end) → count over the beams of the set's live blocks (BeamSet:
/// refreshed here when due), and returns the sum of the counts. The blocks skipped hold only
/// broken beams, whose results are exact zeros already (apply_breaking, set_beam_intact and
/// beam_state_restored zero them), so the per-beam results are those of a visit of every beam.
/// Consecutive blocks run as one range; the live blocks are split statically into contiguous
/// chunks, one per OpenMP thread. (A split by hand: a multiversioned kernel cannot sit under
/// `omp for`.)
template <class KernelOnRange>
std::size_t run_on_live_beam_blocks(BeamSet& beams, KernelOnRange&& kernel_on_range) {
  refresh_live_beams(beams);
  const auto n_beams = static_cast<std::ptrdiff_t>(beams.size());
  const std::uint32_t* blocks = beams.live_blocks.data();
  const auto n_blocks = static_cast<std::ptrdiff_t>(beams.live_blocks.size());
  constexpr auto block = static_cast<std::ptrdiff_t>(kBeamBlock);
  const auto on_blocks = [&](std::ptrdiff_t first, std::ptrdiff_t last) {
    std::size_t n_over = 0;
    for (std::ptrdiff_t k = first; k < last;) {
      std::ptrdiff_t m = k + 1;
      while (m < last && blocks[m] == blocks[m - 1] + 1) ++m;
      const std::ptrdiff_t begin = block * static_cast<std::ptrdiff_t>(blocks[k]);
      const std::ptrdiff_t end =
          std::min(n_beams, block * (static_cast<std::ptrdiff_t>(blocks[m - 1]) + 1));
      n_over += kernel_on_range(begin, end);
      k = m;
    }
    return n_over;
  };
  std::size_t n_over = 0;
#ifdef _OPENMP
#pragma omp parallel reduction(+ : n_over) if (block * n_blocks >= parallel_threshold_beams)
  {
    const auto n_threads = static_cast<std::ptrdiff_t>(omp_get_num_threads());
    const auto thread = static_cast<std::ptrdiff_t>(omp_get_thread_num());
    n_over = on_blocks(n_blocks * thread / n_threads, n_blocks * (thread + 1) / n_threads);
  }
#else
  n_over = on_blocks(0, n_blocks);
#endif
  return n_over;
}

}  // namespace detail

/// Defines `void FUNCTION(BeamSet&, const double* x, const double* y, const double* phi,
/// const BeamVelocities* v)` in an anonymous namespace, a BeamForcesFunction (beam_law.hpp) that
/// runs the beam kernel with the breaking rule `RULE_FACTORY(beams)` (a RuleType), damped when `v`
/// is given and the beams are damped. The two kernels behind it are non-template functions with the
/// instruction-set clones (target_clones does not apply to templates), in an anonymous namespace of
/// the translation unit that uses the macro — a registered rule's file
/// (breaking_rule_registry.hpp), listed with the kernel files' COMPILE_OPTIONS in
/// dem/CMakeLists.txt.
#define RINGFRAG_DEFINE_BEAM_FORCES(FUNCTION, RuleType, RULE_FACTORY)                          \
  namespace {                                                                                  \
  RINGFRAG_BEAM_KERNEL_CLONES                                                                  \
  std::size_t FUNCTION##_undamped_kernel(::ringfrag::dem::BeamSet& beams, const double* x,     \
                                         const double* y, const double* phi, RuleType rule,    \
                                         std::ptrdiff_t begin, std::ptrdiff_t end) {           \
    return ::ringfrag::dem::detail::beam_kernel(beams, x, y, phi, rule, begin, end);           \
  }                                                                                            \
  RINGFRAG_BEAM_KERNEL_CLONES                                                                  \
  std::size_t FUNCTION##_damped_kernel(::ringfrag::dem::BeamSet& beams, const double* x,       \
                                       const double* y, const double* phi, RuleType rule,      \
                                       std::ptrdiff_t begin, std::ptrdiff_t end,               \
                                       ::ringfrag::dem::BeamVelocities v) {                    \
    return ::ringfrag::dem::detail::beam_kernel<RuleType, true>(beams, x, y, phi, rule, begin, \
                                                                end, v);                       \
  }                                                                                            \
  void FUNCTION(::ringfrag::dem::BeamSet& beams, const double* x, const double* y,             \
                const double* phi, const ::ringfrag::dem::BeamVelocities* v) {                 \
    const RuleType rule = RULE_FACTORY(beams);                                                 \
    if (v != nullptr && beams.damped) {                                                        \
      const ::ringfrag::dem::BeamVelocities velocities = *v;                                   \
      beams.n_over_threshold = ::ringfrag::dem::detail::run_on_live_beam_blocks(               \
          beams, [&](std::ptrdiff_t begin, std::ptrdiff_t end) {                               \
            return FUNCTION##_damped_kernel(beams, x, y, phi, rule, begin, end, velocities);   \
          });                                                                                  \
    } else {                                                                                   \
      beams.n_over_threshold = ::ringfrag::dem::detail::run_on_live_beam_blocks(               \
          beams, [&](std::ptrdiff_t begin, std::ptrdiff_t end) {                               \
            return FUNCTION##_undamped_kernel(beams, x, y, phi, rule, begin, end);             \
          });                                                                                  \
    }                                                                                          \
  }                                                                                            \
  }

/// compute_beam_forces (beam_law.hpp) with any breaking rule object, compiled in the caller's
/// translation unit without the clones. The model's rule is the set's (BeamSet::forces, a
/// registered rule's cloned kernels), which the non-template overloads of beam_law.hpp call.
template <class BreakingRule>
void compute_beam_forces(BeamSet& beams, const double* x, const double* y, const double* phi,
                         const BreakingRule& rule) {
  beams.n_over_threshold =
      detail::run_on_live_beam_blocks(beams, [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
        return detail::beam_kernel(beams, x, y, phi, rule, begin, end);
      });
}

}  // namespace ringfrag::dem
