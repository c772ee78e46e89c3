// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/mpi_process.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#ifdef RINGFRAG_HAVE_MPI
#include <mpi.h>

#include <mutex>
#endif

namespace ringfrag {

int mpi_launch_rank() {
  for (const char* variable : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"}) {
    if (const char* v = std::getenv(variable)) return std::max(0, std::atoi(v));
  }
  return 0;
}

#ifdef RINGFRAG_HAVE_MPI

namespace {

bool started() {
  int initialised = 0, finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  return initialised && !finalised;
}

}  // namespace

int mpi_launch_size() {
  for (const char* variable : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    if (const char* v = std::getenv(variable)) {
      const int n = std::atoi(v);
      return n > 0 ? n : 1;
    }
  }
  return 0;
}

void ensure_mpi() {
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  int initialised = 0, finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  if (finalised) throw std::runtime_error("MPI is needed after it was finalised");
  if (initialised) return;
  int provided = 0;
  // Multiple: a threaded campaign runs one MPI_COMM_SELF model per thread, and the MPI sweep's
  // coordinator thread talks while its own run goes on.
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_MULTIPLE, &provided);
  // A program whose main does not end MPI (a test, a benchmark) still ends it at exit.
  std::atexit(finish_mpi);
}

void finish_mpi() {
  if (started()) MPI_Finalize();
}

int world_rank() {
  if (!started()) return 0;
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}

int world_size() {
  if (!started()) return 1;
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

#else

int mpi_launch_size() {
  return 0;
}
void ensure_mpi() {}
void finish_mpi() {}
int world_rank() {
  return 0;
}
int world_size() {
  return 1;
}

#endif

}  // namespace ringfrag
