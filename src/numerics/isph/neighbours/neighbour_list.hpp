#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "isph/core/vec2.hpp"
#include "isph/neighbours/cell_grid.hpp"
#include "isph/neighbours/periodicity.hpp"

namespace isph {

// Neighbour lists in CSR form, built with a cell-linked list (cells of the search radius).
// Row a (a < n_rows) lists every active particle within `radius` of a, itself included, in a
// deterministic order. Built with radius = support + skin, one list serves while no particle
// has moved more than skin/2 since the build (a Verlet list); operators still test r < 2h.
// With a periodicity, distances are minimum-image ones and the cells wrap round each period
// (a period must be longer than twice the radius, so that one image of a pair is in range).
class NeighbourList {
 public:
  void build(std::span<const Vec2> position, std::span<const std::uint8_t> active,
             std::size_t n_rows, double radius, const Periodicity& periodicity = {});

  std::span<const int> of(std::size_t a) const {
    return {indices_.data() + offsets_[a], indices_.data() + offsets_[a + 1]};
  }
  std::size_t n_rows() const { return offsets_.empty() ? 0 : offsets_.size() - 1; }
  std::size_t n_entries() const { return indices_.size(); }
  double radius() const { return radius_; }
  const Periodicity& periodicity() const { return periodicity_; }
  const std::vector<int>& offsets() const { return offsets_; }
  const std::vector<int>& indices() const { return indices_; }

 private:
  double radius_ = 0.0;
  Periodicity periodicity_;
  std::vector<int> offsets_;
  std::vector<int> indices_;
  // Cell-linked list scratch, kept between builds to avoid reallocation.
  std::vector<int> cell_start_;
  std::vector<int> cell_particles_;
  std::vector<int> cell_fill_;
  std::vector<int> particle_cell_;
  std::vector<int> row_count_;
  std::vector<std::vector<int>> thread_rows_;  // one buffer per thread
};

// Keeps a Verlet neighbour list valid for the positions it is asked about.
class NeighbourCache {
 public:
  NeighbourCache(double support, double skin, const Periodicity& periodicity = {})
      : support_(support), skin_(skin), periodicity_(periodicity) {}

  // Rebuilds when any particle moved more than skin/2 from where the list was built (the
  // minimum-image displacement: a particle wrapped round a period has not moved far).
  // Returns true when it rebuilt.
  bool ensure(std::span<const Vec2> position, std::span<const std::uint8_t> active,
              std::size_t n_rows);
  void invalidate() { valid_ = false; }
  // The cells a build at these positions sorts the particles into. Fluid kept in the order of
  // these cells gets rows whose fluid neighbours come in increasing index order.
  CellGrid grid(std::span<const Vec2> position, std::span<const std::uint8_t> active) const {
    return CellGrid(position, active, support_ + skin_, periodicity_);
  }
  const NeighbourList& list() const { return list_; }
  long builds() const { return builds_; }
  // The positions the current list was built at (meaningful when valid()). A checkpoint keeps
  // them: the order of each row depends on them, and with it the sums' rounding.
  bool valid() const { return valid_; }
  const std::vector<Vec2>& reference() const { return reference_; }
  // Rebuilds the list at `reference` (the positions of an earlier build, with the particles'
  // present `active` flags: any change of them invalidates a list) and counts `builds`.
  void restore(std::span<const Vec2> reference, std::span<const std::uint8_t> active,
               std::size_t n_rows, long builds);

 private:
  double support_;
  double skin_;
  Periodicity periodicity_;
  bool valid_ = false;
  long builds_ = 0;
  std::vector<Vec2> reference_;
  NeighbourList list_;
};

}  // namespace isph
