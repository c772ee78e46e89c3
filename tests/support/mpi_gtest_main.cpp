// SPDX-License-Identifier: GPL-3.0-or-later
// GoogleTest main for tests of MPI code: MPI is initialised around the tests (a single
// process is a world of one; under mpirun every rank runs every test).
#include <gtest/gtest.h>
#include <mpi.h>

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  const int status = RUN_ALL_TESTS();
  MPI_Finalize();
  return status;
}
