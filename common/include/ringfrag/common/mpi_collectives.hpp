// SPDX-License-Identifier: GPL-3.0-or-later
// The few MPI patterns a method spread over ranks uses (the FEM today), named once: run set-up work
// on rank 0 and end every rank with its error, broadcast a vector or a string, and the scalar
// reductions of the observers and the time step. Everything here is collective over `comm`.
#pragma once

// Needs MPI: built into ringfrag_common when MPI is found (common/CMakeLists.txt).

#include <mpi.h>

#include <functional>
#include <string>
#include <vector>

namespace ringfrag {

/// Runs `work` on rank 0 of `comm`; an exception there is re-thrown on every rank (the same
/// ConfigError, RunInterrupted or InstabilityError, else a runtime_error with its message), so
/// that a bad input or a stop ends all ranks with one line and the status rank 0 alone would
/// have ended with, instead of leaving the others waiting in a collective. Collective.
void run_on_root(MPI_Comm comm, const std::function<void()>& work);

/// `value` summed over the ranks of `comm` (every rank gets the sum). Collective.
double sum_over_ranks(double value, MPI_Comm comm);

/// The largest `value` over the ranks of `comm` (every rank gets it). Collective.
double max_over_ranks(double value, MPI_Comm comm);

/// Rank 0's `v` on every rank of `comm` (bytewise: T must be trivially copyable). Collective.
template <class T>
void broadcast_vector(std::vector<T>& v, MPI_Comm comm) {
  unsigned long long n = v.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, comm);
  v.resize(static_cast<std::size_t>(n));
  if (n > 0) MPI_Bcast(v.data(), static_cast<int>(n * sizeof(T)), MPI_BYTE, 0, comm);
}

/// Rank 0's `text` on every rank of `comm`. Collective.
void broadcast_string(std::string& text, MPI_Comm comm);

}  // namespace ringfrag
