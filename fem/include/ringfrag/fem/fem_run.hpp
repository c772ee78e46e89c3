// SPDX-License-Identifier: GPL-3.0-or-later
// One FEM explosion from a resolved configuration: mesh, wave speed, loading, the shared time
// loop with the end-of-run rule, observation, fragments. Returns a RunResult; writing the files
// is the caller's, on rank 0 (common/run_files.hpp).
#pragma once

#include <mpi.h>

#include <string>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/common/run_output.hpp"
#include "ringfrag/common/run_result.hpp"
#include "ringfrag/fem/fem_model.hpp"
#include "ringfrag/fem/fem_parameters.hpp"

namespace ringfrag::fem {

/// Runs the explosion, collective over control.communicator (world: every rank of the launch;
/// self: this process alone, as in a campaign). Returns the same summary and fragments on every
/// rank; only rank 0's result holds the outputs for the run files. Throws ConfigError for bad
/// input, InstabilityError (with the step and node) for NaN/blow-up, RunInterrupted when stopped
/// (the request is combined over the ranks every 32 steps). MPI must be initialised.
RunResult run_fem(const Config& config, const RunControl& control = {});

/// The FEM wave speed by the protocol shared with the DEM (common/wave_probe.hpp), on welded
/// strips (elastic branch only): the piston drives the x-DoFs of the left edge's nodes. Serial
/// (MPI_COMM_SELF).
double measure_fem_wave_speed(const FemParameters& parameters, const MeshParameters& lattice,
                              int n_strips = 3);

/// measure_fem_wave_speed through the wave-speed cache (common/output_dir.hpp).
double cached_fem_wave_speed(const FemParameters& parameters, const MeshParameters& lattice,
                             bool* from_cache = nullptr);

}  // namespace ringfrag::fem
