// SPDX-License-Identifier: GPL-3.0-or-later
// The entry of libringfrag-fem.so (fem_solver.hpp).
#include "ringfrag/fem/fem_solver.hpp"

#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/fem/fem_material.hpp"
#include "ringfrag/fem/fem_run.hpp"

namespace {

ringfrag::MaterialModel material(const ringfrag::Config& c, ringfrag::Communicator communicator) {
  using namespace ringfrag;
  return fem::fem_material_model(
      fem::fem_parameters_from_config(c),
      communicator == Communicator::world ? MPI_COMM_WORLD : MPI_COMM_SELF);
}

double wave_speed(const ringfrag::Config& c) {
  using namespace ringfrag;
  return fem::cached_fem_wave_speed(fem::fem_parameters_from_config(c),
                                    MeshParameters::from_config(c));
}

}  // namespace

extern "C" const ringfrag::fem::FemSolver* ringfrag_fem_solver() {
  static const ringfrag::fem::FemSolver entry{ringfrag::fem::FemSolver::version,
                                              &ringfrag::fem::run_fem, &material, &wave_speed};
  return &entry;
}
