#pragma once
// A grid of square cells over the plane: where the neighbour search and the memory order of
// the particles find a particle's cell. With the vector type (core/vec2.hpp), the support
// moment (sph/support_moment.hpp) and the walls (boundary/walls.hpp), one of the few places
// that know the problem is 2D (docs/code-layout.md).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "isph/core/vec2.hpp"

namespace isph {

// Cells of side `size` over the bounding box of the active particles, numbered row by row.
class CellGrid {
 public:
  CellGrid(std::span<const Vec2> position, std::span<const std::uint8_t> active, double size)
      : inv_(1.0 / size) {
    lo_ = Vec2::all(std::numeric_limits<double>::max());
    Vec2 hi = -lo_;
    for (std::size_t i = 0; i < position.size(); ++i) {
      if (!active[i]) continue;
      lo_ = min(lo_, position[i]);
      hi = max(hi, position[i]);
    }
    if (lo_.x > hi.x) lo_ = hi = {};
    nx_ = static_cast<int>(std::floor((hi.x - lo_.x) * inv_)) + 1;
    ny_ = static_cast<int>(std::floor((hi.y - lo_.y) * inv_)) + 1;
  }

  std::size_t size() const { return static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_); }
  // The cell of a point inside the box.
  int cell_of(Vec2 x) const {
    const int cx = std::min(nx_ - 1, static_cast<int>((x.x - lo_.x) * inv_));
    const int cy = std::min(ny_ - 1, static_cast<int>((x.y - lo_.y) * inv_));
    return cy * nx_ + cx;
  }
  // Calls visit(cell) for the cell and each cell around it, row by row.
  template <class Visit>
  void for_each_adjacent(int cell, Visit&& visit) const {
    const int cx = cell % nx_, cy = cell / nx_;
    for (int y = std::max(0, cy - 1); y <= std::min(ny_ - 1, cy + 1); ++y)
      for (int x = std::max(0, cx - 1); x <= std::min(nx_ - 1, cx + 1); ++x) visit(y * nx_ + x);
  }

 private:
  Vec2 lo_;
  double inv_;
  int nx_ = 1, ny_ = 1;
};

// An order of the cells of side 1/inv_size from `origin` (row by row) for any point at or
// beyond the origin, as one integer: the key the particles are sorted by in memory.
inline long long cell_order(Vec2 x, Vec2 origin, double inv_size) {
  const Vec2 r = x - origin;
  const auto cx = static_cast<long long>(std::floor(r.x * inv_size));
  const auto cy = static_cast<long long>(std::floor(r.y * inv_size));
  return cy * (1LL << 31) + cx;
}

}  // namespace isph
