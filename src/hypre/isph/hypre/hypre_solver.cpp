#include "isph/hypre/hypre_solver.hpp"

// hypre is built with MPI (and without OpenMP) on Debian. One rank solves on MPI_COMM_SELF, so
// a run under mpirun with several ranks still solves each rank's own system. With
// HypreOptions::ranks > 1 the solve is distributed over worker processes
// (isph/hypre/solver_ranks.hpp): that is how it uses more than one core.
#include <HYPRE_utilities.h>
#include <fmt/format.h>
#include <mpi.h>

#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "isph/cases/names.hpp"
#include "isph/hypre/amg_krylov.hpp"
#include "isph/hypre/parcsr.hpp"
#include "isph/hypre/solver_ranks.hpp"

namespace isph {

namespace {

void finalise_hypre_and_mpi() {
  HYPRE_Finalize();
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
}

// The solve in this process alone: all rows on MPI_COMM_SELF.
class HypreSolver final : public LinearSolver {
 public:
  explicit HypreSolver(const HypreOptions& o) : o_(o), part_(o, MPI_COMM_SELF) {}

  SolveReport solve(const SparseMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x) override {
    const int n = static_cast<int>(A.rows());
    if (auto zero = zero_rhs(b, x)) return *zero;
    if (x.size() != n) x = Eigen::VectorXd::Zero(n);
    const auto t0 = AmgKrylov::Clock::now();
    row_ends(A, ends_);
    return part_.solve(row_block(A, ends_, 0, n), b.data(), x.data(), &A, &b, t0);
  }
  std::string name() const override { return hypre_solver_name(o_); }
  void numbering_changed() override { part_.numbering_changed(); }

 private:
  HypreOptions o_;
  AmgKrylov part_;
  std::vector<int> ends_;  // row ends of the caller's matrix (it may be uncompressed)
};

}  // namespace

void ensure_hypre_initialised() {
  static std::once_flag once;
  std::call_once(once, [] {
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised) {
      // Singleton initialisation: works without mpirun. Only the calling thread uses MPI.
      // Solver ranks may outnumber the cores, and a worker that is just finishing must not
      // block the start of the next solver's (MPI_Comm_spawn counts slots).
      setenv("OMPI_MCA_rmaps_base_oversubscribe", "1", 0);
      int provided = 0;
      if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
        throw std::runtime_error("hypre solver: MPI_Init failed");
      HYPRE_Init();
      std::atexit(finalise_hypre_and_mpi);
    } else {
      HYPRE_Init();  // MPI belongs to the host program, which finalises it
    }
  });
}

std::unique_ptr<LinearSolver> make_hypre_solver(const HypreOptions& options) {
  if (options.ranks < 1) throw std::runtime_error("hypre solver: ranks must be at least 1");
  ensure_hypre_initialised();
  if (options.ranks > 1) return make_hypre_solver_on_ranks(options);
  return std::make_unique<HypreSolver>(options);
}

std::string hypre_solver_name(const HypreOptions& options) {
  std::string s = "hypre-boomeramg-" + to_string(options.krylov);
  if (options.ranks > 1) s += fmt::format(" on {} MPI ranks", options.ranks);
  return s;
}

}  // namespace isph
