#pragma once
// The fully nonlinear solitary wave, computed as a very long periodic wave by the Fourier
// stream-function method of Rienecker & Fenton (1981) (Fenton 1988, "The numerical solution
// of steady water wave problems", Computers & Geosciences 14:357-368).
//
// Units: g = 1 and the still-water depth d = 1 (lengths in d, speeds in sqrt(g d), pressure
// in rho g d). In the frame moving with the wave, x from the crest, y from the bed:
//
//   psi(x, y) = -U y + sum_{j=1..N} B_j sinh(j k y) / cosh(j k) cos(j k x)
//   u = dpsi/dy,  v = -dpsi/dx
//
// psi is harmonic and zero on the bed. The unknowns are B_j, U, the surface heights eta_m at
// the N + 1 collocation points x_m = m L / (2N) (crest to trough), the flux Q and the
// Bernoulli constant R; the equations: psi(x_m, eta_m) = -Q (the surface is a streamline),
// (u^2 + v^2)/2 + eta_m = R (zero pressure on it), the trough depth eta_N = 1 and the crest
// height eta_0 - eta_N = H/d. The wavelength L is so long (L = 24 / kappa0, kappa0 = sqrt(3H/4)
// the first-order decay rate, about 62 d at H/d = 0.2) that the trough is still water to
// round-off: each crest is a solitary wave. Newton's method with the exact Jacobian,
// steps up in H from a small wave whose start is the first-order sech^2 profile.
//
// In the lab frame the wave travels in +x at c = Q / eta_N (the trough's fluid at rest):
// velocity (u + c, v); the pressure follows from Bernoulli's equation of the steady flow,
// p = R - y - (u^2 + v^2)/2.
#include <Eigen/Core>
#include <vector>

#include "isph/core/vec2.hpp"

namespace isph {

class StreamFunctionSolitaryWave {
 public:
  // ratio = H/d in (0, 0.8); modes N (0: the default, 80 up to H/d = 0.3, 120 to 0.5, 160
  // above: the surface conditions then hold to 5e-11 between the collocation points).
  // Throws std::runtime_error if Newton's method does not converge.
  explicit StreamFunctionSolitaryWave(double ratio, int modes = 0, double length_factor = 24.0);

  int modes() const { return n_; }
  double wavelength() const { return length_; }
  double celerity() const { return c_; }  // c / sqrt(g d)
  // Elevation above still water at x from the crest (0 beyond half a wavelength).
  double elevation(double x) const;
  // Lab-frame velocity and pressure at x from the crest, y above the bed (still water beyond
  // half a wavelength).
  Vec2 velocity(double x, double y) const;
  double pressure(double x, double y) const;
  // Residuals of the two surface conditions at any x (between the collocation points too):
  // psi(x, eta(x)) + Q and (u^2 + v^2)/2 + eta(x) - R.
  double kinematic_residual(double x) const;
  double dynamic_residual(double x) const;
  // Spread of the horizontal lab velocity over the trough's depth (0 for a solitary wave).
  double trough_velocity() const;

 private:
  Vec2 moving_velocity(double x, double y) const;
  double stream_function(double x, double y) const;
  double surface(double x) const;  // eta(x) above the bed, x in [0, L/2]
  // The equations' residuals at z for a crest `height` above the trough and, given jac, their
  // Jacobian; returns max |f|.
  double residual(const std::vector<double>& z, double height, std::vector<double>& f,
                  Eigen::MatrixXd* jac = nullptr) const;
  // Index of cos, sin(j m pi / N) in cos_, sin_.
  std::size_t cs_at(int m, int j) const {
    return static_cast<std::size_t>(m) * (static_cast<std::size_t>(n_) + 1) +
           static_cast<std::size_t>(j);
  }

  double length_, k_, c_ = 0.0, u_ = 0.0, q_ = 0.0, r_ = 0.0;
  int n_;
  std::vector<double> b_;          // B_1..B_N (b_[0] unused)
  std::vector<double> eta_;        // cosine coefficients of eta(x), 0..N
  std::vector<double> cos_, sin_;  // cos, sin(j m pi / N) at [m (N + 1) + j]
};

}  // namespace isph
