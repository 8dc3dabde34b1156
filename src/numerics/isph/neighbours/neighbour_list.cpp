#include "isph/neighbours/neighbour_list.hpp"

#include <omp.h>

#include <algorithm>

#include "isph/core/headroom.hpp"
#include "isph/neighbours/cell_grid.hpp"

namespace isph {

void NeighbourList::build(std::span<const Vec2> position, std::span<const std::uint8_t> active,
                          std::size_t n_rows, double radius, const Periodicity& periodicity) {
  radius_ = radius;
  periodicity_ = periodicity;
  const Periodicity& per = periodicity_;
  const std::size_t n = position.size();
  const CellGrid grid(position, active, radius, per);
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
  // Appends row a's neighbours to rows[len...] and returns the new length. Every candidate is
  // written and the length moves on only past those within the radius, so that no jump
  // depends on the distance; the cells of a run lie end to end in cell_particles_.
  auto list_row = [&](std::size_t a, auto&& separation, std::vector<int>& rows, std::size_t len) {
    const int c = particle_cell_[a];
    if (c < 0) return len;
    const Vec2 pa = position[a];
    grid.for_each_adjacent_run(c, [&](int first, int last) {
      const int k0 = cell_start_[first], k1 = cell_start_[last + 1];
      const std::size_t need = len + static_cast<std::size_t>(k1 - k0);
      if (rows.size() < need) rows.resize(std::max(need, rows.size() + rows.size() / 2));
      int* out = rows.data();
      for (int k = k0; k < k1; ++k) {
        const int b = cell_particles_[k];
        out[len] = b;
        len += norm2(separation(pa, position[b])) < r2max ? 1 : 0;
      }
    });
    return len;
  };

  // One pass: each thread lists the rows of its contiguous share into its own buffer, then
  // the buffers are laid end to end in row order, so the result does not depend on the number
  // of threads.
  row_count_.resize(n_rows);
  offsets_.resize(n_rows + 1);
#pragma omp parallel
  {
    const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
#pragma omp single
    thread_rows_.resize(nt);
    // One thread lists straight into the result; more list into buffers of their own.
    std::vector<int>& rows = nt == 1 ? indices_ : thread_rows_[t];
    // Room for a little more than last time (core/headroom.hpp), all of it in use while the
    // rows are listed (cut to their length after).
    const std::size_t last = rows.size();
    rows.clear();
    if (headroom_short(rows.capacity(), last)) rows.reserve(headroom_for(last));
    rows.resize(rows.capacity());
    const std::size_t lo = n_rows * t / nt, hi = n_rows * (t + 1) / nt;
    auto list_rows = [&](auto&& separation) {
      std::size_t len = 0;
      for (std::size_t a = lo; a < hi; ++a) {
        const std::size_t start = len;
        len = list_row(a, separation, rows, len);
        row_count_[a] = static_cast<int>(len - start);
      }
      rows.resize(len);
    };
    per.with_separation(list_rows);
#pragma omp barrier
#pragma omp single
    {
      offsets_[0] = 0;
      for (std::size_t a = 0; a < n_rows; ++a) offsets_[a + 1] = offsets_[a] + row_count_[a];
      if (nt > 1) indices_.resize(static_cast<std::size_t>(offsets_[n_rows]));
    }
    if (nt > 1) std::copy(rows.begin(), rows.end(), indices_.begin() + offsets_[lo]);
  }
  // A list grown from empty may hold up to twice what it needs: give the excess back.
  if (indices_.capacity() > indices_.size() + indices_.size() / 2) indices_.shrink_to_fit();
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
