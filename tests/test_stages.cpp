// The stages of Simulation::step() called one by one: the same state as step(), and what each
// stage promises about the state it leaves (docs/numerics.md §2-§7).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "isph/cases/builder.hpp"
#include "isph/io/case_reader.hpp"
#include "isph/ppe/assembly.hpp"
#include "isph/solver/simulation.hpp"

namespace {

isph::Case hydrostatic() {
  return isph::read_case(std::string(ISPH_SOURCE_DIR) + "/cases/hydrostatic.toml",
                         {"particles.spacing=0.05"});
}

TEST(SimulationStages, OneByOneGiveWhatStepGives) {
  const isph::Case c = hydrostatic();
  isph::Simulation whole(c), staged(c, isph::build_case(c));
  for (int n = 0; n < 30; ++n) {
    whole.step();
    // step() also re-sorts the fluid every 20 steps; do the same through a step of its own
    // when it would, so both stay in the same particle order.
    if (staged.step_count() % 20 == 0) {
      staged.step();
      continue;
    }
    staged.begin_step(staged.time_step());
    staged.predict();
    const auto& s = staged.step_state();
    const auto& p = staged.particles();
    for (std::size_t a = 0; a < p.n_fluid; ++a) {  // r* = r_t + dt u*
      const isph::Vec2 r_star = s.r_old[a] + s.dt * s.u_star[a];
      ASSERT_EQ(p.position[a].x, r_star.x);
      ASSERT_EQ(p.position[a].y, r_star.y);
    }
    staged.density_and_free_surface();
    staged.pressure_source();
    staged.assemble_pressure();
    staged.solve_pressure();
    staged.apply_pressure();
    for (std::size_t d = p.first_dummy(); d < p.size(); ++d)  // the paper's Neumann copy
      ASSERT_EQ(p.pressure[d], p.pressure[static_cast<std::size_t>(p.owner[d])]);
    for (std::size_t a = 0; a < p.n_rows(); ++a) {
      if (p.free_surface[a]) {
        ASSERT_EQ(p.pressure[a], 0.0);
      }
    }
    staged.correct();
    staged.stabilise();
    staged.enforce_walls();
    staged.pairs_and_density_at_new_positions();
    staged.diagnose();
    staged.end_step();
  }
  const auto& a = whole.particles();
  const auto& b = staged.particles();
  ASSERT_EQ(whole.step_count(), staged.step_count());
  EXPECT_EQ(whole.time(), staged.time());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.id[i], b.id[i]);
    ASSERT_EQ(a.position[i].x, b.position[i].x) << i;
    ASSERT_EQ(a.position[i].y, b.position[i].y) << i;
    ASSERT_EQ(a.pressure[i], b.pressure[i]) << i;
  }
  EXPECT_EQ(whole.diagnostics().e_den, staged.diagnostics().e_den);
}

TEST(SimulationStages, RestoreStepPutsBackTheStartOfTheStep) {
  const isph::Case c = hydrostatic();
  isph::Simulation sim(c);
  for (int n = 0; n < 5; ++n) sim.step();
  const isph::Particles before = sim.particles();
  const double t = sim.time();
  sim.begin_step(sim.time_step());
  sim.predict();
  sim.density_and_free_surface();
  sim.pressure_source();
  sim.assemble_pressure();
  sim.solve_pressure();
  sim.apply_pressure();
  sim.correct();
  sim.restore_step();
  const auto& p = sim.particles();
  EXPECT_EQ(sim.time(), t);
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(p.position[i].x, before.position[i].x);
    ASSERT_EQ(p.velocity[i].y, before.velocity[i].y);
    ASSERT_EQ(p.pressure[i], before.pressure[i]);
    ASSERT_EQ(p.density[i], before.density[i]);
    ASSERT_EQ(p.free_surface[i], before.free_surface[i]);
  }
}

// The fluid is kept in the order of the neighbour list's cells (docs/numerics.md §11), so after
// the sort of the first step every row's fluid neighbours come in increasing index order (the
// walls and dummies, numbered after the fluid, may come between them).
TEST(SimulationStages, FluidRowsListTheirFluidNeighboursInIndexOrder) {
  isph::Simulation sim(isph::read_case(
      std::string(ISPH_SOURCE_DIR) + "/cases/dambreak_lee2011.toml", {"particles.spacing=0.02"}));
  sim.step();
  const isph::KernelPairs& pairs = sim.step_state().pairs;
  const std::size_t n_fluid = sim.particles().n_fluid;
  long checked = 0;
  for (std::size_t a = 0; a < n_fluid; ++a) {
    int last = -1;
    for (int k = pairs.begin(a); k < pairs.end(a); ++k) {
      const int b = pairs.neighbour(k);
      if (static_cast<std::size_t>(b) >= n_fluid) continue;
      ASSERT_GT(b, last) << "row " << a;
      last = b;
      ++checked;
    }
  }
  EXPECT_GT(checked, 15L * static_cast<long>(n_fluid));
}

// ppe.wall_contact = "approach" (docs/numerics.md §5): a wall particle the free-surface
// criterion puts on the free surface becomes an unknown when fluid converges on it, with the
// kinematic source; one the fluid leaves, or does not touch, stays on the free surface. The
// still tank's water is set moving at 1 m/s towards the right wall, with the density source, whose
// criterion (rho* < 0.99 rho0) flags the wall particles at and above the surface.
TEST(SimulationStages, WallContactTakesOnlyWallParticlesTheFluidMovesInto) {
  for (const std::string tangent : {"wall", "fluid"})
    for (const std::string contact : {"criterion", "approach"}) {
      SCOPED_TRACE("ppe.wall_tangent = " + tangent + ", ppe.wall_contact = " + contact);
      const isph::Case c =
          isph::read_case(std::string(ISPH_SOURCE_DIR) + "/cases/hydrostatic.toml",
                          {"particles.spacing=0.05", "ppe.source_term=density",
                           "ppe.wall_tangent=" + tangent, "ppe.wall_contact=" + contact});
      isph::BuiltCase built = isph::build_case(c);
      for (std::size_t a = 0; a < built.particles.n_fluid; ++a)
        built.particles.velocity[a] = {1, 0};
      isph::Simulation sim(c, std::move(built));
      sim.begin_step(sim.time_step());
      sim.predict();
      sim.density_and_free_surface();
      const auto& p = sim.particles();
      const std::vector<std::uint8_t> by_criterion(p.free_surface.begin(), p.free_surface.end());
      sim.pressure_source();
      const auto& s = sim.step_state();
      const double theta = 1.0, rho0 = c.fluid.rest_density;
      int taken = 0;
      for (std::size_t a = 0; a < p.n_rows(); ++a) {
        bool wet = false;
        for (int k = s.pairs.begin(a); k < s.pairs.end(a); ++k)
          wet = wet || static_cast<std::size_t>(s.pairs.neighbour(k)) < p.n_fluid;
        const bool pressed = a >= p.first_wall() && by_criterion[a] && s.divergence[a] < 0.0 && wet;
        if (p.free_surface[a] == by_criterion[a]) {
          ASSERT_FALSE(pressed && contact == "approach") << "wall particle " << a << " not taken";
          ASSERT_EQ(s.source[a],
                    isph::ppe_source(theta, rho0, p.density[a], s.divergence[a], s.dt));
          continue;
        }
        ++taken;
        ASSERT_EQ(contact, "approach");
        ASSERT_TRUE(pressed) << "particle " << a;
        EXPECT_GT(p.position[a].x, 0.9) << "only the right wall is met by the flow";
        EXPECT_EQ(s.source[a],
                  isph::wall_contact_source(theta, rho0, p.density[a], s.divergence[a], s.dt));
        EXPECT_LT(s.source[a], 0.0) << "the source of a wall row the fluid presses on pushes back";
      }
      if (contact == "approach") {
        EXPECT_GE(taken, 2);
      }
    }
}

// The source of a wall row held by contact: the kinematic term, and of the density term only a
// compression, which pushes back too.
TEST(WallContactSource, PushesBackOnConvergenceAndCompressionOnly) {
  const double rho0 = 1000, dt = 1e-3;
  EXPECT_EQ(isph::wall_contact_source(1.0, rho0, 900.0, -2.0, dt), -2.0 / dt);
  EXPECT_EQ(isph::wall_contact_source(0.0, rho0, 1100.0, -2.0, dt), -2.0 / dt);
  EXPECT_DOUBLE_EQ(isph::wall_contact_source(0.5, rho0, 1010.0, -2.0, dt),
                   -0.5 * 10.0 / (rho0 * dt * dt) - 2.0 / dt);
  // The same compression in a fluid row's source has the same sign.
  EXPECT_LT(isph::ppe_source(1.0, rho0, 1010.0, 0.0, dt), 0.0);
}

// A wall row's compression term (ppe.wall_compression_weight): a compression of its support at
// the weight the source term lacks, never a deficit (the dry part of a wall particle's support).
TEST(WallCompressionSource, CountsACompressionAtTheWeightTheSourceTermLacks) {
  const double rho0 = 1000, dt = 1e-3;
  EXPECT_DOUBLE_EQ(isph::wall_compression_source(0.03, 0.0, rho0, 1010.0, dt),
                   -0.03 * 10.0 / (rho0 * dt * dt));
  EXPECT_DOUBLE_EQ(isph::wall_compression_source(0.03, 0.01, rho0, 1010.0, dt),
                   -0.02 * 10.0 / (rho0 * dt * dt));
  EXPECT_EQ(isph::wall_compression_source(0.03, 0.0, rho0, 990.0, dt), 0.0);
  EXPECT_EQ(isph::wall_compression_source(0.03, 0.03, rho0, 1010.0, dt), 0.0);
  EXPECT_EQ(isph::wall_compression_source(0.03, 1.0, rho0, 1010.0, dt), 0.0);
  // It pushes back, as the density term of a fluid row does.
  EXPECT_LT(isph::wall_compression_source(0.03, 0.0, rho0, 1010.0, dt), 0.0);
}

// The exact projection's rows (ppe/exact_projection.cpp) are built a block of rows per thread:
// the matrix, and so the run, are bitwise the same at any thread count.
TEST(SimulationStages, ExactRowsAreTheSameAtAnyThreadCount) {
  const isph::Case c =
      isph::read_case(std::string(ISPH_SOURCE_DIR) + "/cases/dambreak_lee2011.toml",
                      {"particles.spacing=0.04", "scheme=exact_projection"});
  const int saved = omp_get_max_threads();
  std::vector<isph::Simulation> runs;
  for (int threads : {1, 3}) {
    omp_set_num_threads(threads);
    runs.emplace_back(c);
    for (int n = 0; n < 40; ++n) runs.back().step();
  }
  omp_set_num_threads(saved);
  const auto &a = runs[0].ppe_system().matrix, &b = runs[1].ppe_system().matrix;
  ASSERT_EQ(a.nonZeros(), b.nonZeros());
  EXPECT_TRUE(std::equal(a.valuePtr(), a.valuePtr() + a.nonZeros(), b.valuePtr()));
  EXPECT_TRUE(std::equal(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros(), b.innerIndexPtr()));
  EXPECT_EQ(runs[0].particles().position, runs[1].particles().position);
}

// enforce_walls() records how each particle left: one moved over the top of the hydrostatic
// tank's open left wall, one under its floor, one above the domain box.
TEST(SimulationStages, EscapesSayHowTheParticleLeft) {
  const isph::Case c =
      isph::read_case(std::string(ISPH_SOURCE_DIR) + "/cases/hydrostatic.toml",
                      {"particles.spacing=0.05", "boundary.max_escaped_fraction=0.1"});
  isph::Simulation sim(c);
  isph::SimulationState state = sim.checkpoint_state();
  auto& p = state.particles;
  p.position[0] = {-0.1, 0.9};
  p.position[1] = {0.5, -0.1};
  p.position[2] = {0.5, 10.0};
  const int ids[] = {p.id[0], p.id[1], p.id[2]};
  sim.restore(std::move(state));
  sim.step();
  const auto& e = sim.escapes();
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(sim.diagnostics().escaped, 3);
  using Route = isph::Escape::Route;
  const Route routes[] = {Route::over_a_wall_end, Route::through_a_wall, Route::out_of_the_domain};
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE(k);
    const auto it = std::find_if(e.begin(), e.end(), [&](const auto& x) { return x.id == ids[k]; });
    ASSERT_NE(it, e.end());
    EXPECT_EQ(it->route, routes[k]);
    EXPECT_EQ(it->wall, k < 2 ? 0 : -1);
    EXPECT_EQ(it->step, 1);
    EXPECT_DOUBLE_EQ(it->time, sim.time());
  }
}

}  // namespace
