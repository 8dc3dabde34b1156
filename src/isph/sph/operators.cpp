#include "isph/sph/operators.hpp"

namespace isph {

void summation_density(const NeighbourList& nbr, const CubicSpline& kernel,
                       std::span<const Vec2> position, std::span<const double> mass,
                       std::span<double> out) {
  const std::size_t n = std::min(nbr.n_rows(), out.size());
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    double rho = 0.0;
    for (int b : nbr.of(a)) rho += mass[b] * kernel.value(norm(position[a] - position[b]));
    out[a] = rho;
  }
}

void velocity_divergence(const NeighbourList& nbr, const CubicSpline& kernel, SphFields f,
                         std::span<const Vec2> velocity, std::span<double> out) {
  const std::size_t n = std::min(nbr.n_rows(), out.size());
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    double sum = 0.0;
    for (int b : nbr.of(a)) {
      const Vec2 r_ab = f.position[a] - f.position[b];
      sum += f.mass[b] * dot(velocity[a] - velocity[b], kernel.gradient(r_ab, norm(r_ab)));
    }
    out[a] = f.density[a] > 0.0 ? -sum / f.density[a] : 0.0;
  }
}

void viscous_acceleration(const NeighbourList& nbr, const CubicSpline& kernel, SphFields f,
                          std::span<const Vec2> velocity, double viscosity, double eta2,
                          std::span<Vec2> out) {
  const std::size_t n = std::min(nbr.n_rows(), out.size());
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    Vec2 acc;
    for (int b : nbr.of(a)) {
      const Vec2 r_ab = f.position[a] - f.position[b];
      const double r = norm(r_ab);
      const double c = f.mass[b] * 4.0 * viscosity / (f.density[a] + f.density[b]) *
                       dot(r_ab, kernel.gradient(r_ab, r)) / (r * r + eta2);
      acc += c * (velocity[a] - velocity[b]);
    }
    out[a] = acc;
  }
}

void pressure_gradient(const NeighbourList& nbr, const CubicSpline& kernel, SphFields f,
                       std::span<const double> pressure, std::span<Vec2> out) {
  const std::size_t n = std::min(nbr.n_rows(), out.size());
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    const double pa = pressure[a] / (f.density[a] * f.density[a]);
    Vec2 g;
    for (int b : nbr.of(a)) {
      const Vec2 r_ab = f.position[a] - f.position[b];
      const double pb = pressure[b] / (f.density[b] * f.density[b]);
      g += f.mass[b] * (pa + pb) * kernel.gradient(r_ab, norm(r_ab));
    }
    out[a] = g;
  }
}

void position_divergence(const NeighbourList& nbr, const CubicSpline& kernel, SphFields f,
                         std::span<double> out) {
  const std::size_t n = std::min(nbr.n_rows(), out.size());
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    double sum = 0.0;
    for (int b : nbr.of(a)) {
      const Vec2 r_ab = f.position[a] - f.position[b];
      sum += f.mass[b] / f.density[b] * dot(r_ab, kernel.gradient(r_ab, norm(r_ab)));
    }
    out[a] = -sum;
  }
}

void pressure_laplacian(const NeighbourList& nbr, const CubicSpline& kernel, SphFields f,
                        std::span<const double> pressure, double eta2, std::span<double> out) {
  const std::size_t n = std::min(nbr.n_rows(), out.size());
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    double sum = 0.0;
    for (int b : nbr.of(a)) {
      const Vec2 r_ab = f.position[a] - f.position[b];
      const double r = norm(r_ab);
      if (r <= 0.0) continue;
      sum += laplacian_coefficient(kernel, r_ab, r, f.mass[b], f.density[a], f.density[b], eta2) *
             (pressure[a] - pressure[b]);
    }
    out[a] = sum;
  }
}

}  // namespace isph
