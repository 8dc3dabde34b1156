// PPE assembly (Eq. 14 with the Laplacian of Eq. 19) and linear solve.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "isph/cases/builder.hpp"
#include "isph/hypre/solver_choice.hpp"
#include "isph/ppe/assembly.hpp"
#include "isph/ppe/linear_solver.hpp"
#include "isph/ppe/wall_tangent.hpp"
#include "isph/sph/operators.hpp"
#include "test_support.hpp"

namespace {

using isph::Kind;
using isph::Vec2;

constexpr double kWidth = 0.4, kDepth = 0.4;

// Still water 0.4 m x 0.4 m in an open tank (walls as one polyline up to 0.6 m), prepared
// like the first step of Simulation: summation density (Eq. 16) for fluid and wall rows, rho0
// for dummies, free surface where rho < beta rho0, u* = g dt for fluid and zero for walls and
// dummies, the divergence-free source (theta = 0), then the PPE solved from p = 0.
struct StillWater {
  isph::Case c;
  isph::BuiltCase built;
  isph::Kernel kernel;
  isph::NeighbourList nbr;
  isph::PpeSystem sys;
  isph::SolveReport report;
  Eigen::VectorXd x;
  std::vector<double> pressure;  // per particle; dummies take their owner's

  static isph::Case make_case(double dx) {
    return isph::test::still_water_case(kWidth, kDepth, dx, 0.6);
  }

  explicit StillWater(double dx = 0.02, double tolerance = 1e-10)
      : c(make_case(dx)), built(isph::build_case(c)), kernel(c.kernel()) {
    isph::Particles& p = built.particles;
    isph::test::assemble_still_water_ppe(c, p, kernel, nbr, sys);
    c.ppe.tolerance = tolerance;
    auto solver = isph::make_linear_solver(c.ppe);
    x = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(sys.particle_of.size()));
    report = solver->solve(sys.matrix, sys.rhs, x);
    pressure.assign(p.size(), 0.0);
    for (std::size_t a = 0; a < p.n_rows(); ++a)
      if (sys.unknown_of[a] >= 0) pressure[a] = x[sys.unknown_of[a]];
    for (std::size_t d = p.first_dummy(); d < p.size(); ++d)
      pressure[d] = pressure[static_cast<std::size_t>(p.owner[d])];
  }

  double dx() const { return c.particles.spacing; }
  // The water surface H: the centre line of the top fluid row, where the free-surface
  // condition p = 0 is imposed (the block top minus dx/2). Comparing with the block top
  // instead would add rho g dx/2 everywhere: 98 Pa, 5 % at mid-depth for dx = 0.02.
  double surface() const { return kDepth - 0.5 * dx(); }
  // Interior: fluid particles at least 2h from every wall line and 2h below the surface.
  bool interior(Vec2 r) const {
    const double s = kernel.support();
    return r.x >= s && r.x <= kWidth - s && r.y >= s && r.y <= surface() - s;
  }
  // Least-squares slope dp/dy over the interior, divided by -rho g (1 is hydrostatic).
  double gradient_ratio() const {
    const auto& p = built.particles;
    double sy = 0, sp = 0, syy = 0, syp = 0;
    int n = 0;
    for (std::size_t a = 0; a < p.n_fluid; ++a) {
      const Vec2 r = p.position[a];
      if (!interior(r)) continue;
      sy += r.y;
      sp += pressure[a];
      syy += r.y * r.y;
      syp += r.y * pressure[a];
      ++n;
    }
    const double slope = (n * syp - sy * sp) / (n * syy - sy * sy);
    return -slope / (c.fluid.rest_density * -c.fluid.gravity.y);
  }
};

TEST(Ppe, StillWaterSolveConvergesToItsTolerance) {
  const StillWater s;
  EXPECT_TRUE(s.report.converged);
  EXPECT_GT(s.report.iterations, 0);
  // The reported residual is the true one, ||b - A x|| / ||b||, and meets the tolerance
  // (measured 4.8e-11 for a tolerance of 1e-10 in 46 iterations).
  const double true_residual = (s.sys.rhs - s.sys.matrix * s.x).norm() / s.sys.rhs.norm();
  EXPECT_NEAR(s.report.residual, true_residual, 1e-3 * true_residual + 1e-15);
  EXPECT_LE(s.report.residual, s.c.ppe.tolerance);
  EXPECT_EQ(s.sys.anchored, 0);  // every group of unknowns reaches the free surface
}

TEST(Ppe, StillWaterFreeSurfaceIsTheTopRow) {
  // The definition of H below rests on this. With beta = 0.99 it is marginal: the second row
  // sums to 0.99043 rho0 (measured), the top row to 0.763 rho0.
  const StillWater s;
  const auto& p = s.built.particles;
  long top = 0, wrong = 0;
  for (std::size_t a = 0; a < p.n_fluid; ++a) {
    const bool is_top = std::abs(p.position[a].y - s.surface()) < 1e-9;
    top += is_top;
    wrong += (p.free_surface[a] != 0) != is_top;
  }
  EXPECT_EQ(top, std::lround(kWidth / s.dx()));
  EXPECT_EQ(wrong, 0);
  // Dry wall particles above the water are free surface too (DESIGN: rho* ~ 0.76 rho0).
  for (std::size_t a = p.first_wall(); a < p.n_rows(); ++a)
    if (p.position[a].y > s.surface() + 1e-9) {
      EXPECT_TRUE(p.free_surface[a]) << "wall particle at y = " << p.position[a].y;
    }
}

TEST(Ppe, StillWaterPressureIsHydrostatic) {
  // The correction must cancel gravity, so the PPE gives p ~ rho g (H - y). The paper's
  // boundary (dummies take their wall particle's pressure: homogeneous Neumann) is only
  // consistent to first order near walls: measured at dx = 0.02 the interior pressure
  // gradient is 0.894 rho g and the worst interior point is 16.0 % below rho g (H - y)
  // (near the surface, where H - y is smallest). Tolerances: 15 % on the gradient, 20 %
  // pointwise. The error shrinks with dx (next test), so it is discretisation, not a bug.
  const StillWater s;
  const auto& p = s.built.particles;
  const double rho_g = s.c.fluid.rest_density * -s.c.fluid.gravity.y;
  double worst = 0.0;
  int n = 0;
  for (std::size_t a = 0; a < p.n_fluid; ++a) {
    const Vec2 r = p.position[a];
    if (!s.interior(r)) continue;
    const double exact = rho_g * (s.surface() - r.y);
    worst = std::max(worst, std::abs(s.pressure[a] - exact) / exact);
    ++n;
  }
  EXPECT_EQ(n, 14 * 14);  // x, y in [0.06, 0.34]: the test is not vacuous
  EXPECT_LT(worst, 0.20);
  EXPECT_NEAR(s.gradient_ratio(), 1.0, 0.15);
  // Pressure is positive everywhere in the water and zero on the free surface.
  for (std::size_t a = 0; a < p.n_fluid; ++a) {
    if (p.free_surface[a]) {
      EXPECT_EQ(s.pressure[a], 0.0);
    } else {
      EXPECT_GT(s.pressure[a], 0.0) << "at y = " << p.position[a].y;
    }
  }
}

TEST(Ppe, StillWaterPressureIsSymmetricAcrossTheTank) {
  // The tank is mirror-symmetric about x = W/2, so p(x, y) = p(W - x, y). Measured 1.1e-14
  // of max p: the iteration keeps the mirror symmetry of the data to rounding, whatever
  // its residual. Tolerance 1e-9: rounding with room, far below any real asymmetry (a
  // one-sided wall or corner error shows up at the 1e-3 level).
  const StillWater s;
  const auto& p = s.built.particles;
  double worst = 0.0, pmax = 0.0;
  for (std::size_t a = 0; a < p.n_fluid; ++a) pmax = std::max(pmax, s.pressure[a]);
  for (std::size_t a = 0; a < p.n_fluid; ++a)
    for (std::size_t b = 0; b < p.n_fluid; ++b)
      if (std::abs(p.position[a].x + p.position[b].x - kWidth) < 1e-9 &&
          std::abs(p.position[a].y - p.position[b].y) < 1e-9)
        worst = std::max(worst, std::abs(s.pressure[a] - s.pressure[b]) / pmax);
  EXPECT_LT(worst, 1e-9);
}

TEST(Ppe, StillWaterPressureConvergesWithResolution) {
  // Measured gradient ratio: 0.827 (dx 0.04), 0.894 (0.02), 0.935 (0.01), 0.957 (0.005):
  // the error falls by 0.61 from dx = 0.02 to 0.01. Require a fall to below 0.8 of it.
  const double coarse = std::abs(StillWater(0.02).gradient_ratio() - 1.0);
  const double fine = std::abs(StillWater(0.01).gradient_ratio() - 1.0);
  EXPECT_LT(fine, 0.8 * coarse);
  EXPECT_LT(fine, 0.09);  // measured 0.065
}

// Fluid particles only (no walls), on lattices placed apart: unknowns form separate groups.
struct Groups {
  isph::Particles p;
  isph::Kernel kernel{isph::KernelKind::cubic_spline, 1.3 * 0.02};
  isph::NeighbourList nbr;
  isph::KernelPairs pairs;
  std::vector<double> source;

  // An n x m lattice at `origin`; `open` gives the top row p = 0 (free surface).
  void add_block(Vec2 origin, int n, int m, bool open) {
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < n; ++i) {
        const std::size_t k = p.size();
        p.resize(k + 1);
        p.position[k] = origin + Vec2{0.02 * i, 0.02 * j};
        p.free_surface[k] = open && j == m - 1;
      }
  }
  void finish() {
    p.n_fluid = p.size();
    double lattice_sum = 0.0;
    for (int i = -4; i <= 4; ++i)
      for (int j = -4; j <= 4; ++j) lattice_sum += kernel.value(0.02 * std::hypot(i, j));
    for (std::size_t a = 0; a < p.size(); ++a) {
      p.mass[a] = 1000.0 / lattice_sum;
      p.density[a] = 1000.0;
    }
    build_pairs();
    source.assign(p.size(), 0.0);
    for (std::size_t a = 0; a < p.size(); ++a) source[a] = 1.0 + 0.1 * static_cast<double>(a % 7);
  }
  // Neighbours and kernel pairs at the current positions.
  void build_pairs() {
    nbr.build(p.position, p.active, p.n_rows(), kernel.support());
    pairs.build(nbr, kernel, p.position);
  }
  // Assembles into `sys`, which keeps what the assembly carries from one call to the next.
  void assemble_into(isph::PpeSystem& sys) const {
    const double eta = 0.1 * kernel.smoothing_length();
    isph::assemble_ppe(
        {p, pairs, source, 1000.0, eta * eta, isph::DummyPressure::wall, {0.0, -9.81}}, sys);
  }
  isph::PpeSystem assemble() const {
    isph::PpeSystem sys;
    assemble_into(sys);
    return sys;
  }
};

// Rows that read p_i = 0: a lone unit diagonal and rhs 0 (anchored, or no neighbour at all),
// counted for the particles [first, last) that are not on the free surface (whose rows are
// p = 0 by definition).
int pinned_rows(const isph::PpeSystem& sys, const isph::Particles& p, std::size_t first,
                std::size_t last) {
  int pinned = 0;
  for (std::size_t a = first; a < last; ++a) {
    const int i = sys.unknown_of[a];
    if (i < 0 || p.free_surface[a]) continue;
    int entries = 0;
    bool unit_diagonal = false;
    for (isph::SparseMatrix::InnerIterator it(sys.matrix, i); it; ++it) {
      if (it.value() != 0.0) ++entries;
      if (it.col() == i && it.value() == 1.0) unit_diagonal = true;
    }
    if (entries == 1 && unit_diagonal && sys.rhs[i] == 0.0) ++pinned;
  }
  return pinned;
}

TEST(Ppe, DetachedGroupsAreAnchoredNotSingular) {
  // A column open to the free surface, two closed blobs far from it (no path to any p = 0:
  // their rows sum to zero, a singular block) and one lone particle with no neighbour.
  Groups g;
  g.add_block({0.0, 0.0}, 5, 6, true);   // particles [0, 30)
  g.add_block({1.0, 0.0}, 3, 3, false);  // [30, 39)
  g.add_block({2.0, 1.0}, 2, 4, false);  // [39, 47)
  g.add_block({3.0, 3.0}, 1, 1, false);  // 47
  g.finish();
  const isph::PpeSystem sys = g.assemble();
  EXPECT_EQ(sys.anchored, 2);  // one per closed blob; the lone row is p = 0 already
  EXPECT_EQ(pinned_rows(sys, g.p, 0, 30), 0);
  EXPECT_EQ(pinned_rows(sys, g.p, 30, 39), 1);
  EXPECT_EQ(pinned_rows(sys, g.p, 39, 47), 1);
  EXPECT_EQ(pinned_rows(sys, g.p, 47, 48), 1);
  isph::PpeParams params;
  params.tolerance = 1e-10;
  auto solver = isph::make_linear_solver(params);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.matrix.rows());
  const isph::SolveReport r = solver->solve(sys.matrix, sys.rhs, x);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.residual, 1e-10);
  EXPECT_TRUE(x.allFinite());

  // Anchoring must not touch the group that reaches the free surface: its solution equals
  // the one of the column alone (tolerance 1e-7 relative: two solves to a 1e-10 residual).
  Groups alone;
  alone.add_block({0.0, 0.0}, 5, 6, true);
  alone.finish();
  const isph::PpeSystem sys_alone = alone.assemble();
  EXPECT_EQ(sys_alone.anchored, 0);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(sys_alone.matrix.rows());
  ASSERT_TRUE(solver->solve(sys_alone.matrix, sys_alone.rhs, y).converged);
  for (int i = 0; i < y.size(); ++i) {
    const int particle = sys_alone.particle_of[i];
    const int unknown = sys.unknown_of[static_cast<std::size_t>(particle)];
    ASSERT_GE(unknown, 0);
    EXPECT_NEAR(x[unknown], y[i], 1e-7 * y.cwiseAbs().maxCoeff()) << "particle " << particle;
  }
}

// For still water the pressure of a dummy below the bed must exceed its wall particle's by
// rho0 |g| depth: p_dummy = p_wall + rho0 g.(r_dummy - r_wall). (DESIGN.md wrote the
// difference the other way round; the code had followed it.) The option remains
// experimental: in the still-water PPE of this file it gives 1.87 rho g (H - y), because the
// wall's divergence source already carries the wall flux and the offset counts it twice.
TEST(Ppe, HydrostaticDummyPressureIncreasesWithDepth) {
  const Vec2 g{0.0, -9.81};
  const Vec2 wall{0.5, -0.01}, dummy{0.5, -0.03};
  const double p =
      isph::dummy_pressure(isph::DummyPressure::hydrostatic, 1000.0, 1000.0, g, wall, dummy);
  EXPECT_NEAR(p, 1000.0 + 1000.0 * 9.81 * 0.02, 1e-9);
}

}  // namespace

// The row numbering is stable: the same particles give renumbered = false, a re-sort of the
// fluid (other particles on the same indices) gives true, so a kept AMG hierarchy is dropped.
TEST(Ppe, RenumberedOnlyWhenRowsChangeParticles) {
  Groups g;
  g.add_block({0.0, 0.0}, 5, 6, true);
  g.finish();
  isph::PpeSystem sys;
  auto assemble = [&] { g.assemble_into(sys); };
  assemble();
  EXPECT_TRUE(sys.renumbered);  // the first assembly
  assemble();
  EXPECT_FALSE(sys.renumbered);
  std::vector<int> reversed(g.p.n_fluid);
  for (std::size_t i = 0; i < reversed.size(); ++i)
    reversed[i] = static_cast<int>(reversed.size() - 1 - i);
  g.p.permute_fluid(reversed);
  g.build_pairs();
  assemble();
  EXPECT_TRUE(sys.renumbered);
  assemble();
  EXPECT_FALSE(sys.renumbered);
}

// ppe.wall_tangent = "fluid" (ppe/wall_tangent.hpp): fluid sliding along the bed at 1 m/s, on
// particles moved off the lattice by up to 0.15 dx, makes a divergence at the bed's wall
// particles from the tangential part of their neighbour sums alone (2.8 1/s at most here),
// which Eq. 18 with the wall's own velocity sees and the fluid's mean tangential velocity
// removes (4e-14 1/s). Bed particles 3 dx and more from a side wall, so that the wall and
// dummy rows around them are regular.
TEST(WallTangent, FluidSlidingAlongAWallMakesNoDivergenceThere) {
  isph::Case c = isph::test::still_water_case(kWidth, kDepth, 0.02, 0.6);
  isph::BuiltCase built = isph::build_case(c);
  isph::Particles& p = built.particles;
  const isph::Kernel kernel = c.kernel();
  const double dx = c.particles.spacing;
  std::mt19937 rng(12345);  // a fixed sequence: the test is the same on every run
  std::uniform_real_distribution<double> jitter(-0.15 * dx, 0.15 * dx);
  for (std::size_t a = 0; a < p.n_fluid; ++a) p.position[a] += Vec2{jitter(rng), jitter(rng)};
  isph::NeighbourList nbr;
  nbr.build(p.position, p.active, p.n_rows(), kernel.support());
  isph::KernelPairs pairs;
  pairs.build(nbr, kernel, p.position, p.mass, std::span<double>(p.density.data(), p.n_rows()));
  std::vector<Vec2> u(p.size());
  for (std::size_t a = 0; a < p.n_fluid; ++a) u[a] = {1.0, 0.0};
  std::vector<double> wall_velocity(p.n_rows());
  isph::velocity_divergence(pairs, {p.position, p.mass, p.density}, u, wall_velocity);
  std::vector<double> fluid_mean = wall_velocity;
  std::vector<Vec2> load(p.n_rows());
  isph::wall_tangent_loads(pairs, p, load);
  isph::add_wall_tangent_divergence(pairs, p, load, u, fluid_mean);
  double largest_wall = 0.0, largest_fluid = 0.0;
  int bed = 0;
  for (std::size_t a = p.first_wall(); a < p.n_rows(); ++a) {
    const Vec2 x = p.position[a];
    if (x.y > 0.0 || x.x < 3 * dx || x.x > kWidth - 3 * dx) continue;
    ++bed;
    largest_wall = std::max(largest_wall, std::abs(wall_velocity[a]));
    largest_fluid = std::max(largest_fluid, std::abs(fluid_mean[a]));
  }
  ASSERT_GT(bed, 10);
  EXPECT_GT(largest_wall, 1.0);
  EXPECT_LT(largest_fluid, 1e-9);
}
