#include "isph/solver/stabilisers.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace isph {

void concentration_gradient(const KernelPairs& pairs, SphFields f, const Particles& p,
                            std::span<Vec2> grad, std::span<std::uint8_t> surface_zone) {
  const std::size_t n = std::min(p.n_fluid, grad.size());
  // Each particle's volume m/rho once, instead of a division at every pair.
  std::vector<double> volume(p.size());
  for (std::size_t b = 0; b < p.size(); ++b) volume[b] = f.mass[b] / f.density[b];
  pairs.periodicity().with_separation([&](auto&& separation) {
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < n; ++a) {
      Vec2 sum;
      bool zone = p.free_surface[a] != 0;
      if (p.active[a]) {
        const Vec2 xa = f.position[a];
        for (int k = pairs.begin(a); k < pairs.end(a); ++k) {
          const int b = pairs.neighbour(k);
          sum += (volume[b] * pairs.factor(k)) * separation(xa, f.position[b]);
          zone |= (p.free_surface[b] != 0) & (p.kind[b] == Kind::fluid);
        }
      }
      grad[a] = sum;
      surface_zone[a] = zone ? 1 : 0;
    }
  });
}

void shift_particles(Particles& p, std::span<const Vec2> grad,
                     std::span<const std::uint8_t> surface_zone, double coefficient, double h,
                     double dt, double max_shift) {
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < p.n_fluid; ++a) {
    if (!p.active[a] || surface_zone[a]) continue;
    Vec2 dr = (-coefficient * h * norm(p.velocity[a]) * dt) * grad[a];
    const double len = norm(dr);
    if (len > max_shift) dr *= max_shift / len;
    p.position[a] += dr;
  }
}

}  // namespace isph
