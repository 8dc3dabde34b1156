#pragma once
// Exact solutions of the verification cases (cases/verification/, docs/verification.md).
#include <cmath>
#include <numbers>

#include "isph/core/vec2.hpp"

namespace isph {

// The Taylor-Green vortex on a square period of side L (x, y from its lower corner):
//   u = U sin(k x) cos(k y) f(t), v = -U cos(k x) sin(k y) f(t), k = 2 pi / L,
//   p = rho U^2/4 (cos(2 k x) + cos(2 k y)) f(t)^2, f(t) = exp(-2 k^2 nu t),
// so the kinetic energy decays as f^2 = exp(-16 pi^2 nu t / L^2).
struct TaylorGreenVortex {
  double speed = 1.0;   // U
  double period = 1.0;  // L
  double viscosity = 0.0;
  double rest_density = 1000.0;
  Vec2 origin;  // the period's lower corner

  double wavenumber() const { return 2.0 * std::numbers::pi / period; }
  double decay(double t) const {
    const double k = wavenumber();
    return std::exp(-2.0 * k * k * viscosity * t);
  }
  Vec2 velocity(Vec2 x, double t) const {
    const double k = wavenumber(), f = speed * decay(t);
    const Vec2 r = x - origin;
    return {f * std::sin(k * r.x) * std::cos(k * r.y), -f * std::cos(k * r.x) * std::sin(k * r.y)};
  }
  double pressure(Vec2 x, double t) const {
    const double k = wavenumber(), f = decay(t);
    const Vec2 r = x - origin;
    return 0.25 * rest_density * speed * speed * (std::cos(2 * k * r.x) + std::cos(2 * k * r.y)) *
           f * f;
  }
  // Kinetic energy at t over that at 0.
  double energy_ratio(double t) const { return decay(t) * decay(t); }
};

// Start-up of plane Poiseuille flow between walls at y = 0 and y = L, driven from rest by a
// body force F along x (Morris, Fox & Zhu 1997, Eq. 21, with the sign that makes u > 0):
//   u(y, t) = F/(2 nu) y (L - y)
//             - sum_n 4 F L^2/(nu pi^3 (2n+1)^3) sin((2n+1) pi y/L) exp(-(2n+1)^2 pi^2 nu t/L^2).
struct PoiseuilleStartUp {
  double force = 0.0;  // F, m/s^2
  double width = 1.0;  // L
  double viscosity = 1.0;

  double velocity(double y, double t, int terms = 200) const {
    const double pi = std::numbers::pi, L = width, nu = viscosity;
    double u = force / (2.0 * nu) * y * (L - y);
    for (int n = 0; n < terms; ++n) {
      const double m = 2.0 * n + 1.0;
      const double decay = std::exp(-m * m * pi * pi * nu * t / (L * L));
      if (decay < 1e-18) break;
      u -= 4.0 * force * L * L / (nu * pi * pi * pi * m * m * m) * std::sin(m * pi * y / L) * decay;
    }
    return u;
  }
  double steady_maximum() const { return force * width * width / (8.0 * viscosity); }
};

// Start-up of plane Couette flow: fluid at rest between a wall at y = 0 and one at y = L that
// slides at U from t = 0 (Morris, Fox & Zhu 1997, Eq. 22):
//   u(y, t) = U y/L + sum_{n>=1} 2U/(n pi) (-1)^n sin(n pi y/L) exp(-n^2 pi^2 nu t/L^2).
struct CouetteStartUp {
  double speed = 0.0;  // U, m/s
  double width = 1.0;  // L
  double viscosity = 1.0;

  double velocity(double y, double t, int terms = 2000) const {
    const double pi = std::numbers::pi, L = width;
    double u = speed * y / L;
    for (int n = 1; n <= terms; ++n) {
      const double decay = std::exp(-n * n * pi * pi * viscosity * t / (L * L));
      if (decay < 1e-18) break;
      u += 2.0 * speed / (n * pi) * (n % 2 ? -1.0 : 1.0) * std::sin(n * pi * y / L) * decay;
    }
    return u;
  }
};

}  // namespace isph
