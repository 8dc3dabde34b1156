// Cases written from docs/case-file.md alone (geometry, fluid and probes, nothing else) get the
// default scheme, and it works: the presets resolve as documented and a dam break that no
// shipped case resembles keeps every particle with each source term.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include "isph/boundary/walls.hpp"
#include "isph/io/case_reader.hpp"
#include "isph/solver/simulation.hpp"
#include "test_support.hpp"

namespace {

using isph::test::TempDir;

// A 0.5 m x 0.25 m column in a 1.5 m x 1 m open-top tank: only the required keys and a probe.
std::string schema_only_dam_break(const TempDir& dir) {
  const std::string file = (dir / "dam.toml").string();
  std::ofstream(file) << R"(name = "schema_only_dam_break"
[particles]
spacing = 0.0125
[time]
end = 1.0
[[fluid_block]]
min = [0.0, 0.0]
max = [0.5, 0.25]
[[wall]]
name = "tank"
points = [[0.0, 1.0], [0.0, 0.0], [1.5, 0.0], [1.5, 1.0]]
fluid_side = "left"
[[probe]]
name = "P"
position = [1.5, 0.02]
)";
  return file;
}

TEST(SchemePresets, ResolveAsDocumented) {
  TempDir dir;
  const std::string file = schema_only_dam_break(dir);
  // The default, "exact_projection": walls held by the PPE, no guard.
  const isph::Case d = isph::read_case(file, {});
  EXPECT_EQ(d.scheme, isph::Scheme::exact_projection);
  EXPECT_FALSE(d.stabilisation.wall_guard);
  EXPECT_EQ(d.ppe.laplacian_share, 0.02);
  EXPECT_EQ(d.ppe.wall_tangent, isph::WallTangent::fluid);
  EXPECT_EQ(d.ppe.wall_contact, isph::WallContact::approach);
  EXPECT_EQ(d.ppe.wall_compression_weight, 0.03);  // the mixed source's theta
  EXPECT_EQ(d.stabilisation.shifting, isph::Shifting::lind2012);
  EXPECT_TRUE(d.stabilisation.clamp_negative_pressure);
  EXPECT_EQ(d.ppe.solver, isph::PpeSolver::automatic);
  EXPECT_EQ(d.ppe.free_surface_criterion, isph::SurfaceCriterion::automatic);
  EXPECT_EQ(d.ppe.free_surface_gradient, isph::SurfaceGradient::renormalised);
  EXPECT_EQ(d.ppe.gradient_correction, isph::GradientCorrection::none);
  EXPECT_EQ(d.particles.short_range_gradient, isph::ShortRangeGradient::kernel);

  const isph::Case p = isph::read_case(file, {"scheme=paper"});
  EXPECT_FALSE(p.stabilisation.wall_guard);
  EXPECT_EQ(p.ppe.wall_compression_weight, 0.0);
  EXPECT_EQ(p.stabilisation.shifting, isph::Shifting::none);
  EXPECT_FALSE(p.stabilisation.clamp_negative_pressure);
  EXPECT_EQ(p.ppe.free_surface_criterion, isph::SurfaceCriterion::density);
  EXPECT_EQ(p.ppe.free_surface_gradient, isph::SurfaceGradient::symmetric);
  EXPECT_EQ(p.ppe.gradient_correction, isph::GradientCorrection::none);
  EXPECT_EQ(p.particles.short_range_gradient, isph::ShortRangeGradient::kernel);
  EXPECT_EQ(p.ppe.laplacian_share, 1.0);
  EXPECT_EQ(p.ppe.wall_contact, isph::WallContact::criterion);
  EXPECT_EQ(
      isph::read_case(file, {"particles.short_range_gradient=peak"}).particles.short_range_gradient,
      isph::ShortRangeGradient::peak);
  EXPECT_EQ(isph::read_case(file, {"ppe.gradient_correction=kernel"}).ppe.gradient_correction,
            isph::GradientCorrection::kernel);

  // The density source gets more of Eq. 19 (its still-water pressure swings at 0.02), unless
  // the file sets the share; the other presets keep Eq. 19 alone whatever the source.
  EXPECT_EQ(isph::read_case(file, {"ppe.source_term=density"}).ppe.laplacian_share, 0.1);
  EXPECT_EQ(isph::read_case(file, {"ppe.source_term=divergence"}).ppe.laplacian_share, 0.02);
  EXPECT_EQ(isph::read_case(file, {"ppe.theta=0.5"}).ppe.laplacian_share, 0.1);
  EXPECT_EQ(isph::read_case(file, {"ppe.source_term=density", "ppe.laplacian_share=0.02"})
                .ppe.laplacian_share,
            0.02);
  EXPECT_EQ(isph::read_case(file, {"scheme=isph", "ppe.source_term=density"}).ppe.laplacian_share,
            1.0);

  // "isph": the same stabilisers with the paper's operator and the wall guard.
  const isph::Case g = isph::read_case(file, {"scheme=isph"});
  EXPECT_TRUE(g.stabilisation.wall_guard);
  EXPECT_EQ(g.stabilisation.shifting, isph::Shifting::lind2012);
  EXPECT_TRUE(g.stabilisation.clamp_negative_pressure);
  EXPECT_EQ(g.ppe.laplacian_share, 1.0);
  EXPECT_EQ(g.ppe.wall_tangent, isph::WallTangent::wall);
  EXPECT_EQ(g.ppe.wall_contact, isph::WallContact::criterion);
  EXPECT_EQ(g.ppe.wall_compression_weight, 0.0);
  EXPECT_EQ(g.ppe.theta_reference_cfl, d.ppe.theta_reference_cfl);
  EXPECT_EQ(g.time.cfl, d.time.cfl);

  // A key the file (or --set) gives wins over the preset.
  EXPECT_TRUE(isph::read_case(file, {"stabilisation.wall_guard=true"}).stabilisation.wall_guard);
  EXPECT_TRUE(isph::read_case(file, {"scheme=paper", "stabilisation.wall_guard=true"})
                  .stabilisation.wall_guard);

  // The shipped cases take the preset, so --set scheme=paper reaches them too.
  const isph::Case lee = isph::read_case(
      std::string(ISPH_SOURCE_DIR) + "/cases/dambreak_lee2011.toml", {"scheme=paper"});
  EXPECT_FALSE(lee.stabilisation.wall_guard);
  EXPECT_EQ(lee.stabilisation.shifting, isph::Shifting::none);

  EXPECT_THROW(isph::read_case(file, {"scheme=fast"}), isph::InputError);
}

// The scaled mixed source gets tolerance 1e-3 when the case sets none; a fixed weight (density,
// divergence, a fixed theta, a fixed step) keeps 1e-4 (docs/performance.md, fourteenth round).
TEST(SchemePresets, ToleranceFollowsTheSourceTerm) {
  TempDir dir;
  const std::string file = schema_only_dam_break(dir);
  EXPECT_EQ(isph::read_case(file, {}).ppe.tolerance, 1e-3);
  EXPECT_EQ(isph::read_case(file, {"ppe.source_term=density"}).ppe.tolerance, 1e-4);
  EXPECT_EQ(isph::read_case(file, {"ppe.source_term=divergence"}).ppe.tolerance, 1e-4);
  EXPECT_EQ(isph::read_case(file, {"ppe.theta_reference_cfl=0"}).ppe.tolerance, 1e-4);
  EXPECT_EQ(isph::read_case(file, {"time.dt=1e-4"}).ppe.tolerance, 1e-4);
  EXPECT_EQ(isph::read_case(file, {"scheme=paper"}).ppe.tolerance, 1e-4);
  EXPECT_EQ(isph::read_case(file, {"ppe.tolerance=1e-6"}).ppe.tolerance, 1e-6);
  EXPECT_EQ(isph::read_case(file, {"ppe.source_term=density", "ppe.tolerance=1e-3"}).ppe.tolerance,
            1e-3);
}

// Under "isph" the mixed source's theta is the weight of a step at cfl 0.2 and scales with the
// step, and the case gets cfl 0.3; the fixed weights keep 0.2 (docs/numerics.md §5).
TEST(SchemePresets, MixedThetaScalesWithTheStep) {
  TempDir dir;
  const std::string file = schema_only_dam_break(dir);
  const isph::Case d = isph::read_case(file, {});
  EXPECT_EQ(d.ppe.source_term, isph::SourceTerm::mixed);
  EXPECT_EQ(d.ppe.theta_reference_cfl, 0.2);
  EXPECT_EQ(d.time.cfl, 0.3);
  EXPECT_EQ(isph::read_case(file, {"ppe.source_term=density"}).time.cfl, 0.2);
  EXPECT_EQ(isph::read_case(file, {"ppe.source_term=divergence"}).time.cfl, 0.2);
  EXPECT_EQ(isph::read_case(file, {"ppe.theta_reference_cfl=0"}).time.cfl, 0.2);
  EXPECT_EQ(isph::read_case(file, {"time.cfl=0.3"}).time.cfl, 0.3);
  const isph::Case p = isph::read_case(file, {"scheme=paper"});
  EXPECT_EQ(p.ppe.theta_reference_cfl, 0.0);
  EXPECT_EQ(p.time.cfl, 0.2);

  // No dt_max, so that once the column moves the CFL limit holds and a step at cfl 0.3 is 1.5
  // times the reference one, and so is the weight. At the reference CFL number it is theta.
  isph::Simulation sim(isph::read_case(file, {"time.dt_max=1"}));
  sim.begin_step(sim.time_step());
  EXPECT_EQ(sim.step_state().density_weight, d.ppe.theta);  // at rest: the depth limit
  for (int n = 0; n < 40; ++n) sim.step();
  const double dt = sim.time_step(), dt_ref = sim.step_at_cfl(0.2);
  ASSERT_NEAR(dt / dt_ref, 1.5, 1e-12);
  sim.begin_step(dt);
  EXPECT_DOUBLE_EQ(sim.step_state().density_weight, 1.5 * d.ppe.theta);
  EXPECT_GT(sim.mean_density_weight(), d.ppe.theta);  // run.json's figure follows the steps

  isph::Simulation fixed(isph::read_case(file, {"time.dt_max=1", "time.cfl=0.2"}));
  for (int n = 0; n < 40; ++n) fixed.step();
  fixed.begin_step(fixed.time_step());
  EXPECT_EQ(fixed.step_state().density_weight, d.ppe.theta);
}

// With the paper's scheme this case loses 9 of 800 particles through the walls by t = 0.56 s
// (mixed); with the defaults every source term runs to 1 s (past the impact on the far wall at
// about 0.5 s and the run-up) with no particle lost and no wall guard (the tests below).
class SchemaOnlyDamBreak : public ::testing::TestWithParam<std::string> {};

// The fluid particles behind a wall line.
int behind_a_wall_line(const isph::Simulation& sim) {
  const auto& p = sim.particles();
  int behind = 0;
  for (std::size_t a = 0; a < p.n_fluid; ++a) {
    const auto& s = sim.segments()[static_cast<std::size_t>(
        isph::nearest_segment(sim.segments(), p.position[a]).index)];
    if (p.active[a] && isph::signed_distance_to_segment(s, p.position[a]) < 0.0) {
      ADD_FAILURE() << "fluid particle " << a << " behind a wall line at (" << p.position[a].x
                    << ", " << p.position[a].y << "), t = " << sim.time();
      ++behind;
    }
  }
  return behind;
}

// When the fluid is checked for particles behind a wall line.
enum class Behind { at_the_end, after_every_step };

// Runs the case to its end and checks that no particle was lost and none is behind a wall line
// (at the end, or after every step).
void expect_every_particle_kept(const isph::Case& c, Behind check = Behind::at_the_end) {
  isph::Simulation sim(c);
  while (sim.time() < c.time.end * (1 - 1e-12)) {
    ASSERT_NO_THROW(sim.step()) << sim.time();
    if (check == Behind::after_every_step) {
      ASSERT_EQ(behind_a_wall_line(sim), 0);
    }
  }
  EXPECT_EQ(sim.diagnostics().escaped, 0);
  EXPECT_EQ(behind_a_wall_line(sim), 0);
}

// Without the wall guard, Eq. 19's operator loses 1 (density), 1 (divergence) and 7 (mixed)
// particles of this case through the walls by 1 s; with the exact projection blended in
// (ppe.laplacian_share = 0.02, docs/numerics.md §5) the walls hold by themselves, here with the
// wall rows' tangent as the wall's. With the fluid's tangent alone the density and divergence
// sources left particles behind a wall line in most runs (up to 0.05 dx in an earlier build, the
// divergence source's 0.11-0.14 dx now); with wall contact as well (the default
// exact_projection scheme, below) the density source's stay in front, the divergence source's do
// not (§8).
TEST_P(SchemaOnlyDamBreak, ExactProjectionKeepsEveryParticleWithoutTheGuard) {
  TempDir dir;
  expect_every_particle_kept(
      isph::read_case(schema_only_dam_break(dir),
                      {"ppe.source_term=" + GetParam(), "stabilisation.wall_guard=false",
                       "ppe.laplacian_share=0.02", "ppe.wall_tangent=wall"}));
}

// The default scheme (exact_projection): the fluid's tangent and wall contact as well, checked
// after every step. Without the wall rows' compression weight (ppe.wall_compression_weight = 0)
// the divergence source's particles running along the bed at 1.5 m/s, compressed to
// 1.06-1.14 rho0 but at a pressure the solve gives negative (clamped to 0), sink behind the bed
// line from t = 0.9 s (up to 0.26 dx): a source that does not see the density does not stop
// that drift unless the wall rows do (§8). With the weight its closest particle stays
// 0.04-0.14 dx in front in this run and four with the step scaled by 0.996-1.004.
TEST_P(SchemaOnlyDamBreak, DefaultsKeepEveryParticleInFrontOfTheWalls) {
  TempDir dir;
  expect_every_particle_kept(
      isph::read_case(schema_only_dam_break(dir), {"ppe.source_term=" + GetParam()}),
      Behind::after_every_step);
}

// The default's wall compression weight is the mixed source's default theta, so mixed and
// density runs are bitwise those without it; the divergence source's are not (its wall rows
// count the compression of the column pressing on the bed from the first steps).
TEST(WallCompressionWeight, LeavesMixedAndDensityAsTheyWere) {
  TempDir dir;
  const std::string file = schema_only_dam_break(dir);
  for (const std::string source : {"mixed", "density", "divergence"}) {
    SCOPED_TRACE(source);
    isph::Simulation with(isph::read_case(file, {"ppe.source_term=" + source}));
    isph::Simulation without(
        isph::read_case(file, {"ppe.source_term=" + source, "ppe.wall_compression_weight=0"}));
    for (int n = 0; n < 100; ++n) {
      with.step();
      without.step();
    }
    const auto& a = with.particles().pressure;
    const auto& b = without.particles().pressure;
    if (source == "divergence") {
      EXPECT_NE(a, b);
    } else {
      EXPECT_EQ(a, b);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(SourceTerms, SchemaOnlyDamBreak,
                         ::testing::Values("density", "divergence", "mixed"));

// Beyond a segment's end the signed distance is the distance to the end point: at a step's
// convex corner (0.6, 0.08), a point 0.22 m above it and 1 mm left of the face's line is 0.22 m
// from the face, not 1 mm; past the top of a wall it is behind by its distance to the top.
TEST(WallDistance, BeyondASegmentsEndIsTheDistanceToTheEnd) {
  isph::WallSpec step;
  step.points = {{0.0, 0.0}, {0.6, 0.0}, {0.6, 0.08}, {1.0, 0.08}};
  const auto segments = isph::wall_segments({step});
  ASSERT_EQ(segments.size(), 3u);
  const isph::WallSegment& face = segments[1];
  EXPECT_NEAR(isph::signed_distance_to_segment(face, {0.599, 0.3}), std::hypot(0.001, 0.22), 1e-12);
  EXPECT_NEAR(isph::signed_distance_to_segment(face, {0.599, 0.04}), 0.001, 1e-12);
  EXPECT_NEAR(isph::signed_distance_to_segment(face, {0.601, 0.04}), -0.001, 1e-12);
  EXPECT_NEAR(isph::signed_distance_to_segment(face, {0.601, 0.1}), -std::hypot(0.001, 0.02),
              1e-12);
}

// A 0.3 m x 0.6 m column released over a bed with a 0.08 m step up at x = 0.6 m, onto a wall at
// x = 1 m, dx 0.02. The wall guard once measured distances to the step face's line rather than
// to the face, so above the corner it pushed the water back from an invisible wall: the front
// stopped at 0.62-0.63 m and climbed (density and mixed, t = 0.45 s). Now the front is at the
// far wall by then (0.995 m with the isph preset, 0.975-0.992 m with the default exact_projection)
// and every particle is kept to 1 s. The walls rise to 2 m so that the run-up stays inside.
class DamBreakOverAStep : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

TEST_P(DamBreakOverAStep, ReachesTheFarWallAndKeepsEveryParticle) {
  TempDir dir;
  const std::string file = (dir / "step.toml").string();
  std::ofstream(file) << R"(name = "dam_break_over_a_step"
[particles]
spacing = 0.02
[time]
end = 1.0
[[fluid_block]]
min = [0.0, 0.0]
max = [0.3, 0.6]
[[wall]]
name = "tank"
points = [[0.0, 2.0], [0.0, 0.0], [0.6, 0.0], [0.6, 0.08], [1.0, 0.08], [1.0, 2.0]]
)";
  const auto [scheme, source] = GetParam();
  const isph::Case c = isph::read_case(file, {"scheme=" + scheme, "ppe.source_term=" + source});
  isph::Simulation sim(c);
  while (sim.time() < 0.45) ASSERT_NO_THROW(sim.step()) << sim.time();
  EXPECT_GT(sim.diagnostics().front_x, 0.95);
  while (sim.time() < c.time.end * (1 - 1e-12)) ASSERT_NO_THROW(sim.step()) << sim.time();
  EXPECT_EQ(sim.diagnostics().escaped, 0);
}

INSTANTIATE_TEST_SUITE_P(SchemesAndSourceTerms, DamBreakOverAStep,
                         ::testing::Combine(::testing::Values("isph", "exact_projection"),
                                            ::testing::Values("density", "divergence", "mixed")),
                         [](const auto& info) {
                           return std::get<0>(info.param) + "_" + std::get<1>(info.param);
                         });

}  // namespace
