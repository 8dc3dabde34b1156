#include "isph/solver/simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

#include "isph/hypre/solver_choice.hpp"
#include "isph/neighbours/cell_grid.hpp"
#include "isph/ppe/wall_tangent.hpp"
#include "isph/solver/stabilisers.hpp"
#include "isph/sph/operators.hpp"

namespace isph {

namespace {

using Clock = std::chrono::steady_clock;

class StageTimer {
 public:
  explicit StageTimer(double& into) : into_(into), t0_(Clock::now()) {}
  ~StageTimer() { into_ += std::chrono::duration<double>(Clock::now() - t0_).count(); }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  double& into_;
  Clock::time_point t0_;
};

// Verlet skin of the neighbour lists, in smoothing lengths.
constexpr double kSkinOverH = 0.3;
// Fluid particles are re-sorted by cell this often (steps), so neighbours stay close in memory.
constexpr long kSortInterval = 20;

}  // namespace

Periodicity periodicity_of(const DomainParams& domain) {
  Periodicity p;
  if (!domain.periodic_x.empty()) {
    p.x = true;
    p.lo.x = domain.periodic_x[0];
    p.length.x = domain.periodic_x[1] - domain.periodic_x[0];
  }
  if (!domain.periodic_y.empty()) {
    p.y = true;
    p.lo.y = domain.periodic_y[0];
    p.length.y = domain.periodic_y[1] - domain.periodic_y[0];
  }
  return p;
}

Simulation::Simulation(const Case& c) : Simulation(c, build_case(c)) {}

Simulation::Simulation(const Case& c, BuiltCase built)
    : case_(c),
      p_(std::move(built.particles)),
      segments_(std::move(built.segments)),
      kernel_(c.kernel()),
      periodicity_(periodicity_of(c.domain)),
      neighbours_(2.0 * c.smoothing_length(), kSkinOverH * c.smoothing_length(), periodicity_),
      solver_(make_linear_solver(c.ppe)),
      fluid_dropped_(built.fluid_dropped_near_walls) {
  solver_name_ = solver_->name();
  for (std::size_t i = 0; i < c.probes.size(); ++i)
    probes_.push_back(probe_weights(c.probes[i], i, p_, segments_, kernel_, c.particles.spacing));
  for (std::size_t i = 0; i < c.force_gauges.size(); ++i)
    forces_.push_back(
        force_weights(c.force_gauges[i], i, p_, segments_, c.walls, c.particles.spacing));
  for (std::size_t i = 0; i < c.wave_gauges.size(); ++i)
    wave_gauges_.emplace_back(c.wave_gauges[i], i, segments_, c.particles.spacing,
                              c.smoothing_length());

  // The domain: [domain] min and max, or else the initial particles' bounding box (walls and
  // dummies included) with a margin of a few smoothing lengths, and raised against gravity by
  // its own height (width), so that splash thrown above an open-topped tank, which falls back,
  // has not escaped.
  if (c.domain.has_box()) {
    domain_lo_ = {c.domain.min[0], c.domain.min[1]};
    domain_hi_ = {c.domain.max[0], c.domain.max[1]};
  } else {
    domain_lo_ = Vec2::all(std::numeric_limits<double>::max());
    domain_hi_ = -domain_lo_;
    for (Vec2 x : p_.position) {
      domain_lo_ = min(domain_lo_, x);
      domain_hi_ = max(domain_hi_, x);
    }
    const Vec2 extent = domain_hi_ - domain_lo_;
    const Vec2 margin = Vec2::all(4.0 * c.smoothing_length());
    domain_lo_ -= margin;
    domain_hi_ += margin;
    const Vec2 g = c.fluid.gravity;
    if (g.x < 0.0) domain_hi_.x += extent.x;
    if (g.x > 0.0) domain_lo_.x -= extent.x;
    if (g.y < 0.0) domain_hi_.y += extent.y;
    if (g.y > 0.0) domain_lo_.y -= extent.y;
  }

  const std::size_t n = p_.size();
  state_.r_old.resize(n);
  state_.u_old.resize(n);
  state_.u_star.resize(n);
  state_.acceleration.resize(n);
  state_.divergence.assign(n, 0.0);
  state_.source.assign(n, 0.0);

  // Initial state: densities and free surface at the initial positions, so snapshots and the
  // first viscous term see consistent values.
  density_and_free_surface();
  for (std::size_t a = 0; a < p_.n_fluid; ++a)
    p_.density_error[a] = std::abs(p_.density[a] - c.fluid.rest_density) / c.fluid.rest_density;
  diag_.front_x = front_x(p_);
}

double Simulation::time_step() const {
  return case_.time.dt > 0.0 ? case_.time.dt : step_at_cfl(case_.time.cfl);
}

double Simulation::step_at_cfl(double cfl) const {
  const TimeParams& t = case_.time;
  const double h = kernel_.smoothing_length();
  const double g = norm(case_.fluid.gravity);
  const Vec2 up = g > 0.0 ? (-1.0 / g) * case_.fluid.gravity : Vec2{};
  double vmax = 0.0;
  double lowest = std::numeric_limits<double>::max(), highest = -lowest;  // heights along -g
  for (std::size_t a = 0; a < p_.n_fluid; ++a) {
    if (!p_.active[a]) continue;
    vmax = std::max(vmax, norm2(p_.velocity[a]));
    const double height = dot(p_.position[a], up);
    lowest = std::min(lowest, height);
    highest = std::max(highest, height);
  }
  vmax = std::sqrt(vmax);
  double dt = t.dt_max;
  if (vmax > 0.0) dt = std::min(dt, cfl * h / vmax);
  if (case_.fluid.viscosity > 0.0)
    dt = std::min(dt, t.viscous_number * h * h / case_.fluid.viscosity);
  if (g > 0.0) dt = std::min(dt, t.body_force_number * std::sqrt(h / g));
  // The depth limit: a step of at most C_H h / sqrt(g H), H the fluid's height. Without it a
  // fine spacing at the 1 ms cap blows up near the bed within a few steps, the fluid at rest
  // (docs/numerics.md §2): the cap and the other limits do not shrink with h as this does.
  if (g > 0.0 && highest > lowest)
    dt = std::min(dt, t.depth_number * h / std::sqrt(g * (highest - lowest)));
  return dt;
}

void Simulation::ensure_neighbours() {
  StageTimer timer(times_.neighbours);
  neighbours_.ensure(p_.position, p_.active, p_.n_rows());
}

void Simulation::begin_step(double dt) {
  state_.dt = dt;
  // theta scales with the step against the reference CFL number's step, at the velocities of
  // the step's start as time_step()'s (a fixed time.dt is its own reference), and so does the
  // wall rows' compression weight, under every source term. The reference step is a pass over
  // the particles, taken only when a weight scales.
  const PpeParams& ppe = case_.ppe;
  const bool scales = case_.time.dt <= 0.0 && ppe.theta_reference_cfl > 0.0 &&
                      (ppe.scales_theta() || ppe.wall_compression_weight > 0.0);
  const double dt_ref = scales ? step_at_cfl(ppe.theta_reference_cfl) : dt;
  state_.density_weight = scales ? ppe.density_weight(dt, dt_ref) : ppe.density_weight();
  state_.wall_compression_weight = PpeParams::at_step(ppe.wall_compression_weight, dt, dt_ref);
  density_weight_sum_ += state_.density_weight;
  ++density_weight_steps_;
  std::copy(p_.position.begin(), p_.position.end(), state_.r_old.begin());
  std::copy(p_.velocity.begin(), p_.velocity.end(), state_.u_old.begin());
  Particles::for_each_step_field([](auto, auto& saved, const auto& now) { saved = now; },
                                 state_.backup, std::as_const(p_));
  state_.diagnostics = diag_;
}

void Simulation::restore_step() {
  Particles::for_each_step_field([](auto, auto& now, auto& saved) { now.swap(saved); }, p_,
                                 state_.backup);
  diag_ = state_.diagnostics;
  neighbours_.invalidate();
  state_.pairs_current = false;
}

SimulationState Simulation::checkpoint_state() const {
  SimulationState s;
  s.particles = p_;
  s.diagnostics = diag_;
  s.neighbours_valid = neighbours_.valid();
  if (s.neighbours_valid) s.neighbour_reference = neighbours_.reference();
  s.neighbour_builds = neighbours_.builds();
  return s;
}

void Simulation::restore(SimulationState s) {
  Particles& q = s.particles;
  const std::size_t n = p_.size();
  if (q.n_fluid != p_.n_fluid || q.n_wall != p_.n_wall || q.n_dummy != p_.n_dummy)
    throw std::runtime_error(fmt::format(
        "the saved state has {} fluid, {} wall and {} dummy particles, the case {}, {} and {}",
        q.n_fluid, q.n_wall, q.n_dummy, p_.n_fluid, p_.n_wall, p_.n_dummy));
  bool sizes = q.id.size() == n && (!s.neighbours_valid || s.neighbour_reference.size() == n);
  auto check = [&](auto, const auto& v) { sizes = sizes && v.size() == n; };
  Particles::for_each_step_field(check, std::as_const(q));
  Particles::for_each_fixed_field(check, std::as_const(q));
  if (!sizes)
    throw std::runtime_error("the saved particle arrays do not all have one entry per particle");
  // Walls and dummies never move, so they must be where the case puts them, bit for bit.
  for (std::size_t a = p_.first_wall(); a < n; ++a)
    if (q.position[a] != p_.position[a] || q.kind[a] != p_.kind[a] || q.owner[a] != p_.owner[a])
      throw std::runtime_error(
          fmt::format("the saved {} particle {} is not the case's (the walls differ)",
                      to_string(q.kind[a]), a));
  p_ = std::move(q);
  diag_ = s.diagnostics;
  if (s.neighbours_valid)
    neighbours_.restore(s.neighbour_reference, p_.active, p_.n_rows(), s.neighbour_builds);
  else
    neighbours_.invalidate();
  state_.pairs_current = false;  // predict() builds them from the restored list
}

// Eqs. 3-5: u* = u_t + (g + nu lap u_t) dt, r* = r_t + u* dt.
void Simulation::predict() {
  StepState& s = state_;
  if (!s.pairs_current) {
    ensure_neighbours();
    StageTimer timer(times_.neighbours);
    s.pairs.build(neighbours_.list(), kernel_, p_.position);
  }
  s.pairs_current = false;  // the positions move to r* below
  StageTimer timer(times_.predict);
  const double eta = case_.ppe.eta_over_h * kernel_.smoothing_length();
  viscous_acceleration(s.pairs, {p_.position, p_.mass, p_.density}, p_.velocity,
                       case_.fluid.viscosity, eta * eta,
                       std::span<Vec2>(s.acceleration.data(), p_.n_fluid));
  const Vec2 g = case_.fluid.gravity;
  const double dt = s.dt;
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < p_.n_fluid; ++a) {
    if (!p_.active[a]) continue;
    s.u_star[a] = p_.velocity[a] + dt * (g + s.acceleration[a]);
    p_.position[a] = s.r_old[a] + dt * s.u_star[a];
  }
}

// Eq. 16 at the current positions (r*), and the free surface (fluid and wall particles) by
// ppe.free_surface_criterion.
void Simulation::density_and_free_surface() {
  StepState& s = state_;
  ensure_neighbours();
  StageTimer timer(times_.density_and_free_surface);
  build_pairs_and_density();
  const double rho0 = case_.fluid.rest_density;
  for (std::size_t d = p_.first_dummy(); d < p_.size(); ++d) p_.density[d] = rho0;
  const SurfaceCriterion rule = case_.ppe.surface_criterion();
  const bool none = rule == SurfaceCriterion::none;
  const bool by_density = !none && rule != SurfaceCriterion::position_divergence;
  const bool by_divergence = !none && rule != SurfaceCriterion::density;
  if (by_divergence)
    position_divergence(s.pairs, {p_.position, p_.mass, p_.density},
                        std::span<double>(s.divergence.data(), p_.n_rows()));
  const double limit = case_.ppe.free_surface_threshold * rho0;
  const double div_limit = case_.ppe.free_surface_position_divergence;
  for (std::size_t a = 0; a < p_.n_rows(); ++a)
    p_.free_surface[a] = p_.active[a] && ((by_density && p_.density[a] < limit) ||
                                          (by_divergence && s.divergence[a] < div_limit))
                             ? 1
                             : 0;
}

bool Simulation::has_fluid_neighbour(std::size_t a) const {
  const KernelPairs& pairs = state_.pairs;
  for (int k = pairs.begin(a); k < pairs.end(a); ++k) {
    const auto b = static_cast<std::size_t>(pairs.neighbour(k));
    if (b < p_.n_fluid && p_.active[b]) return true;
  }
  return false;
}

void Simulation::pressure_source() {
  StepState& s = state_;
  StageTimer timer(times_.source);
  // Walls and dummies keep their velocity (zero, or a sliding wall's); u* of fluid particles
  // is in u_star.
  for (std::size_t a = p_.n_fluid; a < p_.size(); ++a) s.u_star[a] = p_.velocity[a];
  velocity_divergence(s.pairs, {p_.position, p_.mass, p_.density}, s.u_star,
                      std::span<double>(s.divergence.data(), p_.n_rows()));
  if (case_.ppe.wall_tangent == WallTangent::fluid) {
    s.wall_tangent_load.resize(p_.n_rows());
    wall_tangent_loads(s.pairs, p_, s.wall_tangent_load);
    add_wall_tangent_divergence(s.pairs, p_, s.wall_tangent_load, s.u_star,
                                std::span<double>(s.divergence.data(), p_.n_rows()));
  }
  const double theta = s.density_weight;
  const double rho0 = case_.fluid.rest_density;
  for (std::size_t a = 0; a < p_.n_rows(); ++a)
    s.source[a] = ppe_source(theta, rho0, p_.density[a], s.divergence[a], s.dt);
  // Wall rows count a compression of their support with at least the wall weight (§8).
  const double wall_weight = s.wall_compression_weight;
  for (std::size_t a = p_.first_wall(); a < p_.n_rows(); ++a)
    s.source[a] += wall_compression_source(wall_weight, theta, rho0, p_.density[a], s.dt);
  // Wall contact: a wall particle on the free surface that fluid converges on (div u* < 0 in
  // its row, and a fluid neighbour) becomes an unknown, so that the projection stops the fluid
  // at the wall even when the fluid arriving is itself on the free surface (a jet's tip, a surge
  // front).
  if (case_.ppe.wall_contact == WallContact::approach)
    for (std::size_t a = p_.first_wall(); a < p_.n_rows(); ++a)
      if (p_.active[a] && p_.free_surface[a] && s.divergence[a] < 0.0 && has_fluid_neighbour(a)) {
        p_.free_surface[a] = 0;
        s.source[a] = wall_contact_source(std::max(theta, wall_weight), rho0, p_.density[a],
                                          s.divergence[a], s.dt);
      }
}

void Simulation::assemble_pressure() {
  StageTimer timer(times_.assembly);
  const double eta = case_.ppe.eta_over_h * kernel_.smoothing_length();
  assemble_ppe({p_, state_.pairs, state_.source, case_.fluid.rest_density, eta * eta,
                case_.boundary.dummy_pressure, case_.fluid.gravity, case_.ppe.laplacian_share,
                state_.wall_tangent_load},
               ppe_);
}

void Simulation::solve_pressure() {
  StageTimer timer(times_.solve);
  const int n = static_cast<int>(ppe_.particle_of.size());
  ppe_x_.resize(n);
  for (int i = 0; i < n; ++i) {  // warm start
    const int a = ppe_.particle_of[i];
    ppe_x_[i] = p_.free_surface[a] ? 0.0 : p_.pressure[a];
  }
  zero_floating_pins(ppe_, ppe_x_);
  if (ppe_.renumbered) solver_->numbering_changed();
  const SolveReport r = solver_->solve(ppe_.matrix, ppe_.rhs, ppe_x_);
  zero_floating_minima(ppe_, ppe_x_);
  diag_.ppe_unknowns = n - ppe_.free_surface_rows;
  diag_.ppe_iterations = r.iterations;
  diag_.ppe_residual = r.residual;
  diag_.ppe_anchored = ppe_.anchored;
  diag_.ppe_setup_seconds = r.setup_seconds;
  diag_.ppe_solve_seconds = r.solve_seconds;
  if (!r.converged)
    throw SimulationError(fmt::format(
        "PPE solve ({}) did not converge at step {} (t = {:.6g} s, dt = {:.3g} s): {} unknowns, "
        "{} iterations, relative residual {:.3g} > tolerance {:.3g}",
        solver_name_, diag_.step + 1, diag_.time + state_.dt, state_.dt, n, r.iterations,
        r.residual, case_.ppe.tolerance));
}

void Simulation::apply_pressure() {
  StageTimer timer(times_.solve);
  for (std::size_t a = 0; a < p_.n_rows(); ++a) {
    const int i = ppe_.unknown_of[a];
    double value = i >= 0 && !p_.free_surface[a] ? ppe_x_[i] : 0.0;
    if (case_.stabilisation.clamp_negative_pressure) value = std::max(0.0, value);
    p_.pressure[a] = value;
  }
  for (std::size_t d = p_.first_dummy(); d < p_.size(); ++d) {
    const int w = p_.owner[d];
    p_.pressure[d] =
        dummy_pressure(case_.boundary.dummy_pressure, p_.pressure[w], case_.fluid.rest_density,
                       case_.fluid.gravity, p_.position[w], p_.position[d]);
  }
}

// Eqs. 6-8: u_{t+1} = u* - dt (1/rho* grad p), r_{t+1} = r_t + (u_t + u_{t+1}) dt / 2.
void Simulation::correct() {
  StepState& s = state_;
  StageTimer timer(times_.correct);
  pressure_gradient(s.pairs, {p_.position, p_.mass, p_.density}, p_.pressure,
                    std::span<Vec2>(s.acceleration.data(), p_.n_fluid));
  if (case_.ppe.free_surface_gradient == SurfaceGradient::renormalised)
    renormalise_surface_gradient(s.pairs, {p_.position, p_.mass, p_.density}, p_.free_surface,
                                 std::span<Vec2>(s.acceleration.data(), p_.n_fluid));
  // Inside the fluid, the corrected form where the support moment can be inverted: its
  // smallest eigenvalue at least 1/2 (a support half filled or better), the same bound as the
  // factor 2 of the surface renormalisation.
  if (case_.ppe.gradient_correction == GradientCorrection::kernel)
    correct_pressure_gradient(s.pairs, {p_.position, p_.mass, p_.density}, p_.pressure,
                              p_.free_surface, 0.5,
                              std::span<Vec2>(s.acceleration.data(), p_.n_fluid));
  s.pairs_current = false;  // the positions move to r_{t+1} below
  const double dt = s.dt;
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < p_.n_fluid; ++a) {
    if (!p_.active[a]) continue;
    p_.velocity[a] = s.u_star[a] - dt * s.acceleration[a];
    p_.position[a] = s.r_old[a] + (0.5 * dt) * (s.u_old[a] + p_.velocity[a]);
  }
}

void Simulation::stabilise() {
  const StabilisationParams& st = case_.stabilisation;
  if (st.shifting == Shifting::none) return;
  ensure_neighbours();
  StageTimer timer(times_.correct);
  shift_particles(neighbours_.list(), kernel_, p_, st.shifting_coefficient, state_.dt,
                  st.shifting_max_fraction * case_.particles.spacing, state_.acceleration);
}

// A fluid particle that crossed a periodic side re-enters through the other. A fluid particle
// outside the domain box or behind a wall's particle row has left the flow: it is frozen,
// counted and reported, never silently dropped. With the wall guard on, a particle closer to
// a wall line than the guard distance is put back to it first.
void Simulation::enforce_walls() {
  if (periodicity_.any())
    for (std::size_t a = 0; a < p_.n_fluid; ++a) p_.position[a] = periodicity_.wrap(p_.position[a]);
  long newly = 0, corrected = 0;
  const double behind =
      case_.boundary.wall_offset * case_.boundary.spacing_ratio * case_.particles.spacing;
  const bool guard = case_.stabilisation.wall_guard;
  const double guard_distance = case_.stabilisation.wall_guard_distance * case_.particles.spacing;
  for (std::size_t a = 0; a < p_.n_fluid; ++a) {
    if (!p_.active[a]) continue;
    Vec2& x = p_.position[a];
    Escape::Route route =
        !is_finite(x) ? Escape::Route::not_finite : Escape::Route::out_of_the_domain;
    bool out = !in_box(x, domain_lo_, domain_hi_) || !is_finite(x);
    int wall = -1;
    if (!out && !segments_.empty()) {
      const WallSegment& nearest =
          segments_[static_cast<std::size_t>(nearest_segment(segments_, x).index)];
      const double sd = signed_distance_to_segment(nearest, x);
      if (guard && sd < guard_distance && sd > -behind - guard_distance) {
        const Vec2 n = nearest.fluid_normal;
        x += (guard_distance - sd) * n;
        Vec2& u = p_.velocity[a];
        const double un = dot(u, n);
        if (un < 0.0) u -= un * n;
        ++corrected;
      } else {
        out = sd < -behind - 1e-9;
        wall = nearest.wall;
        route = nearest_is_a_free_end(nearest, x) ? Escape::Route::over_a_wall_end
                                                  : Escape::Route::through_a_wall;
      }
    }
    if (out) {
      escapes_.push_back({diag_.step + 1, diag_.time + state_.dt, p_.id[a], x, route, wall});
      p_.active[a] = 0;
      p_.velocity[a] = {};
      p_.pressure[a] = 0.0;
      p_.free_surface[a] = 0;
      ++newly;
    }
  }
  if (newly > 0) neighbours_.invalidate();
  diag_.escaped += newly;
  diag_.wall_corrections = corrected;
  const double fraction = static_cast<double>(diag_.escaped) / static_cast<double>(p_.n_fluid);
  if (fraction > case_.boundary.max_escaped_fraction)
    throw SimulationError(fmt::format(
        "{} of {} fluid particles ({:.2f} %) have left the domain by step {} (t = {:.6g} s), more "
        "than boundary.max_escaped_fraction = {}",
        diag_.escaped, p_.n_fluid, 100.0 * fraction, diag_.step + 1, diag_.time,
        case_.boundary.max_escaped_fraction));
}

// The pairs and the summation density (Eq. 16, over all neighbours) at r_{t+1}: diagnose()
// measures with them and the next step's predict() (viscous term at r_t) reuses them.
void Simulation::pairs_and_density_at_new_positions() {
  ensure_neighbours();
  StageTimer timer(times_.diagnostics);
  build_pairs_and_density();
}

// The kernel pairs at the current positions, with the summation density (Eq. 16) of every
// fluid and wall particle from the same kernel evaluations.
void Simulation::build_pairs_and_density() {
  state_.pairs.build(neighbours_.list(), kernel_, p_.position, p_.mass,
                     std::span<double>(p_.density.data(), p_.n_rows()));
  state_.pairs_current = true;
}

// Eqs. 21 and 22 at r_{t+1} over the inner fluid particles (not on the free surface this
// step), with rho from Eq. 16 and div u from Eq. 18 over all neighbours.
void Simulation::diagnose() {
  StageTimer timer(times_.diagnostics);
  const double rho0 = case_.fluid.rest_density;
  velocity_divergence(state_.pairs, {p_.position, p_.mass, p_.density}, p_.velocity,
                      std::span<double>(p_.velocity_divergence.data(), p_.n_fluid));
  double sum_den = 0.0, sum_div = 0.0, ke = 0.0, vmax2 = 0.0;
  long inner = 0, surface = 0;
  for (std::size_t a = 0; a < p_.n_fluid; ++a) {
    if (!p_.active[a]) continue;
    p_.density_error[a] = std::abs(p_.density[a] - rho0) / rho0;
    const double v2 = norm2(p_.velocity[a]);
    ke += 0.5 * p_.mass[a] * v2;
    vmax2 = std::max(vmax2, v2);
    if (p_.free_surface[a]) {
      ++surface;
      continue;
    }
    sum_den += p_.density_error[a];
    sum_div += std::abs(p_.velocity_divergence[a]);
    ++inner;
  }
  diag_.dt = state_.dt;
  diag_.e_den = inner > 0 ? sum_den / static_cast<double>(inner) : 0.0;
  diag_.e_div = inner > 0 ? sum_div / static_cast<double>(inner) : 0.0;
  diag_.kinetic_energy = ke;
  diag_.max_speed = std::sqrt(vmax2);
  diag_.free_surface = surface;
  diag_.front_x = front_x(p_);
  if (!std::isfinite(ke))
    throw SimulationError(fmt::format("non-finite velocity at step {} (t = {:.6g} s)",
                                      diag_.step + 1, diag_.time + state_.dt));
}

void Simulation::end_step() {
  diag_.step += 1;
  diag_.time += state_.dt;
}

// Orders the fluid particles by the cell of the next neighbour build they lie in, row by row,
// ties by id, so that the order depends only on the positions, neighbours sit close in memory
// and each row's fluid neighbours come in increasing index order (the PPE rows then need
// almost no sorting).
void Simulation::sort_fluid_by_cell() {
  StageTimer timer(times_.neighbours);
  const CellGrid grid = neighbours_.grid(p_.position, p_.active);
  std::vector<std::pair<int, int>> key(p_.n_fluid);
  for (std::size_t a = 0; a < p_.n_fluid; ++a)  // an escaped particle (maybe at NaN) goes last
    key[a] = {p_.active[a] ? grid.cell_of(p_.position[a]) : std::numeric_limits<int>::max(),
              p_.id[a]};
  std::vector<int> order(p_.n_fluid);
  for (std::size_t a = 0; a < p_.n_fluid; ++a) order[a] = static_cast<int>(a);
  std::sort(order.begin(), order.end(), [&](int i, int j) { return key[i] < key[j]; });
  p_.permute_fluid(order);
  neighbours_.invalidate();
  state_.pairs_current = false;
}

void Simulation::step() {
  if (diag_.step % kSortInterval == 0) sort_fluid_by_cell();
  const double dt = time_step();
  if (!(dt >= case_.time.dt_min))
    throw SimulationError(
        fmt::format("time step {:.3g} s fell below time.dt_min = {:.3g} s at "
                    "step {} (t = {:.6g} s, max speed {:.3g} m/s)",
                    dt, case_.time.dt_min, diag_.step + 1, diag_.time, diag_.max_speed));
  begin_step(dt);
  try {
    predict();
    density_and_free_surface();
    pressure_source();
    assemble_pressure();
    solve_pressure();
    apply_pressure();
    correct();
    stabilise();
    enforce_walls();
    pairs_and_density_at_new_positions();
    diagnose();
  } catch (...) {
    restore_step();  // the last good state stays in place for the writers
    throw;
  }
  end_step();
}

std::vector<double> Simulation::probe_pressures() const {
  std::vector<double> out;
  for (const auto& w : probes_) out.push_back(w.evaluate(p_.pressure));
  return out;
}

std::vector<double> Simulation::wall_forces() const {
  std::vector<double> out;
  for (const auto& w : forces_) out.push_back(w.evaluate(p_.pressure));
  return out;
}

std::vector<double> Simulation::wave_elevations() const {
  std::vector<double> out;
  for (const auto& g : wave_gauges_) out.push_back(g.evaluate(p_));
  return out;
}

}  // namespace isph
