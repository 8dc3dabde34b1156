#include "isph/diagnostics/measurements.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "isph/core/errors.hpp"

namespace isph {

WeightedSet probe_weights(const ProbeSpec& probe, std::size_t index, const Particles& p,
                          const std::vector<WallSegment>& segments, const Kernel& kernel,
                          double spacing) {
  const std::string key = fmt::format("probe[{}]", index);
  const auto [nearest, best] = nearest_segment(segments, probe.position);
  if (nearest < 0 || best > spacing)
    throw GeometryError(key, fmt::format("probe '{}' at ({}, {}) is not on a wall (nearest wall "
                                         "line is {:.4g} m away)",
                                         probe.name, probe.position.x, probe.position.y, best));
  const WallSegment& s = segments[static_cast<std::size_t>(nearest)];
  WeightedSet set;
  double total = 0.0;
  for (std::size_t k = p.first_wall(); k < p.first_dummy(); ++k) {
    if (p.segment[k] != nearest) continue;
    const double along = std::abs(dot(p.position[k] - probe.position, s.tangent));
    const double w = kernel.value(along);
    if (w <= 0.0) continue;
    set.particle.push_back(static_cast<int>(k));
    set.weight.push_back(w);
    total += w;
  }
  if (total <= 0.0)
    throw GeometryError(key, fmt::format("probe '{}' has no wall particle within 2h", probe.name));
  for (double& w : set.weight) w /= total;
  return set;
}

WeightedSet force_weights(const ForceGaugeSpec& gauge, std::size_t index, const Particles& p,
                          const std::vector<WallSegment>& segments,
                          const std::vector<WallSpec>& walls, double spacing) {
  const std::string key = fmt::format("force_gauge[{}]", index);
  int wall = -1;
  for (std::size_t w = 0; w < walls.size(); ++w)
    if (walls[w].name == gauge.wall) wall = static_cast<int>(w);
  if (wall < 0)
    throw GeometryError(key + ".wall", fmt::format("force gauge '{}' names wall '{}', which the "
                                                   "case does not define",
                                                   gauge.name, gauge.wall));
  const Vec2 axis = gauge.to - gauge.from;
  const double len2 = norm2(axis);
  WeightedSet set;
  for (std::size_t k = p.first_wall(); k < p.first_dummy(); ++k) {
    const int s = p.segment[k];
    if (s < 0 || segments[static_cast<std::size_t>(s)].wall != wall) continue;
    // Foot of the wall particle on its wall line.
    const WallSegment& seg = segments[static_cast<std::size_t>(s)];
    const Vec2 foot = seg.a + dot(p.position[k] - seg.a, seg.tangent) * seg.tangent;
    if (len2 > 0.0) {
      const double t = dot(foot - gauge.from, axis) / len2;
      const double off = std::abs(cross(axis, foot - gauge.from)) / std::sqrt(len2);
      if (t < 0.0 || t > 1.0 || off > 0.5 * spacing) continue;
    }
    set.particle.push_back(static_cast<int>(k));
    set.weight.push_back(p.wall_length[k] * gauge.width);
  }
  if (set.particle.empty())
    throw GeometryError(key, fmt::format("force gauge '{}' covers no wall particle of wall '{}'",
                                         gauge.name, gauge.wall));
  return set;
}

double front_x(const Particles& p) {
  double x = -std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < p.n_fluid; ++i)
    if (p.active[i]) x = std::max(x, p.position[i].x);
  return x;
}

}  // namespace isph
