// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh generation throughput in cells per second (lattice + CGAL Voronoi + ring cut).
// Usage: bench_mesh [R] [thickness] [repeats]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "ringfrag/common/ring_mesh.hpp"

int main(int argc, char** argv) {
  ringfrag::MeshParameters p;
  p.outer_radius = argc > 1 ? std::atof(argv[1]) : 120.0;
  p.thickness = argc > 2 ? std::atof(argv[2]) : 1.0;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 5;
  double best = 1e30;
  std::size_t cells = 0;
  for (int r = 0; r < repeats; ++r) {
    p.seed = static_cast<std::uint64_t>(r + 1);
    const auto t0 = std::chrono::steady_clock::now();
    const ringfrag::RingMesh mesh = ringfrag::build_ring_mesh(p);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, s);
    cells = mesh.n_cells();
  }
  std::printf("bench_mesh R=%g thickness=%g: %zu cells, best of %d: %.4f s, %.3e cells/s\n",
              p.outer_radius, p.thickness, cells, repeats, best, static_cast<double>(cells) / best);
  return 0;
}
