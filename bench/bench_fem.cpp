// SPDX-License-Identifier: GPL-3.0-or-later
// Whole-step FEM throughput in DoF-steps/s — update, ghost exchange, bulk forces, cohesive
// interfaces (damage update included), link bookkeeping — for the ring R = 60, ΔR/R = 0.1 at
// the default resolution, loaded at the default normalised rate (interfaces open during the
// measurement). Run it on 1 and on 2 ranks:
//   build/bench/bench_fem [steps] [R] [thickness] [bulk_law]
//   mpirun --oversubscribe -np 2 build/bench/bench_fem [steps] [R] [thickness] [bulk_law]
// (defaults 4000, 60, 0.1, neo_hookean; e.g. `bench_fem 200 120 1` for the reference disc,
// `bench_fem 4000 60 0.1 saint_venant_kirchhoff` for the other finite-strain law).
#include <malloc.h>
#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/fem/fem_model.hpp"

using namespace ringfrag;

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  const int steps = argc > 1 ? std::atoi(argv[1]) : 4000;
  MeshParameters mp;
  mp.outer_radius = argc > 2 ? std::atof(argv[2]) : 60.0;
  mp.thickness = argc > 3 ? std::atof(argv[3]) : 0.1;
  const RingMesh mesh = build_ring_mesh(mp);
  fem::FemParameters p;
  if (argc > 4) {
    const std::string law = argv[4];
    bool known = false;
    for (const auto l : {fem::BulkLaw::neo_hookean, fem::BulkLaw::saint_venant_kirchhoff,
                         fem::BulkLaw::small_strain})
      if (law == fem::to_string(l)) p.elastic.law = l, known = true;
    if (!known) {
      std::fprintf(stderr, "bench_fem: unknown bulk law %s\n", argv[4]);
      MPI_Finalize();
      return 2;
    }
  }
  const auto setup_start = std::chrono::steady_clock::now();
  fem::FemModel model(mesh, p, MPI_COMM_WORLD);
  // Default rate 0.004 R⁻¹ v_e with v_e ≈ 1: v0 = 0.004.
  model.set_radial_velocity_uniform(0.004);
  const double setup =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - setup_start).count();
  for (int k = 0; k < steps / 10; ++k) model.step();  // warm-up
  MPI_Barrier(MPI_COMM_WORLD);
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) model.step();
  MPI_Barrier(MPI_COMM_WORLD);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (rank == 0) {
    const double dof_steps = static_cast<double>(model.n_dofs()) * steps / seconds;
    std::printf(
        "bench_fem R=%g dR/R=%g elements_per_edge=%d: %zu cells, %zu elements, %zu DoFs, %zu "
        "interface "
        "points, %d rank(s)\n",
        mp.outer_radius, mp.thickness, p.elements_per_edge, mesh.n_cells(), model.n_elements(),
        model.n_dofs(), model.fem_mesh().points.size(), ranks);
    std::printf("  setup %.2f s; %d steps in %.3f s (dt %.4g); %zu links broken\n", setup, steps,
                seconds, model.dt(), model.n_links_broken());
    std::printf("  %.3g DoF-steps/s  (%.3g element-steps/s)\n", dof_steps,
                static_cast<double>(model.n_elements()) * steps / seconds);
    const struct mallinfo2 heap = mallinfo2();
    std::printf("  heap in use on rank 0: %.1f MB (%.2f KB per DoF)\n",
                static_cast<double>(heap.uordblks + heap.hblkhd) / 1e6,
                static_cast<double>(heap.uordblks + heap.hblkhd) / 1e3 /
                    static_cast<double>(model.n_dofs()));
    const auto& t = model.section_times();
    for (std::size_t s = 0; s < t.size(); ++s)
      std::printf("    %-9s %7.3f s (rank 0)\n", t.name(s).c_str(), t.seconds(s));
  }
  MPI_Finalize();
  return 0;
}
