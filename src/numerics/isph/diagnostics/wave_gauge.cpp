#include "isph/diagnostics/wave_gauge.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "isph/core/errors.hpp"

namespace isph {

double bed_level_at(const std::vector<WallSegment>& segments, double x) {
  double best = std::numeric_limits<double>::quiet_NaN();
  for (const auto& s : segments) {
    if (s.fluid_normal.y <= 1e-6) continue;  // walls and roofs
    const double x0 = std::min(s.a.x, s.b.x), x1 = std::max(s.a.x, s.b.x);
    if (x < x0 || x > x1 || x1 - x0 <= 0.0) continue;
    const double y = s.a.y + (s.b.y - s.a.y) * (x - s.a.x) / (s.b.x - s.a.x);
    if (std::isnan(best) || y > best) best = y;
  }
  return best;
}

WaveGauge::WaveGauge(const WaveGaugeSpec& spec, std::size_t index,
                     const std::vector<WallSegment>& segments, double spacing,
                     double smoothing_length)
    : x_(spec.x),
      bed_(bed_level_at(segments, spec.x)),
      volume_(spacing * spacing),
      h_(smoothing_length),
      norm_(1.0) {
  if (std::isnan(bed_))
    throw GeometryError(fmt::format("wave_gauge[{}]", index),
                        fmt::format("wave gauge '{}' at x = {} has no bed (upward-facing wall) "
                                    "under it",
                                    spec.name, spec.x));
  // 1D lattice sum of W1 at spacing dx, averaged over the lattice offset.
  const int n = static_cast<int>(std::ceil(2.0 * h_ / spacing)) + 2;
  double sum = 0.0;
  const int offsets = 16;
  for (int o = 0; o < offsets; ++o)
    for (int i = -n; i <= n; ++i)
      sum += spacing * kernel1d(std::abs((i + static_cast<double>(o) / offsets) * spacing));
  norm_ = sum / offsets;
}

double WaveGauge::kernel1d(double r) const {
  const double q = r / h_;
  const double sigma = 2.0 / (3.0 * h_);
  if (q < 1.0) return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
  if (q < 2.0) {
    const double t = 2.0 - q;
    return sigma * 0.25 * t * t * t;
  }
  return 0.0;
}

double WaveGauge::evaluate(const Particles& p) const {
  double depth = 0.0;
  for (std::size_t i = 0; i < p.n_fluid; ++i) {
    if (!p.active[i]) continue;
    const double r = std::abs(p.position[i].x - x_);
    if (r < 2.0 * h_) depth += volume_ * kernel1d(r);
  }
  return bed_ + depth / norm_;
}

}  // namespace isph
