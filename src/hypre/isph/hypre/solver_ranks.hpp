#pragma once
// The hypre solve on several MPI ranks (HypreOptions::ranks > 1): the solving process
// (rank 0) starts ranks - 1 workers, this same program started again with
// --isph-solver-worker (MPI_Comm_spawn from a singleton, no mpirun needed), and hands each
// of them an even share of the rows of every system.
#include <memory>
#include <optional>

#include "isph/hypre/hypre_solver.hpp"
#include "isph/ppe/linear_solver.hpp"

namespace isph {

// Every program that may create a hypre solver with ranks > 1 starts main() with
//   if (auto rc = isph::maybe_run_solver_worker(argc, argv)) return *rc;
// so that the processes it spawns serve the solve instead of running the program. Returns
// the worker's exit code when this process is one, nothing otherwise. A worker ignores
// SIGINT: on a Ctrl-C the run it serves ends its step cleanly and then shuts it down.
std::optional<int> maybe_run_solver_worker(int argc, char** argv);

// The solver of make_hypre_solver for options.ranks > 1; the workers start with its start()
// or its first solve.
std::unique_ptr<LinearSolver> make_hypre_solver_on_ranks(const HypreOptions& options);

}  // namespace isph
