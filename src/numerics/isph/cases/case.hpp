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
  Scheme scheme = Scheme::exact_projection;  // the default preset: scheme_defaults()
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

// The share of Eq. 19 in the PPE operator a case gets when it sets none (ppe.laplacian_share):
// 1 (Eq. 19 alone) but under "exact_projection", where it is 0.02 and, where the density part
// of the source dominates (density weight >= 0.2, the rule of the free-surface criterion), 0.1.
// Measured with wall contact and the guard off (docs/numerics.md §8, "The density source's
// share"): at 0.02 the density source's pressure in a still tank swings by 0.49 rho g H from
// step to step, at 0.1 by 0.034, and every particle stays in front of the walls; at 0.2 one
// crosses a wall line by 0.04 dx at impact, at 0.5 Lee loses 3. Mixed at theta 0.03 and
// divergence lose particles already at 0.2 (Lee at dx 0.02 fails at 0.89 s, mixed).
inline double default_laplacian_share(Scheme scheme, const PpeParams& ppe) {
  if (scheme != Scheme::exact_projection) return 1.0;
  return ppe.density_weight() >= 0.2 ? 0.1 : 0.02;
}

// The defaults a case file gets under each scheme. The structs above hold the paper's method
// (Gui, Dong & Shao 2014) with the free surface of docs/numerics.md §4; on top of it:
// - "exact_projection" (the default): the best configuration measured whose walls hold by
//   themselves (docs/numerics.md §8, "Walls that hold without the guard"): the exact
//   projection with 2 % of Eq. 19 (10 % for the density source; default_laplacian_share()),
//   the wall rows' tangent the fluid's, wall contact and wall rows that count a compression
//   with at least the mixed source's theta (docs/numerics.md §5), Lind et al. (2012) shifting,
//   negative pressures clamped to zero, the linear solver chosen by size (ppe.solver = "auto"),
//   and for the mixed source a theta that scales with the step (theta_reference_cfl 0.2), with
//   which the case reader's CFL number is 0.3. It keeps every particle of the cases measured
//   (Lee, Colagrossi, Robertson, the hydrostatic tank, schema-only dam breaks, all three source
//   terms).
// - "isph": the same stabilisers with the paper's operator (Eq. 19 alone) and the wall guard
//   instead of the exact projection: about a third of the cost of a step and impact pressures
//   a little closer to Buchner's (docs/results/colagrossi), but without the guard its walls let
//   particles through at a dam break's first impact and at the contact line of still water.
// - "paper": the paper's scheme as published: no stabiliser, the density free-surface
//   criterion and the plain pressure gradient of Eq. 17 on surface particles.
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
      c.ppe.laplacian_share = default_laplacian_share(scheme, c.ppe);
      c.ppe.wall_tangent = WallTangent::fluid;
      c.ppe.wall_contact = WallContact::approach;
      // Mixed's default theta: mixed at that theta and density are left as they were.
      c.ppe.wall_compression_weight = PpeParams{}.theta;
    }
  } else {
    c.ppe.free_surface_criterion = SurfaceCriterion::density;
    c.ppe.free_surface_gradient = SurfaceGradient::symmetric;
  }
  return c;
}

}  // namespace isph
