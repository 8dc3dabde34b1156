// Tests of the paper's case machinery: polygon fill, sloped walls, force and wave gauges,
// the initial solitary wave, and the case files of the paper's benchmarks.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <vector>

#include "crest_track.hpp"
#include "isph/boundary/walls.hpp"
#include "isph/cases/builder.hpp"
#include "isph/cases/solitary_wave.hpp"
#include "isph/diagnostics/measurements.hpp"
#include "isph/diagnostics/wave_gauge.hpp"
#include "isph/io/case_reader.hpp"
#include "isph/solver/simulation.hpp"

using namespace isph;

namespace {

const std::string kCases = std::string(ISPH_SOURCE_DIR) + "/cases/";

double polygon_area(const std::vector<Vec2>& p) {
  double a = 0.0;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) a += cross(p[j], p[i]);
  return 0.5 * std::abs(a);
}

double polygon_perimeter(const std::vector<Vec2>& p) {
  double l = 0.0;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) l += norm(p[i] - p[j]);
  return l;
}

// A flume like Robertson et al. (2013), scaled by `scale`, with a slope of 1:`run`.
Case flume(double dx, double run, double scale = 1.0) {
  Case c;
  c.name = "flume";
  c.particles.spacing = dx;
  c.boundary.dummy_layers = 2;
  const double toe = 30.0 * scale, rise = 2.36 * scale, top = toe + run * rise,
               end = top + 10.0 * scale, swl = 2.66 * scale;
  c.walls.push_back(
      {"flume",
       {{0.0, 5.0 * scale}, {0.0, 0.0}, {toe, 0.0}, {top, rise}, {end, rise}, {end, 9.0 * scale}},
       FluidSide::left,
       {}});
  c.fluid_polygons.push_back(
      {{{0.0, 0.0}, {toe, 0.0}, {top, rise}, {end, rise}, {end, swl}, {0.0, swl}}});
  return c;
}

}  // namespace

TEST(PaperPolygonFill, CountMatchesAreaAndNoPointOutside) {
  const Case c = flume(0.1, 12.0);
  const auto& poly = c.fluid_polygons[0].points;
  const double dx = 0.1;
  const auto pts = polygon_lattice(c.fluid_polygons[0], dx);
  const double expected = polygon_area(poly) / (dx * dx);
  // Lattice cells cut by the boundary: on average half of the perimeter's cells are in.
  EXPECT_NEAR(static_cast<double>(pts.size()), expected, 0.5 * polygon_perimeter(poly) / dx);
  for (Vec2 p : pts) ASSERT_TRUE(point_in_polygon(poly, p)) << p.x << ", " << p.y;
  // A triangle: same rules.
  const FluidPolygon tri{{{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}}};
  const auto t = polygon_lattice(tri, 0.01);
  EXPECT_NEAR(static_cast<double>(t.size()), 5000.0, 100.0);
  for (Vec2 p : t) ASSERT_TRUE(p.x + p.y < 1.0 + 1e-9 && p.x > 0.0 && p.y > 0.0);
}

// Every point of the solid within 2h of the wall line (away from the open ends of the
// polyline) lies within 0.75 ds of a boundary particle; no two boundary particles are closer
// than 0.5 ds; no fluid particle is closer than 0.5 dx to a boundary particle.
class PaperSlopedWall : public ::testing::TestWithParam<double> {};

TEST_P(PaperSlopedWall, NoGapsNoOverlapsAtCorners) {
  const double dx = 0.1, run = GetParam();
  const Case c = flume(dx, run, 0.25);
  const BuiltCase b = build_case(c);
  const Particles& p = b.particles;
  const double ds = dx * c.boundary.spacing_ratio, h = c.smoothing_length();
  std::vector<Vec2> boundary(p.position.begin() + static_cast<long>(p.first_wall()),
                             p.position.end());
  ASSERT_GT(boundary.size(), 100u);

  double min_pair = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < boundary.size(); ++i)
    for (std::size_t j = i + 1; j < boundary.size(); ++j)
      min_pair = std::min(min_pair, norm(boundary[i] - boundary[j]));
  EXPECT_GE(min_pair, 0.5 * ds) << "overlapping boundary particles";

  const auto& pts = c.walls[0].points;
  const Vec2 first = pts.front(), last = pts.back();
  Vec2 lo{1e9, 1e9}, hi{-1e9, -1e9};
  for (Vec2 q : pts) {
    lo = {std::min(lo.x, q.x), std::min(lo.y, q.y)};
    hi = {std::max(hi.x, q.x), std::max(hi.y, q.y)};
  }
  const double step = 0.1 * ds;
  double worst = 0.0;
  Vec2 worst_at;
  long checked = 0;
  for (double x = lo.x - 2.0 * h; x <= hi.x + 2.0 * h; x += step)
    for (double y = lo.y - 2.0 * h; y <= hi.y + 2.0 * h; y += step) {
      const Vec2 q{x, y};
      if (norm(q - first) < 2.5 * h || norm(q - last) < 2.5 * h) continue;
      double best = std::numeric_limits<double>::max();
      const WallSegment* nearest = nullptr;
      for (const auto& s : b.segments) {
        const double d = distance_to_segment(s, q);
        if (d < best) {
          best = d;
          nearest = &s;
        }
      }
      // Solid side, within 2h of the wall line.
      if (best > 2.0 * h || best < 1e-9 || signed_distance_to_segment(*nearest, q) >= 0.0) continue;
      // Inside the solid: behind every segment it is within 2h of.
      bool behind_all = true;
      for (const auto& s : b.segments)
        if (distance_to_segment(s, q) < best + 1e-9 && signed_distance_to_segment(s, q) > 0.0)
          behind_all = false;
      if (!behind_all) continue;
      double d = std::numeric_limits<double>::max();
      for (Vec2 r : boundary) d = std::min(d, norm(r - q));
      ++checked;
      if (d > worst) {
        worst = d;
        worst_at = q;
      }
    }
  EXPECT_GT(checked, 1000);
  // 0.8 ds, not 0.75: a square lattice alone leaves 0.707 ds at its cell centres, and at a
  // corner the row-to-row spacing may stretch to about 1.2 ds (one more particle would sit
  // closer than the 0.6 ds overlap limit), whose cell centre is sqrt(0.6^2 + 0.5^2) = 0.78 ds.
  EXPECT_LE(worst, 0.8 * ds) << "gap at (" << worst_at.x << ", " << worst_at.y << ")";

  double min_fluid = std::numeric_limits<double>::max();
  for (std::size_t a = 0; a < p.n_fluid; ++a)
    for (Vec2 r : boundary) min_fluid = std::min(min_fluid, norm(r - p.position[a]));
  EXPECT_GE(min_fluid, 0.5 * dx);
  RecordProperty("worst_gap_over_ds", std::to_string(worst / ds));
  RecordProperty("min_pair_over_ds", std::to_string(min_pair / ds));
}

// 1:12 (the Robertson beach), 1:2 and 1:1 slopes.
INSTANTIATE_TEST_SUITE_P(Paper, PaperSlopedWall, ::testing::Values(12.0, 2.0, 1.0));

TEST(PaperForceGauge, HydrostaticWallForce) {
  // Still water of depth H in a tank 1 m wide; p = rho g (H - y) (zero above the water) on
  // fluid and wall particles. The wall's midpoint quadrature of a linear pressure is exact
  // when H is a multiple of ds; 0.51 m is not, so allow rho g ds^2 / 8 plus 0.5 %.
  for (double H : {0.5, 0.51}) {
    Case c;
    c.name = "hydrostatic";
    c.particles.spacing = 0.02;
    c.fluid_blocks.push_back({{0.0, 0.0}, {1.0, H}});
    c.walls.push_back(
        {"tank", {{0.0, 0.7}, {0.0, 0.0}, {1.0, 0.0}, {1.0, 0.7}}, FluidSide::left, {}});
    c.force_gauges.push_back({"right", "tank", {1.0, 0.0}, {1.0, 0.7}, 1.0});
    BuiltCase b = build_case(c);
    Particles& p = b.particles;
    const double rho = c.fluid.rest_density, g = 9.81;
    for (std::size_t i = 0; i < p.first_dummy(); ++i)
      p.pressure[i] = std::max(0.0, rho * g * (H - p.position[i].y));
    const WeightedSet w = force_weights(c.force_gauges[0], 0, p, b.segments, c.walls, 0.02);
    const double force = w.evaluate(p.pressure);
    const double exact = 0.5 * rho * g * H * H;
    EXPECT_NEAR(force, exact, 0.005 * exact + rho * g * 0.02 * 0.02 / 8.0) << "H = " << H;
    RecordProperty(H == 0.5 ? "force_rel_error_H0.50" : "force_rel_error_H0.51",
                   std::to_string(force / exact - 1.0));
  }
}

TEST(PaperWaveGauge, StillWaterReadsTheDepth) {
  {  // A flat tank, depth 0.5 m at dx = 0.02 m.
    Case c;
    c.particles.spacing = 0.02;
    c.fluid_blocks.push_back({{0.0, 0.0}, {1.0, 0.5}});
    c.walls.push_back(
        {"tank", {{0.0, 0.7}, {0.0, 0.0}, {1.0, 0.0}, {1.0, 0.7}}, FluidSide::left, {}});
    const BuiltCase b = build_case(c);
    for (double x : {0.1, 0.5, 0.83}) {
      const WaveGauge g({"g", x}, 0, b.segments, 0.02, c.smoothing_length());
      EXPECT_NEAR(g.bed(), 0.0, 1e-12);
      EXPECT_NEAR(g.evaluate(b.particles), 0.5, 0.01) << "x = " << x;
    }
  }
  {  // The Robertson flume at dx = 0.1 m: offshore, on the slope and on the reef.
    const Case c = flume(0.1, 12.0);
    const BuiltCase b = build_case(c);
    for (double x : {5.0, 20.0, 40.0, 50.0, 62.0}) {
      const WaveGauge g({"g", x}, 0, b.segments, 0.1, c.smoothing_length());
      EXPECT_NEAR(g.evaluate(b.particles), 2.66, 0.05) << "x = " << x;
    }
    EXPECT_NEAR(bed_level_at(b.segments, 44.16), 1.18, 1e-9);  // mid-slope
  }
  {  // No bed under the gauge: a geometry error naming the gauge.
    Case c;
    c.walls.push_back({"w", {{0.0, 1.0}, {0.0, 0.0}, {1.0, 0.0}}, FluidSide::left, {}});
    const auto segs = wall_segments(c.walls);
    EXPECT_THROW(WaveGauge({"g", 2.0}, 3, segs, 0.02, 0.026), GeometryError);
  }
}

namespace {

Case flat_solitary(double d, double ratio, double dx, double length, double crest) {
  Case c;
  c.name = "solitary_flat";
  c.particles.spacing = dx;
  c.fluid_blocks.push_back({{0.0, 0.0}, {length, d}});
  c.walls.push_back({"tank",
                     {{0.0, 3.0 * d}, {0.0, 0.0}, {length, 0.0}, {length, 3.0 * d}},
                     FluidSide::left,
                     {}});
  SolitaryWaveSpec w;
  w.height = ratio * d;
  w.depth = d;
  w.crest_x = crest;
  w.still_water_level = d;
  w.theory = SolitaryTheory::first_order;  // these tests measure the paper's start:
  w.layout = SolitaryLayout::lattice;      // its wave, on the still-water lattice
  c.solitary_wave = w;
  return c;
}

}  // namespace

TEST(PaperSolitaryWave, InitialStateMatchesTheFormula) {
  const double d = 0.1, dx = d / 15.0, H = 0.2 * d, x0 = 1.0, g = 9.81;
  const Case c = flat_solitary(d, 0.2, dx, 2.5, x0);
  const SolitaryWave wave(*c.solitary_wave, g);
  // The formula itself.
  EXPECT_NEAR(wave.wavenumber(), std::sqrt(3.0 * H / (4.0 * d * d * d)), 1e-12);
  EXPECT_NEAR(wave.celerity(), std::sqrt(g * (d + H)), 1e-12);
  EXPECT_NEAR(wave.surface(x0), d + H, 1e-12);
  // Continuity: du/dx + dv/dy = 0 (central differences), and the kinematic surface condition.
  for (double x : {0.7, 0.9, 1.05, 1.3}) {
    const double e = 1e-5, y = 0.06;
    const double dudx = (wave.velocity({x + e, y}).x - wave.velocity({x - e, y}).x) / (2 * e);
    const double dvdy = (wave.velocity({x, y + e}).y - wave.velocity({x, y - e}).y) / (2 * e);
    EXPECT_NEAR(dudx + dvdy, 0.0, 1e-6 * std::abs(dudx) + 1e-9);
    const double detadx = (wave.elevation(x + e) - wave.elevation(x - e)) / (2 * e);
    const Vec2 us = wave.velocity({x, wave.surface(x)});
    EXPECT_NEAR(us.y, (us.x - wave.celerity()) * detadx, 1e-7);
    EXPECT_NEAR(wave.velocity({x, 0.0}).y, 0.0, 1e-15);
  }

  const BuiltCase b = build_case(c);
  const Particles& p = b.particles;
  // Velocities are the formula's; no particle above the surface; every column is filled up
  // to within dx of the surface.
  std::map<long, double> top;
  for (std::size_t a = 0; a < p.n_fluid; ++a) {
    const Vec2 r = p.position[a];
    const Vec2 u = wave.velocity(r);
    ASSERT_NEAR(p.velocity[a].x, u.x, 1e-12);
    ASSERT_NEAR(p.velocity[a].y, u.y, 1e-12);
    ASSERT_LT(r.y, wave.surface(r.x));
    const long col = std::lround(r.x / dx - 0.5);
    top[col] = std::max(top.count(col) ? top[col] : -1.0, r.y);
  }
  for (const auto& [col, y] : top) {
    const double x = (col + 0.5) * dx;
    EXPECT_GE(y + dx, wave.surface(x) - 1e-12) << "column at x = " << x;
  }
  // Volume: the added particles carry the wave's volume sqrt(16 H d^3 / 3) within 5 %.
  const double still = std::floor(d / dx + 0.5) * (2.5 / dx);
  const double added = static_cast<double>(p.n_fluid) - still;
  const double volume = std::sqrt(16.0 * H * d * d * d / 3.0);
  EXPECT_NEAR(added * dx * dx, volume, 0.05 * volume);
  // A wave gauge at the crest reads the crest height within dx/2.
  const WaveGauge gauge({"crest", x0}, 0, b.segments, dx, c.smoothing_length());
  EXPECT_NEAR(gauge.evaluate(p), d + H, 0.5 * dx);
}

// The default layout, "lagrangian" (cases/solitary_wave.hpp): the still-water lattice moved
// with the wave. Its particles carry the wave's volume (to within half a column, the rounding
// of the columns added behind the wave), every column ends a half spacing below the surface
// (a smooth surface, not whole rows), and each particle keeps an area of dx^2 within 1 %.
TEST(SolitaryWaveLayout, LagrangianCarriesTheVolumeAndKeepsTheParticleArea) {
  const double d = 0.1, dx = d / 16.0, length = 2.5;
  Case c = flat_solitary(d, 0.2, dx, length, 1.0);
  c.solitary_wave->theory = SolitaryTheory::fully_nonlinear;
  c.solitary_wave->layout = SolitaryLayout::lagrangian;
  const SolitaryWave wave(*c.solitary_wave, 9.81);
  const BuiltCase b = build_case(c);
  const Particles& p = b.particles;

  double volume = 0.0;  // of the wave over the tank, trapezoidal on dx / 200
  const int n = static_cast<int>(std::lround(length / dx * 200.0));
  for (int i = 0; i < n; ++i)
    volume += 0.5 * (length / n) *
              (wave.elevation(i * length / n) + wave.elevation((i + 1) * length / n));
  const double still = std::round(d / dx) * std::round(length / dx);
  EXPECT_NEAR((static_cast<double>(p.n_fluid) - still) * dx * dx, volume, 0.5 * d * dx);

  std::map<double, std::vector<double>> columns;  // a column's particles share one x
  for (std::size_t a = 0; a < p.n_fluid; ++a) columns[p.position[a].x].push_back(p.position[a].y);
  std::vector<double> xs;
  for (auto& [x, ys] : columns) {
    xs.push_back(x);
    std::sort(ys.begin(), ys.end());
    ASSERT_EQ(ys.size(), 16u) << "column at x = " << x;
    const double lift = 1.0 + wave.elevation(x) / d;
    EXPECT_NEAR(ys.back() + 0.5 * dx * lift, wave.surface(x), 1e-9) << "x = " << x;
    EXPECT_NEAR(ys[1] - ys[0], dx * lift, 1e-9) << "x = " << x;
  }
  EXPECT_GE(xs.front(), 0.45 * dx);
  EXPECT_LE(xs.back(), length - 0.45 * dx);
  for (std::size_t i = 1; i + 1 < xs.size(); ++i) {
    const double area = 0.5 * (xs[i + 1] - xs[i - 1]) * dx * (1.0 + wave.elevation(xs[i]) / d);
    EXPECT_NEAR(area / (dx * dx), 1.0, 0.01) << "column at x = " << xs[i];
  }
}

TEST(PaperCases, ShippedCasesReadAndBuild) {
  struct Expect {
    const char* file;
    long min_fluid, max_fluid;
  };
  for (const Expect& e : {Expect{"dambreak_colagrossi2003.toml", 5000, 5000},
                          Expect{"solitary_robertson2013_h0532.toml", 16000, 18500},
                          Expect{"solitary_robertson2013_h1064.toml", 12500, 14500}}) {
    const CaseFile c = read_case(kCases + e.file, {});
    const BuiltCase b = build_case(c);
    EXPECT_GE(static_cast<long>(b.particles.n_fluid), e.min_fluid) << e.file;
    EXPECT_LE(static_cast<long>(b.particles.n_fluid), e.max_fluid) << e.file;
    for (const auto& r : c.references)
      EXPECT_FALSE(r.resolved_file.empty()) << e.file << ": " << r.file << " not found";
  }
  const CaseFile col = read_case(kCases + "dambreak_colagrossi2003.toml", {});
  EXPECT_NEAR(col.time.end * std::sqrt(9.81 / 1.0), 8.0, 1e-3);
  EXPECT_EQ(col.probes.at(0).name, "P1");
  EXPECT_NEAR(col.probes.at(0).position.y, 0.2, 1e-12);
  EXPECT_GE(col.references.size(), 4u);
  const Case sw = read_case(kCases + "solitary_robertson2013_h1064.toml", {});
  ASSERT_TRUE(sw.solitary_wave.has_value());
  EXPECT_DOUBLE_EQ(sw.solitary_wave->height, 1.064);
  EXPECT_GE(sw.time.end, 14.63 + 1.0);
}

TEST(PaperCases, ReaderRejectsBadReportKeys) {
  const std::string file = kCases + "dambreak_colagrossi2003.toml";
  EXPECT_THROW(read_case(file, {"reference.0.probe=P9"}), InputError);
  EXPECT_THROW(read_case(file, {"reference.0.colour=red"}), InputError);
  EXPECT_THROW(read_case(file, {"report.rms_window=[3.0, 1.0]"}), InputError);
  EXPECT_THROW(read_case(file, {"initial.solitary_wave.height=0.5"}), InputError);  // no depth
  EXPECT_NO_THROW(read_case(file, {"report.snapshot_colour=velocity"}));
}

// "auto" picks the density criterion for the density-invariant source (and mixed with
// theta >= 0.2) and the position divergence otherwise (docs/numerics.md §4); an explicit
// choice is kept.
TEST(PaperCaseKeys, FreeSurfaceCriterionFollowsTheSourceTerm) {
  const std::string file = kCases + "dambreak_lee2011.toml";
  EXPECT_EQ(read_case(file, {"ppe.source_term=density"}).ppe.surface_criterion(),
            SurfaceCriterion::density);
  EXPECT_EQ(read_case(file, {"ppe.source_term=mixed"}).ppe.surface_criterion(),
            SurfaceCriterion::position_divergence);
  EXPECT_EQ(read_case(file, {"ppe.source_term=divergence"}).ppe.surface_criterion(),
            SurfaceCriterion::position_divergence);
  // A mixed source whose density part dominates is treated as the density source.
  EXPECT_EQ(read_case(file, {"ppe.source_term=mixed", "ppe.theta=0.5"}).ppe.surface_criterion(),
            SurfaceCriterion::density);
  EXPECT_EQ(read_case(file, {"ppe.source_term=divergence", "ppe.free_surface_criterion=either"})
                .ppe.surface_criterion(),
            SurfaceCriterion::either);
  EXPECT_EQ(read_case(file, {}).ppe.free_surface_gradient, SurfaceGradient::renormalised);
  EXPECT_THROW(read_case(file, {"ppe.free_surface_criterion=shape"}), InputError);
  EXPECT_THROW(read_case(file, {"ppe.free_surface_gradient=corrected"}), InputError);
}

// A solitary wave over a flat bed keeps its speed sqrt(g (d + H)) within 3 % and its height
// within 15 % over ten depths of travel (d = 0.1 m, H/d = 0.2, dx = d/15). The crest is
// tracked on the surface profile, not at single gauges: wave gauges every 0.025 m give eta(x)
// every 10 steps, and the crest position is the eta-weighted centroid of the main hump (where
// eta > eta_max/2). One gauge's crest time jitters by +-0.05 s (its reading carries about
// dx/7 of noise on a crest that is 1.6 m long), the centroid of the hump does not. Speed:
// least-squares slope of the crest position over the travel; height: hump maximum, averaged
// over the last 10 % of the travel (measured: speed ratio 0.998, height ratio 1.141; with the
// density criterion and plain Eq. 17 on the surface, before the auto criterion and the
// renormalised surface gradient became the defaults: 0.987 and 0.953).
TEST(PaperSolitaryWave, KeepsSpeedAndHeightOverTenDepths) {
  const double d = 0.1, ratio = 0.2, dx = d / 15.0, x0 = 0.8, travel = 10.0 * d;
  Case c = flat_solitary(d, ratio, dx, x0 + travel + 1.2, x0);
  c.time.end = 10.0;
  std::vector<double> xs;
  for (double x = 0.2; x <= x0 + travel + 0.9 + 1e-9; x += 0.025) {
    xs.push_back(x);
    c.wave_gauges.push_back({fmt::format("g{}", xs.size()), x});
  }
  Simulation sim(c);
  const double H = ratio * d, speed = std::sqrt(9.81 * (d + H));
  const double t_end = travel / speed;
  const test::CrestTrack track = test::track_crest(sim, xs, d, t_end);
  const std::vector<double>& ts = track.time;
  const std::vector<double>& crest = track.position;
  ASSERT_GE(ts.size(), 20u);
  const double measured = track.speed(0, ts.size());
  const double height = track.mean_height(ts.size() - ts.size() / 10, ts.size());
  RecordProperty("speed_ratio", std::to_string(measured / speed));
  RecordProperty("height_ratio", std::to_string(height / H));
  std::printf(
      "solitary wave: crest from %.3f to %.3f m, speed %.4f m/s (theory %.4f, ratio %.4f), "
      "height %.5f m at the end (H %.4f, ratio %.3f)\n",
      crest.front(), crest.back(), measured, speed, measured / speed, height, H, height / H);
  EXPECT_NEAR(measured / speed, 1.0, 0.03);
  EXPECT_NEAR(height / H, 1.0, 0.15);
}
