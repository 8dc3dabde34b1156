// Hot kernels of one ISPH step at N = 1e4, 1e5 and 1e6 fluid particles: the Lee (2011) dam
// break column (0.4 m x 0.8 m in a closed 1.6 m tank, dx = sqrt(0.32 / N)) at its first step.
// Names carry the size as N1e4, N1e5, N1e6, so `--benchmark_filter=N1e[45]` leaves out the
// long 1e6 cases. Solve benchmarks start from x = 0 every repetition (a cold start, the same
// for every solver) and report iterations, the relative residual ||b - Ax|| / ||b|| computed
// in double, and the unknowns as counters.
#include <HYPRE.h>
#include <HYPRE_IJ_mv.h>
#include <HYPRE_parcsr_ls.h>
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <mpi.h>

#include <cmath>
#include <memory>
#include <vector>

#include "isph/cases/builder.hpp"
#include "isph/cases/names.hpp"
#include "isph/hypre/hypre_solver.hpp"
#include "isph/hypre/solver_choice.hpp"
#include "isph/hypre/solver_ranks.hpp"
#include "isph/kernel/kernel.hpp"
#include "isph/neighbours/neighbour_list.hpp"
#include "isph/ppe/assembly.hpp"
#include "isph/ppe/linear_solver.hpp"
#include "isph/solver/simulation.hpp"
#include "isph/sph/operators.hpp"

namespace {

using namespace isph;

constexpr double kTolerance = 1e-8;  // the case default
constexpr double kDt = 1e-3;         // the dam break's dt cap, which binds at these sizes

Case dambreak_case(long n_fluid) {
  Case c;
  c.name = fmt::format("bench_dambreak_{}", n_fluid);
  c.particles.spacing = std::sqrt(0.32 / static_cast<double>(n_fluid));
  c.particles.h_over_spacing = 1.3;
  c.ppe.source_term = SourceTerm::mixed;
  c.ppe.theta = 0.03;
  c.ppe.tolerance = kTolerance;
  c.ppe.max_iterations = 20000;
  c.boundary.dummy_layers = 2;
  c.fluid_blocks.push_back({{0.0, 0.0}, {0.4, 0.8}});
  c.walls.push_back(
      {"tank", {{0.0, 0.0}, {1.6, 0.0}, {1.6, 1.6}, {0.0, 1.6}, {0.0, 0.0}}, FluidSide::left, {}});
  return c;
}

// The state of the first step up to the PPE, as Simulation builds it: u* = g dt (the initial
// velocity is zero), r* = r + u* dt, neighbours, summation density, free surface, source.
struct State {
  explicit State(long n) : c(dambreak_case(n)), kernel(c.kernel()) {
    p = build_case(c).particles;
    const double h = c.smoothing_length();
    radius = 2.3 * h;  // support 2h plus the 0.3h Verlet skin of Simulation
    const Vec2 g = c.fluid.gravity;
    u_star.assign(p.size(), Vec2{});
    for (std::size_t a = 0; a < p.n_fluid; ++a) {
      u_star[a] = kDt * g;
      p.position[a] += kDt * u_star[a];
    }
    nbr.build(p.position, p.active, p.n_rows(), radius);
    density();
    div.assign(p.n_rows(), 0.0);
    velocity_divergence(pairs, {p.position, p.mass, p.density}, u_star, div);
    source.assign(p.n_rows(), 0.0);
    for (std::size_t a = 0; a < p.n_rows(); ++a)
      source[a] = ppe_source(c.ppe.density_weight(), rho0(), p.density[a], div[a], kDt);
    assemble();
  }
  double rho0() const { return c.fluid.rest_density; }
  double eta2() const {
    const double eta = c.ppe.eta_over_h * c.smoothing_length();
    return eta * eta;
  }
  void density() {
    pairs.build(nbr, kernel, p.position, p.mass, std::span<double>(p.density.data(), p.n_rows()));
    for (std::size_t d = p.first_dummy(); d < p.size(); ++d) p.density[d] = rho0();
    const double limit = c.ppe.free_surface_threshold * rho0();
    for (std::size_t a = 0; a < p.n_rows(); ++a)
      p.free_surface[a] = p.active[a] && p.density[a] < limit ? 1 : 0;
  }
  void assemble() {
    assemble_ppe({p, pairs, source, rho0(), eta2(), c.boundary.dummy_pressure, c.fluid.gravity},
                 sys);
  }

  Case c;
  Kernel kernel;
  Particles p;
  double radius = 0.0;
  NeighbourList nbr;
  KernelPairs pairs;
  std::vector<Vec2> u_star;
  std::vector<double> div, source;
  PpeSystem sys;
};

// One state at a time (the 1e6 one takes about a gigabyte); benchmarks of one size run
// together, in registration order.
State& state(long n) {
  static std::unique_ptr<State> s;
  static long s_n = -1;
  if (s_n != n) {
    s.reset();
    s = std::make_unique<State>(n);
    s_n = n;
  }
  return *s;
}

void size_counters(benchmark::State& bs, const State& s) {
  bs.counters["fluid"] = static_cast<double>(s.p.n_fluid);
  bs.counters["unknowns"] = static_cast<double>(s.sys.matrix.rows());
  bs.counters["nnz"] = static_cast<double>(s.sys.matrix.nonZeros());
}

void BM_NeighbourBuild(benchmark::State& bs, long n) {
  State& s = state(n);
  NeighbourList list;
  for (auto _ : bs) {
    list.build(s.p.position, s.p.active, s.p.n_rows(), s.radius);
    benchmark::DoNotOptimize(list.n_entries());
  }
  size_counters(bs, s);
  bs.counters["entries_per_row"] =
      static_cast<double>(list.n_entries()) / static_cast<double>(s.p.n_rows());
  bs.SetItemsProcessed(bs.iterations() * static_cast<long>(s.p.n_rows()));
}

// The kernel pairs of one position set with the summation density (Eq. 16) from them: the
// one kernel evaluation per pair that every operator of the step then reads.
void BM_KernelPairsAndDensity(benchmark::State& bs, long n) {
  State& s = state(n);
  KernelPairs pairs;
  std::vector<double> out(s.p.n_rows());
  for (auto _ : bs) {
    pairs.build(s.nbr, s.kernel, s.p.position, s.p.mass, out);
    benchmark::DoNotOptimize(out.data());
  }
  size_counters(bs, s);
  bs.counters["pairs_per_row"] =
      static_cast<double>(pairs.n_pairs()) / static_cast<double>(s.p.n_rows());
  bs.SetItemsProcessed(bs.iterations() * static_cast<long>(s.p.n_rows()));
}

void BM_PpeAssembly(benchmark::State& bs, long n) {
  State& s = state(n);
  for (auto _ : bs) {
    s.assemble();
    benchmark::DoNotOptimize(s.sys.matrix.valuePtr());
  }
  size_counters(bs, s);
  bs.SetItemsProcessed(bs.iterations() * static_cast<long>(s.sys.matrix.rows()));
}

void solve_with(benchmark::State& bs, long n, PpeParams params) {
  State& s = state(n);
  params.tolerance = kTolerance;
  params.max_iterations = s.c.ppe.max_iterations;
  std::unique_ptr<LinearSolver> solver = make_linear_solver(params);
  const auto& A = s.sys.matrix;
  const auto& b = s.sys.rhs;
  Eigen::VectorXd x;
  SolveReport r;
  double setup = 0.0, solve = 0.0;
  for (auto _ : bs) {
    x = Eigen::VectorXd::Zero(A.rows());
    r = solver->solve(A, b, x);
    setup += r.setup_seconds;
    solve += r.solve_seconds;
  }
  if (!r.converged) bs.SkipWithError(fmt::format("{}: no convergence", solver->name()).c_str());
  size_counters(bs, s);
  bs.counters["iterations"] = r.iterations;
  bs.counters["residual"] = relative_residual(A, b, x);
  const double k = static_cast<double>(bs.iterations());
  bs.counters["setup_s"] = setup / k;
  bs.counters["solve_s"] = solve / k;
  bs.SetLabel(solver->name());
}

void BM_SolveEigenJacobi(benchmark::State& bs, long n) {
  PpeParams p;
  p.solver = PpeSolver::eigen;
  p.preconditioner = Preconditioner::jacobi;
  solve_with(bs, n, p);
}

void BM_SolveEigenIlut(benchmark::State& bs, long n) {
  PpeParams p;
  p.solver = PpeSolver::eigen;
  p.preconditioner = Preconditioner::ilut;
  solve_with(bs, n, p);
}

void BM_SolveHypre(benchmark::State& bs, long n, Krylov krylov) {
  PpeParams p;
  p.solver = PpeSolver::hypre;
  p.krylov = krylov;
  p.amg_reuse = false;  // every repetition pays the AMG setup, as hypre alone does
  solve_with(bs, n, p);
}

// BoomerAMG settings other than the wrapper's defaults (BiCGSTAB), to back the defaults.
void BM_AmgVariant(benchmark::State& bs, long n, HypreOptions o, const std::string& label) {
  State& s = state(n);
  o.tolerance = kTolerance;
  o.max_iterations = s.c.ppe.max_iterations;
  o.reuse_setup = false;
  std::unique_ptr<LinearSolver> solver = make_hypre_solver(o);
  const auto& A = s.sys.matrix;
  const auto& b = s.sys.rhs;
  Eigen::VectorXd x;
  SolveReport r;
  double setup = 0.0, solve = 0.0;
  for (auto _ : bs) {
    x = Eigen::VectorXd::Zero(A.rows());
    r = solver->solve(A, b, x);
    setup += r.setup_seconds;
    solve += r.solve_seconds;
  }
  if (!r.converged) bs.SkipWithError("no convergence");
  size_counters(bs, s);
  bs.counters["iterations"] = r.iterations;
  bs.counters["residual"] = r.residual;
  const double k = static_cast<double>(bs.iterations());
  bs.counters["setup_s"] = setup / k;
  bs.counters["solve_s"] = solve / k;
  bs.SetLabel(label);
}

// hypre alone: the same matrix and tolerance, BoomerAMG with the settings of the wrapper,
// through hypre's IJ interface as a hypre user would write it. The IJ matrix and vectors
// are built outside the timed region unless `with_ij`, so the plain variant is what hypre
// itself costs (AMG setup + Krylov solve).
void BM_HypreAlone(benchmark::State& bs, long n, Krylov krylov, bool with_ij) {
  State& s = state(n);
  ensure_hypre_initialised();
  const auto& A = s.sys.matrix;
  const int rows = static_cast<int>(A.rows());
  std::vector<int> row_index(static_cast<std::size_t>(rows)), row_size(row_index.size()),
      offd(row_index.size(), 0);
  for (int i = 0; i < rows; ++i) {
    row_index[i] = i;
    row_size[i] = A.outerIndexPtr()[i + 1] - A.outerIndexPtr()[i];
  }
  std::vector<double> zeros(row_index.size(), 0.0);
  HYPRE_IJMatrix ij = nullptr;
  HYPRE_IJVector ib = nullptr, ix = nullptr;
  auto build = [&] {
    HYPRE_IJMatrixCreate(MPI_COMM_SELF, 0, rows - 1, 0, rows - 1, &ij);
    HYPRE_IJMatrixSetObjectType(ij, HYPRE_PARCSR);
    HYPRE_IJMatrixSetDiagOffdSizes(ij, row_size.data(), offd.data());
    HYPRE_IJMatrixInitialize(ij);
    HYPRE_IJMatrixSetValues(ij, rows, row_size.data(), row_index.data(), A.innerIndexPtr(),
                            A.valuePtr());
    HYPRE_IJMatrixAssemble(ij);
    HYPRE_IJVectorCreate(MPI_COMM_SELF, 0, rows - 1, &ib);
    HYPRE_IJVectorSetObjectType(ib, HYPRE_PARCSR);
    HYPRE_IJVectorInitialize(ib);
    HYPRE_IJVectorSetValues(ib, rows, row_index.data(), s.sys.rhs.data());
    HYPRE_IJVectorAssemble(ib);
    HYPRE_IJVectorCreate(MPI_COMM_SELF, 0, rows - 1, &ix);
    HYPRE_IJVectorSetObjectType(ix, HYPRE_PARCSR);
    HYPRE_IJVectorInitialize(ix);
    HYPRE_IJVectorSetValues(ix, rows, row_index.data(), zeros.data());
    HYPRE_IJVectorAssemble(ix);
  };
  auto destroy = [&] {
    HYPRE_IJMatrixDestroy(ij);
    HYPRE_IJVectorDestroy(ib);
    HYPRE_IJVectorDestroy(ix);
  };
  int iterations = 0;
  Eigen::VectorXd x(rows);
  if (!with_ij) build();
  for (auto _ : bs) {
    if (with_ij) {
      build();
    } else {
      bs.PauseTiming();
      HYPRE_IJVectorSetValues(ix, rows, row_index.data(), zeros.data());
      bs.ResumeTiming();
    }
    HYPRE_ParCSRMatrix pA;
    HYPRE_ParVector pb, px;
    HYPRE_IJMatrixGetObject(ij, reinterpret_cast<void**>(&pA));
    HYPRE_IJVectorGetObject(ib, reinterpret_cast<void**>(&pb));
    HYPRE_IJVectorGetObject(ix, reinterpret_cast<void**>(&px));
    HYPRE_Solver amg, k;
    HYPRE_BoomerAMGCreate(&amg);
    HYPRE_BoomerAMGSetPrintLevel(amg, 0);
    HYPRE_BoomerAMGSetMaxIter(amg, 1);
    HYPRE_BoomerAMGSetTol(amg, 0.0);
    // The wrapper's settings for a system of this size (HypreOptions' size rule).
    const HypreOptions defaults;
    const bool small = A.rows() < defaults.small_rows;
    HYPRE_BoomerAMGSetStrongThreshold(
        amg, small ? defaults.small_strong_threshold : defaults.strong_threshold);
    HYPRE_BoomerAMGSetAggNumLevels(
        amg, small ? defaults.small_aggressive_levels : defaults.aggressive_levels);
    HYPRE_BoomerAMGSetCoarsenType(amg, 10);
    HYPRE_BoomerAMGSetInterpType(amg, 6);
    HYPRE_BoomerAMGSetPMaxElmts(amg, 4);
    HYPRE_BoomerAMGSetCycleRelaxType(amg, 3, 1);
    HYPRE_BoomerAMGSetCycleRelaxType(amg, 4, 2);
    HYPRE_BoomerAMGSetCycleRelaxType(amg, 9, 3);
    if (krylov == Krylov::gmres) {
      HYPRE_ParCSRGMRESCreate(MPI_COMM_SELF, &k);
      HYPRE_ParCSRGMRESSetKDim(k, 20);
      HYPRE_ParCSRGMRESSetTol(k, kTolerance);
      HYPRE_ParCSRGMRESSetMaxIter(k, 20000);
      HYPRE_ParCSRGMRESSetPrecond(k, HYPRE_BoomerAMGSolve, HYPRE_BoomerAMGSetup, amg);
      HYPRE_ParCSRGMRESSetup(k, pA, pb, px);
      HYPRE_ParCSRGMRESSolve(k, pA, pb, px);
      HYPRE_ParCSRGMRESGetNumIterations(k, &iterations);
      HYPRE_ParCSRGMRESDestroy(k);
    } else {
      HYPRE_ParCSRBiCGSTABCreate(MPI_COMM_SELF, &k);
      HYPRE_ParCSRBiCGSTABSetTol(k, kTolerance);
      HYPRE_ParCSRBiCGSTABSetMaxIter(k, 20000);
      HYPRE_ParCSRBiCGSTABSetPrecond(k, HYPRE_BoomerAMGSolve, HYPRE_BoomerAMGSetup, amg);
      HYPRE_ParCSRBiCGSTABSetup(k, pA, pb, px);
      HYPRE_ParCSRBiCGSTABSolve(k, pA, pb, px);
      HYPRE_ParCSRBiCGSTABGetNumIterations(k, &iterations);
      HYPRE_ParCSRBiCGSTABDestroy(k);
    }
    HYPRE_BoomerAMGDestroy(amg);
    HYPRE_ClearAllErrors();
    bs.PauseTiming();
    HYPRE_IJVectorGetValues(ix, rows, row_index.data(), x.data());
    if (with_ij) destroy();
    bs.ResumeTiming();
  }
  if (!with_ij) destroy();
  size_counters(bs, s);
  bs.counters["iterations"] = iterations;
  bs.counters["residual"] = relative_residual(A, s.sys.rhs, x);
  bs.SetLabel(fmt::format("hypre-boomeramg-{}{}", to_string(krylov), with_ij ? "+ij" : ""));
}

// Whole time steps of the dam break with one PPE solver: warm starts, changing unknowns and
// (optionally) AMG reuse as in a run. The run starts from the initial column every time the
// benchmark is entered and makes a fixed number of steps, so solvers see the same flow.
// Counters: mean PPE iterations and PPE setup/solve seconds per step.
void BM_Step(benchmark::State& bs, long n, PpeParams ppe, int warmup) {
  Case c = dambreak_case(n);
  ppe.source_term = c.ppe.source_term;
  ppe.theta = c.ppe.theta;
  ppe.max_iterations = 20000;
  c.ppe = ppe;
  c.time.end = 10.0;
  Simulation sim(c);
  for (int i = 0; i < warmup; ++i) sim.step();
  double iterations = 0, setup = 0, solve = 0;
  for (auto _ : bs) {
    sim.step();
    const StepDiagnostics& d = sim.diagnostics();
    iterations += d.ppe_iterations;
    setup += d.ppe_setup_seconds;
    solve += d.ppe_solve_seconds;
  }
  const double k = static_cast<double>(bs.iterations());
  bs.counters["fluid"] = static_cast<double>(sim.particles().n_fluid);
  bs.counters["unknowns"] = sim.diagnostics().ppe_unknowns;
  bs.counters["iterations"] = iterations / k;
  bs.counters["ppe_setup_s"] = setup / k;
  bs.counters["ppe_solve_s"] = solve / k;
  bs.SetItemsProcessed(bs.iterations() * static_cast<long>(sim.particles().n_fluid));
  bs.SetLabel(sim.solver_name());
}

void register_steps() {
  struct Solver {
    std::string name;
    PpeParams p;
  };
  std::vector<Solver> solvers;
  auto add = [&](std::string name, PpeSolver s, Krylov k, bool reuse) {
    PpeParams p;
    p.solver = s;
    p.krylov = k;
    p.amg_reuse = reuse;
    p.tolerance = kTolerance;
    solvers.push_back({std::move(name), p});
  };
  add("eigen_jacobi", PpeSolver::eigen, Krylov::bicgstab, false);
  add("hypre_bicgstab", PpeSolver::hypre, Krylov::bicgstab, false);
  add("hypre_gmres", PpeSolver::hypre, Krylov::gmres, false);
  add("hypre_bicgstab_reuse", PpeSolver::hypre, Krylov::bicgstab, true);
  add("hypre_gmres_reuse", PpeSolver::hypre, Krylov::gmres, true);
  // Sizes around the eigen/hypre crossover, then the large ones; steps per size.
  const std::vector<std::pair<long, int>> sizes = {
      {500, 100}, {1000, 100}, {2000, 60}, {4000, 40}, {10000, 30}, {100000, 10}, {1000000, 3}};
  for (auto [n, steps] : sizes) {
    const std::string tag = n == 10000     ? "N1e4"
                            : n == 100000  ? "N1e5"
                            : n == 1000000 ? "N1e6"
                                           : fmt::format("N{}", n);
    for (const Solver& s : solvers)
      benchmark::RegisterBenchmark(("step_" + s.name + "/" + tag).c_str(),
                                   [n, p = s.p](benchmark::State& st) { BM_Step(st, n, p, 5); })
          ->Iterations(steps)
          ->Unit(benchmark::kMillisecond)
          ->MeasureProcessCPUTime()
          ->UseRealTime();
  }
}

void register_all() {
  for (long n : {10000L, 100000L, 1000000L}) {
    const std::string tag = n == 10000 ? "N1e4" : n == 100000 ? "N1e5" : "N1e6";
    auto reg = [&](const std::string& what, auto fn) {
      return benchmark::RegisterBenchmark((what + "/" + tag).c_str(), fn)
          ->Unit(benchmark::kMillisecond)
          ->MeasureProcessCPUTime()
          ->UseRealTime();
    };
    reg("neighbour_build", [n](benchmark::State& s) { BM_NeighbourBuild(s, n); });
    reg("kernel_pairs_and_density", [n](benchmark::State& s) { BM_KernelPairsAndDensity(s, n); });
    reg("ppe_assembly", [n](benchmark::State& s) { BM_PpeAssembly(s, n); });
    reg("ppe_solve_eigen_jacobi", [n](benchmark::State& s) { BM_SolveEigenJacobi(s, n); });
    reg("ppe_solve_eigen_ilut", [n](benchmark::State& s) { BM_SolveEigenIlut(s, n); });
    reg("ppe_solve_hypre_bicgstab",
        [n](benchmark::State& s) { BM_SolveHypre(s, n, Krylov::bicgstab); });
    reg("ppe_solve_hypre_gmres", [n](benchmark::State& s) { BM_SolveHypre(s, n, Krylov::gmres); });
    reg("hypre_alone_bicgstab",
        [n](benchmark::State& s) { BM_HypreAlone(s, n, Krylov::bicgstab, false); });
    reg("hypre_alone_bicgstab_ij",
        [n](benchmark::State& s) { BM_HypreAlone(s, n, Krylov::bicgstab, true); });
    reg("hypre_alone_gmres",
        [n](benchmark::State& s) { BM_HypreAlone(s, n, Krylov::gmres, false); });
    struct Variant {
      std::string name;
      HypreOptions o;
    };
    std::vector<Variant> variants;
    auto variant = [&](std::string name, auto&& change) {
      HypreOptions o;
      o.small_rows = 0;  // the variants change the large-system settings at every size
      change(o);
      variants.push_back({std::move(name), o});
    };
    variant("strong0.5", [](HypreOptions& o) { o.strong_threshold = 0.5; });
    variant("pmis", [](HypreOptions& o) { o.coarsen_type = 8; });
    variant("pmax2", [](HypreOptions& o) { o.p_max_elements = 2; });
    variant("aggressive1", [](HypreOptions& o) { o.aggressive_levels = 1; });
    variant("pmis_aggressive1", [](HypreOptions& o) {
      o.coarsen_type = 8;
      o.aggressive_levels = 1;
    });
    for (const Variant& v : variants)
      reg("amg_variant_" + v.name, [n, v](benchmark::State& s) {
        BM_AmgVariant(s, n, v.o, "hypre-boomeramg-bicgstab " + v.name);
      });
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (auto rc = isph::maybe_run_solver_worker(argc, argv)) return *rc;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  register_all();
  register_steps();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
