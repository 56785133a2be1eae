// GoogleTest main with MPI and hypre initialised once for the whole suite, and floating-point
// traps on in every test: an invalid operation (NaN from 0/0, sqrt of a negative), a division
// by zero or an overflow anywhere in isph's code, or in the libraries it calls, raises SIGFPE and
// fails the run instead of leaving a NaN for a later assertion to miss. The traps are set on
// every OpenMP thread (each thread has its own floating-point environment).
#include <fenv.h>
#include <gtest/gtest.h>
#include <omp.h>

#include "pressure/ppe_solver.hpp"

namespace {
constexpr int trapped_exceptions = FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW;

void set_traps_on_every_thread(bool on) {
#pragma omp parallel
  {
    feclearexcept(FE_ALL_EXCEPT);
    if (on) feenableexcept(trapped_exceptions);
    else fedisableexcept(FE_ALL_EXCEPT);
  }
  feclearexcept(FE_ALL_EXCEPT);
  if (on) feenableexcept(trapped_exceptions);
  else fedisableexcept(FE_ALL_EXCEPT);
}

class FloatingPointTraps : public ::testing::EmptyTestEventListener {
  void OnTestStart(const ::testing::TestInfo&) override { set_traps_on_every_thread(true); }
  void OnTestEnd(const ::testing::TestInfo&) override { set_traps_on_every_thread(false); }
};
}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  isph::ParallelEnvironment parallel(&argc, &argv);
  ::testing::UnitTest::GetInstance()->listeners().Append(new FloatingPointTraps);
  return RUN_ALL_TESTS();
}
