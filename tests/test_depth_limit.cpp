// The depth limit of the time step, dt <= C_H h / sqrt(|g| H) (docs/numerics.md §2): its value,
// and the failure it prevents, a fine spacing at the 1 ms cap blowing up near the bed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "isph/io/case_reader.hpp"
#include "isph/solver/simulation.hpp"

namespace {

std::string lee_case() { return std::string(ISPH_SOURCE_DIR) + "/cases/dambreak_lee2011.toml"; }

// At rest only the cap and the depth limit can hold; with the cap lifted the step is C_H h /
// sqrt(g H), H the column's height between its lowest and highest particle centres.
TEST(DepthLimit, HoldsTheStepOfAFineColumnAtRest) {
  const isph::Case c = isph::read_case(lee_case(), {"particles.spacing=0.005", "time.dt_max=1"});
  isph::Simulation sim(c);
  const double h = c.smoothing_length(), g = 9.81;
  const double height = 0.8 - c.particles.spacing;  // centres dx/2 inside the column
  EXPECT_NEAR(sim.time_step(), c.time.depth_number * h / std::sqrt(g * height), 1e-12);
  EXPECT_LT(sim.time_step(), c.time.body_force_number * std::sqrt(h / g));
  // At the shipped spacing it stays above the 1 ms cap: the shipped cases do not feel it.
  EXPECT_EQ(isph::Simulation(isph::read_case(lee_case(), {})).time_step(), 1e-3);
}

// The Lee column at 2.5e5 particles (dx = 1.13 mm): at the 1 ms cap the bed rows are thrown
// through the floor at the fifth step (336 particles lost, 466 m/s at the sixth); with the limit
// (0.26 ms a step) the column collapses as it should. Twelve steps each, about 10 s in all.
// Measured with the isph scheme (the paper's Laplacian): the default's exact projection holds
// the bed rows even at the cap (0.44 m/s by the twelfth step), so it does not show the failure.
TEST(DepthLimit, KeepsAFineDamBreakFromBlowingUp) {
  struct Outcome {
    double largest_speed = 0.0;
    long escaped = 0;
  };
  auto run = [](const std::string& depth_number) {
    isph::Simulation sim(isph::read_case(lee_case(), {"scheme=isph", "particles.spacing=0.00113137",
                                                      "time.depth_number=" + depth_number}));
    Outcome o;
    for (int n = 0; n < 12; ++n) {
      try {
        sim.step();
      } catch (const isph::SimulationError&) {
        o.largest_speed = 1e9;  // failed: too many particles lost, or a step below dt_min
        break;
      }
      o.largest_speed = std::max(o.largest_speed, sim.diagnostics().max_speed);
    }
    o.escaped = sim.diagnostics().escaped;
    return o;
  };
  const Outcome without = run("10");
  EXPECT_GT(without.largest_speed, 10.0) << "the failure this limit prevents no longer shows";
  const Outcome with = run(std::to_string(isph::TimeParams{}.depth_number));
  EXPECT_EQ(with.escaped, 0);
  // Free fall for the 3.2 ms gives 0.03 m/s; the toe of the column, pushed out by the
  // pressure, reaches 0.12 m/s.
  EXPECT_LT(with.largest_speed, 0.5);
}

}  // namespace
