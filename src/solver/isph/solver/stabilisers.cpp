#include "isph/solver/stabilisers.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace isph {

void shift_particles(const NeighbourList& nbr, const Kernel& kernel, Particles& p,
                     double coefficient, double dt, double max_shift, std::span<Vec2> shift) {
  const double h = kernel.smoothing_length();
  const double support2 = kernel.support() * kernel.support();
  // Each particle's volume m/rho once, instead of a division at every pair.
  std::vector<double> volume(p.size());
  for (std::size_t b = 0; b < p.size(); ++b) volume[b] = p.mass[b] / p.density[b];
  // The loop once for each kernel, so that the kernel's kind is tested once.
  auto shifts = [&]<KernelKind K>(auto&& separation, std::integral_constant<KernelKind, K>) {
#pragma omp parallel
    {
      // One row's candidates: pair vector, distance and gradient factor, in passes as in
      // KernelPairs::build so that the square roots and divisions are vectorised.
      std::vector<Vec2> r_ab;
      std::vector<double> r2, f;
      const Kernel w = kernel;  // a copy the stores cannot alias
#pragma omp for schedule(static)
      for (std::size_t a = 0; a < p.n_fluid; ++a) {
        shift[a] = {};
        if (!p.active[a]) continue;
        const std::span<const int> candidates = nbr.of(a);
        const std::size_t nc = candidates.size();
        if (r2.size() < nc) {
          r_ab.resize(nc);
          r2.resize(nc);
          f.resize(nc);
        }
        for (std::size_t j = 0; j < nc; ++j) {
          r_ab[j] = separation(p.position[a], p.position[candidates[j]]);
          r2[j] = norm2(r_ab[j]);
        }
        for (std::size_t j = 0; j < nc; ++j) {
          double w_ab, f_ab;  // W is not used: the one kernel routine the pairs use too
          w.value_and_factor_or_zero<K>(std::sqrt(r2[j]), w_ab, f_ab);
          f[j] = r2[j] < support2 ? f_ab : 0.0;
        }
        Vec2 grad_c;
        bool near_surface = p.free_surface[a] != 0;
        for (std::size_t j = 0; j < nc; ++j) {
          const int b = candidates[j];
          grad_c += volume[b] * (f[j] * r_ab[j]);
          near_surface |=
              (r2[j] < support2) & (p.free_surface[b] != 0) & (p.kind[b] == Kind::fluid);
        }
        if (near_surface) continue;
        Vec2 dr = (-coefficient * h * norm(p.velocity[a]) * dt) * grad_c;
        const double len = norm(dr);
        if (len > max_shift) dr *= max_shift / len;
        shift[a] = dr;
      }
    }
  };
  nbr.periodicity().with_separation(
      [&](auto&& separation) { kernel.with_kind([&](auto kind) { shifts(separation, kind); }); });
  for (std::size_t a = 0; a < p.n_fluid; ++a) p.position[a] += shift[a];
}

}  // namespace isph
