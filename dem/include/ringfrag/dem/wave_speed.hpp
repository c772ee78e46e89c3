// SPDX-License-Identifier: GPL-3.0-or-later
// The elastic wave speed v_e of the model solid, measured on the lattice itself (SPEC §3):
// the speed of the front that a piston sends along a straight strip of the same Voronoi
// cells and beams. The static uniaxial modulus Y of the same strip (linear solve) gives the
// independent check v_e ≈ √(Y/ρ) used by the tests.
#pragma once

#include <string>

#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/common/wave_probe.hpp"
#include "ringfrag/dem/dem_model.hpp"

namespace ringfrag::dem {

/// The protocol shared with the FEM (common/wave_probe.hpp).
using WaveProbe = ringfrag::WaveProbe;

/// Bar wave speed [l0/t] by the shared time-of-flight protocol (common/wave_probe.hpp) on strips
/// of the DEM: the piston drives the x coordinate of the cells on the strip's left end; beams
/// unbreakable and contacts off during the probe.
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
