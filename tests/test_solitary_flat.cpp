// The verification case cases/verification/solitary_flat.toml (a solitary wave of permanent
// form, H/d = 0.2, over a flat bed, docs/verification.md "Solitary wave") at its coarser
// resolution, d/dx = 16, scaled by Froude similarity to d = 0.1 m (lengths / 4, times and the
// step cap / 2; the Reynolds number c d / nu is 2e5, so viscosity does not enter) to run in
// about three minutes.
// The crest is tracked as in PaperSolitaryWave.KeepsSpeedAndHeightOverTenDepths (tests/
// crest_track.hpp) from 2.5 depths after the start, to let it settle, over 20 depths.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "crest_track.hpp"
#include "isph/cases/solitary_wave.hpp"
#include "isph/io/case_reader.hpp"
#include "isph/solver/simulation.hpp"

namespace {

using namespace isph;

const std::string kCase = std::string(ISPH_SOURCE_DIR) + "/cases/verification/solitary_flat.toml";

struct Measured {
  double speed, first_height, last_height;  // / c, / H
};

Measured run(const std::string& theory) {
  const double d = 0.1, H = 0.02, x0 = 0.75, settle = 2.5 * d, travel = 20.0 * d;
  Case c =
      read_case(kCase, {"particles.spacing=0.00625", "initial.solitary_wave.height=0.02",
                        "initial.solitary_wave.depth=0.1", "initial.solitary_wave.crest_x=0.75",
                        "initial.solitary_wave.theory=" + theory, "fluid_block.0.max=[5.5, 0.1]",
                        "wall.0.points=[[0.0, 0.3], [0.0, 0.0], [5.5, 0.0], [5.5, 0.3]]",
                        "time.dt_max=1e-3"});
  c.wave_gauges.clear();
  std::vector<double> xs;
  for (double x = 0.2; x <= x0 + settle + travel + 0.5 + 1e-9; x += 0.025) {
    xs.push_back(x);
    c.wave_gauges.push_back({fmt::format("g{}", xs.size()), x});
  }
  // The exact wave's speed is the reference for both starts.
  SolitaryWaveSpec exact = *c.solitary_wave;
  exact.theory = SolitaryTheory::fully_nonlinear;
  const double speed = SolitaryWave(exact, norm(c.fluid.gravity)).celerity();
  Simulation sim(c);
  const double still = sim.wave_elevations().back();  // the wave's tail there is 1e-7 H
  const test::CrestTrack track =
      test::track_crest(sim, xs, still, (settle + travel) / speed + 0.05);
  std::size_t from = 0, to = track.time.size();
  while (from < to && track.position[from] < x0 + settle) ++from;
  while (to > from && track.position[to - 1] > x0 + settle + travel) --to;
  EXPECT_GE(to - from, 100u);
  const std::size_t tenth = (to - from) / 10;
  const Measured m{track.speed(from, to) / speed, track.mean_height(from, from + tenth) / H,
                   track.mean_height(to - tenth, to) / H};
  std::printf("%s start: crest from %.3f to %.3f m, speed / c %.4f, height / H %.3f then %.3f\n",
              theory.c_str(), track.position[from], track.position[to - 1], m.speed, m.first_height,
              m.last_height);
  return m;
}

// The targets of a wave of permanent form: the speed within 1 % and the height within 3 %
// over 20 depths, asserted here. The case starts the exact wave on the Lagrangian layout with
// the Wendland C2 kernel at h/dx = 2; this run measured speed / c 0.9942 and height / H 0.987
// over the first tenth of the travel and 0.981 over the last. With the lattice layout the
// first tenth read 1.072 H (the start's overshoot), and with the cubic spline at h/dx = 1.3 as
// well the wave ran at 0.967 c and grew to 1.12-1.17 H (docs/verification.md "Solitary wave").
TEST(SolitaryFlat, ExactStartHeightAndSpeedOverTwentyDepths) {
  const Measured m = run("fully_nonlinear");
  RecordProperty("speed_ratio", std::to_string(m.speed));
  RecordProperty("first_height_ratio", std::to_string(m.first_height));
  RecordProperty("last_height_ratio", std::to_string(m.last_height));
  EXPECT_NEAR(m.speed, 1.0, 0.01);
  EXPECT_NEAR(m.first_height, 1.0, 0.03);
  EXPECT_NEAR(m.last_height, 1.0, 0.03);
}

}  // namespace
