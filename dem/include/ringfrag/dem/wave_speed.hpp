// SPDX-License-Identifier: GPL-3.0-or-later
// The elastic wave speed v_e of the model solid, measured on the lattice itself (SPEC §3):
// the speed of the front that a piston sends along a straight strip of the same Voronoi
// cells and beams. The static uniaxial modulus Y of the same strip (linear solve) gives the
// independent check v_e ≈ √(Y/ρ) used by the tests.
#pragma once

#include <string>

#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/dem/dem_model.hpp"

namespace ringfrag::dem {

/// The measurement protocol, fixed so that results can be cached per material and lattice.
struct WaveProbe {
  double length = 60.0;    ///< strip length [l0]
  double width = 10.0;     ///< strip width [l0]
  double station_1 = 15.0; ///< x of the first and second recording stations [l0]
  double station_2 = 45.0;
  double piston_speed = 1e-4;  ///< [l0/t]; strains ~1e-4: linear response
  int n_strips = 3;            ///< independent lattices (seeds 1001, 1002, …), averaged
};

/// Bar wave speed [l0/t] measured by time of flight: the piston drives the left end of the
/// strip at constant speed; at each station the mean x-velocity of the cells within 1 l0 is
/// recorded and the front's arrival is the first time it reaches half the piston speed
/// (linearly interpolated between steps); v_e = (station_2 − station_1)/(t_2 − t_1), so the
/// start-up of the front cancels. Beams unbreakable and contacts off during the probe.
/// `lattice` gives the lattice type, disorder and sliver threshold (its seed and radius are
/// not used).
double measure_wave_speed(const ModelParameters& material, const MeshParameters& lattice,
                          const WaveProbe& probe = {});

/// Static uniaxial modulus Y [E] of a strip of the lattice: the linearised beam network is
/// solved (Eigen sparse LDLᵀ) with the left end held at u_x = 0, the right end pulled by
/// u_x = 10⁻³·L, y and rotations free (one y fixed against rigid motion). Y = σ/ε with
/// σ = reaction / width and ε the mean strain between x = L/4 and 3L/4 (away from the ends).
/// Also returns the effective density ρ·(kept area)/(L·W) in *density_effective if given.
double measure_static_modulus(const ModelParameters& material, const MeshParameters& lattice,
                              std::uint64_t seed, double length, double width,
                              double* density_effective = nullptr);

/// measure_wave_speed through a small cache file keyed by material and lattice
/// ($RINGFRAG_CACHE_DIR, else $XDG_CACHE_HOME/ringfrag, else ~/.cache/ringfrag; a cache that
/// cannot be written is silently skipped). *from_cache tells which happened.
double cached_wave_speed(const ModelParameters& material, const MeshParameters& lattice,
                         bool* from_cache = nullptr);

}  // namespace ringfrag::dem
