// The elliptic drop (docs/verification.md): its exact solution, and the case's reading and
// building ([initial.elliptic_drop], [domain] min/max). The runs against the exact solution
// are EllipticDrop.* in tests/test_verification.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "isph/cases/builder.hpp"
#include "isph/cases/exact_solutions.hpp"
#include "isph/core/errors.hpp"
#include "isph/io/case_reader.hpp"
#include "test_support.hpp"

namespace {

const std::string kCase = std::string(ISPH_SOURCE_DIR) + "/cases/verification/elliptic_drop.toml";

// The invariants (a b = R^2, kinetic energy A^2 (a^2 + b^2) = 2 A0^2 R^2), and the time by an
// independent quadrature: with them, da/dt = -A a = -sqrt(2) A0 R a / sqrt(a^2 + R^4/a^2), so
// t(a) = int_a^R sqrt(s^2 + R^4/s^2) / (sqrt(2) A0 R s) ds (Simpson's rule).
TEST(EllipticDropExact, KeepsAreaAndEnergyAndMatchesTheQuadrature) {
  const isph::EllipticDrop drop{100.0, 1.0, 1000.0};
  const auto s0 = drop.at(0.0);
  EXPECT_DOUBLE_EQ(s0.centre_pressure, 0.5 * 1000.0 * 100.0 * 100.0);
  for (double t : {0.002, 0.005, 0.008}) {
    const auto s = drop.at(t);
    EXPECT_NEAR(s.a * s.b, 1.0, 1e-12) << t;
    EXPECT_NEAR(s.rate * s.rate * (s.a * s.a + s.b * s.b), 2.0 * 100.0 * 100.0, 1e-7) << t;
    EXPECT_NEAR(s.centre_pressure,
                1000.0 * s.rate * s.rate * s.a * s.a * s.b * s.b / (s.a * s.a + s.b * s.b), 1e-6);
    const int n = 2000;
    const double h = (1.0 - s.a) / n;
    auto f = [](double x) {
      return std::sqrt(x * x + 1.0 / (x * x)) / (std::sqrt(2.0) * 100.0 * x);
    };
    double sum = f(s.a) + f(1.0);
    for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(s.a + i * h);
    EXPECT_NEAR(sum * h / 3.0, t, 1e-10) << t;
  }
  // Scale: a/R and b/R depend on A0 t alone, the pressure on (A0 R)^2.
  const isph::EllipticDrop big{50.0, 2.0, 1000.0};
  const auto s = drop.at(0.008), g = big.at(0.016);
  EXPECT_NEAR(g.b / 2.0, s.b, 1e-12);
  EXPECT_NEAR(g.centre_pressure, s.centre_pressure, 1e-6 * s.centre_pressure);
}

TEST(EllipticDropCase, BuildsTheDiscWithTheExactVelocityAndPressure) {
  const isph::Case c =
      isph::read_case(kCase, {"initial.elliptic_drop.centre=[0.5, -0.25]",
                              "fluid_block.0.min=[-0.5, -1.25]", "fluid_block.0.max=[1.5, 0.75]"});
  const isph::BuiltCase b = isph::build_case(c);
  const isph::Particles& p = b.particles;
  // The lattice points of the block strictly within R of the centre.
  const double dx = c.particles.spacing;
  std::size_t want = 0;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 50; ++j)
      if (std::hypot(-1.0 + (i + 0.5) * dx, -1.0 + (j + 0.5) * dx) < 1.0) ++want;
  EXPECT_EQ(p.n_fluid, want);
  EXPECT_EQ(p.n_wall + p.n_dummy, 0u);
  for (std::size_t a = 0; a < p.n_fluid; ++a) {
    const isph::Vec2 r = p.position[a] - isph::Vec2{0.5, -0.25};
    ASSERT_LT(isph::norm(r), 1.0);
    EXPECT_NEAR(p.velocity[a].x, -100.0 * r.x, 1e-9);
    EXPECT_NEAR(p.velocity[a].y, 100.0 * r.y, 1e-9);
    EXPECT_NEAR(p.pressure[a], 0.5 * 1000.0 * 1e4 * (1.0 - isph::norm2(r)), 1e-3);
  }
}

// Reads the shipped case with `from` replaced by `to` in its text.
isph::Case edited(const std::string& from, const std::string& to) {
  std::string text = isph::test::read_text(kCase);
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("not in the case: " + from);
  text.replace(at, from.size(), to);
  isph::test::TempDir dir;
  isph::test::write_text(dir / "drop.toml", text);
  return isph::read_case((dir / "drop.toml").string());
}

void expect_input_error(const std::string& from, const std::string& to, const std::string& key) {
  try {
    edited(from, to);
    ADD_FAILURE() << "accepted: " << to;
  } catch (const isph::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  }
}

TEST(EllipticDropCase, BadInputNamesTheKey) {
  // The disc not covered by a block.
  expect_input_error("min = [-1.0, -1.0]", "min = [-0.9, -1.0]", "initial.elliptic_drop");
  // Half a box; a box turned over; no box and no wall.
  expect_input_error("max = [2.0, 3.0]", "", "domain.max");
  expect_input_error("max = [2.0, 3.0]", "max = [-3.0, 3.0]", "domain.max");
  expect_input_error("min = [-2.0, -3.0]\nmax = [2.0, 3.0]", "", "wall");
  // Combined with another initial flow.
  expect_input_error("[initial.elliptic_drop]",
                     "[initial.solitary_wave]\nheight = 0.1\ndepth = 1.0\ncrest_x = 0.0\n"
                     "[initial.elliptic_drop]",
                     "initial.elliptic_drop");
  // A fluid particle outside the box fails the build, naming the region.
  const isph::Case c = edited("max = [2.0, 3.0]", "max = [0.5, 3.0]");
  EXPECT_THROW(isph::build_case(c), isph::GeometryError);
}

}  // namespace
