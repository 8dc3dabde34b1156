#pragma once
// What a case file says about its geometry and its measurements: fluid regions, walls,
// probes, gauges and the initial flows (solitary wave, Taylor-Green vortex, elliptic drop).
// Plain data.
#include <string>
#include <vector>

#include "isph/core/vec2.hpp"

namespace isph {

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

// Which solution starts an initial solitary wave (see cases/solitary_wave.hpp):
// - first_order: Boussinesq's eta = H sech^2(k (x - x0)), k = sqrt(3H / (4 d^3)),
//   c = sqrt(g (d + H)), the start of Gui et al.'s Robertson cases;
// - fully_nonlinear: the exact solitary wave of the Euler equations, computed by the Fourier
//   stream-function method (cases/stream_function_wave.hpp), with its pressure.
enum class SolitaryTheory { first_order, fully_nonlinear };

// How an initial solitary wave's particles are placed (see cases/solitary_wave.hpp):
// - lagrangian: the still-water lattice moved with the fluid, as if the wave had arrived over
//   still water: columns pressed together under the wave and stretched up to its surface, so
//   that the particles carry the wave's volume and keep their area dx^2;
// - lattice: the still-water lattice cut at the surface, or extended up to it, in whole rows.
enum class SolitaryLayout { lagrangian, lattice };

// Initial solitary wave.
struct SolitaryWaveSpec {
  double height = 0.0;             // H, m
  double depth = 0.0;              // d, still-water depth under the wave, m
  double crest_x = 0.0;            // x0, m
  double still_water_level = 0.0;  // y of the still-water surface; defaults to depth (bed at y = 0)
  SolitaryTheory theory = SolitaryTheory::fully_nonlinear;
  SolitaryLayout layout = SolitaryLayout::lagrangian;
};

// Initial Taylor-Green vortex on a square period of side L ([domain] periodic in x and y),
// with x, y measured from the period's lower corner: u = U sin(2 pi x/L) cos(2 pi y/L),
// v = -U cos(2 pi x/L) sin(2 pi y/L), p = rho0 U^2/4 (cos(4 pi x/L) + cos(4 pi y/L)).
struct TaylorGreenSpec {
  double speed = 0.0;  // U, m/s
};

// Initial elliptic drop (Monaghan 1994): the fluid regions cut to the disc of radius R about
// the centre c, with u = (-A0 (x - cx), A0 (y - cy)) and the exact pressure
// p = rho0 A0^2/2 (R^2 - |x - c|^2). See cases/exact_solutions.hpp for how it evolves.
struct EllipticDropSpec {
  double a0 = 0.0;      // A0, 1/s
  double radius = 0.0;  // R, m
  Vec2 centre;
};

}  // namespace isph
