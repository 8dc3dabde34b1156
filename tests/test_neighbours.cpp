// Neighbour lists (cell-linked list, CSR) against brute force.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

#include "isph/cases/builder.hpp"
#include "isph/neighbours/cell_grid.hpp"
#include "isph/neighbours/neighbour_list.hpp"
#include "test_support.hpp"

namespace {

using isph::NeighbourList;
using isph::Vec2;

// Every row a < n_rows must hold exactly {b active : |r_a - r_b| < radius} (itself
// included), each once. Compared as sets in both directions, so a missing neighbour and a
// spurious one are both reported. The brute force uses the same distance expression as the
// list (norm2(r_a - r_b) < radius^2), so pairs at exactly the radius cannot differ by
// rounding: the comparison is exact, no tolerance.
void expect_equals_brute_force(const NeighbourList& list, const std::vector<Vec2>& x,
                               const std::vector<std::uint8_t>& active, std::size_t n_rows,
                               double radius) {
  ASSERT_EQ(list.n_rows(), n_rows);
  const double r2 = radius * radius;
  long missing = 0, spurious = 0, duplicated = 0;
  for (std::size_t a = 0; a < n_rows; ++a) {
    std::set<int> expected;
    if (active[a])
      for (std::size_t b = 0; b < x.size(); ++b)
        if (active[b] && isph::norm2(x[a] - x[b]) < r2) expected.insert(static_cast<int>(b));
    const auto row = list.of(a);
    const std::set<int> got(row.begin(), row.end());
    duplicated += static_cast<long>(row.size() - got.size());
    for (int b : expected)
      if (!got.count(b)) {
        if (++missing <= 5) ADD_FAILURE() << "row " << a << " misses neighbour " << b;
      }
    for (int b : got)
      if (!expected.count(b)) {
        if (++spurious <= 5) ADD_FAILURE() << "row " << a << " has spurious neighbour " << b;
      }
  }
  EXPECT_EQ(missing, 0);
  EXPECT_EQ(spurious, 0);
  EXPECT_EQ(duplicated, 0);
}

// Symmetry between rows: b in row a iff a in row b (for a, b < n_rows).
void expect_symmetric(const NeighbourList& list, std::size_t n_rows) {
  std::vector<std::set<int>> rows(n_rows);
  for (std::size_t a = 0; a < n_rows; ++a) {
    const auto r = list.of(a);
    rows[a].insert(r.begin(), r.end());
  }
  long asymmetric = 0;
  for (std::size_t a = 0; a < n_rows; ++a)
    for (int b : rows[a])
      if (static_cast<std::size_t>(b) < n_rows && !rows[b].count(static_cast<int>(a))) ++asymmetric;
  EXPECT_EQ(asymmetric, 0);
}

// Builds the same list with 1 and with 2 OpenMP threads: offsets and indices (including
// their order) must be identical.
void expect_thread_independent(const std::vector<Vec2>& x, const std::vector<std::uint8_t>& active,
                               std::size_t n_rows, double radius) {
  const int saved = omp_get_max_threads();
  NeighbourList one, two;
  omp_set_num_threads(1);
  one.build(x, active, n_rows, radius);
  omp_set_num_threads(2);
  two.build(x, active, n_rows, radius);
  omp_set_num_threads(saved);
  EXPECT_EQ(one.offsets(), two.offsets());
  EXPECT_EQ(one.indices(), two.indices());
}

TEST(NeighbourList, RandomPointsEqualBruteForce) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> ux(-0.3, 0.7), uy(0.1, 0.5);
  std::vector<Vec2> x(1500);
  for (auto& p : x) p = {ux(rng), uy(rng)};
  // A few exactly coincident points and a tight cluster (r = 0 pairs, many per cell).
  x[10] = x[11] = x[12];
  for (int i = 0; i < 40; ++i) x[100 + i] = {0.2 + 1e-4 * i, 0.3 - 1e-4 * i};
  std::vector<std::uint8_t> active(x.size(), 1);
  for (std::size_t i = 0; i < x.size(); i += 17) active[i] = 0;  // some inactive particles
  const double radius = 0.026 + 0.0039;                          // 2h + skin for h = 0.013
  // Only the first 1200 particles get rows, like fluid + wall with dummies as columns only.
  const std::size_t n_rows = 1200;
  NeighbourList list;
  list.build(x, active, n_rows, radius);
  expect_equals_brute_force(list, x, active, n_rows, radius);
  expect_symmetric(list, n_rows);
  // Inactive particles have empty rows and appear in no row.
  for (std::size_t a = 0; a < n_rows; ++a) {
    if (!active[a]) {
      EXPECT_TRUE(list.of(a).empty()) << "row " << a;
    }
    for (int b : list.of(a)) EXPECT_TRUE(active[b]) << "row " << a << " lists inactive " << b;
  }
  // The test must not pass vacuously: the rows hold many neighbours on average.
  EXPECT_GT(static_cast<double>(list.n_entries()) / n_rows, 3.0);
  expect_thread_independent(x, active, n_rows, radius);
}

TEST(NeighbourList, LatticeWithRadiusOnLatticeDistancesEqualsBruteForce) {
  // A lattice whose spacing makes the radius equal to lattice distances (2 dx, and the
  // lattice points fall on cell edges): the hardest case for cell assignment.
  const double dx = 0.01;
  std::vector<Vec2> x;
  for (int j = 0; j < 30; ++j)
    for (int i = 0; i < 45; ++i) x.push_back({0.25 + i * dx, -0.1 + j * dx});
  std::vector<std::uint8_t> active(x.size(), 1);
  for (double radius : {2.0 * dx, 2.6 * dx, 2.6 * dx + 0.3 * 1.3 * dx}) {
    SCOPED_TRACE(radius);
    NeighbourList list;
    list.build(x, active, x.size(), radius);
    expect_equals_brute_force(list, x, active, x.size(), radius);
    expect_symmetric(list, x.size());
    expect_thread_independent(x, active, x.size(), radius);
  }
}

TEST(NeighbourList, BuiltCaseWithWallsAndDummiesEqualsBruteForce) {
  // A real case: fluid, wall and dummy particles from isph::build_case, the fluid slightly
  // disturbed so it is off the wall lattice. Rows for fluid and wall particles only.
  isph::Case c = isph::test::still_water_case(0.4, 0.3, 0.02, 0.5);
  c.boundary.dummy_layers = 3;
  isph::BuiltCase built = isph::build_case(c);
  isph::Particles& p = built.particles;
  ASSERT_GT(p.n_wall, 0u);
  ASSERT_GT(p.n_dummy, 0u);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.004, 0.004);
  for (std::size_t a = 0; a < p.n_fluid; ++a) p.position[a] += Vec2{jitter(rng), jitter(rng)};
  p.active[5] = 0;
  const double radius = 2.0 * c.smoothing_length() + 0.3 * c.smoothing_length();
  NeighbourList list;
  list.build(p.position, p.active, p.n_rows(), radius);
  expect_equals_brute_force(list, p.position, p.active, p.n_rows(), radius);
  expect_symmetric(list, p.n_rows());
  // Wall rows see dummies, and fluid rows next to the bed see walls and dummies.
  long wall_rows_with_dummies = 0;
  for (std::size_t a = p.first_wall(); a < p.n_rows(); ++a)
    for (int b : list.of(a))
      if (p.kind[b] == isph::Kind::dummy) {
        ++wall_rows_with_dummies;
        break;
      }
  EXPECT_EQ(wall_rows_with_dummies, static_cast<long>(p.n_wall));
  expect_thread_independent(p.position, p.active, p.n_rows(), radius);
}

// The grid over 0 <= x <= 1, 0 <= y <= 0.5 with cells of 0.25: 5 x 3 cells (the box's upper
// edges fall in a last cell of their own), the inactive point far away ignored. Each point
// lies in the cell its coordinates give, and a cell's adjacent cells are the ones at most one
// step away in each direction.
TEST(CellGrid, CellsAndTheirNeighboursFollowTheCoordinates) {
  const std::vector<Vec2> x{{0.0, 0.0}, {1.0, 0.5}, {0.3, 0.2}, {0.6, 0.45}, {50.0, 50.0}};
  const std::vector<std::uint8_t> active{1, 1, 1, 1, 0};
  const isph::CellGrid grid(x, active, 0.25);
  ASSERT_EQ(grid.size(), 15u);
  EXPECT_EQ(grid.cell_of(x[0]), 0);
  EXPECT_EQ(grid.cell_of(x[1]), 2 * 5 + 4);
  EXPECT_EQ(grid.cell_of(x[2]), 0 * 5 + 1);
  EXPECT_EQ(grid.cell_of(x[3]), 1 * 5 + 2);
  using Runs = std::vector<std::pair<int, int>>;
  Runs around;
  auto runs = [&](int c) {
    grid.for_each_adjacent_run(c, [&](int a, int b) { around.push_back({a, b}); });
  };
  runs(0);
  EXPECT_EQ(around, (Runs{{0, 1}, {5, 6}}));
  around.clear();
  runs(1 * 5 + 2);
  EXPECT_EQ(around, (Runs{{1, 3}, {6, 8}, {11, 13}}));
  // Periodic in x (5 cells over the period): the cells round the period split a row's run.
  const isph::CellGrid wrapped(x, active, 0.25,
                               isph::Periodicity{true, false, {0.0, 0.0}, {1.25, 0.0}});
  around.clear();
  wrapped.for_each_adjacent_run(0, [&](int a, int b) { around.push_back({a, b}); });
  EXPECT_EQ(around, (Runs{{0, 1}, {4, 4}, {5, 6}, {9, 9}}));
}

// Particles put in the order of the cells of the cache's grid (what Simulation does to the
// fluid) get rows that list their neighbours in increasing index order, which the PPE rows
// rely on to need almost no sorting. Scattered points, so the order is not the lattice's.
TEST(NeighbourCache, ParticlesInTheOrderOfItsCellsGetRowsInIndexOrder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec2> x(400);
  for (Vec2& xi : x) xi = {u(rng), 0.5 * u(rng)};
  const std::vector<std::uint8_t> active(x.size(), 1);
  isph::NeighbourCache cache(0.08, 0.02);
  const isph::CellGrid grid = cache.grid(x, active);
  std::stable_sort(x.begin(), x.end(),
                   [&](Vec2 a, Vec2 b) { return grid.cell_of(a) < grid.cell_of(b); });
  ASSERT_TRUE(cache.ensure(x, active, x.size()));
  long listed = 0;
  for (std::size_t a = 0; a < x.size(); ++a) {
    const std::span<const int> row = cache.list().of(a);
    listed += static_cast<long>(row.size());
    EXPECT_TRUE(std::is_sorted(row.begin(), row.end())) << "row " << a;
  }
  EXPECT_GT(listed, 10L * static_cast<long>(x.size()));  // rows long enough to be out of order
}

TEST(NeighbourCache, RebuildsOnlyWhenAParticleMovedMoreThanHalfTheSkin) {
  std::vector<Vec2> x;
  for (int j = 0; j < 10; ++j)
    for (int i = 0; i < 10; ++i) x.push_back({i * 0.01, j * 0.01});
  std::vector<std::uint8_t> active(x.size(), 1);
  isph::NeighbourCache cache(0.026, 0.004);  // skin/2 = 0.002
  EXPECT_TRUE(cache.ensure(x, active, x.size()));
  x[42].x += 0.0019;  // less than skin/2: the list still covers radius 0.026
  EXPECT_FALSE(cache.ensure(x, active, x.size()));
  x[42].x += 0.0002;  // now 0.0021 from the build position
  EXPECT_TRUE(cache.ensure(x, active, x.size()));
  EXPECT_EQ(cache.builds(), 2);
  cache.invalidate();
  EXPECT_TRUE(cache.ensure(x, active, x.size()));
  EXPECT_EQ(cache.list().radius(), 0.026 + 0.004);
}

}  // namespace
