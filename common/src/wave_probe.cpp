// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/wave_probe.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "ringfrag/common/interruption.hpp"

namespace ringfrag {

namespace {

/// First time the station signal reaches `level`, interpolated between samples.
struct ArrivalDetector {
  double level = 0;
  double previous_time = 0, previous_value = 0;
  double arrival = -1;
  void sample(double time, double value) {
    if (arrival < 0 && value >= level) {
      const double f =
          value > previous_value ? (level - previous_value) / (value - previous_value) : 1.0;
      arrival = previous_time + f * (time - previous_time);
    }
    previous_time = time;
    previous_value = value;
  }
};

}  // namespace

double measure_wave_speed(const WaveProbe& probe, const MeshParameters& lattice,
                          const MakeProbeStrip& make_strip, const std::string& method) {
  double sum = 0;
  std::vector<double> mass, vx;
  for (int s = 0; s < probe.n_strips; ++s) {
    MeshParameters p = lattice;
    p.seed = probe.first_seed + static_cast<std::uint64_t>(s);
    const RingMesh strip = build_strip_mesh(p, probe.length, probe.width);
    const std::unique_ptr<ProbeStrip> model = make_strip(strip, probe.piston_speed);
    std::vector<int> station[2];
    for (std::size_t c = 0; c < strip.n_cells(); ++c) {
      const double x = strip.centroid[c].x;
      if (std::abs(x - probe.station_1) <= 1.0) station[0].push_back(static_cast<int>(c));
      if (std::abs(x - probe.station_2) <= 1.0) station[1].push_back(static_cast<int>(c));
    }
    ArrivalDetector detector[2];
    for (auto& d : detector) d.level = 0.5 * probe.piston_speed;
    // Generous bound: a front slower than 0.05 l0/t would mean a broken model.
    const double t_limit = probe.station_2 / 0.05;
    while (detector[1].arrival < 0) {
      check_interruption("the wave-speed probe");
      model->step();
      model->cell_mass_and_x_velocity(mass, vx);
      for (int k = 0; k < 2; ++k) {
        double v = 0, m = 0;
        for (int c : station[k]) {
          v += mass[c] * vx[c];
          m += mass[c];
        }
        detector[k].sample(model->time(), v / m);
      }
      if (model->time() > t_limit)
        throw std::runtime_error(
            fmt::format("{} wave-speed probe (strip seed {}): no front reached the far station by "
                        "t = {:.4g} (mean "
                        "x-velocities {:.3g}, {:.3g} of the piston's {:.3g}); the model is too "
                        "soft or unstable",
                        method, p.seed, model->time(), detector[0].previous_value,
                        detector[1].previous_value, probe.piston_speed));
    }
    sum += (probe.station_2 - probe.station_1) / (detector[1].arrival - detector[0].arrival);
  }
  return sum / probe.n_strips;
}

}  // namespace ringfrag
