// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/sparse_solver.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#ifdef RINGFRAG_HAVE_PETSC
#include <petscksp.h>

#include <mutex>
#else
#include <Eigen/Sparse>
#endif

namespace ringfrag {

namespace {

void check_system(const LinearSystem& s) {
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

/// A free DoF that no entry couples (a cell held by nothing) would make the matrix singular: a
/// relative 1e-12 on the diagonal pins it without changing any other displacement measurably.
double regularisation(const std::vector<MatrixEntry>& entries) {
  double largest = 0;
  for (const auto& e : entries)
    if (e.row == e.column) largest = std::max(largest, std::abs(e.value));
  return 1e-12 * largest;
}

}  // namespace

#ifdef RINGFRAG_HAVE_PETSC

namespace {

void check(PetscErrorCode code, const char* what) {
  if (code != 0) throw std::runtime_error(fmt::format("PETSc: {} failed (error {})", what, code));
}

/// PETSc is initialised once per process, on top of the MPI that main started (or, in a test
/// program without MPI, starting MPI itself); it is never finalised, since MPI_Finalize may
/// already have run when static destructors do.
void ensure_petsc() {
  static std::once_flag once;
  std::call_once(once, [] {
    PetscBool initialised = PETSC_FALSE;
    check(PetscInitialized(&initialised), "PetscInitialized");
    if (initialised) return;
    // PETSc's own signal handlers would take SIGINT/SIGTERM from the program's (a run that is
    // told to stop ends cleanly, app/registry.cpp).
    check(PetscOptionsSetValue(nullptr, "-no_signal_handler", nullptr), "PetscOptionsSetValue");
    check(PetscInitializeNoArguments(), "PetscInitialize");
  });
}

/// Largest global reduction of a double over the communicator.
double global_max(MPI_Comm comm, double v) {
  double out = v;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MAX, comm);
  return out;
}

/// The whole of a distributed vector on every rank.
std::vector<double> gather_to_all(Vec v) {
  VecScatter scatter;
  Vec all;
  check(VecScatterCreateToAll(v, &scatter, &all), "VecScatterCreateToAll");
  check(VecScatterBegin(scatter, v, all, INSERT_VALUES, SCATTER_FORWARD), "VecScatterBegin");
  check(VecScatterEnd(scatter, v, all, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
  PetscInt n = 0;
  check(VecGetSize(all, &n), "VecGetSize");
  const PetscScalar* a = nullptr;
  check(VecGetArrayRead(all, &a), "VecGetArrayRead");
  std::vector<double> out(a, a + n);
  check(VecRestoreArrayRead(all, &a), "VecRestoreArrayRead");
  VecScatterDestroy(&scatter);
  VecDestroy(&all);
  return out;
}

/// Sets the owned part of v from a global array.
void set_owned(Vec v, const std::vector<double>& values) {
  PetscInt begin = 0, end = 0;
  check(VecGetOwnershipRange(v, &begin, &end), "VecGetOwnershipRange");
  PetscScalar* a = nullptr;
  check(VecGetArray(v, &a), "VecGetArray");
  for (PetscInt i = begin; i < end; ++i) a[i - begin] = values[static_cast<std::size_t>(i)];
  check(VecRestoreArray(v, &a), "VecRestoreArray");
}

/// Orthonormalises the modes (modified Gram–Schmidt; the same on every rank).
std::vector<std::vector<double>> orthonormal(std::vector<std::vector<double>> modes) {
  std::vector<std::vector<double>> out;
  for (auto& m : modes) {
    for (const auto& q : out) {
      double dot = 0;
      for (std::size_t i = 0; i < m.size(); ++i) dot += m[i] * q[i];
      for (std::size_t i = 0; i < m.size(); ++i) m[i] -= dot * q[i];
    }
    double norm = 0;
    for (const double x : m) norm += x * x;
    norm = std::sqrt(norm);
    if (norm == 0) continue;
    for (double& x : m) x /= norm;
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace

bool linear_solver_is_parallel() {
  return true;
}

LinearSolution solve_linear_system(const LinearSystem& system, Communicator communicator,
                                   const LinearSolverOptions& options) {
  check_system(system);
  ensure_petsc();
  MPI_Comm comm = communicator == Communicator::world ? PETSC_COMM_WORLD : PETSC_COMM_SELF;
  int rank = 0, n_ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &n_ranks);
  const auto n = static_cast<PetscInt>(system.n_dofs);

  // The matrix from this rank's triplets (PETSc adds duplicates and sends off-rank rows).
  const double shift = global_max(comm, regularisation(system.entries));
  std::vector<PetscInt> rows, columns;
  std::vector<PetscScalar> values;
  const bool mine = rank == 0 || !system.replicated_entries;
  const std::size_t n_entries =
      (mine ? system.entries.size() : 0) + (rank == 0 ? system.n_dofs : 0);
  rows.reserve(n_entries), columns.reserve(n_entries), values.reserve(n_entries);
  for (const auto& e : system.entries) {
    if (!mine) break;
    rows.push_back(static_cast<PetscInt>(e.row));
    columns.push_back(static_cast<PetscInt>(e.column));
    values.push_back(e.value);
  }
  if (rank == 0)
    for (PetscInt d = 0; d < n; ++d)
      rows.push_back(d), columns.push_back(d), values.push_back(shift);

  Mat K = nullptr, A = nullptr;
  check(MatCreate(comm, &K), "MatCreate");
  check(MatSetSizes(K, PETSC_DECIDE, PETSC_DECIDE, n, n), "MatSetSizes");
  check(MatSetBlockSize(K, system.block_size), "MatSetBlockSize");
  check(MatSetType(K, MATAIJ), "MatSetType");
  check(
      MatSetPreallocationCOO(K, static_cast<PetscCount>(rows.size()), rows.data(), columns.data()),
      "MatSetPreallocationCOO");
  check(MatSetValuesCOO(K, values.data(), ADD_VALUES), "MatSetValuesCOO");
  check(MatSetOption(K, MAT_SYMMETRIC, PETSC_TRUE), "MatSetOption");
  check(MatDuplicate(K, MAT_COPY_VALUES, &A), "MatDuplicate");

  Vec x = nullptr, b = nullptr, r = nullptr;
  check(MatCreateVecs(K, &x, &b), "MatCreateVecs");
  check(VecDuplicate(b, &r), "VecDuplicate");
  std::vector<double> u0(system.n_dofs, 0.0), f(system.n_dofs, 0.0);
  std::vector<PetscInt> fixed;
  PetscInt begin = 0, end = 0;
  check(VecGetOwnershipRange(x, &begin, &end), "VecGetOwnershipRange");
  for (std::size_t d = 0; d < system.n_dofs; ++d) {
    if (!std::isnan(system.prescribed[d])) {
      u0[d] = system.prescribed[d];
      const auto row = static_cast<PetscInt>(d);
      if (row >= begin && row < end) fixed.push_back(row);
    } else if (!system.force.empty()) {
      f[d] = system.force[d];
    }
  }
  set_owned(x, u0);
  set_owned(b, f);
  // K_ff u_f = f_f − K_fp u_p, with the prescribed rows and columns replaced by the identity.
  check(MatZeroRowsColumns(A, static_cast<PetscInt>(fixed.size()), fixed.data(), 1.0, x, b),
        "MatZeroRowsColumns");

  if (!system.rigid_body_modes.empty()) {
    const auto modes = orthonormal(system.rigid_body_modes);
    std::vector<Vec> vectors(modes.size());
    for (std::size_t m = 0; m < modes.size(); ++m) {
      check(VecDuplicate(x, &vectors[m]), "VecDuplicate");
      set_owned(vectors[m], modes[m]);
    }
    MatNullSpace space = nullptr;
    check(MatNullSpaceCreate(comm, PETSC_FALSE, static_cast<PetscInt>(vectors.size()),
                             vectors.data(), &space),
          "MatNullSpaceCreate");
    check(MatSetNearNullSpace(A, space), "MatSetNearNullSpace");
    MatNullSpaceDestroy(&space);
    for (auto& v : vectors) VecDestroy(&v);
  }

  KSP ksp = nullptr;
  PC pc = nullptr;
  check(KSPCreate(comm, &ksp), "KSPCreate");
  check(KSPSetOperators(ksp, A, A), "KSPSetOperators");
  check(KSPSetType(ksp, KSPCG), "KSPSetType");
  check(KSPGetPC(ksp, &pc), "KSPGetPC");
  check(PCSetType(pc, PCGAMG), "PCSetType");
  check(KSPSetTolerances(ksp, options.relative_tolerance, 1e-300, PETSC_DEFAULT,
                         options.max_iterations),
        "KSPSetTolerances");
  check(KSPSetInitialGuessNonzero(ksp, PETSC_TRUE), "KSPSetInitialGuessNonzero");
  check(KSPSolve(ksp, b, x), "KSPSolve");
  KSPConvergedReason reason;
  check(KSPGetConvergedReason(ksp, &reason), "KSPGetConvergedReason");
  PetscInt iterations = 0;
  check(KSPGetIterationNumber(ksp, &iterations), "KSPGetIterationNumber");

  LinearSolution out;
  out.iterations = static_cast<int>(iterations);
  out.solver = fmt::format("PETSc CG + GAMG ({} rank{})", n_ranks, n_ranks == 1 ? "" : "s");
  // The true residual of the constrained system, relative to its right-hand side.
  PetscReal residual = 0, rhs_norm = 0;
  check(MatMult(A, x, r), "MatMult");
  check(VecAXPY(r, -1.0, b), "VecAXPY");
  check(VecNorm(r, NORM_2, &residual), "VecNorm");
  check(VecNorm(b, NORM_2, &rhs_norm), "VecNorm");
  out.relative_residual = rhs_norm > 0 ? residual / rhs_norm : residual;
  out.displacement = gather_to_all(x);
  // Reactions from the unconstrained matrix: K u − f.
  Vec ku = nullptr;
  check(VecDuplicate(x, &ku), "VecDuplicate");
  check(MatMult(K, x, ku), "MatMult");
  out.reaction = gather_to_all(ku);
  for (std::size_t d = 0; d < system.n_dofs; ++d) out.reaction[d] -= f[d];

  VecDestroy(&ku);
  KSPDestroy(&ksp);
  VecDestroy(&x), VecDestroy(&b), VecDestroy(&r);
  MatDestroy(&A), MatDestroy(&K);
  if (reason < 0)
    throw std::runtime_error(
        fmt::format("static solve of {} DoFs did not converge: {} after {} iterations (relative "
                    "residual {:.2e})",
                    system.n_dofs, KSPConvergedReasons[reason], iterations, out.relative_residual));
  return out;
}

#else  // without PETSc: a direct solve on this process

bool linear_solver_is_parallel() {
  return false;
}

LinearSolution solve_linear_system(const LinearSystem& system, Communicator,
                                   const LinearSolverOptions&) {
  check_system(system);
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
  const double shift = regularisation(system.entries);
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

#endif

}  // namespace ringfrag
