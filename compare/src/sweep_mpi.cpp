// SPDX-License-Identifier: GPL-3.0-or-later
// The MPI layer of the sweep (MPI itself is initialised once, by the program's main): rank 0
// answers work requests from a coordinator thread that polls (MPI_Iprobe + a short sleep) instead
// of blocking in MPI_Recv, because a blocking receive spins and would steal a core from the runs.
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <thread>

#include "ringfrag/compare/sweep.hpp"

#ifdef RINGFRAG_HAVE_MPI
#include <mpi.h>
#endif

namespace ringfrag::compare {

bool launched_under_mpi() {
#ifdef RINGFRAG_HAVE_MPI
  for (const char* variable : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    if (const char* v = std::getenv(variable)) return std::atoi(v) > 1;
  }
#endif
  return false;
}

#ifdef RINGFRAG_HAVE_MPI

namespace {

constexpr int kRequest = 11;
constexpr int kReply = 12;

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
  // campaign on every rank.
  try {
    run_sweep(config, dir, methods, options);
  } catch (...) {
    if (coordinator.joinable()) coordinator.detach();
    MPI_Abort(MPI_COMM_WORLD, 1);
    throw;
  }
  return rank;
}

#else

int run_sweep_mpi(const Config&, const std::string&, const MethodRegistry&, SweepOptions) {
  throw std::runtime_error("ringfrag was built without MPI (RINGFRAG_MPI=OFF)");
}

#endif

}  // namespace ringfrag::compare
