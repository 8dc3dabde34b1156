#include "isph/hypre/amg_krylov.hpp"

#include <HYPRE.h>
#include <HYPRE_krylov.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace isph {

namespace {

double seconds_since(AmgKrylov::Clock::time_point t0) {
  return std::chrono::duration<double>(AmgKrylov::Clock::now() - t0).count();
}

// A preconditioner "setup" that keeps the hierarchy already built (AMG reuse).
HYPRE_Int keep_setup(HYPRE_Solver, HYPRE_ParCSRMatrix, HYPRE_ParVector, HYPRE_ParVector) {
  return 0;
}

}  // namespace

AmgKrylov::AmgKrylov(const HypreOptions& options, MPI_Comm comm)
    : o_(options),
      comm_(comm),
      reuse_(options.reuse_setup, options.reuse_factor, options.setup_iterations) {
  MPI_Comm_size(comm_, &size_);
}

AmgKrylov::~AmgKrylov() {
  destroy_amg();
  destroy_system();
}

SolveReport AmgKrylov::solve(const LocalRows& rows, const double* b, double* x,
                             const SparseMatrix* A, const Eigen::VectorXd* b_full,
                             Clock::time_point t0) {
  SolveReport r;
  const int n = rows.n;
  const int m = rows.hi - rows.lo;
  load(rows, b, x);
  const bool reuse = agree(reuse_.keep(n));
  if (!reuse) build_amg(n);
  r.setup_reused = reuse;
  r.setup_seconds = seconds_since(t0);

  // A pass that stops short of the tolerance in our own residual (hypre's BiCGSTAB and
  // GMRES check the true residual, but in their own summation order) goes on from where
  // it stopped; a reused hierarchy that fails is rebuilt once.
  const double b_norm = A ? b_full->norm() : std::sqrt(hypre_ParVectorInnerProd(b_, b_));
  bool fresh = !reuse;
  std::vector<double> x0;
  if (reuse) x0.assign(x, x + m);  // the warm start, should a stale hierarchy diverge
  bool amg_set_up = reuse;
  int passes = 0;
  int since_setup = 0;  // iterations with the hierarchy built in this solve
  for (;;) {
    t0 = Clock::now();
    int left = o_.max_iterations - r.iterations;
    if (left <= 0) break;  // not converged within max_iterations
    if (!fresh) left = std::min(left, reuse_.kept_iteration_limit());
    const Pass p = run_krylov(amg_set_up, left, &r.setup_seconds);
    amg_set_up = true;
    r.solve_seconds += seconds_since(t0) - p.setup_seconds;
    r.iterations += p.iterations;
    if (fresh) since_setup += p.iterations;
    std::copy_n(local_values(x_), m, x);
    r.residual = residual(A, b_full, x, m, b_norm);
    r.converged = std::isfinite(r.residual) && r.residual <= o_.tolerance;
    ++passes;
    if (r.converged) break;
    if (!fresh) {  // a stale hierarchy: rebuild it and go on from the current x
      if (!std::isfinite(r.residual)) {  // or from the warm start, if it diverged
        std::copy(x0.begin(), x0.end(), x);
        std::copy_n(x0.data(), m, local_values(x_));
      }
      t0 = Clock::now();
      build_amg(n);
      r.setup_seconds += seconds_since(t0);
      r.setup_reused = false;
      fresh = true;
      amg_set_up = false;
      continue;
    }
    if (!std::isfinite(r.residual) || passes >= 3 || r.iterations >= o_.max_iterations ||
        p.broke_down)
      break;
  }
  if (fresh) {
    reuse_.solved_on_new(n, since_setup);
  } else {
    reuse_.solved_on_kept(r.iterations);
  }
  return r;
}

// Rank 0's value of a decision, on every rank.
bool AmgKrylov::agree(bool value) const {
  if (size_ == 1) return value;
  int v = value ? 1 : 0;
  MPI_Bcast(&v, 1, MPI_INT, 0, comm_);
  return v != 0;
}
double AmgKrylov::agree(double value) const {
  if (size_ > 1) MPI_Bcast(&value, 1, MPI_DOUBLE, 0, comm_);
  return value;
}

// ||b - Ax|| / ||b|| of the current x_: in double from the caller's matrix on one rank (as
// every other solver of isph computes it), with hypre's distributed product otherwise.
double AmgKrylov::residual(const SparseMatrix* A, const Eigen::VectorXd* b, const double* x, int m,
                           double b_norm) {
  if (A) return (*b - *A * Eigen::Map<const Eigen::VectorXd>(x, m)).norm() / b_norm;
  hypre_ParCSRMatrixMatvecOutOfPlace(-1.0, A_, x_, 1.0, b_, r_);
  return agree(std::sqrt(hypre_ParVectorInnerProd(r_, r_)) / b_norm);
}

void AmgKrylov::load(const LocalRows& rows, const double* b, const double* x) {
  const int m = rows.hi - rows.lo;
  destroy_parcsr(A_);
  A_ = to_parcsr(comm_, rows);
  if (rows_ != rows.n || lo_ != rows.lo || hi_ != rows.hi) {
    for (hypre_ParVector** v : {&b_, &x_, &r_}) {
      if (*v) hypre_ParVectorDestroy(*v);
      *v = nullptr;
    }
    b_ = make_par_vector(comm_, rows.n, rows.lo, rows.hi);
    x_ = make_par_vector(comm_, rows.n, rows.lo, rows.hi);
    if (size_ > 1) r_ = make_par_vector(comm_, rows.n, rows.lo, rows.hi);  // residual(): ranks
    rows_ = rows.n;
    lo_ = rows.lo;
    hi_ = rows.hi;
  }
  std::copy_n(b, m, local_values(b_));
  std::copy_n(x, m, local_values(x_));
}

void AmgKrylov::build_amg(int n) {
  destroy_amg();
  HYPRE_BoomerAMGCreate(&amg_);
  HYPRE_BoomerAMGSetPrintLevel(amg_, 0);
  HYPRE_BoomerAMGSetMaxIter(amg_, 1);  // one V-cycle per preconditioner application
  HYPRE_BoomerAMGSetTol(amg_, 0.0);
  const bool small = n < o_.small_rows;
  HYPRE_BoomerAMGSetStrongThreshold(amg_, small ? o_.small_strong_threshold : o_.strong_threshold);
  HYPRE_BoomerAMGSetCoarsenType(amg_, o_.coarsen_type);
  HYPRE_BoomerAMGSetInterpType(amg_, o_.interp_type);
  HYPRE_BoomerAMGSetPMaxElmts(amg_, o_.p_max_elements);
  HYPRE_BoomerAMGSetAggNumLevels(amg_, small ? o_.small_aggressive_levels : o_.aggressive_levels);
  // Hybrid Gauss-Seidel (plain Gauss-Seidel on one rank), forward down, backward up: it
  // reads the diagonal of the matrix it is given, so a reused hierarchy smooths with the
  // current matrix on the finest level.
  HYPRE_BoomerAMGSetCycleRelaxType(amg_, 3, 1);
  HYPRE_BoomerAMGSetCycleRelaxType(amg_, 4, 2);
  HYPRE_BoomerAMGSetCycleRelaxType(amg_, 9, 3);
  HYPRE_BoomerAMGSetNumSweeps(amg_, 1);
}

// One Krylov pass from the current x_, preconditioned by the AMG hierarchy (set up first
// unless amg_set_up).
AmgKrylov::Pass AmgKrylov::run_krylov(bool amg_set_up, int max_iterations, double* setup_seconds) {
  Pass p;
  HYPRE_Solver k = nullptr;
  auto setup_fn = amg_set_up ? reinterpret_cast<HYPRE_PtrToParSolverFcn>(keep_setup)
                             : reinterpret_cast<HYPRE_PtrToParSolverFcn>(HYPRE_BoomerAMGSetup);
  auto solve_fn = reinterpret_cast<HYPRE_PtrToParSolverFcn>(HYPRE_BoomerAMGSolve);
  auto A = reinterpret_cast<HYPRE_ParCSRMatrix>(A_);
  auto b = reinterpret_cast<HYPRE_ParVector>(b_);
  auto x = reinterpret_cast<HYPRE_ParVector>(x_);
  const int iters = std::max(1, max_iterations);
  HYPRE_Int err = 0;
  auto t0 = Clock::now();
  if (o_.krylov == Krylov::gmres) {
    HYPRE_ParCSRGMRESCreate(comm_, &k);
    HYPRE_ParCSRGMRESSetKDim(k, o_.gmres_restart);
    HYPRE_ParCSRGMRESSetTol(k, o_.tolerance);
    HYPRE_ParCSRGMRESSetMaxIter(k, iters);
    HYPRE_ParCSRGMRESSetPrecond(k, solve_fn, setup_fn, amg_);
    HYPRE_ParCSRGMRESSetup(k, A, b, x);
    *setup_seconds += p.setup_seconds = seconds_since(t0);
    err = HYPRE_ParCSRGMRESSolve(k, A, b, x);
    HYPRE_ParCSRGMRESGetNumIterations(k, &p.iterations);
    HYPRE_ParCSRGMRESDestroy(k);
  } else {
    HYPRE_ParCSRBiCGSTABCreate(comm_, &k);
    HYPRE_ParCSRBiCGSTABSetTol(k, o_.tolerance);
    HYPRE_ParCSRBiCGSTABSetMaxIter(k, iters);
    HYPRE_ParCSRBiCGSTABSetPrecond(k, solve_fn, setup_fn, amg_);
    HYPRE_ParCSRBiCGSTABSetup(k, A, b, x);
    *setup_seconds += p.setup_seconds = seconds_since(t0);
    err = HYPRE_ParCSRBiCGSTABSolve(k, A, b, x);
    HYPRE_ParCSRBiCGSTABGetNumIterations(k, &p.iterations);
    HYPRE_ParCSRBiCGSTABDestroy(k);
  }
  // Not converging is judged from the residual; any other error (a breakdown) ends the
  // solve with whatever x it reached.
  p.broke_down = agree((err & ~HYPRE_ERROR_CONV) != 0);
  HYPRE_ClearAllErrors();
  return p;
}

void AmgKrylov::destroy_amg() {
  if (amg_) HYPRE_BoomerAMGDestroy(amg_);
  amg_ = nullptr;
}

void AmgKrylov::destroy_system() {
  destroy_parcsr(A_);
  for (hypre_ParVector* v : {b_, x_, r_})
    if (v) hypre_ParVectorDestroy(v);
  A_ = nullptr;
  b_ = x_ = r_ = nullptr;
  rows_ = -1;
}

}  // namespace isph
