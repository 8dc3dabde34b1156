#include "isph/ppe/wall_tangent.hpp"

#include <algorithm>

namespace isph {

void wall_tangent_loads(const KernelPairs& pairs, const Particles& p, std::span<Vec2> load) {
  std::fill(load.begin(), load.end(), Vec2{});
  pairs.periodicity().with_separation([&](auto&& separation) {
#pragma omp parallel for schedule(static)
    for (std::size_t a = p.first_wall(); a < p.n_rows(); ++a) {
      if (p.segment[a] < 0) continue;
      Vec2 s;  // S_a over every neighbour
      double wsum = 0.0;
      for (int k = pairs.begin(a); k < pairs.end(a); ++k) {
        const int b = pairs.neighbour(k);
        if (p.kind[b] == Kind::fluid && !p.active[b]) continue;
        const Vec2 r = separation(p.position[a], p.position[b]);
        s += (p.mass[b] * pairs.factor(k)) * r;
        if (p.kind[b] == Kind::fluid)
          wsum += wall_tangent_weight(p.mass[b], p.density[b], pairs.factor(k), r);
      }
      if (wsum <= 0.0) continue;
      const Vec2 n = p.wall_normal[a];
      const Vec2 t{-n.y, n.x};
      load[a] = (dot(t, s) / (p.density[a] * wsum)) * t;
    }
  });
}

void add_wall_tangent_divergence(const KernelPairs& pairs, const Particles& p,
                                 std::span<const Vec2> load, std::span<const Vec2> velocity,
                                 std::span<double> divergence) {
  pairs.periodicity().with_separation([&](auto&& separation) {
#pragma omp parallel for schedule(static)
    for (std::size_t a = p.first_wall(); a < p.n_rows(); ++a) {
      const Vec2 q = load[a];
      if (q.x == 0.0 && q.y == 0.0) continue;
      double d = 0.0;
      for (int k = pairs.begin(a); k < pairs.end(a); ++k) {
        const int c = pairs.neighbour(k);
        if (p.kind[c] != Kind::fluid || !p.active[c]) continue;
        const Vec2 r = separation(p.position[a], p.position[c]);
        d += wall_tangent_weight(p.mass[c], p.density[c], pairs.factor(k), r) *
             dot(velocity[c] - velocity[a], q);
      }
      divergence[a] -= d;
    }
  });
}

}  // namespace isph
