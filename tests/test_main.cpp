// GoogleTest main with MPI and hypre initialised once for the whole suite.
#include <gtest/gtest.h>

#include "pressure/ppe_solver.hpp"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  isph::ParallelEnvironment parallel(&argc, &argv);
  return RUN_ALL_TESTS();
}
