#pragma once
// A case: everything a run needs, resolved from the case file. Plain data, no I/O.
#include <optional>
#include <string>
#include <vector>

#include "isph/core/vec2.hpp"

namespace isph {

// The PPE source term (Eqs. 10, 13, 14). Its weight on the density-invariant part is theta.
enum class SourceTerm { density, divergence, mixed };

struct FluidParams {
  double rest_density = 1000.0;  // kg/m^3
  double viscosity = 1e-6;       // kinematic, m^2/s
  Vec2 gravity{0.0, -9.81};      // m/s^2
};

struct ParticleParams {
  double spacing = 0.0;         // m
  double h_over_spacing = 1.3;  // kappa: h = kappa dx
};

struct TimeParams {
  double end = 0.0;              // s
  double output_interval = 0.0;  // s between snapshots; 0 writes only the first and last
  long max_steps = -1;           // optional cap
  // s between checkpoints (isph run --resume); 0: only every 5 min of wall-clock and on a stop
  double checkpoint_interval = 0.0;
  double dt = 0.0;                  // fixed step when > 0
  double cfl = 0.2;                 // dt <= cfl h / max|u|
  double viscous_number = 0.125;    // dt <= viscous_number h^2 / nu
  double body_force_number = 0.25;  // dt <= body_force_number sqrt(h / |g|)
  double dt_max = 1e-3;             // s, cap
  double dt_min = 1e-7;             // s, below this the run is declared failed
};

enum class DummyPressure { wall, hydrostatic };
enum class Preconditioner { ilut, jacobi };
// The PPE linear solver: Eigen's BiCGSTAB (preconditioner below), hypre's BoomerAMG under a
// Krylov method, or auto: Eigen below auto_crossover unknowns, hypre from there on.
enum class PpeSolver { automatic, eigen, hypre };
enum class Krylov { bicgstab, gmres };  // the Krylov method around BoomerAMG (hypre only)
// Which particles are free surface (p = 0), docs/numerics.md §4: rho* < beta rho0 (Shao & Lo
// 2003), position divergence below a limit (Lee et al. 2008), either, or auto (see
// PpeParams::surface_criterion()); none for a flow with no free surface (a domain closed by
// walls and periods, such as the Taylor-Green vortex or a periodic channel).
enum class SurfaceCriterion { automatic, density, position_divergence, either, none };
// The pressure gradient (Eq. 17) on free-surface particles: as it is, or divided by the
// fraction of the kernel support that is filled (docs/numerics.md §4).
enum class SurfaceGradient { renormalised, symmetric };

struct PpeParams {
  SourceTerm source_term = SourceTerm::mixed;
  double theta = 0.03;  // weight of the density-invariant part (mixed only)
  SurfaceCriterion free_surface_criterion = SurfaceCriterion::automatic;
  double free_surface_threshold = 0.99;  // beta: rho* < beta rho0 is free surface
  // Lee et al. (2008): a position divergence (2 inside a 2D fluid) below this is free surface.
  double free_surface_position_divergence = 1.5;
  SurfaceGradient free_surface_gradient = SurfaceGradient::renormalised;
  PpeSolver solver = PpeSolver::eigen;  // Jacobi-BiCGSTAB unless the case asks otherwise
  Preconditioner preconditioner = Preconditioner::jacobi;  // eigen only
  Krylov krylov = Krylov::bicgstab;                        // hypre only
  int auto_crossover = 1500;  // auto: unknowns from which hypre is used (measured)
  bool amg_reuse = true;      // hypre: keep the AMG setup while it works
  int solver_ranks = 1;       // hypre: MPI ranks of the solve (workers spawned)
  double tolerance = 1e-8;    // relative residual
  int max_iterations = 2000;
  double eta_over_h = 0.1;  // eta = 0.1 h in Eq. 19

  // The free-surface criterion in force: "auto" is the density criterion where the density
  // part of the source dominates (theta >= 0.2: density, and mixed with a large theta), the
  // position divergence otherwise. Measured in the still tank (docs/numerics.md §4): mixed
  // with the position divergence is calm at theta 0.03-0.1 and fails from theta 0.7; with the
  // density criterion it swings at theta 0.1 and is calm from 0.3.
  SurfaceCriterion surface_criterion() const {
    if (free_surface_criterion != SurfaceCriterion::automatic) return free_surface_criterion;
    return density_weight() >= 0.2 ? SurfaceCriterion::density
                                   : SurfaceCriterion::position_divergence;
  }

  // Weight of the density-invariant part for the chosen source term (cases/names.hpp).
  double density_weight() const;
};

struct BoundaryParams {
  int dummy_layers = 2;        // layers behind the wall particles
  double spacing_ratio = 1.0;  // boundary spacing / fluid spacing
  double wall_offset = 0.5;    // wall particles this many boundary spacings behind the wall line
  DummyPressure dummy_pressure = DummyPressure::wall;
  double max_escaped_fraction = 0.01;  // more escaped fluid particles than this fails the run
};

enum class Shifting { none, lind2012 };

struct StabilisationParams {
  Shifting shifting = Shifting::none;
  double shifting_coefficient = 2.0;   // A in dr = -A h |u| dt grad C (Lind et al. 2012)
  double shifting_max_fraction = 0.2;  // |dr| capped at this fraction of dx
  bool clamp_negative_pressure = false;
  // Keeps fluid particles at least wall_guard_distance * dx in front of the wall line,
  // removing the velocity component into the wall (a collision model, as in Lee et al. 2011).
  bool wall_guard = false;
  double wall_guard_distance = 0.25;
};

// Periodic directions ([domain], docs/case-file.md): [lo, hi] of the period, empty where the
// direction is not periodic.
struct DomainParams {
  std::vector<double> periodic_x;
  std::vector<double> periodic_y;
  bool periodic() const { return !periodic_x.empty() || !periodic_y.empty(); }
};

struct FluidBlock {
  Vec2 min, max;
};

struct FluidPolygon {
  std::vector<Vec2> points;
};

enum class FluidSide { left, right };

struct WallSpec {
  std::string name;
  std::vector<Vec2> points;  // a polyline; closed when the last point equals the first
  FluidSide fluid_side = FluidSide::left;
  // Tangential velocity of the wall's surface (m/s): the wall slides along itself, so its
  // particles keep their places and carry this velocity (Couette flow). Zero: at rest.
  Vec2 velocity;
};

struct ProbeSpec {
  std::string name;
  Vec2 position;
};

struct ForceGaugeSpec {
  std::string name;
  std::string wall;
  Vec2 from, to;
  double width = 1.0;  // m; 1 gives force per unit width (N/m)
};

// Free-surface elevation gauge at a fixed x (gauges.csv, m). See diagnostics/wave_gauge.hpp
// for the definition of the surface height.
struct WaveGaugeSpec {
  std::string name;
  double x = 0.0;
};

// Initial solitary wave (first-order Boussinesq, see cases/solitary_wave.hpp):
// eta = H sech^2(k (x - x0)), k = sqrt(3H / (4 d^3)), c = sqrt(g (d + H)).
struct SolitaryWaveSpec {
  double height = 0.0;             // H, m
  double depth = 0.0;              // d, still-water depth under the wave, m
  double crest_x = 0.0;            // x0, m
  double still_water_level = 0.0;  // y of the still-water surface; defaults to depth (bed at y = 0)
};

// Initial Taylor-Green vortex on a square period of side L ([domain] periodic in x and y),
// with x, y measured from the period's lower corner: u = U sin(2 pi x/L) cos(2 pi y/L),
// v = -U cos(2 pi x/L) sin(2 pi y/L), p = rho0 U^2/4 (cos(4 pi x/L) + cos(4 pi y/L)).
struct TaylorGreenSpec {
  double speed = 0.0;  // U, m/s
};

// A reference curve to compare a probe, force gauge or wave gauge with (read by the report).
struct ReferenceSpec {
  std::string name;
  std::string file;           // as written in the case file
  std::string resolved_file;  // absolute path found at read time; empty when not found
  std::string probe;          // name of a probe, force gauge or wave gauge
  std::string time_column;    // column name, or a 0-based index written as a string
  std::string value_column;
  double time_scale = 1.0;   // multiply the file's time to get the report's time unit
  double value_scale = 1.0;  // multiply the file's value to get the report's value unit
};

// How the report presents a case: simulated values are multiplied by these scales.
struct ReportParams {
  double time_scale = 1.0;
  std::string time_label = "t (s)";
  double pressure_scale = 1.0;
  std::string pressure_label = "p (Pa)";
  double force_scale = 1.0;
  std::string force_label = "F (N/m)";
  double elevation_scale = 1.0;
  std::string elevation_label = "eta (m)";
  std::vector<double> snapshot_times;  // s; empty: four evenly spread snapshots
  std::vector<double> rms_window;  // [t0, t1] in report time units; empty: the reference's range
  std::string snapshot_colour = "velocity";  // velocity | pressure
  // The impact score (tools/study_report.py): RMS of each variant and of every other reference
  // of the same probe against score_reference, both interpolated linearly on a uniform grid
  // of step score_step, over each of score_windows; and the step-to-step noise of each
  // variant over plateau_window. All in report time units.
  std::string score_reference;  // a [[reference]] name; empty: no score
  std::vector<std::vector<double>> score_windows;
  double score_step = 0.005;
  std::vector<double> plateau_window;  // [t0, t1]; empty: no noise figure
};

// A named set of defaults for the numerical scheme (the top-level key `scheme`); every key a
// case file sets explicitly overrides its preset value. See scheme_defaults().
enum class Scheme { isph, paper };

struct Case {
  std::string name;
  Scheme scheme = Scheme::isph;
  std::string source_file;
  FluidParams fluid;
  ParticleParams particles;
  TimeParams time;
  PpeParams ppe;
  BoundaryParams boundary;
  StabilisationParams stabilisation;
  DomainParams domain;
  std::vector<FluidBlock> fluid_blocks;
  std::vector<FluidPolygon> fluid_polygons;
  std::vector<WallSpec> walls;
  std::vector<ProbeSpec> probes;
  std::vector<ForceGaugeSpec> force_gauges;
  std::vector<WaveGaugeSpec> wave_gauges;
  std::optional<SolitaryWaveSpec> solitary_wave;  // [initial.solitary_wave]
  std::optional<TaylorGreenSpec> taylor_green;    // [initial.taylor_green]
  std::vector<ReferenceSpec> references;
  ReportParams report;

  double smoothing_length() const { return particles.h_over_spacing * particles.spacing; }
};

// The defaults a case file gets under each scheme. The structs above hold the paper's method
// (Gui, Dong & Shao 2014) with the free surface of docs/numerics.md §4; on top of it:
// - "isph" (the default): the best configuration measured (docs/numerics.md §8): the wall guard,
//   Lind et al. (2012) shifting, negative pressures clamped to zero, and the linear solver
//   chosen by size (ppe.solver = "auto"). Without the guard the walls of this boundary
//   treatment let particles through at a dam break's first impact and at the contact line of
//   still water.
// - "paper": the paper's scheme as published: no stabiliser, the density free-surface
//   criterion and the plain pressure gradient of Eq. 17 on surface particles.
inline Case scheme_defaults(Scheme scheme) {
  Case c;
  c.scheme = scheme;
  c.ppe.solver = PpeSolver::automatic;
  if (scheme == Scheme::isph) {
    c.stabilisation.wall_guard = true;
    c.stabilisation.shifting = Shifting::lind2012;
    c.stabilisation.clamp_negative_pressure = true;
  } else {
    c.ppe.free_surface_criterion = SurfaceCriterion::density;
    c.ppe.free_surface_gradient = SurfaceGradient::symmetric;
  }
  return c;
}

// The names of cases/names.hpp.
std::string to_string(Scheme s);
std::string to_string(SourceTerm s);
std::string to_string(PpeSolver s);
std::string to_string(Krylov k);
std::string to_string(SurfaceCriterion s);

}  // namespace isph
