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

// Applies the wave to the lattice points of one fluid region (the points a region fills,
// before the wall filter): points whose centre lies above the wave surface are removed, and
// every lattice column whose top point lies within 1.5 dx below the still-water level (the
// region reaches the still-water surface there) is extended upward on the same lattice
// while the point centres stay below the surface. Returns the new points.
std::vector<Vec2> apply_solitary_wave(const SolitaryWave& wave, const std::vector<Vec2>& lattice,
                                      double dx);

}  // namespace isph
