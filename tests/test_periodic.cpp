// Periodic boundaries ([domain] periodic_x, periodic_y): neighbour lists across the period
// against brute force with the minimum image, a periodic lattice with no edge, the PPE of a
// domain with no free surface, and the wrap of particles that cross a period's side.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "isph/cases/builder.hpp"
#include "isph/io/case_reader.hpp"
#include "isph/neighbours/neighbour_list.hpp"
#include "isph/solver/simulation.hpp"
#include "isph/sph/operators.hpp"

namespace {

using isph::NeighbourList;
using isph::Periodicity;
using isph::Vec2;

// Every row must hold exactly {b active : |minimum image of r_a - r_b| < radius}, each once.
// The brute force takes the minimum image its own way (every image within one period), so
// it does not share the list's expression.
void expect_brute_force(const NeighbourList& list, const std::vector<Vec2>& x,
                        const Periodicity& per, double radius) {
  long missing = 0, spurious = 0, duplicated = 0, across = 0;
  for (std::size_t a = 0; a < x.size(); ++a) {
    std::set<int> expected;
    for (std::size_t b = 0; b < x.size(); ++b) {
      double best = std::numeric_limits<double>::max();
      for (int i = -1; i <= 1; ++i)
        for (int j = -1; j <= 1; ++j) {
          if ((i != 0 && !per.x) || (j != 0 && !per.y)) continue;
          const Vec2 image = x[b] + Vec2{i * per.length.x, j * per.length.y};
          best = std::min(best, isph::norm2(x[a] - image));
        }
      if (best < radius * radius) {
        expected.insert(static_cast<int>(b));
        across += isph::norm2(x[a] - x[b]) >= radius * radius ? 1 : 0;
      }
    }
    const auto row = list.of(a);
    const std::set<int> got(row.begin(), row.end());
    duplicated += static_cast<long>(row.size() - got.size());
    for (int b : expected)
      if (!got.count(b) && ++missing <= 5) ADD_FAILURE() << "row " << a << " misses " << b;
    for (int b : got)
      if (!expected.count(b) && ++spurious <= 5) ADD_FAILURE() << "row " << a << " has " << b;
  }
  EXPECT_EQ(missing, 0);
  EXPECT_EQ(spurious, 0);
  EXPECT_EQ(duplicated, 0);
  EXPECT_GT(across, 0) << "no pair reached across a period: the test proves nothing";
}

TEST(PeriodicNeighbours, MatchBruteForceWithMinimumImage) {
  std::mt19937 rng(7);
  const double radius = 0.1;
  // Periods of many cells, of 3, of 2 (each cell's neighbours wrap onto one another) in x,
  // y periodic or not; some points lie outside the period (r* before the wrap).
  for (double lx : {1.0, 0.35, 0.21})
    for (bool py : {false, true}) {
      Periodicity per;
      per.x = true;
      per.y = py;
      per.lo = {-0.3, 0.2};
      per.length = {lx, 0.6};
      std::uniform_real_distribution<double> ux(per.lo.x - 0.02, per.lo.x + lx + 0.02);
      std::uniform_real_distribution<double> uy(per.lo.y, per.lo.y + per.length.y);
      std::vector<Vec2> x(400);
      for (auto& p : x) p = {ux(rng), uy(rng)};
      std::vector<std::uint8_t> active(x.size(), 1);
      NeighbourList list;
      list.build(x, active, x.size(), radius, per);
      SCOPED_TRACE("period " + std::to_string(lx) + (py ? ", y periodic" : ""));
      expect_brute_force(list, x, per, radius);
    }
}

TEST(PeriodicNeighbours, SeparationIsTheMinimumImage) {
  Periodicity per;
  per.x = true;
  per.lo = {0.0, 0.0};
  per.length = {1.0, 0.0};
  const Vec2 d = per.separation({0.02, 0.5}, {0.97, 0.1});
  EXPECT_NEAR(d.x, 0.05, 1e-15);
  EXPECT_EQ(d.y, 0.4);  // not periodic in y: the plain difference
  const Periodicity none;
  const Vec2 a{0.3, 0.7}, b{-0.45, 0.1};
  EXPECT_EQ(none.separation(a, b).x, (a - b).x);  // bit for bit
  EXPECT_EQ(none.separation(a, b).y, (a - b).y);
  EXPECT_DOUBLE_EQ(per.wrap({1.25, 3.0}).x, 0.25);
  EXPECT_DOUBLE_EQ(per.wrap({-0.25, 3.0}).x, 0.75);
  EXPECT_EQ(per.wrap({1.0, 3.0}).x, 0.0);  // the upper end is the lower one
  EXPECT_EQ(per.wrap({0.5, 3.0}).y, 3.0);
}

isph::Case taylor_green(const std::vector<std::string>& sets = {}) {
  return isph::read_case(std::string(ISPH_SOURCE_DIR) + "/cases/verification/taylor_green.toml",
                         sets);
}

// The Taylor-Green case's lattice has no edge: every particle sums to rho0 (Eq. 16) as an
// interior particle of an unbounded lattice does, none is free surface, and the gradient of
// a constant pressure (Eq. 17) vanishes everywhere. Without the periods the edge particles
// of the same lattice sum to about 0.75 rho0, so the test would notice their loss.
TEST(PeriodicLattice, RestDensityAndNoGradientEverywhere) {
  const isph::Case c = taylor_green({"particles.spacing=0.1"});
  const isph::Simulation sim(c);
  const isph::Particles& p = sim.particles();
  ASSERT_EQ(p.n_fluid, 100u);
  ASSERT_EQ(p.n_wall + p.n_dummy, 0u);
  for (std::size_t a = 0; a < p.n_fluid; ++a) {
    // 1e-12 relative: the rounding of a sum of about 20 terms.
    EXPECT_NEAR(p.density[a], c.fluid.rest_density, 1e-12 * c.fluid.rest_density) << a;
    EXPECT_EQ(p.free_surface[a], 0) << a;
  }
  const isph::KernelPairs& pairs = sim.step_state().pairs;
  std::vector<double> pressure(p.size(), 1234.5);
  std::vector<Vec2> grad(p.n_fluid);
  isph::pressure_gradient(pairs, {p.position, p.mass, p.density}, pressure, grad);
  // The scale of one pair's term: m p / rho^2 |grad W| ~ p / (rho h); 1e-12 of it.
  const double scale = 1234.5 / (c.fluid.rest_density * c.smoothing_length());
  for (std::size_t a = 0; a < p.n_fluid; ++a) {
    EXPECT_NEAR(grad[a].x, 0.0, 1e-12 * scale) << a;
    EXPECT_NEAR(grad[a].y, 0.0, 1e-12 * scale) << a;
  }
  std::vector<double> divergence(p.n_fluid);
  isph::position_divergence(pairs, {p.position, p.mass, p.density}, divergence);
  // Every particle has the position divergence of an unbounded lattice's interior: 2 (1 + eps)
  // with the lattice bias eps (2.021 at h = 1.3 dx), the same everywhere to rounding.
  EXPECT_NEAR(divergence[0], 2.0, 0.05);
  for (std::size_t a = 0; a < p.n_fluid; ++a) EXPECT_NEAR(divergence[a], divergence[0], 1e-12) << a;

  isph::Case open = c;
  open.domain = {};
  open.taylor_green.reset();
  const isph::Simulation bounded(open);
  double lowest = c.fluid.rest_density;
  for (std::size_t a = 0; a < bounded.particles().n_fluid; ++a)
    lowest = std::min(lowest, bounded.particles().density[a]);
  EXPECT_LT(lowest, 0.8 * c.fluid.rest_density);
}

// A uniform stream through the doubly periodic square: the PPE has no free surface (one
// anchored group, solved to zero mean pressure), nothing accelerates, and every particle
// crosses the period's side and re-enters at the other, where x0 + U t puts it.
TEST(PeriodicWrap, UniformStreamReentersAtTheOtherSide) {
  const isph::Case c = taylor_green({"particles.spacing=0.1", "ppe.source_term=divergence"});
  isph::BuiltCase built = isph::build_case(c);
  const Vec2 stream{0.7, -0.3};
  std::vector<Vec2> start;
  for (std::size_t a = 0; a < built.particles.n_fluid; ++a) {
    built.particles.velocity[a] = stream;
    start.push_back(built.particles.position[a]);
  }
  isph::Simulation sim(c, std::move(built));
  const Periodicity& per = sim.periodicity();
  while (sim.time() < 2.0) sim.step();  // 1.4 periods in x, 0.6 in y
  const isph::Particles& p = sim.particles();
  EXPECT_EQ(sim.diagnostics().escaped, 0);
  EXPECT_EQ(sim.diagnostics().ppe_anchored, 1);
  double mean_p = 0.0;
  for (std::size_t a = 0; a < p.n_fluid; ++a) {
    const Vec2 x = p.position[a];
    ASSERT_TRUE(x.x >= 0.0 && x.x < 1.0 && x.y >= 0.0 && x.y < 1.0) << a;
    const std::size_t i = static_cast<std::size_t>(p.id[a]);
    const Vec2 d = per.separation(x, start[i] + sim.time() * stream);
    // 1e-9 m: the drift of rounding over some 200 steps (the PPE source is round-off).
    EXPECT_NEAR(d.x, 0.0, 1e-9) << a;
    EXPECT_NEAR(d.y, 0.0, 1e-9) << a;
    EXPECT_NEAR(p.velocity[a].x, stream.x, 1e-9) << a;
    mean_p += p.pressure[a];
  }
  EXPECT_NEAR(mean_p / static_cast<double>(p.n_fluid), 0.0, 1e-9);
}

}  // namespace
