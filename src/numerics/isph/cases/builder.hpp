#pragma once
// Geometry builders: fluid regions on a lattice, walls with their dummy layers.
#include <vector>

#include "isph/boundary/walls.hpp"
#include "isph/cases/case.hpp"
#include "isph/core/errors.hpp"
#include "isph/core/particles.hpp"

namespace isph {

struct BuiltCase {
  Particles particles;
  std::vector<WallSegment> segments;
  std::vector<long> fluid_per_region;  // particles kept per block, then per polygon
  long fluid_dropped_near_walls = 0;   // lattice points closer than dx/2 to a wall
};

// Lattice points of a fluid block: one per dx x dx square, at the square centres, so a W x H
// block holds (W/dx)(H/dx) particles.
std::vector<Vec2> block_lattice(const FluidBlock& block, double dx);
// Lattice points inside a polygon (centres of the dx x dx squares of the polygon's bounding
// box whose centre lies inside).
std::vector<Vec2> polygon_lattice(const FluidPolygon& polygon, double dx);
bool point_in_polygon(const std::vector<Vec2>& polygon, Vec2 p);

// Builds every particle of a case: masses, densities and kinds set, velocities zero (or
// those of [initial.solitary_wave], which also shapes the fluid regions' surface).
// Throws GeometryError when a region yields no particle inside the walls.
BuiltCase build_case(const Case& c);

}  // namespace isph
