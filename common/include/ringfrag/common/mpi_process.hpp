// SPDX-License-Identifier: GPL-3.0-or-later
// MPI for this process, started when it is first needed (docs/architecture.md, "MPI"): at once
// when an MPI launcher (mpirun, srun) started the process, otherwise by the first call of
// ensure_mpi() — the campaign commands call it before they start their threads, the FEM solver
// and the PETSc solve before they are opened. A command that needs no MPI (--version, config,
// mesh, dem, analyze, plot) does not pay MPI's start (about 0.3 s with Open MPI) and is a world of
// one. In a build without MPI every function here is the world of one.
#pragma once

namespace ringfrag {

/// The world size an MPI launcher announced in the environment (Open MPI's
/// OMPI_COMM_WORLD_SIZE, PMI_SIZE, PMIX_SIZE); 0 when none did (or the build has no MPI).
int mpi_launch_size();
/// This process's rank as the launcher announced it (OMPI_COMM_WORLD_RANK, PMI_RANK, PMIX_RANK);
/// 0 when none did. Needs no MPI call, so a thread may ask it while MPI is busy or stuck.
int mpi_launch_rank();

/// Starts MPI (MPI_THREAD_MULTIPLE) unless it is started already (by this function or by a
/// program's own main); thread-safe. Call it on the main thread where a command may need MPI,
/// before it starts threads: MPI is finalised by the thread that started it. Throws
/// std::runtime_error if MPI was finalised already.
void ensure_mpi();

/// Ends MPI if it was started and is not finalised yet (at the end of main).
void finish_mpi();

/// This process's rank in MPI_COMM_WORLD: 0 while MPI is not started.
int world_rank();
/// Processes in MPI_COMM_WORLD: 1 while MPI is not started.
int world_size();

}  // namespace ringfrag
