#include "isph/solver/stabilisers.hpp"

#include <algorithm>

namespace isph {

void shift_particles(const NeighbourList& nbr, const Kernel& kernel, Particles& p,
                     double coefficient, double dt, double max_shift, std::span<Vec2> shift) {
  const double h = kernel.smoothing_length();
  const double support = kernel.support();
  // Candidates clearly beyond the support are skipped before the square root; the margin
  // leaves the decision at the support's edge to the test on r below.
  const double beyond2 = 1.0001 * support * support;
  // Each particle's volume m/rho once, instead of a division at every pair.
  std::vector<double> volume(p.size());
  for (std::size_t b = 0; b < p.size(); ++b) volume[b] = p.mass[b] / p.density[b];
  auto shifts = [&](auto&& separation) {
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < p.n_fluid; ++a) {
      shift[a] = {};
      if (!p.active[a]) continue;
      Vec2 grad_c;
      bool near_surface = p.free_surface[a] != 0;
      for (int b : nbr.of(a)) {
        const Vec2 r_ab = separation(p.position[a], p.position[b]);
        if (norm2(r_ab) > beyond2) continue;
        const double r = norm(r_ab);
        if (r >= support) continue;
        grad_c += volume[b] * kernel.gradient(r_ab, r);
        near_surface = near_surface || (p.free_surface[b] && p.kind[b] == Kind::fluid);
      }
      Vec2 dr = (-coefficient * h * norm(p.velocity[a]) * dt) * grad_c;
      if (near_surface) {
        const double g = norm(grad_c);
        if (g > 0.0) {
          const Vec2 n = (1.0 / g) * grad_c;
          dr -= dot(dr, n) * n;
        }
      }
      const double len = norm(dr);
      if (len > max_shift) dr *= max_shift / len;
      shift[a] = dr;
    }
  };
  nbr.periodicity().with_separation(shifts);
  for (std::size_t a = 0; a < p.n_fluid; ++a) p.position[a] += shift[a];
}

}  // namespace isph
