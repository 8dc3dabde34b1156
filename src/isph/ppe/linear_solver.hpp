#pragma once
// Linear solvers for the PPE behind one interface, so a case can choose one by name.
#include <Eigen/Sparse>
#include <memory>
#include <string>

#include "isph/cases/case.hpp"
#include "isph/ppe/assembly.hpp"

namespace isph {

struct SolveReport {
  int iterations = 0;
  double residual = 0.0;  // final ||b - Ax|| / ||b||
  bool converged = false;
  double setup_seconds = 0.0;
  double solve_seconds = 0.0;
};

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  // Solves A x = b starting from the x given (warm start).
  virtual SolveReport solve(const SparseMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x) = 0;
  virtual std::string name() const = 0;
};

std::unique_ptr<LinearSolver> make_linear_solver(const PpeParams& params);

}  // namespace isph
