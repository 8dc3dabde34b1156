#include "isph/cases/solitary_wave.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "isph/core/errors.hpp"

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

namespace {

// The lattice columns of a region: x rounded to a thousandth of dx -> the column's points.
std::map<long long, std::vector<Vec2>> lattice_columns(const std::vector<Vec2>& lattice,
                                                       double dx) {
  std::map<long long, std::vector<Vec2>> columns;
  for (Vec2 p : lattice) columns[std::llround(p.x / (1e-3 * dx))].push_back(p);
  return columns;
}

double column_top(const std::vector<Vec2>& column) {
  double top = column.front().y;
  for (Vec2 p : column) top = std::max(top, p.y);
  return top;
}

// A column reaches the still-water surface when its top point lies within 1.5 dx below it.
bool reaches_still_water(const SolitaryWave& wave, double top, double dx) {
  return top >= wave.still_water_level() - 1.5 * dx;
}

std::vector<Vec2> cut_or_extend(const SolitaryWave& wave, const std::vector<Vec2>& lattice,
                                double dx) {
  std::vector<Vec2> out;
  out.reserve(lattice.size());
  for (Vec2 p : lattice)
    if (p.y < wave.surface(p.x)) out.push_back(p);
  for (const auto& [key, column] : lattice_columns(lattice, dx)) {
    const double top = column_top(column);
    if (!reaches_still_water(wave, top, dx)) continue;
    const double x = column.front().x;
    for (double y = top + dx; y < wave.surface(x); y += dx) out.push_back({x, y});
  }
  return out;
}

std::vector<Vec2> lagrangian(const SolitaryWave& wave, const std::vector<Vec2>& lattice,
                             double dx) {
  const auto columns = lattice_columns(lattice, dx);
  const double swl = wave.still_water_level(), d = wave.depth(), bed = wave.bed_level();
  for (const auto& [key, column] : columns)
    if (!reaches_still_water(wave, column_top(column), dx))
      throw GeometryError("initial.solitary_wave.layout",
                          fmt::format("layout = \"lagrangian\" needs every column of a fluid "
                                      "region to reach the still-water level {} m; the column at "
                                      "x = {:.6g} m ends at {:.6g} m (use layout = \"lattice\")",
                                      swl, column.front().x, column_top(column)));
  const double left = columns.begin()->second.front().x - 0.5 * dx;
  const double right = columns.rbegin()->second.front().x + 0.5 * dx;
  // V(x) from the left edge, trapezoidal on a grid of dx / 20 (eta is smooth on that scale).
  const double step = dx / 20.0;
  const auto n = static_cast<std::size_t>(std::ceil((right - left) / step));
  std::vector<double> volume(n + 1, 0.0);
  for (std::size_t i = 1; i <= n; ++i)
    volume[i] =
        volume[i - 1] +
        0.5 * step * (wave.elevation(left + (i - 1) * step) + wave.elevation(left + i * step));
  auto volume_at = [&](double x) {
    const double s = std::clamp((x - left) / step, 0.0, static_cast<double>(n));
    const auto i = std::min(static_cast<std::size_t>(s), n - 1);
    return volume[i] + (s - i) * (volume[i + 1] - volume[i]);
  };
  const double total = volume[n];
  const long extra = std::lround(total / (d * dx));
  const double lambda = extra > 0 ? extra * d * dx / total : 0.0;
  auto moved = [&](double xi) {  // Newton on X - lambda (V_R - V(X)) / d = xi, increasing in X
    double x = xi;
    for (int it = 0; it < 50; ++it) {
      const double g = x - lambda * (total - volume_at(x)) / d - xi;
      x -= g / (1.0 + lambda * wave.elevation(x) / d);
      if (std::abs(g) < 1e-12 * dx) break;
    }
    return x;
  };
  std::vector<Vec2> out;
  out.reserve(lattice.size() + static_cast<std::size_t>(extra) * columns.begin()->second.size());
  auto place = [&](const std::vector<Vec2>& column, double xi) {
    const double x = moved(xi);
    const double eta = wave.elevation(x), lift = 1.0 + eta / d, surface = swl + eta;
    for (Vec2 p : column) {
      const Vec2 q{x, p.y > bed ? bed + (p.y - bed) * lift : p.y};
      if (q.y < surface) out.push_back(q);  // a region filled above the still water
    }
  };
  const auto& first = columns.begin()->second;
  for (long k = extra; k >= 1; --k) place(first, first.front().x - k * dx);
  for (const auto& [key, column] : columns) place(column, column.front().x);
  return out;
}

}  // namespace

std::vector<Vec2> apply_solitary_wave(const SolitaryWave& wave, const std::vector<Vec2>& lattice,
                                      double dx) {
  if (lattice.empty()) return {};
  return wave.layout() == SolitaryLayout::lagrangian ? lagrangian(wave, lattice, dx)
                                                     : cut_or_extend(wave, lattice, dx);
}

}  // namespace isph
