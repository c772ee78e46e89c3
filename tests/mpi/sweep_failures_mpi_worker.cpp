// SPDX-License-Identifier: GPL-3.0-or-later
// `sweep_failures_mpi_worker DIR [--retry-failed]`, started by tests/unit/test_sweep_failures.cpp
// under mpirun: the campaign of that test's grid over MPI ranks (run_sweep_mpi), with the DEM under
// its own name failing (InstabilityError) at every run of rate 0.05, unless --retry-failed is given
// (then nothing fails). Prints the rank's failures of this session, one line each.
#include <mpi.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "ringfrag/app/program_parameters.hpp"
#include "ringfrag/common/errors.hpp"
#include "ringfrag/compare/sweep.hpp"
#include "ringfrag/dem/dem_method.hpp"

using namespace ringfrag;

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_MULTIPLE, &provided);
  if (argc < 2) return 2;
  const bool retry_failed = argc > 2 && std::strcmp(argv[2], "--retry-failed") == 0;
  Method method = dem::dem_method();
  method.run = [run = method.run, retry_failed](const Config& config, const RunControl& control) {
    if (!retry_failed && config.real("load.strain_rate") == 0.05)
      throw InstabilityError("instability at step 7 (t = 0.1): NaN velocity at body 3");
    return run(config, control);
  };
  MethodRegistry methods;
  methods.add(method);
  const ParameterRegistry parameters = ringfrag::app::program_parameters(methods);
  const Config config =
      load_config(parameters, std::nullopt,
                  {"ring.R=10", "sweep.thicknesses=[0.3]", "sweep.strain_rates=[0.05,2]",
                   "sweep.realizations=2", "run.t_max=3", "run.t_min=0"});
  compare::SweepOptions options;
  options.retry_failed = retry_failed;
  int status = 0;
  try {
    compare::run_sweep_mpi(config, argv[1], methods, options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sweep_failures_mpi_worker: %s\n", e.what());
    status = 1;
  }
  MPI_Finalize();
  return status;
}
