// SPDX-License-Identifier: GPL-3.0-or-later
// Whole-step DEM throughput (predict, beam forces, contact search and forces, correct,
// breaking) in polygon-steps/s and beam-steps/s, on 1 and 2 threads, for the thin ring
// R = 120, ΔR/R = 0.05 and the full disc R = 120, plus the memory the model holds per cell.
// Usage: bench_dem [steps_thin] [steps_disc]
#include <malloc.h>
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/dem/dem_model.hpp"

using namespace ringfrag;

namespace {

/// Heap bytes in use (glibc's allocator statistics, mmapped blocks included): unlike the
/// resident set, it does not depend on which freed pages the allocator happens to reuse.
double heap_in_use() {
  const struct mallinfo2 info = mallinfo2();
  return static_cast<double>(info.uordblks + info.hblkhd);
}

void run_case(const char* name, double thickness, int steps) {
  MeshParameters p;
  p.outer_radius = 120;
  p.thickness = thickness;
  const RingMesh mesh = build_ring_mesh(p);
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    const double before = heap_in_use();
    dem::DemModel model(mesh, dem::ModelParameters{});
    // A moderate explosion (normalised rate ≈ 0.01): beams strain and start to break, the
    // contact machinery runs on every step.
    model.set_radial_velocity_uniform(0.01 * 0.925);
    model.advance(50);  // warm-up; the contact lists now exist
    const double bytes_per_cell = (heap_in_use() - before) / static_cast<double>(mesh.n_cells());
    const auto t0 = std::chrono::steady_clock::now();
    model.advance(static_cast<std::size_t>(steps));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf(
        "%-28s threads=%d cells=%zu beams=%zu steps=%d: %.3e polygon-steps/s, %.3e beam-steps/s, "
        "model memory %.0f B/cell\n",
        name, threads, mesh.n_cells(), model.beams().size(), steps,
        static_cast<double>(mesh.n_cells()) * steps / s,
        static_cast<double>(model.beams().size()) * steps / s, bytes_per_cell);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int steps_thin = argc > 1 ? std::atoi(argv[1]) : 4000;
  const int steps_disc = argc > 2 ? std::atoi(argv[2]) : 400;
  run_case("ring R=120 thickness=0.05", 0.05, steps_thin);
  run_case("disc R=120 thickness=1", 1.0, steps_disc);
  return 0;
}
