#include "isph/boundary/walls.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace isph {

bool is_closed(const WallSpec& w) {
  return w.points.size() > 2 &&
         norm(w.points.front() - w.points.back()) < 1e-12 * (1.0 + norm(w.points.front()));
}

std::vector<WallSegment> wall_segments(const std::vector<WallSpec>& walls) {
  std::vector<WallSegment> out;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const auto& pts = walls[w].points;
    const std::size_t first = out.size();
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
    if (out.size() > first && !is_closed(walls[w])) {
      out[first].a_free = true;
      out.back().b_free = true;
    }
  }
  return out;
}

double distance_to_segment(const WallSegment& s, Vec2 p) {
  const double t = std::clamp(dot(p - s.a, s.tangent), 0.0, s.length);
  return norm(p - (s.a + t * s.tangent));
}

double signed_distance_to_segment(const WallSegment& s, Vec2 p) {
  const double d = distance_to_segment(s, p);
  return dot(p - s.a, s.fluid_normal) < 0.0 ? -d : d;
}

bool nearest_is_a_free_end(const WallSegment& s, Vec2 p) {
  const double t = dot(p - s.a, s.tangent);
  return (t <= 0.0 && s.a_free) || (t >= s.length && s.b_free);
}

NearestSegment nearest_segment(const std::vector<WallSegment>& segments, Vec2 p) {
  NearestSegment best{-1, std::numeric_limits<double>::infinity()};
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const double d = distance_to_segment(segments[s], p);
    if (d < best.distance) best = {static_cast<int>(s), d};
  }
  return best;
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
// kept first). Where a particle conflicts with exactly one kept particle of its own kind (the
// two rows meeting at a corner that is concave on the solid side), the kept one moves to the
// midpoint of the two instead, so the corner keeps no hole where the removed one stood; a
// merged wall particle keeps the wall length of both (force integration). Dummies whose
// owner was removed move to the merged or nearest kept wall particle.
void remove_overlaps(BoundarySet& set, double min_distance) {
  const double cell = min_distance;
  using Cell = std::pair<long long, long long>;
  auto cell_of = [cell](Vec2 p) {
    return Cell{static_cast<long long>(std::floor(p.x / cell)),
                static_cast<long long>(std::floor(p.y / cell))};
  };
  auto key = [](Cell c) { return (c.first * 73856093LL) ^ (c.second * 19349663LL); };
  struct Entry {
    bool wall;
    int index;
  };
  std::unordered_map<long long, std::vector<Entry>> grid;
  BoundarySet out;
  auto position = [&](const Entry& e) {
    return e.wall ? out.wall_position[e.index] : out.dummy_position[e.index];
  };
  auto conflicts = [&](Vec2 p) {
    std::vector<Entry> found;
    auto [cx, cy] = cell_of(p);
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy) {
        auto it = grid.find(key({cx + dx, cy + dy}));
        if (it == grid.end()) continue;
        for (const Entry& e : it->second)
          if (norm2(p - position(e)) < min_distance * min_distance) found.push_back(e);
      }
    return found;
  };
  auto insert = [&](Entry e) { grid[key(cell_of(position(e)))].push_back(e); };
  auto move = [&](Entry e, Vec2 to) {
    auto& v = grid[key(cell_of(position(e)))];
    v.erase(std::remove_if(v.begin(), v.end(),
                           [&](const Entry& x) { return x.wall == e.wall && x.index == e.index; }),
            v.end());
    (e.wall ? out.wall_position[e.index] : out.dummy_position[e.index]) = to;
    insert(e);
  };
  std::vector<int> new_index(set.wall_position.size(), -1);
  for (std::size_t i = 0; i < set.wall_position.size(); ++i) {
    const Vec2 p = set.wall_position[i];
    const auto found = conflicts(p);
    if (!found.empty()) {
      if (found.size() == 1 && found[0].wall) {
        const int q = found[0].index;
        move(found[0], 0.5 * (out.wall_position[q] + p));
        out.wall_normal[q] = unit(out.wall_normal[q] + set.wall_normal[i]);
        out.wall_length[q] += set.wall_length[i];
        new_index[i] = q;
      }
      continue;
    }
    new_index[i] = static_cast<int>(out.wall_position.size());
    out.wall_position.push_back(p);
    out.wall_normal.push_back(set.wall_normal[i]);
    out.wall_segment.push_back(set.wall_segment[i]);
    out.wall_length.push_back(set.wall_length[i]);
    insert({true, new_index[i]});
  }
  for (std::size_t i = 0; i < set.dummy_position.size(); ++i) {
    const Vec2 p = set.dummy_position[i];
    const auto found = conflicts(p);
    if (!found.empty()) {
      if (found.size() == 1 && !found[0].wall)
        move(found[0], 0.5 * (out.dummy_position[found[0].index] + p));
      continue;
    }
    int owner = new_index[set.dummy_owner[i]];
    if (owner < 0) {
      double best = std::numeric_limits<double>::max();
      for (std::size_t w = 0; w < out.wall_position.size(); ++w) {
        const double d = norm2(out.wall_position[w] - p);
        if (d < best) {
          best = d;
          owner = static_cast<int>(w);
        }
      }
    }
    out.dummy_position.push_back(p);
    out.dummy_normal.push_back(set.dummy_normal[i]);
    out.dummy_owner.push_back(owner);
    out.dummy_segment.push_back(set.dummy_segment[i]);
    insert({false, static_cast<int>(out.dummy_position.size()) - 1});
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
      const int w =
          b.add_wall(base + (offset * spacing) * solid, s.fluid_normal, static_cast<int>(si), step);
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
      if (!is_closed(spec)) continue;
      for (std::size_t k = 0; k < segments.size(); ++k)
        if (segments[k].wall == s1.wall) {
          s2 = &segments[k];
          break;
        }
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
      // Any other angle: in each layer, fill the path from the last particle of s1's row to
      // the first of s2's row (half a row step along s1, the arc of radius r between the two
      // normals, half a row step along s2) with evenly spaced particles, as many as make the
      // spacing closest to ds. (Counting the arc alone left a gap of up to about one ds at
      // small angles, e.g. at the toe of a 1:12 slope.)
      const double phi = std::acos(std::clamp(dot(n1, n2), -1.0, 1.0));
      const double sgn = cross(n1, n2) >= 0 ? 1.0 : -1.0;
      auto rotate = [&](double a) {  // n1 rotated toward n2 by angle a
        return Vec2{n1.x * std::cos(a) - sgn * n1.y * std::sin(a),
                    sgn * n1.x * std::sin(a) + n1.y * std::cos(a)};
      };
      auto row_step = [&](const WallSegment& s) {
        return s.length / std::max(1, static_cast<int>(std::lround(s.length / spacing)));
      };
      const double half1 = 0.5 * row_step(s1), half2 = 0.5 * row_step(*s2);
      int corner_wall = -1;
      for (int k = 0; k <= layers; ++k) {
        const double r = (offset + k) * spacing;
        const double arc = r * phi, total = half1 + arc + half2;
        const int n = static_cast<int>(std::lround(total / spacing)) - 1;
        for (int j = 1; j <= n; ++j) {
          const double at = total * j / (n + 1);
          Vec2 pos, dir;
          if (at < half1) {
            dir = n1;
            pos = v - (half1 - at) * s1.tangent + r * n1;
          } else if (at <= half1 + arc || arc <= 0.0) {
            dir = rotate(r > 0.0 ? (at - half1) / r : 0.0);
            pos = v + r * dir;
          } else {
            dir = n2;
            pos = v + (at - half1 - arc) * s2->tangent + r * n2;
          }
          if (k == 0) {
            corner_wall = b.add_wall(pos, -dir, -1, 0.0);
          } else {
            int owner = corner_wall;
            if (owner < 0) {  // no wall particle in the fan: the nearest one overall
              double best = std::numeric_limits<double>::max();
              for (std::size_t w = 0; w < b.set.wall_position.size(); ++w) {
                const double d = norm2(b.set.wall_position[w] - pos);
                if (d < best) {
                  best = d;
                  owner = static_cast<int>(w);
                }
              }
            }
            b.add_dummy(pos, -dir, owner, -1);
          }
        }
      }
    }
  }
  remove_overlaps(b.set, 0.6 * spacing);
  return b.set;
}

}  // namespace isph
