#pragma once
// The crest of a solitary wave tracked on the surface profile of a row of wave gauges, for
// the flat-bed solitary-wave tests. Every `every` steps until `t_end`: the still water is
// subtracted from each gauge, the crest position is the eta-weighted centroid of the main
// hump (the gauges around the maximum that read more than half of it) and its height the
// hump's maximum. One gauge's crest time jitters (its reading carries about dx/7 of noise on
// a crest much longer than dx); the centroid of the hump does not.
#include <cstddef>
#include <vector>

#include "isph/solver/simulation.hpp"

namespace isph::test {

struct CrestTrack {
  std::vector<double> time, position, height;
  // Least-squares slope of position against time over samples [from, to).
  double speed(std::size_t from, std::size_t to) const {
    double mt = 0.0, mx = 0.0;
    for (std::size_t i = from; i < to; ++i) {
      mt += time[i];
      mx += position[i];
    }
    mt /= static_cast<double>(to - from);
    mx /= static_cast<double>(to - from);
    double sxy = 0.0, sxx = 0.0;
    for (std::size_t i = from; i < to; ++i) {
      sxy += (time[i] - mt) * (position[i] - mx);
      sxx += (time[i] - mt) * (time[i] - mt);
    }
    return sxy / sxx;
  }
  // Mean crest height over samples [from, to).
  double mean_height(std::size_t from, std::size_t to) const {
    double sum = 0.0;
    for (std::size_t i = from; i < to; ++i) sum += height[i];
    return sum / static_cast<double>(to - from);
  }
};

// xs: the gauges' positions, in the order of Simulation::wave_elevations(); still: the
// still-water reading subtracted from every gauge.
inline CrestTrack track_crest(Simulation& sim, const std::vector<double>& xs, double still,
                              double t_end, long every = 10) {
  CrestTrack out;
  long step = 0;
  while (sim.time() < t_end) {
    sim.step();
    if (++step % every != 0) continue;
    const auto e = sim.wave_elevations();
    std::size_t k = 0;
    for (std::size_t i = 0; i < e.size(); ++i)
      if (e[i] > e[k]) k = i;
    const double peak = e[k] - still;
    std::size_t lo = k, hi = k;
    while (lo > 0 && e[lo - 1] - still > 0.5 * peak) --lo;
    while (hi + 1 < e.size() && e[hi + 1] - still > 0.5 * peak) ++hi;
    double sw = 0.0, sx = 0.0;
    for (std::size_t i = lo; i <= hi; ++i) {
      sw += e[i] - still;
      sx += (e[i] - still) * xs[i];
    }
    out.time.push_back(sim.time());
    out.position.push_back(sx / sw);
    out.height.push_back(peak);
  }
  return out;
}

}  // namespace isph::test
