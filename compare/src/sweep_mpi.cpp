// SPDX-License-Identifier: GPL-3.0-or-later
// The MPI layer of the sweep (MPI itself is started by the program under a launcher): rank 0
// answers work requests from a coordinator thread that polls (MPI_Iprobe + a short sleep) instead
// of blocking in MPI_Recv, because a blocking receive spins and would steal a core from the runs.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <thread>

#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/interruption.hpp"
#include "ringfrag/common/mpi_process.hpp"
#include "ringfrag/compare/sweep.hpp"

#ifdef RINGFRAG_HAVE_MPI
#include <mpi.h>
#endif

namespace ringfrag::compare {

bool launched_under_mpi() {
  return mpi_launch_size() > 1;
}

#ifdef RINGFRAG_HAVE_MPI

namespace {

constexpr int kRequest = 11;
constexpr int kReply = 12;

/// An error as it crosses the ranks: the exit status it ends the command with, and for a
/// ConfigError its key and reason (else the message).
struct SharedError {
  int status = 1;
  std::string key;
  std::string text;
};

SharedError share(const std::exception_ptr& failure) {
  SharedError shared{exit_status(failure), "", "unknown error"};
  try {
    std::rethrow_exception(failure);
  } catch (const ConfigError& e) {
    shared.key = e.key();
    shared.text = e.reason();
  } catch (const std::exception& e) {
    shared.text = e.what();
  } catch (...) {
  }
  return shared;
}

[[noreturn]] void rethrow_shared(const SharedError& e, int from_rank) {
  if (e.status == 2) throw ConfigError(e.key, e.text);
  if (e.status == 130) throw RunInterrupted(e.text);
  throw std::runtime_error(
      from_rank == 0 ? e.text : e.text + " (on rank " + std::to_string(from_rank) + ")");
}

/// SweepOptions::agree over MPI_COMM_WORLD.
void agree_over_ranks(const std::exception_ptr& failure, int rank, int size) {
  int first = failure ? rank : size;
  MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (first == size) return;
  SharedError e;
  if (rank == first) e = share(failure);
  int header[3] = {e.status, static_cast<int>(e.key.size()), static_cast<int>(e.text.size())};
  MPI_Bcast(header, 3, MPI_INT, first, MPI_COMM_WORLD);
  e.status = header[0];
  e.key.resize(static_cast<std::size_t>(header[1]));
  e.text.resize(static_cast<std::size_t>(header[2]));
  MPI_Bcast(e.key.data(), header[1], MPI_CHAR, first, MPI_COMM_WORLD);
  MPI_Bcast(e.text.data(), header[2], MPI_CHAR, first, MPI_COMM_WORLD);
  if (rank == 0 && first == 0) std::rethrow_exception(failure);
  if (rank == 0) rethrow_shared(e, first);
  throw FailedOnAnotherRank(e.status);
}

}  // namespace

int run_sweep_mpi(const Config& config, const std::string& dir, const MethodRegistry& methods,
                  SweepOptions options) {
  int provided = 0;
  MPI_Query_thread(&provided);
  if (provided < MPI_THREAD_MULTIPLE)
    throw std::runtime_error(
        "the MPI library does not support MPI_THREAD_MULTIPLE, which the sweep needs");
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);

  std::atomic<long> counter{0};
  std::atomic<long> total{-1};
  std::thread coordinator;
  std::atomic<bool> coordinator_started{false};

  options.rank = rank;
  options.n_ranks = size;
  options.barrier = [] { MPI_Barrier(MPI_COMM_WORLD); };
  options.agree = [rank, size](const std::exception_ptr& failure) {
    agree_over_ranks(failure, rank, size);
  };
  bool set_up = true;  // until the set-up is agreed, an error is every rank's: no abort
  options.started = [&set_up] { set_up = false; };
  if (rank == 0) {
    options.next_index = [&](long n_pending) {
      if (!coordinator_started.exchange(true)) {
        total = n_pending;
        coordinator = std::thread([&, size] {
          int finished_ranks = 0;
          while (finished_ranks < size - 1) {
            int flag = 0;
            MPI_Status status;
            MPI_Iprobe(MPI_ANY_SOURCE, kRequest, MPI_COMM_WORLD, &flag, &status);
            if (!flag) {
              // Interrupted: every rank got the signal (mpirun forwards it) and asks no more.
              if (interruption_requested()) break;
              std::this_thread::sleep_for(std::chrono::milliseconds(5));
              continue;
            }
            int dummy = 0;
            MPI_Recv(&dummy, 1, MPI_INT, status.MPI_SOURCE, kRequest, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE);
            long k = counter.fetch_add(1);
            if (k >= total) {
              k = -1;
              ++finished_ranks;
            }
            MPI_Send(&k, 1, MPI_LONG, status.MPI_SOURCE, kReply, MPI_COMM_WORLD);
          }
        });
      }
      const long k = counter.fetch_add(1);
      return k < n_pending ? k : -1;
    };
    options.finish = [&] {
      if (!coordinator_started.exchange(true)) {
        // Rank 0 had nothing to do: still serve the others until they are done.
        total = 0;
        int finished_ranks = 0;
        while (finished_ranks < size - 1) {
          int dummy = 0;
          MPI_Status status;
          MPI_Recv(&dummy, 1, MPI_INT, MPI_ANY_SOURCE, kRequest, MPI_COMM_WORLD, &status);
          const long k = -1;
          ++finished_ranks;
          MPI_Send(&k, 1, MPI_LONG, status.MPI_SOURCE, kReply, MPI_COMM_WORLD);
        }
      }
      if (coordinator.joinable()) coordinator.join();
      // Ready for the next pass of the sweep (a refinement round): every other rank has had its
      // −1, and none asks again before the barrier that follows this.
      counter = 0;
      total = -1;
      coordinator_started = false;
    };
  } else {
    options.next_index = [](long) {
      int dummy = 0;
      long k = -1;
      MPI_Send(&dummy, 1, MPI_INT, 0, kRequest, MPI_COMM_WORLD);
      MPI_Recv(&k, 1, MPI_LONG, 0, kReply, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      return k;
    };
  }
  // A failed run does not get here (run_sweep journals it and goes on); what does stops the
  // campaign on every rank. In the set-up every rank has the agreed error (SweepOptions::agree)
  // and ends normally with it; later only this rank has it: it says why (nobody else can), then
  // ends every rank with the status the error has without MPI.
  try {
    run_sweep(config, dir, methods, options);
  } catch (...) {
    const SharedError e = share(std::current_exception());
    // A signal reaches every rank (mpirun forwards it): each stops its runs and ends with 130,
    // rank 0 saying so, no abort. (An interruption of this rank alone is no signal: aborted.)
    if (set_up || (e.status == 130 && interruption_requested())) {
      if (coordinator.joinable()) coordinator.join();
      throw;
    }
    if (coordinator.joinable()) coordinator.detach();
    const std::string where = size > 1 ? " on rank " + std::to_string(rank) : "";
    if (e.status == 2)
      std::fprintf(stderr, "ringfrag: error%s: %s: %s\n", where.c_str(), e.key.c_str(),
                   e.text.c_str());
    else if (e.status == 130)
      std::fprintf(stderr, "\nringfrag%s: %s\n", where.c_str(), e.text.c_str());
    else
      std::fprintf(stderr, "ringfrag: failed%s: %s\n", where.c_str(), e.text.c_str());
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, e.status);
  }
  return rank;
}

#else

int run_sweep_mpi(const Config&, const std::string&, const MethodRegistry&, SweepOptions) {
  throw std::runtime_error("ringfrag was built without MPI (RINGFRAG_MPI=OFF)");
}

#endif

}  // namespace ringfrag::compare
