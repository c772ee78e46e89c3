// SPDX-License-Identifier: GPL-3.0-or-later
// The elastic wave speed v_e of the model solid, measured on the lattice itself (docs/dem.md):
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

/// measure_wave_speed through a small cache file keyed by material and lattice
/// ($RINGFRAG_CACHE_DIR, else $XDG_CACHE_HOME/ringfrag, else ~/.cache/ringfrag; a cache that
/// cannot be written is silently skipped). *from_cache tells which happened.
double cached_wave_speed(const ModelParameters& material, const MeshParameters& lattice,
                         bool* from_cache = nullptr);

}  // namespace ringfrag::dem
