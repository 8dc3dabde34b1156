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
  double spacing = 0.0;          // m
  double h_over_spacing = 1.3;   // kappa: h = kappa dx
};

struct TimeParams {
  double end = 0.0;              // s
  double output_interval = 0.0;  // s between snapshots; 0 writes only the first and last
  long max_steps = -1;           // optional cap
  double dt = 0.0;               // fixed step when > 0
  double cfl = 0.2;              // dt <= cfl h / max|u|
  double viscous_number = 0.125; // dt <= viscous_number h^2 / nu
  double body_force_number = 0.25;  // dt <= body_force_number sqrt(h / |g|)
  double dt_max = 1e-3;          // s, cap
  double dt_min = 1e-7;          // s, below this the run is declared failed
};

enum class DummyPressure { wall, hydrostatic };
enum class Preconditioner { ilut, jacobi };
// The PPE linear solver: Eigen's BiCGSTAB (preconditioner below), hypre's BoomerAMG under a
// Krylov method, or auto: Eigen below auto_crossover unknowns, hypre from there on.
enum class PpeSolver { automatic, eigen, hypre };
enum class Krylov { bicgstab, gmres };  // the Krylov method around BoomerAMG (hypre only)

struct PpeParams {
  SourceTerm source_term = SourceTerm::mixed;
  double theta = 0.03;                   // weight of the density-invariant part (mixed only)
  double free_surface_threshold = 0.99;  // beta: rho* < beta rho0 is free surface
  PpeSolver solver = PpeSolver::eigen;  // Jacobi-BiCGSTAB unless the case asks otherwise
  Preconditioner preconditioner = Preconditioner::jacobi;  // eigen only
  Krylov krylov = Krylov::bicgstab;      // hypre only
  int auto_crossover = 1500;             // auto: unknowns from which hypre is used (measured)
  bool amg_reuse = true;                 // hypre: keep the AMG setup while it works
  double tolerance = 1e-8;               // relative residual
  int max_iterations = 2000;
  double eta_over_h = 0.1;               // eta = 0.1 h in Eq. 19

  // Weight of the density-invariant part for the chosen source term.
  double density_weight() const {
    switch (source_term) {
      case SourceTerm::density: return 1.0;
      case SourceTerm::divergence: return 0.0;
      case SourceTerm::mixed: return theta;
    }
    return theta;
  }
};

struct BoundaryParams {
  int dummy_layers = 3;         // layers behind the wall particles
  double spacing_ratio = 1.0;   // boundary spacing / fluid spacing
  double wall_offset = 0.5;     // wall particles this many boundary spacings behind the wall line
  DummyPressure dummy_pressure = DummyPressure::wall;
  double max_escaped_fraction = 0.01;  // more escaped fluid particles than this fails the run
};

enum class Shifting { none, lind2012 };

struct StabilisationParams {
  Shifting shifting = Shifting::none;
  double shifting_coefficient = 2.0;        // A in dr = -A h |u| dt grad C (Lind et al. 2012)
  double shifting_max_fraction = 0.2;       // |dr| capped at this fraction of dx
  bool clamp_negative_pressure = false;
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
  std::vector<Vec2> points;   // a polyline; closed when the last point equals the first
  FluidSide fluid_side = FluidSide::left;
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

struct Case {
  std::string name;
  std::string source_file;
  FluidParams fluid;
  ParticleParams particles;
  TimeParams time;
  PpeParams ppe;
  BoundaryParams boundary;
  StabilisationParams stabilisation;
  std::vector<FluidBlock> fluid_blocks;
  std::vector<FluidPolygon> fluid_polygons;
  std::vector<WallSpec> walls;
  std::vector<ProbeSpec> probes;
  std::vector<ForceGaugeSpec> force_gauges;

  double smoothing_length() const { return particles.h_over_spacing * particles.spacing; }
};

std::string to_string(SourceTerm s);
std::string to_string(PpeSolver s);     // defined in ppe/linear_solver.cpp
std::string to_string(Krylov k);

}  // namespace isph
