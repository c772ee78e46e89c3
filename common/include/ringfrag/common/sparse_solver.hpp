// SPDX-License-Identifier: GPL-3.0-or-later
// The static linear solve of the material probe (common/material_probe.hpp): K u = f for a
// symmetric positive (semi-)definite stiffness with prescribed displacements, through PETSc —
// conjugate gradients preconditioned by PETSc's smoothed-aggregation algebraic multigrid (GAMG)
// with the rigid-body modes as its near null space, in parallel over the ranks of a
// communicator. The PETSc solve is a plugin (libringfrag-petsc.so, common/plugin.hpp) opened on
// the first solve, so that commands without a static solve do not load PETSc. Builds without
// PETSc (RINGFRAG_HAVE_PETSC undefined: no MPI) solve the same system with Eigen's sparse
// Cholesky factorisation on one process.
//
// Why a wrapper of our own: the two methods assemble their stiffness from different
// discretisations (beams with rotations, triangles with interface springs) into the same
// triplet form; the boundary conditions, the solve, its checks and the reactions are here once.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "ringfrag/common/run_output.hpp"

namespace ringfrag {

struct MatrixEntry {
  std::size_t row = 0, column = 0;
  double value = 0;
};

/// A linear static problem in global numbering. Every rank holds the whole description except
/// `entries`, which are this rank's share (entries of one position on several ranks are added)
/// — or, with `replicated_entries`, all of them on every rank (a model that is not shared out
/// over ranks: the solver then takes rank 0's).
struct LinearSystem {
  std::size_t n_dofs = 0;
  /// DoFs per node, contiguous (2: x, y; 3: x, y, φ); the multigrid aggregates by node.
  int block_size = 1;
  std::vector<MatrixEntry> entries;
  bool replicated_entries = false;
  /// Prescribed displacement per DoF; NaN where the DoF is free.
  std::vector<double> prescribed;
  /// External force per DoF (free DoFs); empty = none.
  std::vector<double> force;
  /// The rigid-body modes (2D: x and y translation, rotation), each n_dofs long; empty = none.
  std::vector<std::vector<double>> rigid_body_modes;
};

struct LinearSolverOptions {
  double relative_tolerance = 1e-10;  ///< of the preconditioned residual
  int max_iterations = 5000;
};

struct LinearSolution {
  std::vector<double> displacement;  ///< every DoF (prescribed ones included), on every rank
  std::vector<double> reaction;  ///< K u − f at every DoF: the support forces where prescribed
  int iterations = 0;            ///< Krylov iterations (0 for the direct fallback)
  double relative_residual = 0;  ///< ‖f − K u‖ / ‖f − K u₀‖ over the free DoFs
  std::string solver;            ///< e.g. "PETSc CG + GAMG (2 ranks)"
};

/// Solves the system; collective over `communicator` (with PETSc; the fallback ignores it and
/// solves on each process). Throws std::runtime_error when the solve does not converge.
LinearSolution solve_linear_system(const LinearSystem& system,
                                   Communicator communicator = Communicator::world,
                                   const LinearSolverOptions& options = {});

/// True when this build solves through PETSc.
bool linear_solver_is_parallel();

/// Throws std::invalid_argument when the system's parts do not fit together (a prescribed value
/// or force per DoF, whole blocks, entries inside the matrix).
void check_linear_system(const LinearSystem& system);

/// The shift added to every diagonal entry: a relative 1e-12 of the largest diagonal entry, which
/// pins a free DoF that no entry couples (a cell held by nothing) without changing any other
/// displacement measurably.
double linear_system_regularisation(const std::vector<MatrixEntry>& entries);

/// The entry of the PETSc plugin (its extern "C" ringfrag_parallel_linear_solver()).
struct ParallelLinearSolver {
  static constexpr int version = 1;
  int interface_version = version;
  LinearSolution (*solve)(const LinearSystem&, Communicator, const LinearSolverOptions&) = nullptr;
};

}  // namespace ringfrag
