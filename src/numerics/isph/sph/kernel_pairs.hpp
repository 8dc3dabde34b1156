#pragma once
// The neighbour pairs of one set of positions that lie inside the kernel support, each with
// its kernel gradient factor F_ab = (dW/dr)/r, so that grad_a W_ab = F_ab r_ab, and the pair
// vector r_ab = r_a - r_b (the minimum image under the neighbour list's periodicity). Every
// operator at those positions reads the kernel and r_ab from here instead of computing them
// again.
#include <cstddef>
#include <span>
#include <vector>

#include "isph/core/vec2.hpp"
#include "isph/kernel/kernel.hpp"
#include "isph/neighbours/neighbour_list.hpp"

namespace isph {

class KernelPairs {
 public:
  // The pairs of rows [0, nbr.n_rows()) at `position` (the positions nbr may have been built
  // a skin earlier). With `density` given (one entry per row), also writes the summation
  // density rho_a = sum_b m_b W_ab (Eq. 16) from the same kernel evaluations.
  void build(const NeighbourList& nbr, const Kernel& kernel, std::span<const Vec2> position,
             std::span<const double> mass = {}, std::span<double> density = {});

  std::size_t n_rows() const { return begin_.size(); }
  std::size_t n_pairs() const { return n_pairs_; }
  // Pairs of row a are k in [begin(a), end(a)), in the neighbour list's order, a itself
  // included (with F = 0). A row's pairs lie where the neighbour list holds its candidates,
  // so rows may have gaps between them.
  int begin(std::size_t a) const { return begin_[a]; }
  int end(std::size_t a) const { return end_[a]; }
  int neighbour(int k) const { return neighbour_[static_cast<std::size_t>(k)]; }
  double factor(int k) const { return factor_[static_cast<std::size_t>(k)]; }
  Vec2 r(int k) const { return r_[static_cast<std::size_t>(k)]; }

 private:
  std::vector<int> begin_, end_;
  std::size_t n_pairs_ = 0;
  std::vector<int> neighbour_;
  std::vector<double> factor_;
  std::vector<Vec2> r_;
};

}  // namespace isph
