#pragma once
// The projection time step of Gui, Dong & Shao (2014), Eqs. 3-8, with the PPE of Eq. 14.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "isph/boundary/walls.hpp"
#include "isph/cases/case.hpp"
#include "isph/core/particles.hpp"
#include "isph/diagnostics/measurements.hpp"
#include "isph/diagnostics/wave_gauge.hpp"
#include "isph/kernel/cubic_spline.hpp"
#include "isph/neighbours/neighbour_list.hpp"
#include "isph/sph/kernel_pairs.hpp"
#include "isph/ppe/assembly.hpp"
#include "isph/ppe/linear_solver.hpp"

namespace isph {

// A run that cannot go on (solver failure, NaN, particles lost). The state before the
// failing step is kept, so callers can still write it.
struct SimulationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct StepDiagnostics {
  long step = 0;
  double time = 0.0;
  double dt = 0.0;
  double e_den = 0.0;           // Eq. 21 over inner fluid particles
  double e_div = 0.0;           // Eq. 22 over inner fluid particles, 1/s
  int ppe_unknowns = 0;
  int ppe_iterations = 0;
  double ppe_residual = 0.0;
  int ppe_anchored = 0;
  double kinetic_energy = 0.0;  // J per metre of width
  double front_x = 0.0;
  double max_speed = 0.0;
  long free_surface = 0;        // fluid particles with p = 0
  long escaped = 0;             // fluid particles that left the domain (total)
  long wall_corrections = 0;    // particles the wall guard put back this step
  double ppe_setup_seconds = 0.0;
  double ppe_solve_seconds = 0.0;
};

// Wall-clock seconds spent in each stage, summed over the run.
struct StageTimes {
  double neighbours = 0, density = 0, assembly = 0, solve = 0, correction = 0,
         diagnostics = 0;
  double total() const { return neighbours + density + assembly + solve + correction + diagnostics; }
};

class Simulation {
 public:
  explicit Simulation(const Case& c);

  // Advances one time step. Throws SimulationError and leaves the state as it was before
  // the step when the step fails.
  void step();
  // Starts the PPE solver's helper processes (ppe.solver_ranks > 1) before the first step,
  // so that their start-up is not counted in it. A run calls it; a check does not.
  void start_solver() { solver_->start(); }

  const Case& config() const { return case_; }
  const Particles& particles() const { return p_; }
  const std::vector<WallSegment>& segments() const { return segments_; }
  const StepDiagnostics& diagnostics() const { return diag_; }
  const StageTimes& stage_times() const { return times_; }
  double time() const { return diag_.time; }
  long step_count() const { return diag_.step; }
  long neighbour_builds() const { return neighbours_.builds(); }
  const std::string& solver_name() const { return solver_name_; }
  long fluid_dropped_near_walls() const { return fluid_dropped_; }

  std::vector<double> probe_pressures() const;
  std::vector<double> wall_forces() const;
  // Surface height y (m) at each [[wave_gauge]].
  std::vector<double> wave_elevations() const;
  const std::vector<WaveGauge>& wave_gauges() const { return wave_gauges_; }

 private:
  double time_step() const;
  void predict(double dt);
  void summation_density_and_free_surface();
  void pressure_source(double dt);
  void solve_pressure(double dt);
  void correct(double dt);
  void stabilise(double dt);
  void enforce_walls();
  void sort_fluid_by_cell();
  void diagnose(double dt);

  Case case_;
  Particles p_;
  std::vector<WallSegment> segments_;
  CubicSpline kernel_;
  NeighbourCache neighbours_;
  // Kernel pairs at the current positions when pairs_current_ (built at r* and at r_{t+1};
  // the latter serve the viscous term of the next step).
  KernelPairs pairs_;
  bool pairs_current_ = false;
  std::unique_ptr<LinearSolver> solver_;
  std::string solver_name_;
  PpeSystem ppe_;
  Eigen::VectorXd ppe_x_;
  std::vector<WeightedSet> probes_;
  std::vector<WeightedSet> forces_;
  std::vector<WaveGauge> wave_gauges_;
  long fluid_dropped_ = 0;
  Vec2 domain_lo_, domain_hi_;

  // Work arrays (sized once).
  std::vector<Vec2> r_old_, u_old_, u_star_, acc_;
  std::vector<double> div_, source_;
  StepDiagnostics diag_;
  StageTimes times_;
  Particles backup_;  // per-particle state at the start of the step
};

}  // namespace isph
