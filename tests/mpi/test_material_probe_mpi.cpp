// SPDX-License-Identifier: GPL-3.0-or-later
// The static solves of the material probe through PETSc on 1 and 2 MPI ranks
// (tests/mpi/material_probe_mpi_worker.cpp under mpirun): the same DEM and FEM moduli.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

namespace {

std::string run_worker(int ranks) {
  const std::string command = "mpirun --oversubscribe --allow-run-as-root -np " +
                              std::to_string(ranks) + " " + RINGFRAG_MATERIAL_PROBE_MPI_WORKER +
                              " 2>/dev/null";
  std::string out;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char buffer[512];
    while (fgets(buffer, sizeof buffer, pipe)) out += buffer;
    pclose(pipe);
  }
  return out;
}

TEST(MaterialProbe, OneAndTwoRanksGiveTheSameModuli) {
  // The same strips solved by PETSc (CG + GAMG) on one and on two ranks: the moduli agree to
  // 1e-7 relative (the Krylov tolerance is 1e-10; the partitions change only the rounding and
  // the multigrid's aggregates).
  std::istringstream one(run_worker(1)), two(run_worker(2));
  std::cout << one.str() << two.str();
  for (int k = 0; k < 6; ++k) {
    double a = 0, b = 0;
    ASSERT_TRUE(one >> a) << "no output from the worker on 1 rank";
    ASSERT_TRUE(two >> b) << "no output from the worker on 2 ranks";
    EXPECT_NEAR(a, b, 1e-7 * std::abs(a)) << "value " << k;
  }
  std::string solver;
  std::getline(two, solver);
  EXPECT_NE(solver.find("2 ranks"), std::string::npos) << solver;
}

}  // namespace
