#pragma once
// Wave gauges: the free-surface height y (m) at a fixed x, written to gauges.csv.
//
// Definition (a kernel-weighted column sum, robust to spray and to the lattice):
//   y_surface(x) = y_bed(x) + sum_i V_i W1(|x_i - x|, h)
// over the active fluid particles, with V_i = dx^2 the particle's lattice volume and W1 the
// 1D cubic spline (normalisation 2/(3h), support 2h, the run's h), divided by the 1D lattice
// sum of W1 so that a uniform column of n particles reads exactly n dx. The sum is the water
// volume per unit length under x (the depth), so it reads the still-water depth to well
// within dx/2 and a smooth wave's surface to O(h^2 eta''), but a detached droplet adds only its
// volume rather than a spike, and under an overturning crest it reads the total water depth
// (not the top of the crest). y_bed(x) is the highest upward-facing wall line (fluid normal
// with a positive y component) spanning x. Keep gauges at least 2h from vertical walls: there
// the kernel is cut and the gauge reads low.
#include <string>
#include <vector>

#include "isph/boundary/walls.hpp"
#include "isph/core/geometry.hpp"
#include "isph/core/particles.hpp"

namespace isph {

class WaveGauge {
 public:
  // Throws GeometryError ("wave_gauge[index]") when no bed lies under x.
  WaveGauge(const WaveGaugeSpec& spec, std::size_t index, const std::vector<WallSegment>& segments,
            double spacing, double smoothing_length);

  double bed() const { return bed_; }
  double x() const { return x_; }
  // Surface height y (m) of the current particles.
  double evaluate(const Particles& p) const;

 private:
  double kernel1d(double r) const;
  double x_, bed_, volume_, h_, norm_;
};

// Highest upward-facing wall line at x, or NaN when there is none.
double bed_level_at(const std::vector<WallSegment>& segments, double x);

}  // namespace isph
