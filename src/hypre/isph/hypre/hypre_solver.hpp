#pragma once
// The PPE solved with hypre: BoomerAMG preconditioning a Krylov method that does not need a
// symmetric matrix (BiCGSTAB or GMRES), on one MPI rank (MPI_COMM_SELF) or, with
// HypreOptions::ranks > 1, on worker processes this program starts for it.
#include <memory>
#include <string>
#include <type_traits>

#include "isph/core/params.hpp"
#include "isph/ppe/linear_solver.hpp"

namespace isph {

// Initialises MPI (singleton, no mpirun needed) and hypre once per process; registers
// MPI_Finalize with atexit when it was this call that initialised MPI. Safe to call often.
void ensure_hypre_initialised();

struct HypreOptions {
  Krylov krylov = Krylov::bicgstab;
  double tolerance = 1e-8;  // ||b - Ax|| / ||b||
  int max_iterations = 2000;
  // Keep the AMG hierarchy of an earlier system of the same size and numbering as the
  // preconditioner while it pays: the rule, in iterations, is AmgReuse (isph/hypre/amg_reuse.hpp).
  // setup_iterations is what one setup costs, in iterations (measured in docs/performance.md).
  bool reuse_setup = true;
  double reuse_factor = 3.0;
  int setup_iterations = 8;
  int gmres_restart = 20;
  // BoomerAMG (see docs/performance.md for the measurements behind these defaults).
  double strong_threshold = 0.25;
  int coarsen_type = 10;      // HMIS
  int interp_type = 6;        // extended+i
  int p_max_elements = 4;     // interpolation truncation
  int aggressive_levels = 0;  // levels of aggressive coarsening (cheaper setup, more iterations)
  // Setup reuse applies at every size. At 1e6 rows a kept hierarchy takes 4-15 iterations
  // instead of 4-6, and still saves 15 % of the step (docs/performance.md, third round; with
  // the free-surface flags toggling, before that round, it took 11-22 and was restricted to
  // small systems). Systems below small_rows rows use small_strong_threshold and
  // small_aggressive_levels instead: there the setup, not the iterations, dominates. On the
  // Lee dam break (3,900 rows) 0.5 and one aggressive level cut the setup ~10x and the solve
  // ~2x against 0.25 and none; at 1e6 rows they take 20 iterations instead of 4-5
  // (docs/performance.md).
  int small_rows = 200000;
  double small_strong_threshold = 0.5;
  int small_aggressive_levels = 1;
  // MPI ranks of the solve: 1 solves in this process; more spawns ranks - 1 workers (this
  // program started again, see isph/hypre/solver_ranks.hpp) that each take a share of the
  // rows. Debian's hypre has no OpenMP, so this is how the solve uses more than one core.
  int ranks = 1;
};
static_assert(std::is_trivially_copyable_v<HypreOptions>, "sent to the solver ranks as bytes");

// Throws std::runtime_error when hypre cannot be initialised. With options.ranks > 1 the
// workers start with the solver's start() or its first solve, not here.
std::unique_ptr<LinearSolver> make_hypre_solver(const HypreOptions& options);

// "hypre-boomeramg-bicgstab", with " on N MPI ranks" when options.ranks > 1.
std::string hypre_solver_name(const HypreOptions& options);

}  // namespace isph
