// SPDX-License-Identifier: GPL-3.0-or-later
// Throughput of the DEM beam kernels in fixed units: beam-steps/s for one force step
// (compute_beam_forces + gather_beam_forces + apply_breaking, no beam over the threshold) and,
// for reference, each part alone and the Gear predictor–corrector in dof-steps/s.
//
// Networks: the shared Voronoi meshes (vectorizable random lattice, seed 1) of a thin ring,
// R = 120 with ΔR/R = 0.05 (≈ 13 400 beams), and of the full disc R = 120 (≈ 136 000 beams),
// in a uniformly stretched (ε = 10⁻³) and slightly perturbed state, no beam over the threshold.
//
// Each figure is the best of 5 short windows (robust against other jobs on the machine).
// Usage: bench_beam_kernel [seconds per measurement, default 1]
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/dem/beam_law.hpp"
#include "ringfrag/dem/gear_integrator.hpp"

namespace {

using ringfrag::dem::BeamSet;

/// Seconds per call: the best of 5 windows of budget_s/5 each (the least disturbed by other
/// work on the machine), after a warm-up call.
template <class F>
double seconds_per_call(F&& call, double budget_s) {
  call();
  using clock = std::chrono::steady_clock;
  double best = 1e300;
  for (int window = 0; window < 5; ++window) {
    long calls = 0;
    const auto start = clock::now();
    double elapsed = 0.0;
    do {
      for (int k = 0; k < 10; ++k) call();
      calls += 10;
      elapsed = std::chrono::duration<double>(clock::now() - start).count();
    } while (elapsed < 0.2 * budget_s);
    best = std::min(best, elapsed / static_cast<double>(calls));
  }
  return best;
}

void run_case(const char* name, double thickness, double budget_s) {
  ringfrag::MeshParameters mesh_parameters;
  mesh_parameters.outer_radius = 120.0;
  mesh_parameters.thickness = thickness;
  mesh_parameters.seed = 1;
  const ringfrag::RingMesh mesh = ringfrag::build_ring_mesh(mesh_parameters);
  const std::size_t n_bodies = mesh.n_cells();
  const std::size_t n_beams = mesh.n_links();
  BeamSet beams = ringfrag::dem::build_beam_set(mesh, {});
  // A deformed state well inside the breaking threshold.
  std::mt19937_64 engine(11);
  std::uniform_real_distribution<double> wiggle(-1e-4, 1e-4);
  std::vector<double> x(n_bodies), y(n_bodies), phi(n_bodies);
  for (std::size_t k = 0; k < n_bodies; ++k) {
    x[k] = 1.001 * mesh.centroid[k].x + wiggle(engine);
    y[k] = 1.001 * mesh.centroid[k].y + wiggle(engine);
    phi[k] = 10.0 * wiggle(engine);
  }
  std::vector<double> fx(n_bodies), fy(n_bodies), torque(n_bodies);
  std::vector<double> acceleration(3 * n_bodies, 0.0), zero(3 * n_bodies, 0.0);
  ringfrag::dem::GearIntegrator6 gear(3 * n_bodies, 0.01);
  gear.initialize(zero.data(), zero.data(), nullptr);
  double dissipated = 0.0;

  std::printf("%s: %zu bodies, %zu beams\n", name, n_bodies, n_beams);
  for (const int threads : {1, 2}) {
    omp_set_num_threads(threads);
    const double t_forces = seconds_per_call(
        [&] { ringfrag::dem::compute_beam_forces(beams, x.data(), y.data(), phi.data()); },
        budget_s);
    const double t_gather = seconds_per_call(
        [&] { ringfrag::dem::gather_beam_forces(beams, fx.data(), fy.data(), torque.data()); },
        budget_s);
    const double t_step = seconds_per_call(
        [&] {
          ringfrag::dem::compute_beam_forces(beams, x.data(), y.data(), phi.data());
          ringfrag::dem::gather_beam_forces(beams, fx.data(), fy.data(), torque.data());
          ringfrag::dem::apply_breaking(beams, dissipated, nullptr);
        },
        budget_s);
    const double t_gear = seconds_per_call(
        [&] {
          gear.predict();
          gear.correct(acceleration.data());
        },
        budget_s);
    const double beams_d = static_cast<double>(n_beams);
    std::printf(
        "  threads %d: beam step %8.2f Mbeam-steps/s (%6.2f ns/beam)  | forces %8.2f  gather "
        "%8.2f Mbeam-steps/s | Gear %8.2f Mdof-steps/s\n",
        threads, beams_d / t_step * 1e-6, t_step / beams_d * 1e9, beams_d / t_forces * 1e-6,
        beams_d / t_gather * 1e-6, static_cast<double>(3 * n_bodies) / t_gear * 1e-6);
  }
  if (beams.n_intact != n_beams)
    std::printf("  (unexpected: %zu beams broke)\n", n_beams - beams.n_intact);
}

}  // namespace

int main(int argc, char** argv) {
  const double budget_s = argc > 1 ? std::atof(argv[1]) : 1.0;
  const char* isa = "baseline";
#if defined(__x86_64__) && defined(__GNUC__)
  isa = __builtin_cpu_supports("avx512f") ? "avx512f"
        : __builtin_cpu_supports("avx2")  ? "avx2"
                                          : "baseline";
#endif
  std::printf(
      "bench_beam_kernel: OpenMP max threads %d, %.2f s per measurement, beam kernel "
      "clone %s\n",
      omp_get_max_threads(), budget_s, isa);
  run_case("thin ring R=120, dR/R=0.05", 0.05, budget_s);
  run_case("disc R=120", 1.0, budget_s);
  return 0;
}
