// SPDX-License-Identifier: GPL-3.0-or-later
// The MPI patterns of mpi_collectives.hpp, apart from the models so that a model holds physics
// and bookkeeping, not communication patterns.
#include "ringfrag/common/mpi_collectives.hpp"

#include <exception>
#include <stdexcept>

#include "ringfrag/common/errors.hpp"

namespace ringfrag {

void broadcast_string(std::string& text, MPI_Comm comm) {
  std::vector<char> chars(text.begin(), text.end());
  broadcast_vector(chars, comm);
  text.assign(chars.begin(), chars.end());
}

void run_on_root(MPI_Comm comm, const std::function<void()>& work) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  // The kind of error travels with its message, so that every rank ends as rank 0 would have
  // alone: a stop during the work (a probe polls the flag) is still RunInterrupted, status 130.
  enum Kind : int { fine = 0, config = 1, interrupted = 2, instability = 3, other = 4 };
  int kind = fine;
  std::string key, message;
  if (rank == 0) {
    try {
      work();
    } catch (const ConfigError& e) {
      kind = config;
      key = e.key();
      message = std::string(e.what()).substr(key.size() + 2);
    } catch (const RunInterrupted& e) {
      kind = interrupted;
      message = e.what();
    } catch (const InstabilityError& e) {
      kind = instability;
      message = e.what();
    } catch (const std::exception& e) {
      kind = other;
      message = e.what();
    }
  }
  MPI_Bcast(&kind, 1, MPI_INT, 0, comm);
  if (kind == fine) return;
  broadcast_string(key, comm);
  broadcast_string(message, comm);
  switch (kind) {
    case config:
      throw ConfigError(key, message);
    case interrupted:
      throw RunInterrupted(message);
    case instability:
      throw InstabilityError(message);
    default:
      throw std::runtime_error(message);
  }
}

double sum_over_ranks(double value, MPI_Comm comm) {
  MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_DOUBLE, MPI_SUM, comm);
  return value;
}

double max_over_ranks(double value, MPI_Comm comm) {
  MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_DOUBLE, MPI_MAX, comm);
  return value;
}

}  // namespace ringfrag
