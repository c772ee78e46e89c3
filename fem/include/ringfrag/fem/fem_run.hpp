// SPDX-License-Identifier: GPL-3.0-or-later
// One FEM explosion from a resolved configuration: mesh, wave speed, loading, the time loop
// with the end-of-run rule shared with the DEM, progress, observation, and the outputs of
// docs/output.md (run.h5, run.xdmf, fragments.xdmf, fragments.png, summary.json).
// Collective over `communicator`: every rank calls it; rank 0 writes the files.
#pragma once

#include <mpi.h>

#include <csignal>
#include <nlohmann/json.hpp>
#include <string>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/common/run_output.hpp"
#include "ringfrag/fem/fem_model.hpp"
#include "ringfrag/fem/fem_parameters.hpp"

namespace ringfrag::fem {

/// fem.* and cohesive.*: the model's keys (declare_fem_model_parameters, fem_parameters.hpp)
/// and fem.wave_speed (the shared material.density, load.* and run.* keys come from
/// declare_run_parameters). The model parameters are read by fem_parameters_from_config.
void declare_fem_parameters(ParameterRegistry& registry);

struct FemRunOptions {
  bool progress = false;      ///< progress line on stderr (rank 0; the CLI sets it on a terminal)
  bool timing_table = true;   ///< per-section table on stdout at the end (rank 0)
  bool write_files = true;    ///< run.h5, run.xdmf, fragments.xdmf, fragments.png, summary.json
  FragmentAnalysis* fragments_out = nullptr;  ///< receives the final fragments (every rank)
  /// Polled (and combined over the ranks) every 32 steps; when it turns true the
  /// run stops with RunInterrupted and leaves no result files behind.
  const volatile std::sig_atomic_t* stop_requested = nullptr;
};

/// Runs the explosion and returns the summary (the same on every rank; written by rank 0 to
/// out_dir/summary.json). Throws ConfigError for bad input, InstabilityError (with the step
/// and node) for NaN/blow-up, RunInterrupted when stopped.
nlohmann::json run_fem(const Config& config, const std::string& out_dir, const FemRunOptions& options = {},
                       MPI_Comm communicator = MPI_COMM_WORLD);

/// The measurement protocol of the FEM wave speed — the DEM's (docs/dem.md): a piston drives
/// the left end of a 60 × 10 strip of the same lattice at 10⁻⁴ l0/t; the front's arrival at
/// x = 15 and x = 45 (mass-weighted mean x-velocity of the cells whose centroid lies within 1 l0 reaching half
/// the piston speed) gives v_e = 30 / (t₂ − t₁). Interfaces welded (elastic branch only).
/// Averaged over strips with seeds 1001, 1002, 1003. Serial (MPI_COMM_SELF).
double measure_fem_wave_speed(const FemParameters& parameters, const MeshParameters& lattice, int n_strips = 3);

/// Initialises MPI (thread support: multiple, so that several threads may each run a model on
/// MPI_COMM_SELF) unless it already is; it is finalised at exit. For callers such as a threaded
/// campaign that are not MPI programs themselves.
void ensure_mpi_initialized();

/// measure_fem_wave_speed through the wave-speed cache (common/output_dir.hpp).
double cached_fem_wave_speed(const FemParameters& parameters, const MeshParameters& lattice,
                             bool* from_cache = nullptr);

}  // namespace ringfrag::fem
