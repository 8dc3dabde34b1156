#pragma once
// A case: everything the numerics need of a run, resolved from the case file (the report's
// settings are io/case_file.hpp's). Plain data, no I/O.
#include <optional>
#include <string>
#include <vector>

#include "isph/core/geometry.hpp"
#include "isph/core/params.hpp"
#include "isph/kernel/kernel.hpp"

namespace isph {

// A named set of defaults for the numerical scheme (the top-level key `scheme`); every key a
// case file sets explicitly overrides its preset value. See scheme_defaults().
enum class Scheme { isph, paper, exact_projection };

struct Case {
  std::string name;
  Scheme scheme = Scheme::isph;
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
  std::optional<EllipticDropSpec> elliptic_drop;  // [initial.elliptic_drop]

  double smoothing_length() const { return particles.h_over_spacing * particles.spacing; }
  Kernel kernel() const {
    return Kernel(particles.kernel, smoothing_length(),
                  particles.short_range_gradient == ShortRangeGradient::peak);
  }
};

// The CFL number a case gets when it sets none: the mixed source with a theta that scales with
// the step keeps its accuracy up to 0.3 (its late probe pressures fall beyond), the fixed
// weights (density, divergence, a fixed theta) lose theirs beyond 0.2 (docs/numerics.md §5).
inline double default_cfl(const PpeParams& ppe) {
  return ppe.scales_theta() ? 0.3 : TimeParams{}.cfl;
}

// The PPE tolerance a case gets when it sets none: the mixed source with a theta that scales
// with the step (a step the CFL limit chooses, not a fixed time.dt) keeps its accuracy at 1e-3;
// the fixed weights are measured at 1e-4 (the divergence source's early impact score moves out
// of its spread at 1e-3; docs/performance.md, tenth and fourteenth rounds).
inline double default_tolerance(const PpeParams& ppe, const TimeParams& time) {
  return ppe.scales_theta() && time.dt <= 0.0 ? 1e-3 : PpeParams{}.tolerance;
}

// The defaults a case file gets under each scheme. The structs above hold the paper's method
// (Gui, Dong & Shao 2014) with the free surface of docs/numerics.md §4; on top of it:
// - "isph" (the default): the best configuration measured (docs/numerics.md §8): the wall guard,
//   Lind et al. (2012) shifting, negative pressures clamped to zero, the linear solver
//   chosen by size (ppe.solver = "auto"), and for the mixed source a theta that scales with
//   the step (theta_reference_cfl 0.2), with which the case reader's CFL number is 0.3. Without the
//   guard the walls of this boundary treatment let particles through at a dam break's first impact
//   and at the contact line of still water.
// - "paper": the paper's scheme as published: no stabiliser, the density free-surface
//   criterion and the plain pressure gradient of Eq. 17 on surface particles.
// - "exact_projection": "isph" without the wall guard, whose walls hold by the PPE instead: the
//   exact projection with 2 % of Eq. 19, the wall rows' tangent the fluid's and wall contact
//   (docs/numerics.md §5). It keeps every particle of the cases measured (Lee, Colagrossi, the
//   hydrostatic tank, schema-only dam breaks, all three source terms; docs/numerics.md §8); it
//   costs about 2.5x a step, and its impact pressures score further from Buchner's than
//   "isph"'s (docs/results/colagrossi).
inline Case scheme_defaults(Scheme scheme) {
  Case c;
  c.scheme = scheme;
  c.ppe.solver = PpeSolver::automatic;
  c.ppe.gradient_correction = GradientCorrection::none;  // "kernel" measured: docs/verification.md
  if (scheme != Scheme::paper) {
    c.stabilisation.wall_guard = scheme == Scheme::isph;
    c.stabilisation.shifting = Shifting::lind2012;
    c.stabilisation.clamp_negative_pressure = true;
    c.ppe.theta_reference_cfl = 0.2;
    if (scheme == Scheme::exact_projection) {
      c.ppe.laplacian_share = 0.02;
      c.ppe.wall_tangent = WallTangent::fluid;
      c.ppe.wall_contact = WallContact::approach;
    }
  } else {
    c.ppe.free_surface_criterion = SurfaceCriterion::density;
    c.ppe.free_surface_gradient = SurfaceGradient::symmetric;
  }
  return c;
}

}  // namespace isph
