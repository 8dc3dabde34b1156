#pragma once
// The parameters the numerics read (fluid, particles, time, PPE, boundary, stabilisation), as
// resolved from a case file. Plain data; their names in a case file are in cases/names.hpp.
#include <algorithm>
#include <cmath>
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

// The smoothing kernel (kernel/kernel.hpp): the cubic spline of Monaghan (1992) or the Wendland
// (1995) C2; both reach 2h.
enum class KernelKind { cubic_spline, wendland_c2 };
// The kernel's slope |dW/dr| inside the radius where it peaks: the kernel's own, which falls to
// zero as two particles meet, or held at its peak (Thomas & Couchman 1992), so that a close
// pair keeps pushing apart (docs/numerics.md §0).
enum class ShortRangeGradient { kernel, peak };

struct ParticleParams {
  double spacing = 0.0;         // m
  double h_over_spacing = 1.3;  // kappa: h = kappa dx
  KernelKind kernel = KernelKind::cubic_spline;
  ShortRangeGradient short_range_gradient = ShortRangeGradient::kernel;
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
  double depth_number = 0.5;        // dt <= depth_number h / sqrt(|g| H), H the fluid's height
  double dt_max = 1e-3;             // s, cap
  double dt_min = 1e-7;             // s, below this the run is declared failed
};

enum class DummyPressure { wall, hydrostatic };
// The tangential velocity a wall particle's PPE row takes as its own in the divergence
// (Eq. 18): the wall's (the paper), or the mean of its fluid neighbours' (docs/numerics.md §5).
enum class WallTangent { wall, fluid };
// Which wall particles are unknowns of the PPE: those the free-surface criterion leaves off the
// free surface (the paper), or those and also the ones fluid is converging on, which then take
// the kinematic condition as their source (docs/numerics.md §5, "Wall contact").
enum class WallContact { criterion, approach };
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
// The pressure gradient of fluid particles inside the fluid: Eq. 17 as it is, or the
// kernel-corrected difference form L_a sum_b V_b (p_b - p_a) grad_a W_ab with L_a the inverse
// of the support moment (Bonet & Lok 1999), exact for a linear field (docs/numerics.md).
enum class GradientCorrection { none, kernel };

struct PpeParams {
  SourceTerm source_term = SourceTerm::mixed;
  double theta = 0.03;  // weight of the density-invariant part (mixed only)
  // Mixed only: when > 0, theta is the weight of a step as long as this CFL number gives, and
  // a step of another length gets theta dt / dt_ref (at most 1), so that the density error is
  // corrected at the same rate per second whatever the step (docs/numerics.md §5). 0: theta in
  // every step (the paper).
  double theta_reference_cfl = 0.0;
  SurfaceCriterion free_surface_criterion = SurfaceCriterion::automatic;
  double free_surface_threshold = 0.99;  // beta: rho* < beta rho0 is free surface
  // Lee et al. (2008): a position divergence (2 inside a 2D fluid) below this is free surface.
  double free_surface_position_divergence = 1.5;
  SurfaceGradient free_surface_gradient = SurfaceGradient::renormalised;
  GradientCorrection gradient_correction = GradientCorrection::none;
  PpeSolver solver = PpeSolver::eigen;  // Jacobi-BiCGSTAB unless the case asks otherwise
  Preconditioner preconditioner = Preconditioner::jacobi;  // eigen only
  Krylov krylov = Krylov::bicgstab;                        // hypre only
  int auto_crossover = 1500;  // auto: unknowns from which hypre is used (measured)
  bool amg_reuse = true;      // hypre: keep the AMG setup while it works
  int solver_ranks = 1;       // hypre: MPI ranks of the solve (workers spawned)
  double tolerance = 1e-4;    // relative residual (docs/performance.md, tenth round)
  int max_iterations = 2000;
  double eta_over_h = 0.1;  // eta = 0.1 h in Eq. 19
  // Eq. 19's share of the PPE operator; the rest is the divergence of Eq. 17's correction (the
  // exact projection, docs/numerics.md §5). 1: the paper's operator.
  double laplacian_share = 1.0;
  // "fluid": fluid sliding along a wall makes no divergence in the wall particles' rows (the
  // source and the exact projection's rows; corner particles keep the wall's velocity).
  WallTangent wall_tangent = WallTangent::wall;
  WallContact wall_contact = WallContact::criterion;
  // A wall row counts a compression of its support (rho* > rho0) with at least this weight,
  // whatever the source term's own density weight: fluid that has drifted too close to a wall
  // is pushed back even by the divergence source, which does not see the density
  // (docs/numerics.md §8). 0: the source term's weight alone.
  double wall_compression_weight = 0.0;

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

  bool scales_theta() const {
    return source_term == SourceTerm::mixed && theta_reference_cfl > 0.0;
  }

  // Weight of the density-invariant part of Eq. 14: 1 for density, 0 for divergence, theta
  // for mixed (at the reference step when it scales, the overload below).
  double density_weight() const {
    switch (source_term) {
      case SourceTerm::density:
        return 1.0;
      case SourceTerm::divergence:
        return 0.0;
      case SourceTerm::mixed:
        break;
    }
    return theta;
  }
  // A weight meant for the step theta_reference_cfl gives (dt_ref), for a step of dt: the
  // weight times dt / dt_ref, at most 1 (theta, and wall_compression_weight under every source).
  static double at_step(double weight, double dt, double dt_ref) {
    return std::min(1.0, weight * (dt / dt_ref));
  }
  // The weight of a step of dt where theta_reference_cfl would give dt_ref.
  double density_weight(double dt, double dt_ref) const {
    return scales_theta() ? at_step(theta, dt, dt_ref) : density_weight();
  }
};

// Dummy layers that give a wall particle a full kernel support behind it: every boundary
// lattice row closer than the support radius 2h (h = kappa dx, boundary spacing ratio dx),
// capped at the reader's limit of 10. 2 at kappa = 1.3 and ratio 1, 3 at kappa = 2.
inline int full_support_dummy_layers(double kappa, double ratio) {
  const int rows = static_cast<int>(std::ceil(2.0 * kappa / ratio - 1e-9)) - 1;
  return std::clamp(rows, 0, 10);
}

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

// [domain] (docs/case-file.md): the periodic directions ([lo, hi] of the period, empty where
// the direction is not periodic) and the domain box.
struct DomainParams {
  std::vector<double> periodic_x;
  std::vector<double> periodic_y;
  // The box a fluid particle must stay in ([x, y] each, both or neither): leaving it is an
  // escape. Empty: the initial particles' bounding box widened by 4 h.
  std::vector<double> min, max;
  bool periodic() const { return !periodic_x.empty() || !periodic_y.empty(); }
  bool has_box() const { return !min.empty(); }
};

}  // namespace isph
