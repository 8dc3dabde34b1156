#include "isph/boundary/walls.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace isph {

std::vector<WallSegment> wall_segments(const std::vector<WallSpec>& walls) {
  std::vector<WallSegment> out;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const auto& pts = walls[w].points;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      WallSegment s;
      s.a = pts[i];
      s.b = pts[i + 1];
      s.length = norm(s.b - s.a);
      if (s.length <= 0.0) continue;
      s.tangent = (1.0 / s.length) * (s.b - s.a);
      const Vec2 left = left_normal(s.tangent);
      s.fluid_normal = walls[w].fluid_side == FluidSide::left ? left : -left;
      s.wall = static_cast<int>(w);
      out.push_back(s);
    }
  }
  return out;
}

double distance_to_segment(const WallSegment& s, Vec2 p) {
  const double t = std::clamp(dot(p - s.a, s.tangent), 0.0, s.length);
  return norm(p - (s.a + t * s.tangent));
}

double signed_distance_to_segment(const WallSegment& s, Vec2 p) {
  return dot(p - s.a, s.fluid_normal);
}

namespace {

struct Builder {
  BoundarySet set;
  double ds;

  int add_wall(Vec2 p, Vec2 n, int segment, double length) {
    set.wall_position.push_back(p);
    set.wall_normal.push_back(n);
    set.wall_segment.push_back(segment);
    set.wall_length.push_back(length);
    return static_cast<int>(set.wall_position.size()) - 1;
  }
  void add_dummy(Vec2 p, Vec2 n, int owner, int segment) {
    set.dummy_position.push_back(p);
    set.dummy_normal.push_back(n);
    set.dummy_owner.push_back(owner);
    set.dummy_segment.push_back(segment);
  }
};

Vec2 unit(Vec2 v) { return (1.0 / norm(v)) * v; }

// Removes boundary particles closer than `min_distance` to one kept before them (walls are
// kept first). Dummies whose owner was removed move to the nearest kept wall particle.
void remove_overlaps(BoundarySet& set, double min_distance) {
  const double cell = min_distance;
  auto key = [cell](Vec2 p) {
    const auto ix = static_cast<long long>(std::floor(p.x / cell));
    const auto iy = static_cast<long long>(std::floor(p.y / cell));
    return (ix * 73856093LL) ^ (iy * 19349663LL);
  };
  auto cell_of = [cell](Vec2 p) {
    return std::pair{static_cast<long long>(std::floor(p.x / cell)),
                     static_cast<long long>(std::floor(p.y / cell))};
  };
  std::unordered_map<long long, std::vector<Vec2>> grid;
  auto near_kept = [&](Vec2 p) {
    auto [cx, cy] = cell_of(p);
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy) {
        const Vec2 probe{(static_cast<double>(cx + dx) + 0.5) * cell,
                         (static_cast<double>(cy + dy) + 0.5) * cell};
        auto it = grid.find(key(probe));
        if (it == grid.end()) continue;
        for (Vec2 q : it->second)
          if (norm2(p - q) < min_distance * min_distance) return true;
      }
    return false;
  };
  BoundarySet out;
  std::vector<int> new_index(set.wall_position.size(), -1);
  for (std::size_t i = 0; i < set.wall_position.size(); ++i) {
    const Vec2 p = set.wall_position[i];
    if (near_kept(p)) continue;
    grid[key(p)].push_back(p);
    new_index[i] = static_cast<int>(out.wall_position.size());
    out.wall_position.push_back(p);
    out.wall_normal.push_back(set.wall_normal[i]);
    out.wall_segment.push_back(set.wall_segment[i]);
    out.wall_length.push_back(set.wall_length[i]);
  }
  for (std::size_t i = 0; i < set.dummy_position.size(); ++i) {
    const Vec2 p = set.dummy_position[i];
    if (near_kept(p)) continue;
    grid[key(p)].push_back(p);
    int owner = new_index[set.dummy_owner[i]];
    if (owner < 0) {
      double best = std::numeric_limits<double>::max();
      for (std::size_t w = 0; w < out.wall_position.size(); ++w) {
        const double d = norm2(out.wall_position[w] - p);
        if (d < best) { best = d; owner = static_cast<int>(w); }
      }
    }
    out.dummy_position.push_back(p);
    out.dummy_normal.push_back(set.dummy_normal[i]);
    out.dummy_owner.push_back(owner);
    out.dummy_segment.push_back(set.dummy_segment[i]);
  }
  set = std::move(out);
}

}  // namespace

BoundarySet build_boundary(const std::vector<WallSegment>& segments,
                           const std::vector<WallSpec>& walls, double spacing, int layers,
                           double offset) {
  Builder b{{}, spacing};
  // Rows along each segment: the wall particle and the dummies extruded from it.
  for (std::size_t si = 0; si < segments.size(); ++si) {
    const WallSegment& s = segments[si];
    const int m = std::max(1, static_cast<int>(std::lround(s.length / spacing)));
    const double step = s.length / m;
    const Vec2 solid = -s.fluid_normal;
    for (int j = 0; j < m; ++j) {
      const Vec2 base = s.a + ((j + 0.5) * step) * s.tangent;
      const int w = b.add_wall(base + (offset * spacing) * solid, s.fluid_normal,
                               static_cast<int>(si), step);
      for (int k = 1; k <= layers; ++k)
        b.add_dummy(base + ((offset + k) * spacing) * solid, s.fluid_normal, w,
                    static_cast<int>(si));
    }
  }
  // Corners: consecutive segments of one wall (and the closing vertex of a closed wall).
  for (std::size_t si = 0; si < segments.size(); ++si) {
    const WallSegment& s1 = segments[si];
    const WallSpec& spec = walls[static_cast<std::size_t>(s1.wall)];
    const WallSegment* s2 = nullptr;
    if (si + 1 < segments.size() && segments[si + 1].wall == s1.wall) {
      s2 = &segments[si + 1];
    } else {
      const bool closed = spec.points.size() > 2 && norm(spec.points.front() - spec.points.back()) <
                                                        1e-12 * (1.0 + norm(spec.points.front()));
      if (!closed) continue;
      for (std::size_t k = 0; k < segments.size(); ++k)
        if (segments[k].wall == s1.wall) { s2 = &segments[k]; break; }
    }
    const double turn = cross(s1.tangent, s2->tangent);
    const bool toward_fluid = spec.fluid_side == FluidSide::left ? turn > 1e-12 : turn < -1e-12;
    if (!toward_fluid) continue;  // concave on the solid side: overlaps are removed below
    const Vec2 v = s1.b;
    const Vec2 n1 = -s1.fluid_normal, n2 = -s2->fluid_normal;
    const Vec2 corner_normal = unit(s1.fluid_normal + s2->fluid_normal);
    if (std::abs(dot(s1.tangent, s2->tangent)) < 1e-9) {
      // Right angle: a square block on the boundary lattice, owned by its inner corner.
      const int w = b.add_wall(v + (offset * spacing) * (n1 + n2), corner_normal, -1, 0.0);
      for (int i = 0; i <= layers; ++i)
        for (int j = 0; j <= layers; ++j)
          if (i + j > 0)
            b.add_dummy(v + ((offset + i) * spacing) * n1 + ((offset + j) * spacing) * n2,
                        corner_normal, w, -1);
    } else {
      // Any other angle: a fan of arcs between the two normals.
      const double phi = std::acos(std::clamp(dot(n1, n2), -1.0, 1.0));
      int corner_wall = -1;
      for (int k = 0; k <= layers; ++k) {
        const double r = (offset + k) * spacing;
        const int n = static_cast<int>(std::lround(r * phi / spacing)) - 1;
        for (int j = 1; j <= n; ++j) {
          const double a = phi * j / (n + 1);
          // Rotate n1 toward n2 by angle a.
          const double sgn = cross(n1, n2) >= 0 ? 1.0 : -1.0;
          const Vec2 dir{n1.x * std::cos(a) - sgn * n1.y * std::sin(a),
                         sgn * n1.x * std::sin(a) + n1.y * std::cos(a)};
          if (k == 0) {
            corner_wall = b.add_wall(v + r * dir, -dir, -1, 0.0);
          } else {
            int owner = corner_wall;
            if (owner < 0) {  // no wall particle in the fan: the nearest one overall
              double best = std::numeric_limits<double>::max();
              for (std::size_t w = 0; w < b.set.wall_position.size(); ++w) {
                const double d = norm2(b.set.wall_position[w] - (v + r * dir));
                if (d < best) { best = d; owner = static_cast<int>(w); }
              }
            }
            b.add_dummy(v + r * dir, -dir, owner, -1);
          }
        }
      }
    }
  }
  remove_overlaps(b.set, 0.6 * spacing);
  return b.set;
}

}  // namespace isph
