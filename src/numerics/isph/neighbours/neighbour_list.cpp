#include "isph/neighbours/neighbour_list.hpp"

#include <algorithm>

#include "isph/neighbours/cell_grid.hpp"

namespace isph {

void NeighbourList::build(std::span<const Vec2> position, std::span<const std::uint8_t> active,
                          std::size_t n_rows, double radius) {
  radius_ = radius;
  const std::size_t n = position.size();
  const CellGrid grid(position, active, radius);
  const std::size_t n_cells = grid.size();

  // Counting sort of particles into cells (stable, so the order is deterministic).
  particle_cell_.assign(n, -1);
  cell_start_.assign(n_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!active[i]) continue;
    const int c = grid.cell_of(position[i]);
    particle_cell_[i] = c;
    ++cell_start_[c + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_particles_.resize(static_cast<std::size_t>(cell_start_[n_cells]));
  cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    if (particle_cell_[i] >= 0)
      cell_particles_[cell_fill_[particle_cell_[i]]++] = static_cast<int>(i);

  const double r2max = radius * radius;
  auto for_each_candidate = [&](std::size_t a, auto&& visit) {
    const int c = particle_cell_[a];
    if (c < 0) return;
    const Vec2 pa = position[a];
    grid.for_each_adjacent(c, [&](int cell) {
      for (int k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
        const int b = cell_particles_[k];
        if (norm2(pa - position[b]) < r2max) visit(b);
      }
    });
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
      moved = active[i] && norm2(position[i] - reference_[i]) > limit2;
    if (!moved) return false;
  }
  list_.build(position, active, n_rows, support_ + skin_);
  reference_.assign(position.begin(), position.end());
  valid_ = true;
  ++builds_;
  return true;
}

void NeighbourCache::restore(std::span<const Vec2> reference, std::span<const std::uint8_t> active,
                             std::size_t n_rows, long builds) {
  list_.build(reference, active, n_rows, support_ + skin_);
  reference_.assign(reference.begin(), reference.end());
  valid_ = true;
  builds_ = builds;
}

}  // namespace isph
