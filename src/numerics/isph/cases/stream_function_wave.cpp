#include "isph/cases/stream_function_wave.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace isph {

namespace {

constexpr double kPi = std::numbers::pi;

// sinh(j k y) / cosh(j k) and cosh(j k y) / cosh(j k) for j = 1..n, by powers of e^{k y}.
void hyperbolic(double k, double y, int n, std::vector<double>& s, std::vector<double>& c) {
  s.assign(static_cast<std::size_t>(n) + 1, 0.0);
  c.assign(static_cast<std::size_t>(n) + 1, 0.0);
  const double ey = std::exp(k * y), e1 = std::exp(k);
  double py = 1.0, p1 = 1.0;
  for (int j = 1; j <= n; ++j) {
    py *= ey;
    p1 *= e1;
    const double ch = 0.5 * (p1 + 1.0 / p1);
    s[static_cast<std::size_t>(j)] = 0.5 * (py - 1.0 / py) / ch;
    c[static_cast<std::size_t>(j)] = 0.5 * (py + 1.0 / py) / ch;
  }
}

}  // namespace

StreamFunctionSolitaryWave::StreamFunctionSolitaryWave(double ratio, int modes,
                                                       double length_factor)
    : length_(length_factor / std::sqrt(0.75 * ratio)),
      k_(2.0 * kPi / length_),
      n_(modes > 0      ? modes
         : ratio <= 0.3 ? 80
         : ratio <= 0.5 ? 120
                        : 160) {
  if (!(ratio > 0.0 && ratio < 0.8))
    throw std::runtime_error("solitary wave: H/d must lie in (0, 0.8)");
  const int n = n_;
  const auto un = static_cast<std::size_t>(n);
  const std::size_t size = 2 * un + 4;
  // z = [eta_0..eta_N, B_1..B_N, U, Q, R]
  std::vector<double> z(size, 0.0), f(size);
  auto x_at = [&](int m) { return m * kPi / (n * k_); };
  cos_.resize((un + 1) * (un + 1));
  sin_.resize((un + 1) * (un + 1));
  for (int m = 0; m <= n; ++m)
    for (int j = 0; j <= n; ++j) {
      cos_[cs_at(m, j)] = std::cos(j * m * kPi / n);
      sin_[cs_at(m, j)] = std::sin(j * m * kPi / n);
    }

  // The first, small wave: the first-order profile; B_j and Q from the kinematic condition
  // (a linear system in them once eta and U are fixed); R from Bernoulli in the trough.
  const int steps = std::max(1, static_cast<int>(std::ceil(ratio / (ratio > 0.5 ? 0.02 : 0.05))));
  double h = ratio / steps;
  {
    const double kappa = std::sqrt(0.75 * h), u0 = std::sqrt(1.0 + h);
    for (int m = 0; m <= n; ++m) {
      const double s = 1.0 / std::cosh(kappa * x_at(m));
      z[static_cast<std::size_t>(m)] = 1.0 + h * s * s;
    }
    Eigen::MatrixXd a(n + 1, n + 1);
    Eigen::VectorXd rhs(n + 1);
    std::vector<double> sh, ch;
    for (int m = 0; m <= n; ++m) {
      const double eta = z[static_cast<std::size_t>(m)];
      hyperbolic(k_, eta, n, sh, ch);
      for (int j = 1; j <= n; ++j)
        a(m, j - 1) = sh[static_cast<std::size_t>(j)] * cos_[cs_at(m, j)];
      a(m, n) = 1.0;
      rhs(m) = u0 * eta;
    }
    const Eigen::VectorXd bq = a.partialPivLu().solve(rhs);
    for (int j = 1; j <= n; ++j) z[un + static_cast<std::size_t>(j)] = bq(j - 1);
    z[2 * un + 1] = u0;
    z[2 * un + 2] = bq(n);
    z[2 * un + 3] = 0.5 * u0 * u0 + 1.0;
  }

  Eigen::MatrixXd jac(size, size);
  for (int step = 1; step <= steps; ++step) {
    const double target = ratio * step / steps;
    if (step > 1) {  // the previous wave scaled to the new height
      for (std::size_t i = 0; i <= 2 * un; ++i) {
        if (i <= un)
          z[i] = 1.0 + (z[i] - 1.0) * target / h;
        else
          z[i] *= target / h;
      }
    }
    h = target;
    double norm = 1.0;
    for (int it = 0; it < 40; ++it) {
      norm = residual(z, target, f, &jac);
      if (norm < 1e-13) break;
      const Eigen::VectorXd dz =
          jac.partialPivLu().solve(-Eigen::Map<const Eigen::VectorXd>(f.data(), f.size()));
      for (std::size_t i = 0; i < size; ++i) z[i] += dz(static_cast<Eigen::Index>(i));
    }
    if (!(norm < 1e-11))
      throw std::runtime_error("solitary wave: the stream-function solution did not converge");
  }

  b_.assign(un + 1, 0.0);
  for (std::size_t j = 1; j <= un; ++j) b_[j] = z[un + j];
  u_ = z[2 * un + 1];
  q_ = z[2 * un + 2];
  r_ = z[2 * un + 3];
  c_ = q_ / z[un];
  // eta(x) = sum_j eta_[j] cos(j k x): the cosine transform (DCT-I) of the collocation values.
  eta_.assign(un + 1, 0.0);
  for (int j = 0; j <= n; ++j) {
    double sum = 0.0;
    for (int m = 0; m <= n; ++m)
      sum += (m == 0 || m == n ? 0.5 : 1.0) * z[static_cast<std::size_t>(m)] * cos_[cs_at(m, j)];
    eta_[static_cast<std::size_t>(j)] = (j == 0 || j == n ? 0.5 : 1.0) * 2.0 / n * sum;
  }
}

double StreamFunctionSolitaryWave::residual(const std::vector<double>& z, double height,
                                            std::vector<double>& f, Eigen::MatrixXd* jac) const {
  const int n = n_;
  const auto un = static_cast<std::size_t>(n);
  const double u0 = z[2 * un + 1], q = z[2 * un + 2], r = z[2 * un + 3];
  const auto ib = [&](std::size_t j) { return static_cast<Eigen::Index>(un + j); };
  const auto iu = static_cast<Eigen::Index>(2 * un + 1);
  std::vector<double> sh, ch;
  if (jac) jac->setZero();
  double norm = 0.0;
  for (int m = 0; m <= n; ++m) {
    const auto um = static_cast<std::size_t>(m);
    const auto r1 = static_cast<Eigen::Index>(m), r2 = static_cast<Eigen::Index>(un + 1 + um);
    const double eta = z[um];
    hyperbolic(k_, eta, n, sh, ch);
    // psi, u, v at (x_m, eta_m) and the y-derivatives of u and v (for the Jacobian).
    double psi = -u0 * eta, u = -u0, v = 0.0, uy = 0.0, vy = 0.0;
    for (int j = 1; j <= n; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      const std::size_t t = cs_at(m, j);
      const double bj = z[un + uj], jk = j * k_, cs = cos_[t], sn = sin_[t];
      psi += bj * sh[uj] * cs;
      u += jk * bj * ch[uj] * cs;
      v += jk * bj * sh[uj] * sn;
      uy += jk * jk * bj * sh[uj] * cs;
      vy += jk * jk * bj * ch[uj] * sn;
    }
    f[um] = psi + q;
    f[un + 1 + um] = 0.5 * (u * u + v * v) + eta - r;
    if (!jac) continue;
    auto& a = *jac;
    // d/d eta_m: dpsi/dy = u; d(u^2 + v^2)/2 / dy = u u_y + v v_y.
    a(r1, r1) = u;
    a(r2, r1) = u * uy + v * vy + 1.0;
    for (int j = 1; j <= n; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      const std::size_t t = cs_at(m, j);
      const double jk = j * k_, cs = cos_[t], sn = sin_[t];
      a(r1, ib(uj)) = sh[uj] * cs;
      a(r2, ib(uj)) = u * jk * ch[uj] * cs + v * jk * sh[uj] * sn;
    }
    a(r1, iu) = -eta;
    a(r2, iu) = -u;
    a(r1, iu + 1) = 1.0;
    a(r2, iu + 2) = -1.0;
  }
  f[2 * un + 2] = z[un] - 1.0;
  f[2 * un + 3] = z[0] - z[un] - height;
  if (jac) {
    const auto last = static_cast<Eigen::Index>(2 * un + 2);
    (*jac)(last, static_cast<Eigen::Index>(un)) = 1.0;
    (*jac)(last + 1, 0) = 1.0;
    (*jac)(last + 1, static_cast<Eigen::Index>(un)) = -1.0;
  }
  for (double x : f) norm = std::max(norm, std::abs(x));
  return norm;
}

double StreamFunctionSolitaryWave::surface(double x) const {
  x = std::abs(x);
  if (x >= 0.5 * length_) return 1.0;
  double eta = 0.0;
  for (std::size_t j = 0; j < eta_.size(); ++j) eta += eta_[j] * std::cos(j * k_ * x);
  return eta;
}

double StreamFunctionSolitaryWave::elevation(double x) const { return surface(x) - 1.0; }

Vec2 StreamFunctionSolitaryWave::moving_velocity(double x, double y) const {
  std::vector<double> sh, ch;
  hyperbolic(k_, y, n_, sh, ch);
  double u = -u_, v = 0.0;
  for (int j = 1; j <= n_; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    const double jk = j * k_;
    u += jk * b_[uj] * ch[uj] * std::cos(jk * x);
    v += jk * b_[uj] * sh[uj] * std::sin(jk * x);
  }
  return {u, v};
}

double StreamFunctionSolitaryWave::stream_function(double x, double y) const {
  std::vector<double> sh, ch;
  hyperbolic(k_, y, n_, sh, ch);
  double psi = -u_ * y;
  for (int j = 1; j <= n_; ++j)
    psi += b_[static_cast<std::size_t>(j)] * sh[static_cast<std::size_t>(j)] * std::cos(j * k_ * x);
  return psi;
}

Vec2 StreamFunctionSolitaryWave::velocity(double x, double y) const {
  if (std::abs(x) >= 0.5 * length_) return {0.0, 0.0};
  const Vec2 w = moving_velocity(x, y);
  return {w.x + c_, w.y};
}

double StreamFunctionSolitaryWave::pressure(double x, double y) const {
  if (std::abs(x) >= 0.5 * length_) return 1.0 - y;
  const Vec2 w = moving_velocity(x, y);
  return r_ - y - 0.5 * (w.x * w.x + w.y * w.y);
}

double StreamFunctionSolitaryWave::kinematic_residual(double x) const {
  return stream_function(x, surface(x)) + q_;
}

double StreamFunctionSolitaryWave::dynamic_residual(double x) const {
  const double eta = surface(x);
  const Vec2 w = moving_velocity(x, eta);
  return 0.5 * (w.x * w.x + w.y * w.y) + eta - r_;
}

double StreamFunctionSolitaryWave::trough_velocity() const {
  const double x = 0.5 * length_;
  double spread = 0.0;
  for (double y : {0.0, 0.5, 1.0})
    spread = std::max(spread, std::abs(moving_velocity(x, y).x + c_));
  return spread;
}

}  // namespace isph
