#include "isph/sph/kernel_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace isph {

void KernelPairs::build(const NeighbourList& nbr, const Kernel& kernel,
                        std::span<const Vec2> position, std::span<const double> mass,
                        std::span<double> density) {
  const std::size_t n = nbr.n_rows();
  const double support2 = kernel.support() * kernel.support();
  const Periodicity& per = nbr.periodicity();
  const std::vector<int>& cap = nbr.offsets();
  // One pass writes each row's pairs at the start of its neighbour-list row (a list row holds
  // every candidate, so it has room): the result is the same for any number of threads.
  begin_.assign(cap.begin(), cap.begin() + static_cast<std::ptrdiff_t>(n));
  end_.resize(n);
  // Never shrunk, so that growing back costs no fill of memory the next build overwrites.
  if (neighbour_.size() < nbr.n_entries()) {
    neighbour_.resize(nbr.n_entries());
    factor_.resize(nbr.n_entries());
    r_.resize(nbr.n_entries());
  }
  const bool with_density = !density.empty();
  // The loop once for each kind of pair vector and each kernel, so that a domain without
  // periods pays nothing for them and the kernel's kind is tested once.
  auto rows = [&]<KernelKind K>(auto&& separation, std::integral_constant<KernelKind, K>) {
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < n; ++a) {
      std::size_t k = static_cast<std::size_t>(cap[a]);
      double rho = 0.0;
      for (int b : nbr.of(a)) {
        const Vec2 r_ab = separation(position[a], position[b]);
        const double r2 = norm2(r_ab);
        if (!(r2 < support2)) continue;
        neighbour_[k] = b;
        r_[k] = r_ab;
        if (r2 > 0.0) {
          double w, f;
          kernel.value_and_factor_of<K>(std::sqrt(r2), w, f);
          factor_[k] = f;
          if (with_density) rho += mass[b] * w;
        } else {
          factor_[k] = 0.0;
          if (with_density) rho += mass[b] * kernel.value(0.0);
        }
        ++k;
      }
      end_[a] = static_cast<int>(k);
      if (with_density) density[a] = rho;
    }
  };
  auto with_kernel = [&](auto&& separation) {
    if (kernel.kind() == KernelKind::wendland_c2)
      rows(separation, std::integral_constant<KernelKind, KernelKind::wendland_c2>{});
    else
      rows(separation, std::integral_constant<KernelKind, KernelKind::cubic_spline>{});
  };
  if (per.any())
    with_kernel([&per](Vec2 p, Vec2 q) { return per.separation(p, q); });
  else
    with_kernel([](Vec2 p, Vec2 q) { return p - q; });
  n_pairs_ = 0;
  for (std::size_t a = 0; a < n; ++a) n_pairs_ += static_cast<std::size_t>(end_[a] - begin_[a]);
}

}  // namespace isph
