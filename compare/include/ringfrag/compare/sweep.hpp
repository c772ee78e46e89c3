// SPDX-License-Identifier: GPL-3.0-or-later
// Campaigns (docs/campaigns.md): the grid thickness × normalised rate × realisation, run by one
// registered method (common/method.hpp) through its one run interface, spread over threads or MPI
// ranks with dynamic load balancing, resumable, with results in one HDF5 store
// (campaign_store.hpp). The campaign knows no method by name, and does not analyse (the command
// does: analysis.hpp).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/compare/campaign_store.hpp"

namespace ringfrag::compare {

/// sweep.method (one of `method_names`), sweep.thicknesses, sweep.strain_rates,
/// sweep.realizations, sweep.seed, sweep.workers, sweep.store_interval, sweep.retry_halved_step,
/// sweep.keep_states, sweep.refine, sweep.rate_resolution, sweep.refine_max_rounds,
/// analysis.tau_min_mass, analysis.rate_bootstrap_samples.
void declare_sweep_parameters(ParameterRegistry& registry,
                              const std::vector<std::string>& method_names);

/// Every parameter a program with these methods reads: the shared mesh, load and run keys, each
/// method's own, the campaign's, the analysis's and the comparison's (comparison.hpp) — each
/// declared once.
ParameterRegistry campaign_parameter_registry(const MethodRegistry& methods);

/// A rate added to one thickness by the refinement (sweep.refine, refinement.hpp).
struct AddedRate {
  double rate = 0;               ///< normalised, between two rates run before at that thickness
  std::size_t round = 0;         ///< 1 for the first round after the grid
  std::size_t first_run_id = 0;  ///< its realisation z is run first_run_id + z
};

struct SweepPlan {
  std::string method;
  std::vector<double> thicknesses, rates;  ///< both ascending; `rates` is the grid's
  std::size_t realizations = 0;
  std::uint64_t base_seed = 1;
  /// The grid's runs first: run_id = (thickness_index · n_rates + rate_index) · n_real +
  /// realization; then the refinement's, round by round (add_rates).
  std::vector<SweepPoint> points;
  /// sweep.refine, sweep.rate_resolution, sweep.refine_max_rounds.
  bool refine = false;
  double rate_resolution = 1.15;
  std::size_t refine_max_rounds = 0;
  /// Refinement rounds in the plan, and the rates they added: [thickness index], in the order
  /// added. Derived from finished runs (refinement.hpp: extend_refinement), never configured.
  std::size_t rounds = 0;
  std::vector<std::vector<AddedRate>> added;
  /// sweep.keep_states as indices into `rates`, ascending: realisation 0 at these rates keeps its
  /// final state (at every thickness).
  std::vector<std::size_t> kept_rate_indices;
  /// The campaign's identity as a hash (campaign_id; empty when unknown: a campaign recorded
  /// before campaigns had one). Journal lines and stores of another campaign are not read into
  /// this plan's campaign (read_journals, read_store's callers).
  std::string campaign_id;

  /// Throws ConfigError naming the key for grids that are not ascending and for a
  /// sweep.keep_states rate that is not one of sweep.strain_rates.
  static SweepPlan from_config(const Config& config);
  /// The run keeps its final state in DIR/states (kept_state_path); never a refinement's run.
  bool keeps_state(const SweepPoint& point) const;
  /// Runs of the grid (the first points).
  std::size_t grid_runs() const { return thicknesses.size() * rates.size() * realizations; }
  /// Rates of thickness t, grid and added: rate index q < rates.size() is the grid's rates[q],
  /// q = rates.size() + k the k-th added one.
  std::size_t n_rates(std::size_t t) const { return rates.size() + added_at(t).size(); }
  /// added[t], or none when `added` is shorter (a plan made by hand, without refinement).
  const std::vector<AddedRate>& added_at(std::size_t t) const;
  double rate(std::size_t t, std::size_t q) const;
  /// The refinement round that added rate index q of thickness t (0: the grid).
  std::size_t round(std::size_t t, std::size_t q) const;
  /// The run of realisation z at rate index q of thickness t.
  std::size_t run_id(std::size_t t, std::size_t q, std::size_t z) const;
  /// The rate indices of thickness t in ascending order of their rates.
  std::vector<std::size_t> rate_order(std::size_t t) const;
  /// Appends round `rounds + 1`: new_rates[t] (ascending, none already a rate of t) at
  /// thickness t, every realisation of the grid (the same seeds), thickness-major.
  void add_rates(const std::vector<std::vector<double>>& new_rates);
  /// The configuration of one run: the campaign's with ring.thickness, load.strain_rate,
  /// lattice.seed = beam.threshold_seed = base seed + realization (the same lattices at every
  /// grid point: common random numbers), one thread, no snapshots.
  Config run_config(const Config& campaign, const SweepPoint& point) const;
};

/// How the sweep is spread. Without MPI: `workers` threads on this process. With MPI
/// (run_sweep_mpi) one worker per rank, fed by rank 0.
struct SweepOptions {
  bool progress = false;  ///< a progress line on stderr (a terminal)
  /// Without `progress`: a plain progress line every this many seconds of wall time, at the end
  /// of a run (a batch job's log; run.log_interval); 0: none.
  double log_interval_s = 0;
  /// Runs again the runs that failed in an earlier session (they count as done otherwise). Not a
  /// key of the configuration: it does not change what the campaign is.
  bool retry_failed = false;
  int rank = 0;
  int n_ranks = 1;
  /// Hands out indices into the list of pending runs (n_pending long) until it returns −1.
  /// Empty: a thread-safe local counter.
  std::function<long(long n_pending)> next_index;
  /// Called once by every rank when its own work is done (rank 0 stops handing out work).
  std::function<void(void)> finish;
  /// Returns when every rank has reached it.
  std::function<void(void)> barrier;
  /// Collective: every rank passes what stopped its set-up (null if nothing) and every rank
  /// leaves with the same outcome — returns if no rank failed; else rank 0 throws the error of
  /// the lowest failing rank (so that rank 0 says it, once) and the others FailedOnAnotherRank.
  /// Empty: rethrows `failure` if there is one.
  std::function<void(std::exception_ptr failure)> agree;
  /// Called by every rank when the set-up is agreed and the runs begin.
  std::function<void(void)> started;
};

/// What a sweep did (rank 0; the other ranks see only their own share).
struct SweepOutcome {
  std::size_t runs_planned = 0;
  std::size_t runs_finished_before = 0;
  std::size_t runs_failed_before = 0;  ///< failed earlier and not retried now
  std::size_t runs_this_session = 0;   ///< started in this session (by every rank)
  std::size_t runs_failed = 0;         ///< every failed run known after the sweep (rank 0)
  std::vector<FailedRun> failures_this_session;  ///< of this rank, in the order they ended
};

/// The identity of the campaign of `prepared` (its configuration after method.prepare_campaign):
/// every parameter that can change a result — all but the method's keys_without_effect,
/// sweep.workers, sweep.store_interval, sweep.keep_states, analysis.* and compare.* — with its
/// value.
CampaignIdentity campaign_identity(const Config& prepared, const Method& method);

/// Runs what is missing in DIR with the method sweep.method of `methods` (creating DIR, or
/// refusing it while another process writes it (its DirectoryLock), or if it holds a sweep with
/// another identity: the journals' header lines, and sweep.toml; a journal line that is not a valid
/// record of the plan is reported, one warning line per journal on stderr, and its run is done
/// again); on rank 0 then writes store.h5 and timing.json. A run that throws InstabilityError or
/// another std::exception is journalled as failed and the sweep goes on (with
/// sweep.retry_halved_step it is first retried once at half the method's time-step safety factor);
/// a ConfigError or RunInterrupted stops the sweep and is rethrown.
SweepOutcome run_sweep(const Config& config, const std::string& dir, const MethodRegistry& methods,
                       SweepOptions options);

/// True when this process was started by mpirun with more than one rank and ringfrag was
/// built with MPI.
bool launched_under_mpi();
/// run_sweep over MPI_COMM_WORLD (MPI started by the program under a launcher, with
/// MPI_THREAD_MULTIPLE): rank 0 hands out the runs one at a time to whoever asks (dynamic load
/// balancing) and works itself; each rank appends to its own journal (its failed runs too); rank 0
/// writes the store. Of `options`, progress and retry_failed are used (the rest is set here).
/// Returns the rank.
int run_sweep_mpi(const Config& config, const std::string& dir, const MethodRegistry& methods,
                  SweepOptions options);

}  // namespace ringfrag::compare
