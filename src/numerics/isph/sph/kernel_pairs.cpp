#include "isph/sph/kernel_pairs.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "isph/core/headroom.hpp"

namespace isph {

namespace {

// Rows per block: a thread's pairs of one block are appended to the arrays in row order.
constexpr std::size_t kBlockRows = 1024;

}  // namespace

void KernelPairs::build(const NeighbourList& nbr, const Kernel& kernel,
                        std::span<const Vec2> position, std::span<const double> mass,
                        std::span<double> density) {
  const std::size_t n = nbr.n_rows();
  const double support2 = kernel.support() * kernel.support();
  periodicity_ = nbr.periodicity();
  const std::vector<int>& cap = nbr.offsets();
  offsets_.resize(n + 1);
  offsets_[0] = 0;
  // Room for a little more than last time (core/headroom.hpp), so that the arrays seldom grow
  // (and copy) within a build; the pairs of one build are written once, packed, whatever the
  // number of threads.
  if (headroom_short(neighbour_.capacity(), n_pairs_)) {
    neighbour_.reserve(headroom_for(n_pairs_));
    factor_.reserve(headroom_for(n_pairs_));
  }
  std::size_t n_pairs = 0;
  const std::size_t n_blocks = (n + kBlockRows - 1) / kBlockRows;
  const bool with_density = !density.empty();
  // The loop once for each kind of pair vector and each kernel, so that a domain without
  // periods pays nothing for them and the kernel's kind is tested once.
  auto rows = [&]<KernelKind K>(auto&& separation, std::integral_constant<KernelKind, K>) {
#pragma omp parallel
    {
      const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
#pragma omp single
      blocks_.resize(nt);
      Block& own = blocks_[static_cast<std::size_t>(omp_get_thread_num())];
      // Each thread's own copies, which the stores of the pairs cannot alias (so they stay in
      // registers instead of being read again at every pair).
      const Kernel w = kernel;
      const double s2 = support2;
      const bool with_rho = with_density;
      const Vec2* const x = position.data();
      const double* const m = mass.data();
      // The blocks in turn over the threads, each appended in row order once computed, so the
      // arrays do not depend on the number of threads. One thread writes straight into them.
#pragma omp for ordered schedule(static, 1)
      for (std::size_t block = 0; block < n_blocks; ++block) {
        const std::size_t lo = block * kBlockRows, hi = std::min(n, lo + kBlockRows);
        const std::size_t most = static_cast<std::size_t>(cap[hi] - cap[lo]);
        int* neighbour;
        double* factor;
        if (nt == 1) {
          if (neighbour_.size() < n_pairs + most) {
            neighbour_.resize(n_pairs + most);
            factor_.resize(n_pairs + most);
          }
          neighbour = neighbour_.data() + n_pairs;
          factor = factor_.data() + n_pairs;
        } else {
          own.neighbour.resize(most);
          own.factor.resize(most);
          neighbour = own.neighbour.data();
          factor = own.factor.data();
        }
        std::size_t k = 0;
        for (std::size_t a = lo; a < hi; ++a) {
          const Vec2 xa = x[a];
          const std::span<const int> candidates = nbr.of(a);
          const std::size_t nc = candidates.size();
          if (own.r2.size() < nc) {
            own.r2.resize(nc);
            own.w.resize(nc);
            own.f.resize(nc);
          }
          double* const r2 = own.r2.data();
          double* const wc = own.w.data();
          double* const fc = own.f.data();
          // Three passes over the row's candidates: the distances; the kernel of every
          // candidate, beyond the support masked, in a loop without jumps that the compiler
          // vectorises (the square root and the division are most of a pair's cost); then
          // the pairs written, k moving on only past those inside the support.
          for (std::size_t j = 0; j < nc; ++j) r2[j] = norm2(separation(xa, x[candidates[j]]));
          for (std::size_t j = 0; j < nc; ++j) {
            double w_ab, f_ab;
            w.value_and_factor_or_zero<K>(std::sqrt(r2[j]), w_ab, f_ab);
            wc[j] = r2[j] < s2 ? w_ab : 0.0;
            fc[j] = f_ab;
          }
          double rho = 0.0;
          for (std::size_t j = 0; j < nc; ++j) {
            const int b = candidates[j];
            neighbour[k] = b;
            factor[k] = fc[j];
            if (with_rho) rho += m[b] * wc[j];
            k += r2[j] < s2 ? 1 : 0;
          }
          offsets_[a + 1] = static_cast<int>(k);  // within the block until appended
          if (with_rho) density[a] = rho;
        }
#pragma omp ordered
        {
          if (nt > 1) {
            if (neighbour_.size() < n_pairs + k) {
              neighbour_.resize(n_pairs + k);
              factor_.resize(n_pairs + k);
            }
            std::copy_n(own.neighbour.data(), k, neighbour_.data() + n_pairs);
            std::copy_n(own.factor.data(), k, factor_.data() + n_pairs);
          }
          for (std::size_t a = lo; a < hi; ++a) offsets_[a + 1] += static_cast<int>(n_pairs);
          n_pairs += k;
        }
      }
    }
  };
  periodicity_.with_separation(
      [&](auto&& separation) { kernel.with_kind([&](auto kind) { rows(separation, kind); }); });
  n_pairs_ = n_pairs;
  neighbour_.resize(n_pairs);
  factor_.resize(n_pairs);
  // Arrays grown from empty may hold up to twice what they need: give the excess back.
  if (neighbour_.capacity() > n_pairs + n_pairs / 2) {
    neighbour_.shrink_to_fit();
    factor_.shrink_to_fit();
  }
}

}  // namespace isph
