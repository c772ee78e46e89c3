// SPDX-License-Identifier: GPL-3.0-or-later
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/fem/fem_run.hpp"

namespace ringfrag::fem {

double measure_fem_wave_speed(const FemParameters& parameters, const MeshParameters& lattice, int n_strips) {
  const double length = 60.0, width = 10.0, station_1 = 15.0, station_2 = 45.0, piston = 1e-4;
  FemParameters p = parameters;
  p.cohesive_enabled = false;
  double sum = 0.0;
  for (int s = 0; s < n_strips; ++s) {
    MeshParameters mp = lattice;
    mp.seed = 1001 + static_cast<std::uint64_t>(s);
    const RingMesh strip = build_strip_mesh(mp, length, width);
    FemModel model(strip, p, MPI_COMM_SELF);
    model.prescribe_velocity([](double x, double) { return x < 1e-6; }, 0, piston);
    // Mass-weighted mean x-velocity of the cells whose centroid lies within 1 l0 of a station,
    // from the cell kinematics gathered once per step.
    std::vector<double> mass;
    std::vector<Vec2> position, velocity;
    const auto station_speed = [&](double xs) {
      double m = 0, mv = 0;
      for (std::size_t c = 0; c < strip.n_cells(); ++c)
        if (std::abs(strip.centroid[c].x - xs) < 1.0) m += mass[c], mv += mass[c] * velocity[c].x;
      return mv / m;
    };
    double arrival[2] = {-1, -1};
    double previous[2] = {0, 0};
    const double stations[2] = {station_1, station_2};
    const double t_limit = 3.0 * length;
    while (arrival[1] < 0) {
      model.step();
      if (model.time() > t_limit)
        throw std::runtime_error(fmt::format(
            "fem wave probe (strip seed {}): the front never reached the far station (mean x-velocities {:.3g}, {:.3g} "
            "of the piston's {:.3g}; dt {:.3g})",
            mp.seed, previous[0], previous[1], piston, model.dt()));
      model.cell_kinematics(mass, position, velocity);
      for (int k = 0; k < 2; ++k) {
        if (arrival[k] >= 0) continue;
        const double v = station_speed(stations[k]);
        if (v >= 0.5 * piston) {
          // Linear interpolation between the last two steps.
          const double frac = (0.5 * piston - previous[k]) / (v - previous[k]);
          arrival[k] = model.time() - model.dt() + frac * model.dt();
        }
        previous[k] = v;
      }
    }
    sum += (station_2 - station_1) / (arrival[1] - arrival[0]);
  }
  return sum / n_strips;
}

void ensure_mpi_initialized() {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_MULTIPLE, &provided);
  if (provided < MPI_THREAD_MULTIPLE) throw std::runtime_error("the MPI library does not support MPI_THREAD_MULTIPLE");
  std::atexit([] {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
  });
}

double cached_fem_wave_speed(const FemParameters& p, const MeshParameters& lattice, bool* from_cache) {
  // Everything the probe depends on, printed exactly; the leading tag is bumped whenever the
  // model's numerics change.
  // The probe's interfaces are welded: the law's part of the key is WeldedLaw::cache_key().
  const std::string key = fmt::format(
      "fem-v2 rho={} E={} nu={} plane={} strain={} {} epe={} min_edge={} lattice={} disorder={} "
      "min_area={}",
      p.density, p.elastic.young_modulus, p.elastic.poisson_ratio,
      p.elastic.plane_stress ? "stress" : "strain",
      p.elastic.strain == StrainMeasure::small ? "small" : "green_lagrange",
      WeldedLaw(p.cohesive).cache_key(), p.elements_per_edge, p.min_edge,
      lattice.lattice == LatticeType::poisson ? "poisson" : "vectorizable", lattice.disorder,
      lattice.min_area);
  return cached_value(key, [&] { return measure_fem_wave_speed(p, lattice); }, from_cache);
}

}  // namespace ringfrag::fem
