// SPDX-License-Identifier: GPL-3.0-or-later
// The FEM's MPI helpers (mpi_helpers.hpp), apart from the model so that fem_model.cpp holds
// physics and bookkeeping, not communication patterns.
#include "ringfrag/fem/mpi_helpers.hpp"

#include <exception>
#include <stdexcept>

#include "ringfrag/common/errors.hpp"

namespace ringfrag::fem {

void broadcast_string(std::string& text, MPI_Comm comm) {
  std::vector<char> chars(text.begin(), text.end());
  broadcast_vector(chars, comm);
  text.assign(chars.begin(), chars.end());
}

void run_on_root(MPI_Comm comm, const std::function<void()>& work) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  int kind = 0;  // 0 fine, 1 ConfigError, 2 other error
  std::string key, message;
  if (rank == 0) {
    try {
      work();
    } catch (const ConfigError& e) {
      kind = 1;
      key = e.key();
      message = std::string(e.what()).substr(key.size() + 2);
    } catch (const std::exception& e) {
      kind = 2;
      message = e.what();
    }
  }
  MPI_Bcast(&kind, 1, MPI_INT, 0, comm);
  if (kind == 0) return;
  broadcast_string(key, comm);
  broadcast_string(message, comm);
  if (kind == 1) throw ConfigError(key, message);
  throw std::runtime_error(message);
}

double sum_over_ranks(double value, MPI_Comm comm) {
  MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_DOUBLE, MPI_SUM, comm);
  return value;
}

double max_over_ranks(double value, MPI_Comm comm) {
  MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_DOUBLE, MPI_MAX, comm);
  return value;
}

}  // namespace ringfrag::fem
