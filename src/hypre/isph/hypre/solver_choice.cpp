#include "isph/hypre/solver_choice.hpp"

#include <fmt/format.h>

#include "isph/hypre/hypre_solver.hpp"

namespace isph {

namespace {

HypreOptions hypre_options(const PpeParams& params) {
  HypreOptions o;
  o.krylov = params.krylov;
  o.tolerance = params.tolerance;
  o.max_iterations = params.max_iterations;
  o.reuse_setup = params.amg_reuse;
  o.ranks = params.solver_ranks;
  return o;
}

// Eigen below a number of unknowns, hypre from there on (the crossover is measured, see
// docs/performance.md). hypre, and with it MPI, is only started once a system is that large.
// A 5 % hysteresis keeps a system whose size hovers at the crossover on one solver.
class AutoSolver final : public LinearSolver {
 public:
  explicit AutoSolver(const PpeParams& params)
      : params_(params), eigen_(make_eigen_solver(params)) {}

  SolveReport solve(const SparseMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x) override {
    const double n = static_cast<double>(A.rows());
    const double crossover = static_cast<double>(params_.auto_crossover);
    if (!use_hypre_ && n >= crossover)
      use_hypre_ = true;
    else if (use_hypre_ && n < 0.95 * crossover)
      use_hypre_ = false;
    if (!use_hypre_) return eigen_->solve(A, b, x);
    if (!hypre_) hypre_ = make_hypre_solver(hypre_options(params_));
    return hypre_->solve(A, b, x);
  }
  void numbering_changed() override {
    if (hypre_) hypre_->numbering_changed();
  }
  // Solver ranks are started with the run, whatever size its systems have: that is what
  // asking for them means.
  void start() override {
    if (params_.solver_ranks <= 1) return;
    if (!hypre_) hypre_ = make_hypre_solver(hypre_options(params_));
    hypre_->start();
  }
  std::string name() const override {
    return fmt::format("auto ({} below {} unknowns, else {})", eigen_->name(),
                       params_.auto_crossover, hypre_solver_name(hypre_options(params_)));
  }

 private:
  PpeParams params_;
  std::unique_ptr<LinearSolver> eigen_;
  std::unique_ptr<LinearSolver> hypre_;
  bool use_hypre_ = false;
};

}  // namespace

std::unique_ptr<LinearSolver> make_linear_solver(const PpeParams& params) {
  switch (params.solver) {
    case PpeSolver::eigen:
      return make_eigen_solver(params);
    case PpeSolver::hypre:
      return make_hypre_solver(hypre_options(params));
    case PpeSolver::automatic:
      break;
  }
  return std::make_unique<AutoSolver>(params);
}

}  // namespace isph
