// Shared main of the unit tests: MPI is initialised once for all of them, so that tests of
// collective code (HDF5 files, ghost exchange) can run under mpirun as well as alone.
#include <gtest/gtest.h>
#include <mpi.h>

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  int result = RUN_ALL_TESTS();
  // A failure on any rank fails the run on every rank.
  MPI_Allreduce(MPI_IN_PLACE, &result, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return result;
}
