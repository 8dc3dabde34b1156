// The PPE linear solvers behind make_linear_solver: every configuration on one system,
// hypre's AMG reuse, warm starts, and the [ppe] solver keys through the `isph` binary.
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <Eigen/SVD>
#include <Eigen/SparseLU>
#include <cmath>
#include <limits>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "isph/cases/builder.hpp"
#include "isph/cases/names.hpp"
#include "isph/hypre/hypre_solver.hpp"
#include "isph/hypre/parcsr.hpp"
#include "isph/hypre/solver_choice.hpp"
#include "isph/ppe/assembly.hpp"
#include "isph/ppe/linear_solver.hpp"
#include "isph/sph/operators.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using isph::test::CommandResult;
using isph::test::read_text;
using isph::test::run_isph;
using isph::test::TempDir;

// The still-water PPE of tests/test_ppe.cpp (first step of Simulation, divergence source,
// dt = 1e-3) for a tank `width` wide and 0.4 m deep at dx = 0.02.
isph::PpeSystem still_water_system(double width = 0.4) {
  const isph::Case c = isph::test::still_water_case(width, 0.4, 0.02, 0.6);
  isph::BuiltCase built = isph::build_case(c);
  const isph::Kernel kernel = c.kernel();
  isph::NeighbourList nbr;
  isph::PpeSystem sys;
  isph::test::assemble_still_water_ppe(c, built.particles, kernel, nbr, sys);
  sys.matrix.makeCompressed();
  return sys;
}

// ||b - Ax|| / ||b||, computed here rather than taken from the report.
double residual_of(const isph::SparseMatrix& A, const Eigen::VectorXd& b,
                   const Eigen::VectorXd& x) {
  return (b - A * x).norm() / b.norm();
}

constexpr double kTolerance = 1e-10;

struct Config {
  std::string label;
  isph::PpeParams params;
};

std::vector<Config> all_configs() {
  isph::PpeParams base;
  base.tolerance = kTolerance;
  std::vector<Config> out;
  auto add = [&](std::string label, isph::PpeSolver s, isph::Preconditioner pc, isph::Krylov k,
                 int crossover) {
    isph::PpeParams p = base;
    p.solver = s;
    p.preconditioner = pc;
    p.krylov = k;
    p.auto_crossover = crossover;
    out.push_back({std::move(label), p});
  };
  using isph::Krylov;
  using isph::PpeSolver;
  using isph::Preconditioner;
  add("eigen+jacobi", PpeSolver::eigen, Preconditioner::jacobi, Krylov::bicgstab, 1500);
  add("eigen+ilut", PpeSolver::eigen, Preconditioner::ilut, Krylov::bicgstab, 1500);
  add("hypre+bicgstab", PpeSolver::hypre, Preconditioner::jacobi, Krylov::bicgstab, 1500);
  add("hypre+gmres", PpeSolver::hypre, Preconditioner::jacobi, Krylov::gmres, 1500);
  add("hypre+bicgstab, 2 ranks", PpeSolver::hypre, Preconditioner::jacobi, Krylov::bicgstab, 1500);
  out.back().params.solver_ranks = 2;
  add("auto->hypre", PpeSolver::automatic, Preconditioner::jacobi, Krylov::bicgstab, 0);
  add("auto->eigen", PpeSolver::automatic, Preconditioner::jacobi, Krylov::bicgstab, 2000000000);
  return out;
}

// Every configuration solves the same system from zero, then again from its own solution.
class AllSolvers : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sys_ = new isph::PpeSystem(still_water_system());
    const isph::SparseMatrix& A = sys_->matrix;
    const Eigen::MatrixXd dense(A);
    const Eigen::VectorXd sv = Eigen::BDCSVD<Eigen::MatrixXd>(dense).singularValues();
    cond_ = sv(0) / sv(sv.size() - 1);
    Eigen::SparseLU<isph::SparseMatrix> lu(A);
    exact_ = new Eigen::VectorXd(lu.solve(sys_->rhs));
    for (const Config& c : all_configs()) {
      Run r;
      r.label = c.label;
      auto solver = isph::make_linear_solver(c.params);
      r.name = solver->name();
      r.x = Eigen::VectorXd::Zero(A.rows());
      r.cold = solver->solve(A, sys_->rhs, r.x);
      r.cold_residual = residual_of(A, sys_->rhs, r.x);
      Eigen::VectorXd again = r.x;
      r.warm = solver->solve(A, sys_->rhs, again);
      r.warm_residual = residual_of(A, sys_->rhs, again);
      runs_.push_back(std::move(r));
    }
  }
  static void TearDownTestSuite() {
    delete sys_;
    delete exact_;
    sys_ = nullptr;
    exact_ = nullptr;
    runs_.clear();
  }
  struct Run {
    std::string label, name;
    Eigen::VectorXd x;
    isph::SolveReport cold, warm;
    double cold_residual = 0.0, warm_residual = 0.0;
  };
  static const Run& run(const std::string& label) {
    for (const Run& r : runs_)
      if (r.label == label) return r;
    throw std::runtime_error("no run " + label);
  }
  static inline isph::PpeSystem* sys_ = nullptr;
  static inline Eigen::VectorXd* exact_ = nullptr;
  static inline double cond_ = 0.0;
  static inline std::vector<Run> runs_;
};

TEST_F(AllSolvers, SystemIsTheStillWaterPpe) {
  // One row per fluid and wall particle (482); measured 440 unknowns: fluid and wet wall
  // rows; the 42 free-surface rows read p = 0 and dummies have no row.
  EXPECT_EQ(sys_->matrix.rows(), 482);
  EXPECT_EQ(sys_->matrix.rows() - sys_->free_surface_rows, 440);
  EXPECT_EQ(sys_->anchored, 0);
  EXPECT_GT(sys_->rhs.norm(), 0.0);
  // 2-norm condition number from the dense SVD: measured 590.
  EXPECT_GT(cond_, 1.0);
  EXPECT_LT(cond_, 1e5);
}

TEST_F(AllSolvers, EachConvergesToTheTolerance) {
  for (const Run& r : runs_) {
    SCOPED_TRACE(r.label + " (" + r.name + ")");
    EXPECT_TRUE(r.cold.converged);
    EXPECT_GT(r.cold.iterations, 0);
    EXPECT_LE(r.cold_residual, kTolerance);
    // The reported residual is the true one (to rounding in the order of summation). At a
    // residual of 1e-12 of ||b|| the difference b - Ax has cancelled all but a few digits: its
    // rounding is of order epsilon ||A|| ||x|| / ||b||, so two evaluations summed in different
    // orders (the solver's and this test's; fused multiply-add in the x86-64-v3 build changes
    // it further) differ by some epsilons: 7 (1.6e-15) measured for ILUT on this system.
    EXPECT_NEAR(r.cold.residual, r.cold_residual,
                1e-3 * r.cold_residual + 32 * std::numeric_limits<double>::epsilon());
    EXPECT_TRUE(r.x.allFinite());
  }
}

TEST_F(AllSolvers, SolutionsAgree) {
  // Forward error: ||x - x*|| / ||x*|| <= cond(A) ||b - Ax|| / ||b|| <= cond(A) tol, so two
  // solutions each meeting tol differ by at most 2 cond(A) tol relative to ||x*||. With the
  // measured cond(A) = 590 and tol = 1e-10 that is 1.2e-7; the bound is taken from the
  // cond(A) computed here (against the SparseLU solution: half of it). Measured: at most
  // 5.1e-12 from the direct solution and 6.0e-12 between any two configurations (true
  // residuals 5e-14 to 6.1e-11), so the bound holds with a factor 2e4 to spare.
  const double bound = 2.0 * cond_ * kTolerance;
  const double x_norm = exact_->norm();
  for (const Run& r : runs_) {
    SCOPED_TRACE(r.label);
    EXPECT_LE((r.x - *exact_).norm() / x_norm, 0.5 * bound);
    for (const Run& s : runs_) EXPECT_LE((r.x - s.x).norm() / x_norm, bound) << "vs " << s.label;
  }
}

TEST_F(AllSolvers, AutoForcedEachWayIsThatSolver) {
  // auto_crossover = 0 sends every system to hypre, a huge one to Eigen: the same iterations
  // and the same x, bit for bit, as the solver named directly (both are deterministic).
  const Run& to_hypre = run("auto->hypre");
  const Run& hypre = run("hypre+bicgstab");
  EXPECT_EQ(to_hypre.cold.iterations, hypre.cold.iterations);
  EXPECT_EQ(to_hypre.x, hypre.x);
  const Run& to_eigen = run("auto->eigen");
  const Run& eigen = run("eigen+jacobi");
  EXPECT_EQ(to_eigen.cold.iterations, eigen.cold.iterations);
  EXPECT_EQ(to_eigen.x, eigen.x);
  EXPECT_NE(to_hypre.name.find("auto"), std::string::npos);
}

TEST_F(AllSolvers, WarmStartFromTheSolutionTakesNoMoreIterations) {
  // From the converged x the initial residual already meets the tolerance: measured 0
  // iterations for every configuration (from zero: 46 eigen jacobi, 2 eigen ilut,
  // 5 hypre bicgstab, 9 hypre gmres). "Near zero" is allowed as at most 1 iteration.
  for (const Run& r : runs_) {
    SCOPED_TRACE(r.label);
    EXPECT_TRUE(r.warm.converged);
    EXPECT_LE(r.warm_residual, kTolerance);
    EXPECT_LE(r.warm.iterations, r.cold.iterations);
    EXPECT_LE(r.warm.iterations, 1);
  }
}

// ---------------------------------------------------------------------------------------
// hypre's AMG reuse.

// A copy of A with every value scaled by 1 + eps sin(k), and b likewise: the same pattern
// and size, slightly different values, as between two steps without reordering.
isph::SparseMatrix perturbed(const isph::SparseMatrix& A, double eps) {
  isph::SparseMatrix B = A;
  for (Eigen::Index k = 0; k < B.nonZeros(); ++k)
    B.valuePtr()[k] *= 1.0 + eps * std::sin(static_cast<double>(k));
  return B;
}

TEST(HypreMatrix, OneRankBorrowsThePpeRowsAndCopiesOthers) {
  // The assembled PPE holds each row's diagonal first: on one rank hypre's diagonal block is
  // the matrix's own arrays (no copy). The same matrix with its rows by column is copied
  // (hypre wants the diagonal first). Both give the matrix's product, and giving a borrowed
  // matrix back leaves it untouched.
  isph::ensure_hypre_initialised();
  const isph::PpeSystem sys = still_water_system();
  const isph::SparseMatrix& A = sys.matrix;
  const int n = static_cast<int>(A.rows());
  for (int i = 0; i < n; ++i) ASSERT_EQ(A.innerIndexPtr()[A.outerIndexPtr()[i]], i) << "row " << i;
  isph::SparseMatrix sorted;
  isph::rows_by_column(A, sorted);
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  const Eigen::VectorXd y = A * x;
  const isph::SparseMatrix before = A;
  for (const isph::SparseMatrix* M : std::vector<const isph::SparseMatrix*>{&A, &sorted}) {
    std::vector<int> ends;
    isph::row_ends(*M, ends);
    hypre_ParCSRMatrix* P = isph::to_parcsr(MPI_COMM_SELF, isph::row_block(*M, ends, 0, n));
    hypre_CSRMatrix* diag = hypre_ParCSRMatrixDiag(P);
    EXPECT_EQ(hypre_CSRMatrixData(diag) == M->valuePtr(), M == &A);
    EXPECT_EQ(hypre_CSRMatrixJ(diag) == M->innerIndexPtr(), M == &A);
    hypre_ParVector* px = isph::make_par_vector(MPI_COMM_SELF, n, 0, n);
    hypre_ParVector* py = isph::make_par_vector(MPI_COMM_SELF, n, 0, n);
    std::copy_n(x.data(), n, isph::local_values(px));
    hypre_ParCSRMatrixMatvec(1.0, P, px, 0.0, py);
    const Eigen::Map<const Eigen::VectorXd> hy(isph::local_values(py), n);
    EXPECT_LE((hy - y).norm(), 1e-12 * y.norm());
    hypre_ParVectorDestroy(px);
    hypre_ParVectorDestroy(py);
    isph::destroy_parcsr(P);
  }
  EXPECT_EQ((A - before).norm(), 0.0);
}

TEST(HypreReuse, SameSizeReusesAndNewSizeRebuilds) {
  const isph::PpeSystem sys = still_water_system(0.4);
  const isph::PpeSystem other = still_water_system(0.3);
  ASSERT_NE(sys.matrix.rows(), other.matrix.rows());
  for (int ranks : {1, 2})
    for (isph::Krylov k : {isph::Krylov::bicgstab, isph::Krylov::gmres}) {
      SCOPED_TRACE(isph::to_string(k) + " on " + std::to_string(ranks) + " rank(s)");
      isph::PpeParams params;
      params.solver = isph::PpeSolver::hypre;
      params.solver_ranks = ranks;
      params.krylov = k;
      params.amg_reuse = true;
      params.tolerance = kTolerance;
      auto solver = isph::make_linear_solver(params);

      Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.matrix.rows());
      const isph::SolveReport first = solver->solve(sys.matrix, sys.rhs, x);
      EXPECT_TRUE(first.converged);
      EXPECT_FALSE(first.setup_reused);
      EXPECT_LE(residual_of(sys.matrix, sys.rhs, x), kTolerance);

      // Values perturbed by 1e-3: measured 5 -> 5 iterations (bicgstab), 9 -> 9 (gmres) on
      // the reused hierarchy.
      const isph::SparseMatrix A2 = perturbed(sys.matrix, 1e-3);
      Eigen::VectorXd b2 = sys.rhs;
      for (Eigen::Index i = 0; i < b2.size(); ++i)
        b2[i] *= 1.0 + 1e-3 * std::cos(static_cast<double>(i));
      Eigen::VectorXd y = Eigen::VectorXd::Zero(A2.rows());
      const isph::SolveReport second = solver->solve(A2, b2, y);
      EXPECT_TRUE(second.converged);
      EXPECT_TRUE(second.setup_reused);
      EXPECT_LE(residual_of(A2, b2, y), kTolerance);
      EXPECT_LE(second.iterations, 2 * first.iterations);

      // Another size: the hierarchy is rebuilt.
      Eigen::VectorXd z = Eigen::VectorXd::Zero(other.matrix.rows());
      const isph::SolveReport third = solver->solve(other.matrix, other.rhs, z);
      EXPECT_TRUE(third.converged);
      EXPECT_FALSE(third.setup_reused);
      EXPECT_LE(residual_of(other.matrix, other.rhs, z), kTolerance);
    }
}

TEST(HypreReuse, OffMeansEverySolveSetsUp) {
  const isph::PpeSystem sys = still_water_system(0.4);
  isph::PpeParams params;
  params.solver = isph::PpeSolver::hypre;
  params.amg_reuse = false;
  params.tolerance = kTolerance;
  auto solver = isph::make_linear_solver(params);
  for (int i = 0; i < 2; ++i) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.matrix.rows());
    const isph::SolveReport r = solver->solve(sys.matrix, sys.rhs, x);
    EXPECT_TRUE(r.converged);
    EXPECT_FALSE(r.setup_reused);
  }
}

// ---------------------------------------------------------------------------------------
// The [ppe] solver keys through the binary.

fs::path hydrostatic_case() { return fs::path(ISPH_SOURCE_DIR) / "cases" / "hydrostatic.toml"; }

TEST(SolverKeys, CheckAcceptsEachSolver) {
  TempDir tmp;
  for (const std::string s : {"hypre", "auto", "eigen"}) {
    const CommandResult r =
        run_isph({"check", hydrostatic_case().string(), "--set", "ppe.solver=" + s}, tmp.path());
    EXPECT_EQ(r.exit_code, 0) << s << ": " << r.err;
    if (r.exit_code != 0) continue;
    // `isph check` prints a one-line summary, then the resolved case as TOML.
    const auto eol = r.out.find('\n');
    const toml::table t = toml::parse(r.out.substr(eol == std::string::npos ? 0 : eol + 1));
    EXPECT_EQ(t["ppe"]["solver"].value<std::string>(), s) << r.out;
  }
}

TEST(SolverKeys, CheckRejectsAnUnknownSolver) {
  TempDir tmp;
  const CommandResult r =
      run_isph({"check", hydrostatic_case().string(), "--set", "ppe.solver=petsc"}, tmp.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("ppe.solver"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("petsc"), std::string::npos) << r.err;
}

TEST(SolverKeys, ShortRunWithHypre) {
  TempDir tmp;
  const fs::path out = tmp / "out";
  const CommandResult r = run_isph({"run", hydrostatic_case().string(), "--out", out.string(),
                                    "--set", "ppe.solver=hypre", "--set", "time.max_steps=3"},
                                   tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string json = read_text(out / "run.json");
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("status"\s*:\s*"completed")"))) << json;
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("steps"\s*:\s*3\b)"))) << json;
  EXPECT_TRUE(
      std::regex_search(json, std::regex(R"("linear_solver"\s*:\s*"hypre-boomeramg-bicgstab")")))
      << json.substr(0, 600);
}

TEST(SolverKeys, BadSolverRanksAreAnError) {
  TempDir tmp;
  const CommandResult r =
      run_isph({"check", hydrostatic_case().string(), "--set", "ppe.solver_ranks=0"}, tmp.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("ppe.solver_ranks"), std::string::npos) << r.err;
  // Ranks with the Eigen solver (this case's) would be ignored: an error, not a silent no-op.
  const CommandResult eigen = run_isph({"check", hydrostatic_case().string(), "--set",
                                        "ppe.solver=eigen", "--set", "ppe.solver_ranks=2"},
                                       tmp.path());
  EXPECT_EQ(eigen.exit_code, 2) << eigen.err;
  EXPECT_NE(eigen.err.find("ppe.solver_ranks"), std::string::npos) << eigen.err;
  EXPECT_NE(eigen.err.find("hypre"), std::string::npos) << eigen.err;
}

// The solve on two MPI ranks (a worker process spawned by the run) against the same run on
// one: the distributed BoomerAMG coarsens each rank's rows on its own, so the iterates differ
// and the runs agree to the solver tolerance, not bitwise. Measured on this case to 0.6 s
// (712 steps, through the impact on the right wall): probe pressures within 1.4 Pa of each
// other against a largest 40.2 kPa (3.5e-5), kinetic energy within 6.5e-6 relative, at the
// tolerance 1e-8 the runs are given here (at the default 1e-6 the two runs part by 14.6 Pa,
// 3.6e-4, more through the impact's chaos than through the ranks).
TEST(SolverKeys, TwoSolverRanksGiveTheOneRankRun) {
  TempDir tmp;
  const fs::path file = fs::path(ISPH_SOURCE_DIR) / "cases" / "dambreak_lee2011.toml";
  // (time, P) of each run; the adaptive time step may give the runs different step times. To
  // 0.5 s, just past the impact: the two runs solve each step to the same 1e-8 but with other
  // preconditioners, and after the impact the flow amplifies that difference (with the default
  // scheme P differs by 1.3e-5 of its peak to 0.5 s, 8.6e-4 by 0.55 s).
  std::vector<std::vector<std::pair<double, double>>> probe(2);
  for (int ranks : {1, 2}) {
    const fs::path out = tmp / ("out" + std::to_string(ranks));
    const CommandResult r = run_isph(
        {"run", file.string(), "--out", out.string(), "--no-snapshots", "--set",
         "particles.spacing=0.02", "--set", "ppe.solver=hypre", "--set", "time.end=0.5", "--set",
         "ppe.tolerance=1e-8", "--set", "ppe.solver_ranks=" + std::to_string(ranks)},
        tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string json = read_text(out / "run.json");
    if (ranks == 2) {
      EXPECT_NE(json.find("hypre-boomeramg-bicgstab on 2 MPI ranks"), std::string::npos)
          << json.substr(0, 600);
    }
    std::istringstream csv(read_text(out / "probes.csv"));
    std::string line;
    std::getline(csv, line);  // header
    while (std::getline(csv, line)) {
      const auto comma = line.find(',');
      probe[ranks - 1].emplace_back(std::stod(line.substr(0, comma)),
                                    std::stod(line.substr(comma + 1)));
    }
  }
  ASSERT_GT(probe[0].size(), 100u);
  ASSERT_GT(probe[1].size(), 100u);
  // Run 2 interpolated linearly to the times of run 1.
  double scale = 0.0, diff = 0.0;
  std::size_t j = 0, compared = 0;
  for (const auto& [t, p] : probe[0]) {
    while (j + 1 < probe[1].size() && probe[1][j + 1].first < t) ++j;
    if (j + 1 >= probe[1].size() || probe[1][j].first > t) continue;
    const auto [t0, p0] = probe[1][j];
    const auto [t1, p1] = probe[1][j + 1];
    const double q = t1 > t0 ? p0 + (p1 - p0) * (t - t0) / (t1 - t0) : p0;
    scale = std::max(scale, std::abs(p));
    diff = std::max(diff, std::abs(p - q));
    ++compared;
  }
  EXPECT_GT(compared, probe[0].size() - 3);
  EXPECT_GT(scale, 1e4);
  EXPECT_LT(diff, 2e-4 * scale);
}

// The rule that keeps or rebuilds a reused AMG hierarchy counts iterations, not seconds, so two
// runs of the same case give the same numbers whatever else the machine is doing (with a rule
// in seconds they differed: 5145 against 5424 steps on the full Lee case).
TEST(HypreReuse, RunsAreReproducible) {
  TempDir tmp;
  const fs::path file = fs::path(ISPH_SOURCE_DIR) / "cases" / "dambreak_lee2011.toml";
  std::string probes[2];
  for (int k = 0; k < 2; ++k) {
    const fs::path out = tmp / ("out" + std::to_string(k));
    const CommandResult r =
        run_isph({"run", file.string(), "--out", out.string(), "--no-snapshots", "--set",
                  "particles.spacing=0.02", "--set", "ppe.solver=hypre", "--set", "time.end=0.5"},
                 tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    probes[k] = read_text(out / "probes.csv");
  }
  EXPECT_GT(probes[0].size(), 1000u);
  EXPECT_EQ(probes[0], probes[1]);
}

}  // namespace
