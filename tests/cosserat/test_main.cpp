// GoogleTest main for the Cosserat suites: PETSc (and MPI) initialised once around all tests.
// PETSc options for the tests can be given on the command line after the GoogleTest flags.
#include <gtest/gtest.h>
#include <petscsys.h>

#include "common/mpi_leak_pause.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  {
    const gouge::LeakCheckPause pause;  // OpenMPI's own allocations (common/mpi_leak_pause.h)
    if (PetscInitialize(&argc, &argv, nullptr, nullptr) != 0) return 1;
  }
  const int result = RUN_ALL_TESTS();
  const gouge::LeakCheckPause pause;
  if (PetscFinalize() != 0) return 1;
  return result;
}
