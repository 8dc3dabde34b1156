#pragma once
// The projection time step of Gui, Dong & Shao (2014), Eqs. 3-8, with the PPE of Eq. 14.
#include <memory>
#include <string>
#include <vector>

#include "isph/boundary/walls.hpp"
#include "isph/cases/builder.hpp"
#include "isph/cases/case.hpp"
#include "isph/core/errors.hpp"
#include "isph/core/particles.hpp"
#include "isph/diagnostics/measurements.hpp"
#include "isph/diagnostics/wave_gauge.hpp"
#include "isph/kernel/kernel.hpp"
#include "isph/neighbours/neighbour_list.hpp"
#include "isph/neighbours/periodicity.hpp"
#include "isph/ppe/assembly.hpp"
#include "isph/ppe/linear_solver.hpp"
#include "isph/sph/kernel_pairs.hpp"

namespace isph {

struct StepDiagnostics {
  long step = 0;
  double time = 0.0;
  double dt = 0.0;
  double e_den = 0.0;  // Eq. 21 over inner fluid particles
  double e_div = 0.0;  // Eq. 22 over inner fluid particles, 1/s
  int ppe_unknowns = 0;
  int ppe_iterations = 0;
  double ppe_residual = 0.0;
  int ppe_anchored = 0;
  double kinetic_energy = 0.0;  // J per metre of width
  double front_x = 0.0;
  double max_speed = 0.0;
  long free_surface = 0;      // fluid particles with p = 0
  long escaped = 0;           // fluid particles that left the domain (total)
  long wall_corrections = 0;  // particles the wall guard put back this step
  double ppe_setup_seconds = 0.0;
  double ppe_solve_seconds = 0.0;
};

// A fluid particle that left the flow (docs/numerics.md §9): when, where it was frozen, and how.
struct Escape {
  enum class Route { through_a_wall, over_a_wall_end, out_of_the_domain, not_finite };
  long step = 0;      // the step it left in
  double time = 0.0;  // s, at that step's end
  int id = 0;         // Particles::id
  Vec2 position;
  Route route = Route::out_of_the_domain;
  int wall = -1;  // index into Case::walls for the two wall routes
};

// Wall-clock seconds spent in each stage, summed over the run (neighbour-list builds apart).
struct StageTimes {
  double neighbours = 0, predict = 0, density_and_free_surface = 0, source = 0, assembly = 0,
         solve = 0, correct = 0, diagnostics = 0;
  double total() const {
    return neighbours + predict + density_and_free_surface + source + assembly + solve + correct +
           diagnostics;
  }
};

// What one step carries from stage to stage (Eqs. 3-8). Sized once for all particles.
struct StepState {
  double dt = 0.0;
  double density_weight = 0.0;           // theta of Eq. 14 in this step (§5)
  double wall_compression_weight = 0.0;  // of the wall rows in this step (§8)
  std::vector<Vec2> r_old, u_old;        // r_t and u_t, to restart Eq. 8 from and to restore
  std::vector<Vec2> u_star;              // u* (Eq. 4); zero on wall and dummy particles
  std::vector<Vec2> acceleration;        // the viscous term (Eq. 20), then (1/rho) grad p (Eq. 17)
  std::vector<double> divergence;        // position divergence (§4), then div u* (Eq. 18)
  std::vector<double> source;            // the PPE right-hand side (Eq. 14), per row particle
  std::vector<Vec2> wall_tangent_load;   // ppe.wall_tangent = "fluid" only (ppe/wall_tangent.hpp)
  // The kernel pairs at the positions they were built at: r* (density_and_free_surface) or
  // r_{t+1} (pairs_and_density_at_new_positions, which the next predict() uses).
  KernelPairs pairs;
  bool pairs_current = false;   // the particles have not moved since the pairs were built
  Particles backup;             // Particles::for_each_step_field at the start of the step
  StepDiagnostics diagnostics;  // the diagnostics at the start of the step
};

// What a run carries from one step to the next beyond the case (a checkpoint): every
// particle array, the diagnostics (time, step, escaped count), and the positions the
// neighbour list was built at, since a list rebuilt elsewhere orders its rows differently
// and the sums round differently. The step state is rebuilt by the next step; the linear
// solver's setup cannot be kept (see reset_solver_setup).
struct SimulationState {
  Particles particles;
  StepDiagnostics diagnostics;
  bool neighbours_valid = false;
  std::vector<Vec2> neighbour_reference;
  long neighbour_builds = 0;
};

// The periodic directions of a case's [domain].
Periodicity periodicity_of(const DomainParams& domain);

class Simulation {
 public:
  // Builds the particles of the case.
  explicit Simulation(const Case& c);
  // Starts from given particles and walls (as build_case makes them, or as a run left them).
  Simulation(const Case& c, BuiltCase built);

  // Advances one time step: the stages below in order. Throws SimulationError and leaves the
  // state as it was before the step when the step fails.
  void step();
  // Starts the PPE solver's helper processes (ppe.solver_ranks > 1) before the first step,
  // so that their start-up is not counted in it. A run calls it; a check does not.
  void start_solver() { solver_->start(); }

  // The stages of step(), public so that tests can run them one by one. begin_step() saves
  // the state a failed step restores (restore_step()); end_step() advances the clock.
  double time_step() const;
  // The step the limits of §2 give with this CFL number (what time_step() uses unless time.dt
  // fixes the step).
  double step_at_cfl(double cfl) const;
  void begin_step(double dt);
  void predict();                             // Eqs. 3-5 at r_t
  void density_and_free_surface();            // Eq. 16 at r*, free surface (§4)
  void pressure_source();                     // Eq. 14 with Eq. 18 at r*; wall contact
  void assemble_pressure();                   // Eq. 19
  void solve_pressure();                      // the PPE, warm-started from p_t
  void apply_pressure();                      // p to particles, clamp, dummies
  void correct();                             // Eqs. 6-8
  void stabilise();                           // optional shifting
  void enforce_walls();                       // periodic wrap, escaped particles, guard
  void pairs_and_density_at_new_positions();  // Eq. 16 at r_{t+1}, for diagnose and predict
  void diagnose();                            // Eqs. 21-22 and the other measures
  void end_step();
  void restore_step();

  // The state between two steps, and its return into a simulation built from the same case
  // (the walls, which the case determines, must match). restore() throws std::runtime_error
  // when the state does not fit the case. A run from a restored state takes the same steps,
  // bit for bit, as the run that saved it, provided that run called reset_solver_setup()
  // when it saved (and with the same thread count).
  SimulationState checkpoint_state() const;
  void restore(SimulationState state);
  // Rebuilds the PPE preconditioner (hypre's AMG hierarchy) at the next solve, as a solver
  // started afresh does; Eigen's solvers keep nothing between solves.
  void reset_solver_setup() { solver_->numbering_changed(); }

  const Case& config() const { return case_; }
  const Periodicity& periodicity() const { return periodicity_; }
  const Particles& particles() const { return p_; }
  const std::vector<WallSegment>& segments() const { return segments_; }
  const StepState& step_state() const { return state_; }
  const PpeSystem& ppe_system() const { return ppe_; }
  const StepDiagnostics& diagnostics() const { return diag_; }
  const StageTimes& stage_times() const { return times_; }
  // The escapes of this object's steps, in order (a run resumed from a checkpoint lists only its
  // own; a step that failed and was undone keeps its entries, which tell where it failed).
  const std::vector<Escape>& escapes() const { return escapes_; }
  double time() const { return diag_.time; }
  long step_count() const { return diag_.step; }
  long neighbour_builds() const { return neighbours_.builds(); }
  const std::string& solver_name() const { return solver_name_; }
  long fluid_dropped_near_walls() const { return fluid_dropped_; }
  // The density-invariant part's mean weight over this process's steps (the weight of a
  // reference step before the first step).
  double mean_density_weight() const {
    return density_weight_steps_ > 0 ? density_weight_sum_ / density_weight_steps_
                                     : case_.ppe.density_weight();
  }

  std::vector<double> probe_pressures() const;
  std::vector<double> wall_forces() const;
  // Surface height y (m) at each [[wave_gauge]].
  std::vector<double> wave_elevations() const;
  const std::vector<WaveGauge>& wave_gauges() const { return wave_gauges_; }

 private:
  bool has_fluid_neighbour(std::size_t a) const;  // an active fluid particle among a's pairs
  void sort_fluid_by_cell();
  void ensure_neighbours();
  void build_pairs_and_density();

  Case case_;
  Particles p_;
  std::vector<WallSegment> segments_;
  std::vector<Escape> escapes_;
  Kernel kernel_;
  Periodicity periodicity_;
  NeighbourCache neighbours_;
  std::unique_ptr<LinearSolver> solver_;
  std::string solver_name_;
  PpeSystem ppe_;
  Eigen::VectorXd ppe_x_;
  std::vector<WeightedSet> probes_;
  std::vector<WeightedSet> forces_;
  std::vector<WaveGauge> wave_gauges_;
  long fluid_dropped_ = 0;
  double density_weight_sum_ = 0.0;  // of the weights used, for mean_density_weight()
  long density_weight_steps_ = 0;
  Vec2 domain_lo_, domain_hi_;
  StepState state_;
  StepDiagnostics diag_;
  StageTimes times_;
};

}  // namespace isph
