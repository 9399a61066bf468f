// GoogleTest main for the Cosserat suites: PETSc (and MPI) initialised once around all tests.
// PETSc options for the tests can be given on the command line after the GoogleTest flags.
#include <gtest/gtest.h>
#include <petscsys.h>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (PetscInitialize(&argc, &argv, nullptr, nullptr) != 0) return 1;
  const int result = RUN_ALL_TESTS();
  if (PetscFinalize() != 0) return 1;
  return result;
}
