#include "isph/cases/solitary_wave.hpp"

#include <cmath>
#include <map>

namespace isph {

SolitaryWave::SolitaryWave(const SolitaryWaveSpec& spec, double gravity)
    : spec_(spec),
      gravity_(gravity),
      k_(std::sqrt(3.0 * spec.height / (4.0 * spec.depth * spec.depth * spec.depth))),
      c_(std::sqrt(gravity * (spec.depth + spec.height))) {
  if (spec.theory == SolitaryTheory::fully_nonlinear) {
    exact_ = std::make_shared<const StreamFunctionSolitaryWave>(spec.height / spec.depth);
    c_ = exact_->celerity() * std::sqrt(gravity * spec.depth);
  }
}

double SolitaryWave::elevation(double x) const {
  if (exact_) return spec_.depth * exact_->elevation((x - spec_.crest_x) / spec_.depth);
  const double s = 1.0 / std::cosh(k_ * (x - spec_.crest_x));
  return spec_.height * s * s;
}

std::optional<double> SolitaryWave::pressure(Vec2 r, double rest_density) const {
  if (!exact_) return std::nullopt;
  const double d = spec_.depth;
  return rest_density * gravity_ * d *
         exact_->pressure((r.x - spec_.crest_x) / d, (r.y - bed_level()) / d);
}

Vec2 SolitaryWave::velocity(Vec2 r) const {
  if (exact_) {
    const double d = spec_.depth;
    return std::sqrt(gravity_ * d) *
           exact_->velocity((r.x - spec_.crest_x) / d, (r.y - bed_level()) / d);
  }
  const double theta = k_ * (r.x - spec_.crest_x);
  const double eta = elevation(r.x);
  const double d = spec_.depth;
  const double u = c_ * eta / (d + eta);
  const double v =
      2.0 * c_ * k_ * d * eta * std::tanh(theta) * (r.y - bed_level()) / ((d + eta) * (d + eta));
  return {u, v};
}

double SolitaryWave::half_width(double fraction) const {
  // sech^2(k x) = fraction  =>  x = acosh(1 / sqrt(fraction)) / k
  return std::acosh(1.0 / std::sqrt(fraction)) / k_;
}

std::vector<Vec2> apply_solitary_wave(const SolitaryWave& wave, const std::vector<Vec2>& lattice,
                                      double dx) {
  std::vector<Vec2> out;
  out.reserve(lattice.size());
  // Top point of each lattice column (columns keyed by x rounded to a thousandth of dx).
  std::map<long long, Vec2> top;
  for (Vec2 p : lattice) {
    const long long key = std::llround(p.x / (1e-3 * dx));
    auto it = top.find(key);
    if (it == top.end() || p.y > it->second.y) top[key] = p;
  }
  for (Vec2 p : lattice)
    if (p.y < wave.surface(p.x)) out.push_back(p);
  const double swl = wave.still_water_level();
  for (const auto& [key, p] : top) {
    if (p.y < swl - 1.5 * dx) continue;
    for (double y = p.y + dx; y < wave.surface(p.x); y += dx) out.push_back({p.x, y});
  }
  return out;
}

}  // namespace isph
