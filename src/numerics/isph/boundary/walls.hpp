#pragma once
// Walls as polylines of fixed wall particles with dummy layers behind them (Shao & Lo 2003).
#include <vector>

#include "isph/core/geometry.hpp"
#include "isph/core/vec2.hpp"

namespace isph {

struct WallSegment {
  Vec2 a, b;
  Vec2 tangent;       // unit, a -> b
  Vec2 fluid_normal;  // unit, pointing to the fluid side
  double length = 0.0;
  int wall = 0;  // index into the walls given to wall_segments()
  // Ends that no other segment of the wall joins: the first and last points of an open wall.
  bool a_free = false, b_free = false;
};

// A wall is closed (its last point joins its first, corner included) when the two coincide.
bool is_closed(const WallSpec& w);
std::vector<WallSegment> wall_segments(const std::vector<WallSpec>& walls);

// Distance from p to segment s, and that distance signed by the side of the segment's line
// (positive on the fluid side). Beyond an end the distance is to the end point, not to the
// line: above a step's convex corner a point near the line of the step face is not near
// the wall.
double distance_to_segment(const WallSegment& s, Vec2 p);
double signed_distance_to_segment(const WallSegment& s, Vec2 p);
// Whether the point of s nearest to p is a free end (p is past the top of an open wall).
bool nearest_is_a_free_end(const WallSegment& s, Vec2 p);

// The segment closest to p (index -1 and infinite distance when there is none).
struct NearestSegment {
  int index = -1;
  double distance = 0.0;
};
NearestSegment nearest_segment(const std::vector<WallSegment>& segments, Vec2 p);

struct BoundarySet {
  std::vector<Vec2> wall_position;
  std::vector<Vec2> wall_normal;
  std::vector<int> wall_segment;    // -1 for corner particles
  std::vector<double> wall_length;  // 0 for corner particles
  std::vector<Vec2> dummy_position;
  std::vector<Vec2> dummy_normal;
  std::vector<int> dummy_owner;  // index into wall_position
  std::vector<int> dummy_segment;
};

// Wall particles sit `offset` boundary spacings behind the wall line (0 puts them on it,
// 0.5 continues the fluid lattice so an interior lattice has one uniform density up to
// the wall); `layers` dummy rows lie behind them at the boundary spacing. Corners where the
// solid side is convex are filled (a square block at right angles, a fan otherwise) and
// belong to a corner wall particle; where the solid side is concave, overlapping particles
// are removed.
BoundarySet build_boundary(const std::vector<WallSegment>& segments,
                           const std::vector<WallSpec>& walls, double spacing, int layers,
                           double offset);

}  // namespace isph
