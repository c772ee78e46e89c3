// SPDX-License-Identifier: GPL-3.0-or-later
// Campaigns (SPEC §6): the grid thickness × normalised rate × realisation, run by one method
// through one run interface, spread over threads or MPI ranks with dynamic load balancing,
// resumable, with results in one HDF5 store. Layout of the store: docs/campaigns.md.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"

namespace ringfrag::compare {

/// sweep.method, sweep.thicknesses, sweep.strain_rates, sweep.realizations, sweep.seed,
/// sweep.workers, sweep.store_interval.
void declare_sweep_parameters(ParameterRegistry& registry);

/// One run of the grid.
struct SweepPoint {
  std::size_t run_id = 0;
  std::size_t thickness_index = 0, rate_index = 0, realization = 0;
  double thickness = 0, rate = 0;  ///< ΔR/R and the normalised rate ε̇R/v_e
  std::uint64_t seed = 0;          ///< lattice.seed and beam.threshold_seed of the run
};

/// What a run hands back to the campaign.
struct RunRecord {
  SweepPoint point;
  nlohmann::json summary;                  ///< the method's per-run summary
  std::vector<double> fragment_mass;       ///< every fragment's mass
  std::vector<std::int8_t> fragment_type;  ///< FragmentType as an integer (0 spanning … 3 bulk)
  std::vector<std::uint8_t> fragment_powder;
  double mean_cell_mass = 0;               ///< total mass / number of cells
  double wall_time_s = 0;                  ///< of the run (kept out of `summary`: machine-dependent)
};

struct SweepPlan {
  std::string method;
  std::vector<double> thicknesses, rates;  ///< both ascending
  std::size_t realizations = 0;
  std::uint64_t base_seed = 1;
  std::vector<SweepPoint> points;  ///< run_id = (thickness_index · n_rates + rate_index) · n_real + realization

  static SweepPlan from_config(const Config& config);
  /// The configuration of one run: the campaign's with ring.thickness, load.strain_rate,
  /// lattice.seed = beam.threshold_seed = base seed + realization (the same lattices at every
  /// grid point: common random numbers), one thread, no snapshots.
  Config run_config(const Config& campaign, const SweepPoint& point) const;
};

/// A method's run function (SPEC §6: one interface for DEM and FEM).
using RunMethod = std::function<RunRecord(const Config& run_config, const SweepPoint& point)>;
/// "dem" (and, once it exists, "fem"); throws ConfigError("sweep.method", …) otherwise.
RunMethod method_by_name(const std::string& name);

/// Every finished run found in DIR: the journals journal.<rank>.jsonl (each line one run,
/// appended and fsync'ed when the run ends; a line cut short by a kill is ignored).
std::map<std::size_t, RunRecord> read_journals(const std::string& dir);

/// Writes DIR/store.h5 atomically from the finished runs, in run_id order.
void write_store(const std::string& path, const SweepPlan& plan, const std::map<std::size_t, RunRecord>& runs);
/// Reads the runs back from a store.
std::map<std::size_t, RunRecord> read_store(const std::string& path);

/// How the sweep is spread. Without MPI: `workers` threads on this process. With MPI
/// (run_sweep_mpi) one worker per rank, fed by rank 0.
struct SweepOptions {
  bool progress = false;
  int rank = 0;
  int n_ranks = 1;
  /// Hands out indices into the list of pending runs (n_pending long) until it returns −1.
  /// Empty: a thread-safe local counter.
  std::function<long(long n_pending)> next_index;
  /// Called once by every rank when its own work is done (rank 0 stops handing out work).
  std::function<void(void)> finish;
  /// Returns when every rank has reached it.
  std::function<void(void)> barrier;
};

/// Runs what is missing in DIR (creating it, or refusing it if it holds a sweep with another
/// configuration), then — on rank 0 — writes store.h5 and the analysis products. Returns the
/// campaign summary (rank 0) or an empty object.
nlohmann::json run_sweep(const Config& config, const std::string& dir, SweepOptions options);

/// True when this process was started by mpirun with more than one rank and ringfrag was
/// built with MPI.
bool launched_under_mpi();
/// run_sweep over MPI_COMM_WORLD: MPI initialised here (thread support: multiple), rank 0 hands
/// out the runs one at a time to whoever asks (dynamic load balancing) and works itself; each
/// rank appends to its own journal; rank 0 writes the store and the analysis.
nlohmann::json run_sweep_mpi(const Config& config, const std::string& dir, bool progress);

}  // namespace ringfrag::compare
