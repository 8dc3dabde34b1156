#pragma once
// Exact solutions of the verification cases (cases/verification/, docs/verification.md).
#include <algorithm>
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

// The elliptic drop (Monaghan 1994, Sec. 5; Colagrossi & Landrini 2003): an inviscid drop,
// a disc of radius R at t = 0, with no gravity and p = 0 on its surface, started with the
// velocity u = (-A0 x, A0 y) about its centre. It stays an ellipse x^2/a^2 + y^2/b^2 <= 1 with
//   u = (-A x, A y),  p = P (1 - x^2/a^2 - y^2/b^2),
// and Euler's equations, Du/Dt = (A^2 - A') x = 2 P x/(rho a^2) and
// Dv/Dt = (A^2 + A') y = 2 P y/(rho b^2), give
//   a' = -A a,  b' = A b,  A' = A^2 (a^2 - b^2)/(a^2 + b^2),  P = rho A^2 a^2 b^2/(a^2 + b^2).
// The area (a b = R^2) and the kinetic energy, rho pi a b A^2 (a^2 + b^2)/8, are invariants.
// a(t)/R and b(t)/R depend on A0 t alone. Integrated with fourth-order Runge-Kutta.
struct EllipticDrop {
  double a0 = 100.0;  // A0, 1/s
  double radius = 1.0;
  double rest_density = 1000.0;

  struct State {
    double a = 0.0, b = 0.0, rate = 0.0;  // semi-axes along x and y, A
    double centre_pressure = 0.0;         // P
  };

  State at(double t, int steps_per_unit = 20000) const {
    struct Y {
      double a, b, rate;
    };
    auto f = [](const Y& y) {
      const double a2 = y.a * y.a, b2 = y.b * y.b;
      return Y{-y.rate * y.a, y.rate * y.b, y.rate * y.rate * (a2 - b2) / (a2 + b2)};
    };
    auto axpy = [](const Y& y, double s, const Y& k) {
      return Y{y.a + s * k.a, y.b + s * k.b, y.rate + s * k.rate};
    };
    Y y{radius, radius, a0};
    // Steps of at most 1/(steps_per_unit A0): the solution changes on the scale 1/A0.
    const int n = std::max(1, static_cast<int>(std::ceil(std::abs(a0 * t) * steps_per_unit)));
    const double dt = t / n;
    for (int i = 0; i < n; ++i) {
      const Y k1 = f(y), k2 = f(axpy(y, dt / 2, k1)), k3 = f(axpy(y, dt / 2, k2)),
              k4 = f(axpy(y, dt, k3));
      y = {y.a + dt / 6 * (k1.a + 2 * k2.a + 2 * k3.a + k4.a),
           y.b + dt / 6 * (k1.b + 2 * k2.b + 2 * k3.b + k4.b),
           y.rate + dt / 6 * (k1.rate + 2 * k2.rate + 2 * k3.rate + k4.rate)};
    }
    const double a2 = y.a * y.a, b2 = y.b * y.b;
    return {y.a, y.b, y.rate, rest_density * y.rate * y.rate * a2 * b2 / (a2 + b2)};
  }
};

}  // namespace isph
