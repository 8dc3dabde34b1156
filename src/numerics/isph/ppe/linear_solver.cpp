#include "isph/ppe/linear_solver.hpp"

#include <chrono>
#include <cmath>

namespace isph {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Eigen's BiCGSTAB: the matrix is not symmetric once dummies take their wall particle's
// pressure, so CG does not apply.
template <class Preconditioner>
class EigenBiCGSTAB final : public LinearSolver {
 public:
  EigenBiCGSTAB(double tolerance, int max_iterations, std::string name) : name_(std::move(name)) {
    solver_.setTolerance(tolerance);
    solver_.setMaxIterations(max_iterations);
  }

  SolveReport solve(const SparseMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x) override {
    if (auto zero = zero_rhs(b, x)) return *zero;
    SolveReport r;
    auto t0 = Clock::now();
    rows_by_column(A, sorted_);
    solver_.compute(sorted_);
    r.setup_seconds = seconds_since(t0);
    t0 = Clock::now();
    Eigen::VectorXd guess = x;
    x = solver_.solveWithGuess(b, guess);
    r.solve_seconds = seconds_since(t0);
    r.iterations = static_cast<int>(solver_.iterations());
    r.residual = relative_residual(sorted_, b, x);
    r.converged = solver_.info() == Eigen::Success && std::isfinite(r.residual);
    return r;
  }
  std::string name() const override { return name_; }

 private:
  Eigen::BiCGSTAB<SparseMatrix, Preconditioner> solver_;
  SparseMatrix sorted_;  // the caller's matrix, rows by column
  std::string name_;
};

}  // namespace

double relative_residual(const SparseMatrix& A, const Eigen::VectorXd& b,
                         const Eigen::VectorXd& x) {
  const double bn = b.norm();
  const double rn = (b - A * x).norm();
  return bn > 0.0 ? rn / bn : rn;
}

std::unique_ptr<LinearSolver> make_eigen_solver(const PpeParams& params) {
  switch (params.preconditioner) {
    case Preconditioner::jacobi:
      return std::make_unique<EigenBiCGSTAB<Eigen::DiagonalPreconditioner<double>>>(
          params.tolerance, params.max_iterations, "eigen-bicgstab-jacobi");
    case Preconditioner::ilut:
      break;
  }
  return std::make_unique<EigenBiCGSTAB<Eigen::IncompleteLUT<double, int>>>(
      params.tolerance, params.max_iterations, "eigen-bicgstab-ilut");
}

}  // namespace isph
