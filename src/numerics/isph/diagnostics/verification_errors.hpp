#pragma once
// Errors of a run against an exact solution (docs/verification.md), over the active fluid
// particles at their present positions.
#include <cmath>

#include "isph/core/particles.hpp"
#include "isph/kernel/kernel.hpp"

namespace isph {

// sqrt(sum |u_a - u(x_a)|^2 / sum |u(x_a)|^2): the relative L2 error of the velocity.
template <class Exact>
double relative_velocity_error(const Particles& p, Exact&& exact) {
  double err = 0.0, ref = 0.0;
  for (std::size_t a = 0; a < p.n_fluid; ++a) {
    if (!p.active[a]) continue;
    const Vec2 u = exact(p.position[a]);
    err += norm2(p.velocity[a] - u);
    ref += norm2(u);
  }
  return ref > 0.0 ? std::sqrt(err / ref) : std::sqrt(err);
}

// sqrt(mean |u_a - u(x_a)|^2) / scale: the RMS velocity error in units of `scale`.
template <class Exact>
double rms_velocity_error(const Particles& p, Exact&& exact, double scale) {
  double err = 0.0;
  long n = 0;
  for (std::size_t a = 0; a < p.n_fluid; ++a) {
    if (!p.active[a]) continue;
    err += norm2(p.velocity[a] - exact(p.position[a]));
    ++n;
  }
  return n > 0 ? std::sqrt(err / static_cast<double>(n)) / scale : 0.0;
}

// sqrt(sum (p_a - p(x_a))^2 / sum p(x_a)^2): the relative L2 error of the pressure.
template <class Exact>
double relative_pressure_error(const Particles& p, Exact&& exact) {
  double err = 0.0, ref = 0.0;
  for (std::size_t a = 0; a < p.n_fluid; ++a) {
    if (!p.active[a]) continue;
    const double e = exact(p.position[a]);
    err += (p.pressure[a] - e) * (p.pressure[a] - e);
    ref += e * e;
  }
  return ref > 0.0 ? std::sqrt(err / ref) : std::sqrt(err);
}

// sum_a m_a |u_a|^2 / 2 over the active fluid particles.
inline double fluid_kinetic_energy(const Particles& p) {
  double ke = 0.0;
  for (std::size_t a = 0; a < p.n_fluid; ++a)
    if (p.active[a]) ke += 0.5 * p.mass[a] * norm2(p.velocity[a]);
  return ke;
}

// The centroid and second moments of the active fluid particles (equal weights): for a
// uniformly filled ellipse of semi-axes a, b along x and y, <(x - xc)^2> = a^2/4 and
// <(y - yc)^2> = b^2/4, so a = 2 sqrt(<(x - xc)^2>), b = 2 sqrt(<(y - yc)^2>).
struct CloudMoments {
  Vec2 centroid;
  double xx = 0.0, yy = 0.0;
  double semi_axis_x() const { return 2.0 * std::sqrt(xx); }
  double semi_axis_y() const { return 2.0 * std::sqrt(yy); }
};

inline CloudMoments fluid_moments(const Particles& p) {
  CloudMoments m;
  long n = 0;
  for (std::size_t a = 0; a < p.n_fluid; ++a)
    if (p.active[a]) {
      m.centroid += p.position[a];
      ++n;
    }
  if (n == 0) return m;
  m.centroid *= 1.0 / static_cast<double>(n);
  for (std::size_t a = 0; a < p.n_fluid; ++a)
    if (p.active[a]) {
      const Vec2 r = p.position[a] - m.centroid;
      m.xx += r.x * r.x;
      m.yy += r.y * r.y;
    }
  m.xx /= static_cast<double>(n);
  m.yy /= static_cast<double>(n);
  return m;
}

// The fluid pressure at x, kernel-weighted and Shepard-normalised over the active fluid
// particles within the support; 0 where none is.
inline double fluid_pressure_at(const Particles& p, const Kernel& kernel, Vec2 x) {
  double sum = 0.0, weight = 0.0;
  for (std::size_t a = 0; a < p.n_fluid; ++a) {
    if (!p.active[a]) continue;
    const double w = kernel.value(norm(p.position[a] - x));
    sum += w * p.pressure[a];
    weight += w;
  }
  return weight > 0.0 ? sum / weight : 0.0;
}

}  // namespace isph
