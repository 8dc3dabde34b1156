#pragma once
// Measurements at walls: pressure probes (Shepard-interpolated from the wall particles next
// to the probe point, as the paper does) and wall forces (sum of p ds over a wall segment).
#include <string>
#include <vector>

#include "isph/boundary/walls.hpp"
#include "isph/core/geometry.hpp"
#include "isph/core/particles.hpp"
#include "isph/kernel/kernel.hpp"

namespace isph {

struct WeightedSet {
  std::vector<int> particle;
  std::vector<double> weight;
  double evaluate(const std::vector<double>& pressure) const {
    double s = 0.0;
    for (std::size_t k = 0; k < particle.size(); ++k) s += weight[k] * pressure[particle[k]];
    return s;
  }
};

// Weights over the wall particles of the probe's nearest segment, by kernel distance along
// the wall, normalised to sum to one. Throws GeometryError when the probe is not on a wall.
WeightedSet probe_weights(const ProbeSpec& probe, std::size_t index, const Particles& p,
                          const std::vector<WallSegment>& segments, const Kernel& kernel,
                          double spacing);

// Weights ds * width over the wall particles of the named wall lying between `from` and `to`.
WeightedSet force_weights(const ForceGaugeSpec& gauge, std::size_t index, const Particles& p,
                          const std::vector<WallSegment>& segments,
                          const std::vector<WallSpec>& walls, double spacing);

// Largest x of any active fluid particle (surge front).
double front_x(const Particles& p);

}  // namespace isph
