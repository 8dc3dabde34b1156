#include "isph/sph/kernel_pairs.hpp"

#include <algorithm>
#include <cmath>

namespace isph {

void KernelPairs::build(const NeighbourList& nbr, const CubicSpline& kernel,
                        std::span<const Vec2> position, std::span<const double> mass,
                        std::span<double> density) {
  const std::size_t n = nbr.n_rows();
  const double support2 = kernel.support() * kernel.support();
  const Periodicity& per = nbr.periodicity();
  const std::vector<int>& cap = nbr.offsets();
  // One pass writes each row's pairs at the start of its neighbour-list row (a list row holds
  // every candidate, so it has room), then the rows are packed to the front in order: the
  // result is the same for any number of threads.
  row_count_.resize(n);
  // Never shrunk, so that growing back costs no fill of memory the next build overwrites.
  if (neighbour_.size() < nbr.n_entries()) {
    neighbour_.resize(nbr.n_entries());
    factor_.resize(nbr.n_entries());
    r_.resize(nbr.n_entries());
  }
  const bool with_density = !density.empty();
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    std::size_t k = static_cast<std::size_t>(cap[a]);
    double rho = 0.0;
    for (int b : nbr.of(a)) {
      const Vec2 r_ab = per.separation(position[a], position[b]);
      const double r2 = norm2(r_ab);
      if (!(r2 < support2)) continue;
      neighbour_[k] = b;
      r_[k] = r_ab;
      if (r2 > 0.0) {
        double w, f;
        kernel.value_and_factor(std::sqrt(r2), w, f);
        factor_[k] = f;
        if (with_density) rho += mass[b] * w;
      } else {
        factor_[k] = 0.0;
        if (with_density) rho += mass[b] * kernel.value(0.0);
      }
      ++k;
    }
    row_count_[a] = static_cast<int>(k) - cap[a];
    if (with_density) density[a] = rho;
  }
  offsets_.resize(n + 1);
  offsets_[0] = 0;
  for (std::size_t a = 0; a < n; ++a) {
    const int from = cap[a], to = offsets_[a], count = row_count_[a];
    if (from != to) {  // to < from: moving to the front never overwrites a row not yet moved
      std::copy_n(neighbour_.begin() + from, count, neighbour_.begin() + to);
      std::copy_n(factor_.begin() + from, count, factor_.begin() + to);
      std::copy_n(r_.begin() + from, count, r_.begin() + to);
    }
    offsets_[a + 1] = to + count;
  }
}

}  // namespace isph
