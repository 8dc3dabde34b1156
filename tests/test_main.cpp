// The test program's entry: GoogleTest, unless this process is a solver rank that a test's
// hypre solver started (HypreOptions::ranks > 1).
#include <gtest/gtest.h>

#include "isph/hypre/solver_ranks.hpp"

int main(int argc, char** argv) {
  if (auto rc = isph::maybe_run_solver_worker(argc, argv)) return *rc;
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
