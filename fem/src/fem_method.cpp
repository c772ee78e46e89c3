// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/fem/fem_method.hpp"

#include "ringfrag/common/mpi_process.hpp"
#include "ringfrag/common/plugin.hpp"
#include "ringfrag/fem/fem_parameters.hpp"
#include "ringfrag/fem/fem_solver.hpp"

namespace ringfrag::fem {

const FemSolver& fem_solver() {
  // deal.II's vectors need MPI, also on MPI_COMM_SELF (common/mpi_process.hpp).
  ensure_mpi();
  return plugin_entry<FemSolver>("fem", "ringfrag_fem_solver");
}

Method fem_method() {
  // The strip's wave speed is measured (or read from the cache) once for a whole campaign. Every
  // key of the FEM can change a result (the rank count of a run cannot: bit-identical fragments).
  // A failed campaign run may be retried with a smaller fem.dt_safety. The solver itself is
  // opened on the first run, measurement or wave speed (fem_solver.hpp).
  Method m;
  m.name = "fem";
  m.spreads_over_ranks = true;
  m.description =
      "one FEM explosion, also under mpirun (run.h5, run.xdmf, fragments.png, summary.json)";
  m.declare_parameters = declare_fem_parameters;
  m.prepare_campaign =
      measure_once("fem.wave_speed", [](const Config& c) { return fem_solver().wave_speed(c); });
  m.run = [](const Config& c, const RunControl& control) { return fem_solver().run(c, control); };
  m.scale_time_step = scale_parameter("fem.dt_safety");
  m.material = [](const Config& c, Communicator communicator) {
    return fem_solver().material(c, communicator);
  };
  // A calibration sets the bulk's E and ν (the interfaces' K stays: the sample's modulus,
  // interfaces included, is matched) and the cohesive σc and G_c.
  m.material_keys = {"fem.young_modulus", "fem.poisson_ratio", "cohesive.sigma_c",
                     "cohesive.G_c",      "fem.wave_speed",    "fem.calibration"};
  m.output_files = {"run.xdmf", "links.xdmf", "interfaces.xdmf"};  // fem_run.cpp: FemOutput
  return m;
}

}  // namespace ringfrag::fem
