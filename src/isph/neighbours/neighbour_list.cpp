#include "isph/neighbours/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace isph {

void NeighbourList::build(std::span<const Vec2> position, std::span<const std::uint8_t> active,
                          std::size_t n_rows, double radius, const Periodicity& periodicity) {
  radius_ = radius;
  periodicity_ = periodicity;
  const Periodicity& per = periodicity_;
  const std::size_t n = position.size();
  double xmin = std::numeric_limits<double>::max(), ymin = xmin;
  double xmax = -xmin, ymax = -xmin;
  for (std::size_t i = 0; i < n; ++i) {
    if (!active[i]) continue;
    xmin = std::min(xmin, position[i].x);
    xmax = std::max(xmax, position[i].x);
    ymin = std::min(ymin, position[i].y);
    ymax = std::max(ymax, position[i].y);
  }
  if (xmin > xmax) xmin = xmax = ymin = ymax = 0.0;
  const double inv = 1.0 / radius;
  int nx = static_cast<int>(std::floor((xmax - xmin) * inv)) + 1;
  int ny = static_cast<int>(std::floor((ymax - ymin) * inv)) + 1;
  // A periodic direction has whole cells over its period (each at least the radius wide),
  // and the cell of a particle is that of its image inside the period.
  double inv_x = inv, inv_y = inv;
  if (per.x) {
    xmin = per.lo.x;
    nx = std::max(1, static_cast<int>(std::floor(per.length.x * inv)));
    inv_x = nx / per.length.x;
  }
  if (per.y) {
    ymin = per.lo.y;
    ny = std::max(1, static_cast<int>(std::floor(per.length.y * inv)));
    inv_y = ny / per.length.y;
  }
  const std::size_t n_cells = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);

  // Counting sort of particles into cells (stable, so the order is deterministic).
  particle_cell_.assign(n, -1);
  cell_start_.assign(n_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!active[i]) continue;
    const Vec2 x = per.wrap(position[i]);
    const int cx = std::clamp(static_cast<int>((x.x - xmin) * inv_x), 0, nx - 1);
    const int cy = std::clamp(static_cast<int>((x.y - ymin) * inv_y), 0, ny - 1);
    const int c = cy * nx + cx;
    particle_cell_[i] = c;
    ++cell_start_[c + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_particles_.resize(static_cast<std::size_t>(cell_start_[n_cells]));
  cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    if (particle_cell_[i] >= 0)
      cell_particles_[cell_fill_[particle_cell_[i]]++] = static_cast<int>(i);

  // The cells next to cell c along one direction of m cells, in increasing order: those that
  // exist, or, periodic, the distinct ones of c - 1, c, c + 1 round the period.
  auto adjacent = [](int c, int m, bool periodic, int(&out)[3]) {
    int k = 0;
    if (!periodic) {
      for (int i = std::max(0, c - 1); i <= std::min(m - 1, c + 1); ++i) out[k++] = i;
      return k;
    }
    for (int i = 0; i < m; ++i)
      if (m <= 3 || i == (c + m - 1) % m || i == c || i == (c + 1) % m) out[k++] = i;
    return k;
  };
  const double r2max = radius * radius;
  auto for_each_candidate = [&](std::size_t a, auto&& visit) {
    const int c = particle_cell_[a];
    if (c < 0) return;
    int xs[3], ys[3];
    const int kx = adjacent(c % nx, nx, per.x, xs), ky = adjacent(c / nx, ny, per.y, ys);
    const Vec2 pa = position[a];
    for (int iy = 0; iy < ky; ++iy)
      for (int ix = 0; ix < kx; ++ix) {
        const int cell = ys[iy] * nx + xs[ix];
        for (int k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
          const int b = cell_particles_[k];
          if (norm2(per.separation(pa, position[b])) < r2max) visit(b);
        }
      }
  };

  // Two passes (count, then fill) keep the build parallel and the result independent of
  // the number of threads.
  row_count_.assign(n_rows, 0);
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n_rows; ++a) {
    int count = 0;
    for_each_candidate(a, [&](int) { ++count; });
    row_count_[a] = count;
  }
  offsets_.resize(n_rows + 1);
  offsets_[0] = 0;
  for (std::size_t a = 0; a < n_rows; ++a) offsets_[a + 1] = offsets_[a] + row_count_[a];
  indices_.resize(static_cast<std::size_t>(offsets_[n_rows]));
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n_rows; ++a) {
    int k = offsets_[a];
    for_each_candidate(a, [&](int b) { indices_[k++] = b; });
  }
}

bool NeighbourCache::ensure(std::span<const Vec2> position, std::span<const std::uint8_t> active,
                            std::size_t n_rows) {
  if (valid_ && reference_.size() == position.size()) {
    const double limit2 = 0.25 * skin_ * skin_;
    bool moved = false;
    for (std::size_t i = 0; i < position.size() && !moved; ++i)
      moved = active[i] && norm2(periodicity_.separation(position[i], reference_[i])) > limit2;
    if (!moved) return false;
  }
  list_.build(position, active, n_rows, support_ + skin_, periodicity_);
  reference_.assign(position.begin(), position.end());
  valid_ = true;
  ++builds_;
  return true;
}

void NeighbourCache::restore(std::span<const Vec2> reference, std::span<const std::uint8_t> active,
                             std::size_t n_rows, long builds) {
  list_.build(reference, active, n_rows, support_ + skin_, periodicity_);
  reference_.assign(reference.begin(), reference.end());
  valid_ = true;
  builds_ = builds;
}

}  // namespace isph
