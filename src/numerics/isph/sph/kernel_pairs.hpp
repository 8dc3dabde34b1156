#pragma once
// The neighbour pairs of one set of positions that lie inside the kernel support, each with
// its kernel gradient factor F_ab = (dW/dr)/r, so that grad_a W_ab = F_ab r_ab. Every
// operator at those positions reads the kernel from here instead of computing it again. The
// pair vector r_ab = r_a - r_b is not stored (it would take more memory than the rest of a
// pair): an operator computes it from the same positions with periodicity().with_separation,
// the minimum image under the neighbour list's periodicity.
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "isph/core/vec2.hpp"
#include "isph/kernel/kernel.hpp"
#include "isph/neighbours/neighbour_list.hpp"
#include "isph/neighbours/periodicity.hpp"

namespace isph {

class KernelPairs {
 public:
  // The pairs of rows [0, nbr.n_rows()) at `position` (the positions nbr may have been built
  // a skin earlier). With `density` given (one entry per row), also writes the summation
  // density rho_a = sum_b m_b W_ab (Eq. 16) from the same kernel evaluations.
  void build(const NeighbourList& nbr, const Kernel& kernel, std::span<const Vec2> position,
             std::span<const double> mass = {}, std::span<double> density = {});

  std::size_t n_rows() const { return offsets_.empty() ? 0 : offsets_.size() - 1; }
  std::size_t n_pairs() const { return n_pairs_; }
  // Pairs of row a are k in [begin(a), end(a)), in the neighbour list's order, a itself
  // included (with F = 0); end(a) == begin(a + 1).
  int begin(std::size_t a) const { return offsets_[a]; }
  int end(std::size_t a) const { return offsets_[a + 1]; }
  int neighbour(int k) const { return neighbour_[static_cast<std::size_t>(k)]; }
  double factor(int k) const { return factor_[static_cast<std::size_t>(k)]; }
  // The rule for r_ab at the positions the pairs were built at.
  const Periodicity& periodicity() const { return periodicity_; }

 private:
  // A vector whose resize leaves new entries unwritten, so that memory is touched only
  // where pairs are written (a std::vector would fill it with zeros first).
  template <class T>
  struct Unfilled : std::allocator<T> {
    template <class U>
    struct rebind {
      using other = Unfilled<U>;
    };
    Unfilled() = default;
    template <class U>
    Unfilled(const Unfilled<U>&) {}
    template <class U>
    void construct(U* p) {
      ::new (static_cast<void*>(p)) U;
    }
  };
  template <class T>
  using Array = std::vector<T, Unfilled<T>>;
  struct Block {  // one thread's pairs of a block of rows, before they are appended
    Array<int> neighbour;
    Array<double> factor;
    Array<double> r2, w, f;  // one row's candidates: squared distance, W and F
  };

  Periodicity periodicity_;
  std::vector<int> offsets_;
  std::size_t n_pairs_ = 0;
  Array<int> neighbour_;
  Array<double> factor_;
  std::vector<Block> blocks_;  // one per thread, kept between builds
};

}  // namespace isph
