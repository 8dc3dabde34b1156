#pragma once
// Initial solitary wave, from one of two solutions (SolitaryWaveSpec::theory):
//
// fully_nonlinear: the exact solitary wave of the Euler equations (cases/stream_function_wave.hpp),
// scaled from g = d = 1: x by d, velocity by sqrt(g d), pressure by rho g d. It has the
// pressure field too (Bernoulli), zero on the surface.
//
// first_order: the first-order Boussinesq (Rayleigh / Boussinesq 1872) solution used to start
// the Robertson et al. (2013) cases of Gui, Dong & Shao (2014):
//
//   surface      eta(x)  = H sech^2(theta),  theta = k (x - x0),  k = sqrt(3 H / (4 d^3))
//   celerity     c       = sqrt(g (d + H))
//   horizontal   u(x)    = c eta / (d + eta)            (depth-uniform; flux u (d + eta) = c eta)
//   vertical     v(x, y) = -(y - y_b) du/dx
//                        = 2 c k d eta tanh(theta) (y - y_b) / (d + eta)^2
//
// v follows from continuity du/dx + dv/dy = 0 with v = 0 on the bed y_b = swl - d (swl the
// still-water level); at the surface it equals (u - c) d eta/dx, the kinematic condition of
// a wave of permanent form travelling at c, so the initial surface moves with the wave.
// The wave travels in +x. The pressure is not set (the first PPE solve makes it).
#include <memory>
#include <optional>
#include <vector>

#include "isph/cases/stream_function_wave.hpp"
#include "isph/core/geometry.hpp"
#include "isph/core/vec2.hpp"

namespace isph {

class SolitaryWave {
 public:
  SolitaryWave(const SolitaryWaveSpec& spec, double gravity);

  // k of the first-order profile (either theory); c of the chosen one.
  double wavenumber() const { return k_; }
  double celerity() const { return c_; }
  double still_water_level() const { return spec_.still_water_level; }
  double depth() const { return spec_.depth; }
  SolitaryLayout layout() const { return spec_.layout; }
  double bed_level() const { return spec_.still_water_level - spec_.depth; }
  // Elevation above still water, and the surface height y = swl + eta.
  double elevation(double x) const;
  double surface(double x) const { return spec_.still_water_level + elevation(x); }
  Vec2 velocity(Vec2 r) const;
  // The pressure (Pa, zero on the surface) of the fully nonlinear wave; none for first_order.
  std::optional<double> pressure(Vec2 r, double rest_density) const;
  // Distance from the crest beyond which eta < fraction * H.
  double half_width(double fraction) const;

 private:
  SolitaryWaveSpec spec_;
  double gravity_, k_, c_;
  std::shared_ptr<const StreamFunctionSolitaryWave> exact_;  // fully_nonlinear, units g = d = 1
};

// Applies the wave to the lattice points of one fluid region, as the spec's layout says, and
// returns the new points: for lagrangian the points the wall filter kept, for lattice the
// points the region fills before that filter (build_case).
//
// lagrangian: the region's lattice is taken as the still-water positions xi of the fluid and
// moved to where the wave has carried them, volume for volume. With V(x) the wave's volume
// (integral of eta) from the region's left edge and V_R its total over the region, a column
// at xi goes to the X that solves X - lambda (V_R - V(X)) / d = xi, so columns are pressed
// together by d / (d + lambda eta) under the wave and those behind it move forward by up to
// lambda V_R / d = K dx; K = round(V_R / (d dx)) copies of the leftmost column fill the gap
// that opens behind them (lambda, within dx d / (2 V_R) of 1, makes the gap whole columns).
// Every point is then lifted by (1 + eta(X) / d) above the bed y_b = swl - d, so a column's
// top face reaches the surface. A particle's area becomes dx^2 (1 + eta/d) / (1 + lambda eta/d),
// within 1 % of dx^2; the particles carry the wave's volume within K's rounding, and the
// surface is smooth. Every column must reach the still-water surface (GeometryError if not).
//
// lattice: points whose centre lies above the wave surface are removed, and every lattice
// column whose top point lies within 1.5 dx below the still-water level (the region reaches
// the still-water surface there) is extended upward on the same lattice while the point
// centres stay below the surface.
std::vector<Vec2> apply_solitary_wave(const SolitaryWave& wave, const std::vector<Vec2>& lattice,
                                      double dx);

}  // namespace isph
