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
#include "isph/neighbours/periodicity.hpp"

namespace isph {

// Cells of side `size` over the bounding box of the active particles, numbered row by row. A
// periodic direction (neighbours/periodicity.hpp) has instead whole cells over its period, each
// at least `size` wide, and a point's cell is that of its image inside the period.
class CellGrid {
 public:
  CellGrid(std::span<const Vec2> position, std::span<const std::uint8_t> active, double size,
           const Periodicity& per = {})
      : per_(per) {
    lo_ = Vec2::all(std::numeric_limits<double>::max());
    Vec2 hi = -lo_;
    for (std::size_t i = 0; i < position.size(); ++i) {
      if (!active[i]) continue;
      lo_ = min(lo_, position[i]);
      hi = max(hi, position[i]);
    }
    if (lo_.x > hi.x) lo_ = hi = {};
    const double inv = 1.0 / size;
    inv_ = Vec2::all(inv);
    nx_ = static_cast<int>(std::floor((hi.x - lo_.x) * inv)) + 1;
    ny_ = static_cast<int>(std::floor((hi.y - lo_.y) * inv)) + 1;
    if (per.x) {
      lo_.x = per.lo.x;
      nx_ = std::max(1, static_cast<int>(std::floor(per.length.x * inv)));
      inv_.x = nx_ / per.length.x;
    }
    if (per.y) {
      lo_.y = per.lo.y;
      ny_ = std::max(1, static_cast<int>(std::floor(per.length.y * inv)));
      inv_.y = ny_ / per.length.y;
    }
  }

  std::size_t size() const { return static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_); }
  // The cell of a point inside the box (or, periodic, anywhere).
  int cell_of(Vec2 p) const {
    const Vec2 x = per_.wrap(p);
    const int cx = std::clamp(static_cast<int>((x.x - lo_.x) * inv_.x), 0, nx_ - 1);
    const int cy = std::clamp(static_cast<int>((x.y - lo_.y) * inv_.y), 0, ny_ - 1);
    return cy * nx_ + cx;
  }
  // The cell and each distinct cell around it (round the period where periodic), row by row,
  // as runs of consecutive cells: visit(first, last) for each, one run per row of cells unless
  // a period splits it. The particles of a run lie end to end when sorted by cell.
  template <class Visit>
  void for_each_adjacent_run(int cell, Visit&& visit) const {
    int xs[3], ys[3];
    const int kx = adjacent(cell % nx_, nx_, per_.x, xs);
    const int ky = adjacent(cell / nx_, ny_, per_.y, ys);
    for (int iy = 0; iy < ky; ++iy)
      for (int ix = 0; ix < kx;) {
        int end = ix + 1;
        while (end < kx && xs[end] == xs[end - 1] + 1) ++end;
        visit(ys[iy] * nx_ + xs[ix], ys[iy] * nx_ + xs[end - 1]);
        ix = end;
      }
  }

 private:
  // The cells next to cell c along one direction of m cells, in increasing order: those that
  // exist, or, periodic, the distinct ones of c - 1, c, c + 1 round the period.
  static int adjacent(int c, int m, bool periodic, int (&out)[3]) {
    int k = 0;
    if (!periodic) {
      for (int i = std::max(0, c - 1); i <= std::min(m - 1, c + 1); ++i) out[k++] = i;
      return k;
    }
    for (int i = 0; i < m; ++i)
      if (m <= 3 || i == (c + m - 1) % m || i == c || i == (c + 1) % m) out[k++] = i;
    return k;
  }

  Periodicity per_;
  Vec2 lo_;
  Vec2 inv_;
  int nx_ = 1, ny_ = 1;
};

}  // namespace isph
