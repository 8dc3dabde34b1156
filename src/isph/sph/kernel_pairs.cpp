#include "isph/sph/kernel_pairs.hpp"

#include <cmath>

namespace isph {

void KernelPairs::build(const NeighbourList& nbr, const CubicSpline& kernel,
                        std::span<const Vec2> position, std::span<const double> mass,
                        std::span<double> density) {
  const std::size_t n = nbr.n_rows();
  const double support2 = kernel.support() * kernel.support();
  const Periodicity& per = nbr.periodicity();
  // Count, then fill: parallel, and the result does not depend on the number of threads.
  row_count_.resize(n);
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    int count = 0;
    for (int b : nbr.of(a))
      count += norm2(per.separation(position[a], position[b])) < support2 ? 1 : 0;
    row_count_[a] = count;
  }
  offsets_.resize(n + 1);
  offsets_[0] = 0;
  for (std::size_t a = 0; a < n; ++a) offsets_[a + 1] = offsets_[a] + row_count_[a];
  neighbour_.resize(static_cast<std::size_t>(offsets_[n]));
  factor_.resize(static_cast<std::size_t>(offsets_[n]));
  r_.resize(static_cast<std::size_t>(offsets_[n]));
  const bool with_density = !density.empty();
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    std::size_t k = static_cast<std::size_t>(offsets_[a]);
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
    if (with_density) density[a] = rho;
  }
}

}  // namespace isph
