// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/sparse_solver.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#ifdef RINGFRAG_HAVE_PETSC
#include "ringfrag/common/plugin.hpp"
#else
#include <Eigen/Sparse>
#endif

namespace ringfrag {

void check_linear_system(const LinearSystem& s) {
  if (s.prescribed.size() != s.n_dofs)
    throw std::invalid_argument("linear system: one prescribed value (or NaN) per DoF");
  if (!s.force.empty() && s.force.size() != s.n_dofs)
    throw std::invalid_argument("linear system: one force per DoF");
  if (s.block_size < 1 || s.n_dofs % static_cast<std::size_t>(s.block_size) != 0)
    throw std::invalid_argument("linear system: the DoFs are not whole blocks");
  for (const auto& e : s.entries)
    if (e.row >= s.n_dofs || e.column >= s.n_dofs)
      throw std::invalid_argument("linear system: an entry lies outside the matrix");
}

double linear_system_regularisation(const std::vector<MatrixEntry>& entries) {
  double largest = 0;
  for (const auto& e : entries)
    if (e.row == e.column) largest = std::max(largest, std::abs(e.value));
  return 1e-12 * largest;
}

#ifndef RINGFRAG_HAVE_PETSC
namespace {

/// The system solved by a sparse LDLT factorisation on this process (builds without PETSc).
LinearSolution solve_directly(const LinearSystem& system) {
  const std::size_t n = system.n_dofs;
  std::vector<int> free_index(n, -1);
  int n_free = 0;
  for (std::size_t d = 0; d < n; ++d)
    if (std::isnan(system.prescribed[d])) free_index[d] = n_free++;
  std::vector<double> u(n, 0.0);
  for (std::size_t d = 0; d < n; ++d)
    if (free_index[d] < 0) u[d] = system.prescribed[d];
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n_free);
  for (std::size_t d = 0; d < n; ++d)
    if (free_index[d] >= 0 && !system.force.empty()) rhs[free_index[d]] = system.force[d];
  std::vector<Eigen::Triplet<double>> triplets;
  for (const auto& e : system.entries) {
    const int r = free_index[e.row], c = free_index[e.column];
    if (r < 0) continue;
    if (c >= 0)
      triplets.emplace_back(r, c, e.value);
    else
      rhs[r] -= e.value * u[e.column];
  }
  const double shift = linear_system_regularisation(system.entries);
  for (int d = 0; d < n_free; ++d) triplets.emplace_back(d, d, shift);
  Eigen::SparseMatrix<double> A(n_free, n_free);
  A.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
  if (solver.info() != Eigen::Success)
    throw std::runtime_error(
        fmt::format("static solve of {} DoFs: the factorisation failed", system.n_dofs));
  const Eigen::VectorXd x = solver.solve(rhs);
  for (std::size_t d = 0; d < n; ++d)
    if (free_index[d] >= 0) u[d] = x[free_index[d]];

  LinearSolution out;
  out.solver = "Eigen sparse LDLT (1 process)";
  out.displacement = u;
  out.reaction.assign(n, 0.0);
  for (const auto& e : system.entries) out.reaction[e.row] += e.value * u[e.column];
  for (std::size_t d = 0; d < n; ++d)
    if (!system.force.empty()) out.reaction[d] -= system.force[d];
  const double rhs_norm = rhs.norm();
  out.relative_residual = rhs_norm > 0 ? (A * x - rhs).norm() / rhs_norm : 0.0;
  return out;
}

}  // namespace
#endif

bool linear_solver_is_parallel() {
#ifdef RINGFRAG_HAVE_PETSC
  return true;
#else
  return false;
#endif
}

LinearSolution solve_linear_system(const LinearSystem& system, Communicator communicator,
                                   const LinearSolverOptions& options) {
  check_linear_system(system);
#ifdef RINGFRAG_HAVE_PETSC
  return plugin_entry<ParallelLinearSolver>("petsc", "ringfrag_parallel_linear_solver")
      .solve(system, communicator, options);
#else
  (void)communicator, (void)options;
  return solve_directly(system);
#endif
}

}  // namespace ringfrag
