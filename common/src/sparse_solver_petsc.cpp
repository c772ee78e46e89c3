// SPDX-License-Identifier: GPL-3.0-or-later
// The PETSc solve of common/sparse_solver.hpp, a plugin of its own (libringfrag-petsc.so, opened
// on the first static solve: common/plugin.hpp): conjugate gradients preconditioned by GAMG with
// the rigid-body modes as its near null space, over the ranks of a communicator.
#include <fmt/format.h>
#include <petscksp.h>

#include <cmath>
#include <mutex>
#include <stdexcept>

#include "ringfrag/common/mpi_process.hpp"
#include "ringfrag/common/sparse_solver.hpp"

namespace ringfrag {

namespace {

void check(PetscErrorCode code, const char* what) {
  if (code != 0) throw std::runtime_error(fmt::format("PETSc: {} failed (error {})", what, code));
}

/// PETSc is initialised once per process, on top of MPI (started here if nothing has started it:
/// common/mpi_process.hpp); it is never finalised, since MPI_Finalize may already have run when
/// static destructors do.
void ensure_petsc() {
  static std::once_flag once;
  std::call_once(once, [] {
    ensure_mpi();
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

/// The stiffness matrix from this rank's triplets (PETSc adds duplicates and sends off-rank
/// rows), with the regularising shift on the diagonal.
Mat assemble_matrix(const LinearSystem& system, MPI_Comm comm, int rank) {
  const auto n = static_cast<PetscInt>(system.n_dofs);
  const double shift = global_max(comm, linear_system_regularisation(system.entries));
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

  Mat K = nullptr;
  check(MatCreate(comm, &K), "MatCreate");
  check(MatSetSizes(K, PETSC_DECIDE, PETSC_DECIDE, n, n), "MatSetSizes");
  check(MatSetBlockSize(K, system.block_size), "MatSetBlockSize");
  check(MatSetType(K, MATAIJ), "MatSetType");
  check(
      MatSetPreallocationCOO(K, static_cast<PetscCount>(rows.size()), rows.data(), columns.data()),
      "MatSetPreallocationCOO");
  check(MatSetValuesCOO(K, values.data(), ADD_VALUES), "MatSetValuesCOO");
  check(MatSetOption(K, MAT_SYMMETRIC, PETSC_TRUE), "MatSetOption");
  return K;
}

/// The rigid-body modes (orthonormalised) as the near null space of A, for GAMG; `like` is a
/// vector of A's layout.
void set_near_null_space(Mat A, Vec like, const std::vector<std::vector<double>>& rigid_body_modes,
                         MPI_Comm comm) {
  const auto modes = orthonormal(rigid_body_modes);
  std::vector<Vec> vectors(modes.size());
  for (std::size_t m = 0; m < modes.size(); ++m) {
    check(VecDuplicate(like, &vectors[m]), "VecDuplicate");
    set_owned(vectors[m], modes[m]);
  }
  MatNullSpace space = nullptr;
  check(MatNullSpaceCreate(comm, PETSC_FALSE, static_cast<PetscInt>(vectors.size()), vectors.data(),
                           &space),
        "MatNullSpaceCreate");
  check(MatSetNearNullSpace(A, space), "MatSetNearNullSpace");
  MatNullSpaceDestroy(&space);
  for (auto& v : vectors) VecDestroy(&v);
}

LinearSolution solve(const LinearSystem& system, Communicator communicator,
                     const LinearSolverOptions& options) {
  ensure_petsc();
  MPI_Comm comm = communicator == Communicator::world ? PETSC_COMM_WORLD : PETSC_COMM_SELF;
  int rank = 0, n_ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &n_ranks);

  Mat K = assemble_matrix(system, comm, rank), A = nullptr;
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

  if (!system.rigid_body_modes.empty()) set_near_null_space(A, x, system.rigid_body_modes, comm);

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

}  // namespace

}  // namespace ringfrag

extern "C" const ringfrag::ParallelLinearSolver* ringfrag_parallel_linear_solver() {
  static const ringfrag::ParallelLinearSolver entry{ringfrag::ParallelLinearSolver::version,
                                                    &ringfrag::solve};
  return &entry;
}
