// SPDX-License-Identifier: GPL-3.0-or-later
// The measurement of the elastic wave speed v_e on the lattice itself (docs/dem.md, docs/fem.md),
// one protocol for every method: a piston drives the left end of a straight strip of the same
// Voronoi cells; the front's arrival at two stations gives v_e by time of flight. Each solver only
// says how its model of a strip steps and how fast its cells move (ProbeStrip); the strips,
// stations, detection and averaging are here, so that both methods measure v_e the same way.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ringfrag/common/ring_mesh.hpp"

namespace ringfrag {

/// The protocol, fixed so that results can be cached per material and lattice.
struct WaveProbe {
  double length = 60.0;     ///< strip length [l0]
  double width = 10.0;      ///< strip width [l0]
  double station_1 = 15.0;  ///< x of the first and second recording stations [l0]
  double station_2 = 45.0;
  double piston_speed = 1e-4;  ///< [l0/t]; strains ~1e-4: linear response
  int n_strips = 3;  ///< independent lattices (seeds first_seed, first_seed + 1, …), averaged
  std::uint64_t first_seed = 1001;
};

/// A method's model of one strip, its left end already driven at the piston speed, its links
/// unbreakable (welded) and contacts off.
class ProbeStrip {
 public:
  virtual ~ProbeStrip() = default;
  virtual void step() = 0;
  virtual double time() const = 0;
  /// Mass [ρ l0²] and x-velocity [l0/t] of every cell's centre of mass now, in mesh cell order.
  virtual void cell_mass_and_x_velocity(std::vector<double>& mass, std::vector<double>& vx) = 0;
};

/// Builds a method's ProbeStrip on a strip mesh, driven at `piston_speed`.
using MakeProbeStrip =
    std::function<std::unique_ptr<ProbeStrip>(const RingMesh& strip, double piston_speed)>;

/// Bar wave speed [l0/t] by time of flight: at each station the mass-weighted mean x-velocity of
/// the cells whose centroid lies within 1 l0 is recorded every step, and the front's arrival is
/// the first time it reaches half the piston speed (linearly interpolated between steps);
/// v_e = (station_2 − station_1)/(t_2 − t_1), so the start-up of the front cancels; averaged over
/// the strips. `lattice` gives the lattice type, disorder and sliver threshold (its seed and
/// radius are not used). Throws std::runtime_error naming `method` when no front arrives.
double measure_wave_speed(const WaveProbe& probe, const MeshParameters& lattice,
                          const MakeProbeStrip& make_strip, const std::string& method);

}  // namespace ringfrag
