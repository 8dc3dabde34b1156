#pragma once
// Errors of a run against an exact solution (docs/verification.md), over the active fluid
// particles at their present positions.
#include <cmath>

#include "isph/core/particles.hpp"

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

}  // namespace isph
