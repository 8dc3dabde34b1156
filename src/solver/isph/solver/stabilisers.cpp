#include "isph/solver/stabilisers.hpp"

#include <algorithm>
#include <cmath>

namespace isph {

void shift_particles(const NeighbourList& nbr, const Kernel& kernel, Particles& p,
                     double coefficient, double dt, double max_shift, std::span<Vec2> shift) {
  const double h = kernel.smoothing_length();
  const double support = kernel.support();
  // Each particle's volume m/rho once, instead of a division at every pair.
  std::vector<double> volume(p.size());
  for (std::size_t b = 0; b < p.size(); ++b) volume[b] = p.mass[b] / p.density[b];
  auto shifts = [&](auto&& separation) {
#pragma omp parallel
    {
      // One row's candidates: pair vector, distance and gradient factor, in passes as in
      // KernelPairs::build so that the square roots and divisions are vectorised.
      std::vector<Vec2> r_ab;
      std::vector<double> r, f;
      const Kernel w = kernel;  // a copy the stores cannot alias
#pragma omp for schedule(static)
      for (std::size_t a = 0; a < p.n_fluid; ++a) {
        shift[a] = {};
        if (!p.active[a]) continue;
        const std::span<const int> candidates = nbr.of(a);
        const std::size_t nc = candidates.size();
        if (r.size() < nc) {
          r_ab.resize(nc);
          r.resize(nc);
          f.resize(nc);
        }
        for (std::size_t j = 0; j < nc; ++j) {
          r_ab[j] = separation(p.position[a], p.position[candidates[j]]);
          r[j] = norm2(r_ab[j]);
        }
        for (std::size_t j = 0; j < nc; ++j) {
          r[j] = std::sqrt(r[j]);
          f[j] = r[j] < support ? w.derivative_over_r_or_zero(r[j]) : 0.0;
        }
        Vec2 grad_c;
        bool near_surface = p.free_surface[a] != 0;
        for (std::size_t j = 0; j < nc; ++j) {
          const int b = candidates[j];
          grad_c += volume[b] * (f[j] * r_ab[j]);
          near_surface |= (r[j] < support) & (p.free_surface[b] != 0) & (p.kind[b] == Kind::fluid);
        }
        if (near_surface) continue;
        Vec2 dr = (-coefficient * h * norm(p.velocity[a]) * dt) * grad_c;
        const double len = norm(dr);
        if (len > max_shift) dr *= max_shift / len;
        shift[a] = dr;
      }
    }
  };
  nbr.periodicity().with_separation(shifts);
  for (std::size_t a = 0; a < p.n_fluid; ++a) p.position[a] += shift[a];
}

}  // namespace isph
