#include "isph/ppe/hypre_solver.hpp"

// hypre is built with MPI on Debian; one rank, MPI_COMM_SELF, so a run under mpirun with
// several ranks still solves each rank's own system.
#include <mpi.h>

#include <HYPRE.h>
#include <HYPRE_krylov.h>
#include <HYPRE_parcsr_ls.h>
#include <_hypre_parcsr_mv.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <mutex>
#include <stdexcept>
#include <type_traits>

namespace isph {

static_assert(std::is_same_v<HYPRE_Int, int> && std::is_same_v<HYPRE_BigInt, int>,
              "hypre with 32-bit indices expected (Debian's libhypre-dev)");
static_assert(std::is_same_v<HYPRE_Real, double> && std::is_same_v<HYPRE_Complex, double>,
              "hypre in double precision expected");

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void finalise_hypre_and_mpi() {
  HYPRE_Finalize();
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
}

// A preconditioner "setup" that keeps the hierarchy already built (AMG reuse).
HYPRE_Int keep_setup(HYPRE_Solver, HYPRE_ParCSRMatrix, HYPRE_ParVector, HYPRE_ParVector) {
  return 0;
}

// The system in hypre's sequential ParCSR form: one rank owns every row, no off-process
// part; the diagonal comes first in each row, as hypre's smoothers expect.
hypre_ParCSRMatrix* to_parcsr(const SparseMatrix& A) {
  const int n = static_cast<int>(A.rows());
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* value = A.valuePtr();
  const int* row_nnz = A.innerNonZeroPtr();  // null when compressed
  auto row_begin = [&](int i) { return outer[i]; };
  auto row_end = [&](int i) { return row_nnz ? outer[i] + row_nnz[i] : outer[i + 1]; };
  int nnz = 0;
  for (int i = 0; i < n; ++i) {
    nnz += row_end(i) - row_begin(i);
    bool has_diagonal = false;
    for (int k = row_begin(i); k < row_end(i); ++k) has_diagonal |= inner[k] == i;
    if (!has_diagonal) ++nnz;  // an explicit zero diagonal (never the case for the PPE)
  }
  HYPRE_BigInt starts[2] = {0, n};
  hypre_ParCSRMatrix* P = hypre_ParCSRMatrixCreate(MPI_COMM_SELF, n, n, starts, starts, 0, nnz, 0);
  hypre_ParCSRMatrixInitialize(P);
  hypre_CSRMatrix* diag = hypre_ParCSRMatrixDiag(P);
  int* di = hypre_CSRMatrixI(diag);
  int* dj = hypre_CSRMatrixJ(diag);
  double* dv = hypre_CSRMatrixData(diag);
  // Row offsets first (sequential prefix sum), then the rows in parallel.
  di[0] = 0;
  for (int i = 0; i < n; ++i) {
    int m = row_end(i) - row_begin(i);
    bool has_diagonal = false;
    for (int k = row_begin(i); k < row_end(i); ++k) has_diagonal |= inner[k] == i;
    di[i + 1] = di[i] + m + (has_diagonal ? 0 : 1);
  }
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    int w = di[i] + 1;
    dj[di[i]] = i;
    dv[di[i]] = 0.0;
    for (int k = row_begin(i); k < row_end(i); ++k) {
      if (inner[k] == i) {
        dv[di[i]] = value[k];
      } else {
        dj[w] = inner[k];
        dv[w] = value[k];
        ++w;
      }
    }
  }
  hypre_CSRMatrixSetRownnz(diag);
  hypre_ParCSRMatrixSetNumNonzeros(P);
  hypre_ParCSRMatrixSetDNumNonzeros(P);
  hypre_MatvecCommPkgCreate(P);
  return P;
}

hypre_ParVector* make_vector(int n) {
  HYPRE_BigInt starts[2] = {0, n};
  hypre_ParVector* v = hypre_ParVectorCreate(MPI_COMM_SELF, n, starts);
  hypre_ParVectorInitialize(v);
  return v;
}

double* data_of(hypre_ParVector* v) { return hypre_VectorData(hypre_ParVectorLocalVector(v)); }

class HypreSolver final : public LinearSolver {
 public:
  explicit HypreSolver(const HypreOptions& o) : o_(o) { ensure_hypre_initialised(); }
  ~HypreSolver() override {
    destroy_amg();
    destroy_system();
  }
  HypreSolver(const HypreSolver&) = delete;
  HypreSolver& operator=(const HypreSolver&) = delete;

  SolveReport solve(const SparseMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x) override {
    SolveReport r;
    const int n = static_cast<int>(A.rows());
    if (b.squaredNorm() == 0.0) {
      x.setZero();
      r.converged = true;
      return r;
    }
    if (x.size() != n) x = Eigen::VectorXd::Zero(n);

    auto t0 = Clock::now();
    load(A, b, x);
    const bool reuse =
        o_.reuse_setup && amg_ && amg_rows_ == n && !rebuild_next_;
    if (!reuse) build_amg(n);
    r.setup_reused = reuse;
    r.setup_seconds = seconds_since(t0);

    // A pass that stops short of the tolerance in our own residual (hypre's BiCGSTAB and
    // GMRES check the true residual, but in their own summation order) goes on from where
    // it stopped; a reused hierarchy that fails is rebuilt once.
    const double b_norm = b.norm();
    bool fresh = !reuse;
    Eigen::VectorXd x0;
    if (reuse) x0 = x;  // the warm start, should a stale hierarchy diverge
    bool amg_set_up = reuse;
    int passes = 0;
    int since_setup = 0;  // iterations with the hierarchy built in this solve
    for (;;) {
      t0 = Clock::now();
      int left = o_.max_iterations - r.iterations;
      // A reused hierarchy gets the iterations a fresh one would be allowed before it is
      // judged stale: a shifted row numbering can otherwise cost 5-10x the iterations.
      if (!fresh)
        left = std::min(left, static_cast<int>(std::ceil(o_.reuse_factor * reference_iterations_)) + 2);
      const Pass p = run_krylov(amg_set_up, left, &r.setup_seconds);
      amg_set_up = true;
      r.solve_seconds += seconds_since(t0) - p.setup_seconds;
      r.iterations += p.iterations;
      if (fresh) since_setup += p.iterations;
      std::copy_n(data_of(x_), n, x.data());
      r.residual = (b - A * x).norm() / b_norm;
      r.converged = std::isfinite(r.residual) && r.residual <= o_.tolerance;
      ++passes;
      if (r.converged) break;
      if (!fresh) {  // a stale hierarchy: rebuild it and go on from the current x
        if (!std::isfinite(r.residual)) {  // or from the warm start, if it diverged
          x = x0;
          std::copy_n(x0.data(), n, data_of(x_));
        }
        t0 = Clock::now();
        build_amg(n);
        r.setup_seconds += seconds_since(t0);
        fresh = true;
        amg_set_up = false;
        continue;
      }
      if (!std::isfinite(r.residual) || passes >= 3 || r.iterations >= o_.max_iterations ||
          p.broke_down)
        break;
    }

    // Rebuild once the iterations a kept hierarchy has cost beyond those of a fresh one add
    // up to the price of a setup (amortisation), or once one solve needs reuse_factor x more.
    if (fresh) {
      reference_iterations_ = std::max(1, since_setup);
      excess_iterations_ = 0;
      rebuild_next_ = false;
    } else {
      excess_iterations_ += std::max(0, r.iterations - reference_iterations_);
      rebuild_next_ = excess_iterations_ >= o_.setup_iterations ||
                      r.iterations > o_.reuse_factor * reference_iterations_;
    }
    return r;
  }

  std::string name() const override { return "hypre-boomeramg-" + to_string(o_.krylov); }
  void numbering_changed() override { rebuild_next_ = true; }

 private:
  struct Pass {
    int iterations = 0;
    double setup_seconds = 0.0;
    bool broke_down = false;
  };

  void load(const SparseMatrix& A, const Eigen::VectorXd& b, const Eigen::VectorXd& x) {
    const int n = static_cast<int>(A.rows());
    if (A_) hypre_ParCSRMatrixDestroy(A_);
    A_ = to_parcsr(A);
    if (rows_ != n) {
      if (b_) hypre_ParVectorDestroy(b_);
      if (x_) hypre_ParVectorDestroy(x_);
      b_ = make_vector(n);
      x_ = make_vector(n);
      rows_ = n;
    }
    std::copy_n(b.data(), n, data_of(b_));
    std::copy_n(x.data(), n, data_of(x_));
  }

  void build_amg(int n) {
    destroy_amg();
    amg_rows_ = n;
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
  Pass run_krylov(bool amg_set_up, int max_iterations, double* setup_seconds) {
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
      HYPRE_ParCSRGMRESCreate(MPI_COMM_SELF, &k);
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
      HYPRE_ParCSRBiCGSTABCreate(MPI_COMM_SELF, &k);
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
    p.broke_down = (err & ~HYPRE_ERROR_CONV) != 0;
    HYPRE_ClearAllErrors();
    return p;
  }

  void destroy_amg() {
    if (amg_) HYPRE_BoomerAMGDestroy(amg_);
    amg_ = nullptr;
    amg_rows_ = -1;
  }
  void destroy_system() {
    if (A_) hypre_ParCSRMatrixDestroy(A_);
    if (b_) hypre_ParVectorDestroy(b_);
    if (x_) hypre_ParVectorDestroy(x_);
    A_ = nullptr;
    b_ = x_ = nullptr;
    rows_ = -1;
  }

  HypreOptions o_;
  hypre_ParCSRMatrix* A_ = nullptr;
  hypre_ParVector* b_ = nullptr;
  hypre_ParVector* x_ = nullptr;
  int rows_ = -1;
  HYPRE_Solver amg_ = nullptr;
  int amg_rows_ = -1;
  int reference_iterations_ = 1;
  int excess_iterations_ = 0;  // iterations beyond the fresh count since the last setup
  bool rebuild_next_ = false;
};

}  // namespace

void ensure_hypre_initialised() {
  static std::once_flag once;
  std::call_once(once, [] {
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised) {
      // Singleton initialisation: works without mpirun. Only the calling thread uses MPI.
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
  return std::make_unique<HypreSolver>(options);
}

}  // namespace isph
