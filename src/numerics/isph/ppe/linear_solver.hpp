#pragma once
// Linear solvers for the PPE behind one interface, so a case can choose one by name.
#include <Eigen/Sparse>
#include <memory>
#include <optional>
#include <string>

#include "isph/core/params.hpp"
#include "isph/ppe/assembly.hpp"

namespace isph {

struct SolveReport {
  int iterations = 0;
  double residual = 0.0;  // final ||b - Ax|| / ||b||, computed in double from A, b and x
  bool converged = false;
  double setup_seconds = 0.0;  // preconditioner (and, for hypre, matrix hand-over)
  double solve_seconds = 0.0;  // Krylov iterations
  bool setup_reused = false;   // hypre: the AMG hierarchy of an earlier step was reused
};

// An all-zero right-hand side: x = 0, converged without iterating. Every solver starts with
// this check (`if (auto r = zero_rhs(b, x)) return *r;`).
inline std::optional<SolveReport> zero_rhs(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  if (b.squaredNorm() != 0.0) return std::nullopt;
  x.setZero(b.size());
  SolveReport r;
  r.converged = true;
  return r;
}

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  // Solves A x = b starting from the x given (warm start).
  virtual SolveReport solve(const SparseMatrix& A, const Eigen::VectorXd& b,
                            Eigen::VectorXd& x) = 0;
  virtual std::string name() const = 0;
  // The rows of the next system belong to other particles than those of the last one: a
  // preconditioner kept from an earlier step no longer fits.
  virtual void numbering_changed() {}
  // Starts what the solver needs beyond this process (hypre's solver ranks) ahead of the
  // first solve, so that a run does not count it in a step. Otherwise the first solve does.
  virtual void start() {}
};

// Eigen's BiCGSTAB with ppe.preconditioner (ppe.solver = "eigen"; the others are made by
// make_linear_solver, hypre/solver_choice.hpp).
std::unique_ptr<LinearSolver> make_eigen_solver(const PpeParams& params);

// ||b - Ax|| / ||b|| (||b - Ax|| when b = 0).
double relative_residual(const SparseMatrix& A, const Eigen::VectorXd& b, const Eigen::VectorXd& x);

}  // namespace isph
