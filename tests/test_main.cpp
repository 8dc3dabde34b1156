// The test program's entry: GoogleTest, unless this process is a solver rank that a test's
// hypre solver started (HypreOptions::ranks > 1).
#include <gtest/gtest.h>

#include "isph/ppe/hypre_solver.hpp"

int main(int argc, char** argv) {
  if (isph::is_solver_worker(argc, argv)) return isph::run_solver_worker();
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
