#pragma once
// Initial solitary wave: the first-order Boussinesq (Rayleigh / Boussinesq 1872) solution
// used to start the Robertson et al. (2013) cases of Gui, Dong & Shao (2014).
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
#include <vector>

#include "isph/core/geometry.hpp"
#include "isph/core/vec2.hpp"

namespace isph {

class SolitaryWave {
 public:
  SolitaryWave(const SolitaryWaveSpec& spec, double gravity);

  double wavenumber() const { return k_; }
  double celerity() const { return c_; }
  double still_water_level() const { return spec_.still_water_level; }
  double bed_level() const { return spec_.still_water_level - spec_.depth; }
  // Elevation above still water, and the surface height y = swl + eta.
  double elevation(double x) const;
  double surface(double x) const { return spec_.still_water_level + elevation(x); }
  Vec2 velocity(Vec2 r) const;
  // Distance from the crest beyond which eta < fraction * H.
  double half_width(double fraction) const;

 private:
  SolitaryWaveSpec spec_;
  double k_, c_;
};

// Applies the wave to the lattice points of one fluid region (the points a region fills,
// before the wall filter): points whose centre lies above the wave surface are removed, and
// every lattice column whose top point lies within 1.5 dx below the still-water level (the
// region reaches the still-water surface there) is extended upward on the same lattice
// while the point centres stay below the surface. Returns the new points.
std::vector<Vec2> apply_solitary_wave(const SolitaryWave& wave, const std::vector<Vec2>& lattice,
                                      double dx);

}  // namespace isph
