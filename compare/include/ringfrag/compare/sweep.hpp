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
#include "ringfrag/compare/sweep_plan.hpp"

namespace ringfrag::compare {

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
