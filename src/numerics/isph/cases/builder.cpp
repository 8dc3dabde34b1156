#include "isph/cases/builder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "isph/cases/exact_solutions.hpp"
#include "isph/cases/solitary_wave.hpp"
#include "isph/kernel/kernel.hpp"

namespace isph {

std::vector<Vec2> block_lattice(const FluidBlock& block, double dx) {
  const long nx = std::lround((block.max.x - block.min.x) / dx);
  const long ny = std::lround((block.max.y - block.min.y) / dx);
  std::vector<Vec2> out;
  out.reserve(static_cast<std::size_t>(std::max(0L, nx) * std::max(0L, ny)));
  for (long j = 0; j < ny; ++j)
    for (long i = 0; i < nx; ++i)
      out.push_back({block.min.x + (static_cast<double>(i) + 0.5) * dx,
                     block.min.y + (static_cast<double>(j) + 0.5) * dx});
  return out;
}

bool point_in_polygon(const std::vector<Vec2>& poly, Vec2 p) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 a = poly[i], b = poly[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x)
      inside = !inside;
  }
  return inside;
}

std::vector<Vec2> polygon_lattice(const FluidPolygon& polygon, double dx) {
  Vec2 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
  Vec2 hi = -lo;
  for (Vec2 p : polygon.points) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  }
  std::vector<Vec2> out;
  for (Vec2 p : block_lattice({lo, hi}, dx))
    if (point_in_polygon(polygon.points, p)) out.push_back(p);
  return out;
}

namespace {

// A lattice point is kept when it lies on the fluid side of its nearest wall segment, at
// least dx/2 from every wall (the distance of the lattice from the wall line), and inside
// the walls' bounding box.
bool inside_walls(const std::vector<WallSegment>& segments, Vec2 p, double dx, Vec2 lo, Vec2 hi) {
  if (segments.empty()) return true;
  if (p.x < lo.x || p.x > hi.x || p.y < lo.y) return false;
  const NearestSegment nearest = nearest_segment(segments, p);
  return nearest.distance >= 0.5 * dx * (1.0 - 1e-9) &&
         signed_distance_to_segment(segments[static_cast<std::size_t>(nearest.index)], p) > 0.0;
}

}  // namespace

BuiltCase build_case(const Case& c) {
  BuiltCase out;
  const double dx = c.particles.spacing;
  out.segments = wall_segments(c.walls);
  Vec2 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
  Vec2 hi = -lo;
  for (const auto& s : out.segments)
    for (Vec2 p : {s.a, s.b}) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
    }

  std::vector<Vec2> fluid;
  std::optional<SolitaryWave> wave;
  if (c.solitary_wave) wave.emplace(*c.solitary_wave, norm(c.fluid.gravity));
  auto add_region = [&](const std::vector<Vec2>& region, const std::string& key) {
    // [initial.solitary_wave]: with layout = "lattice" the region is cut at, or extended up
    // to, the wave surface before the wall filter; with "lagrangian" the filtered still-water
    // lattice is moved with the wave after it (the moved points keep the lattice's clearance
    // from the walls only approximately, and are not filtered again).
    const bool lagrangian = wave && wave->layout() == SolitaryLayout::lagrangian;
    const std::vector<Vec2> lattice =
        wave && !lagrangian ? apply_solitary_wave(*wave, region, dx) : region;
    std::vector<Vec2> kept;
    for (Vec2 p : lattice) {
      // [initial.elliptic_drop]: the region is cut to the disc.
      if (c.elliptic_drop &&
          norm(p - c.elliptic_drop->centre) >= c.elliptic_drop->radius * (1.0 - 1e-12))
        continue;
      if (c.domain.has_box() && !(p.x > c.domain.min[0] && p.x < c.domain.max[0] &&
                                  p.y > c.domain.min[1] && p.y < c.domain.max[1]))
        throw GeometryError(key, fmt::format("{} reaches outside the domain box [domain] min, max "
                                             "(fluid particle at [{:.6g}, {:.6g}])",
                                             key, p.x, p.y));
      if (inside_walls(out.segments, p, dx, lo, hi))
        kept.push_back(p);
      else
        ++out.fluid_dropped_near_walls;
    }
    if (kept.empty())
      throw GeometryError(key, fmt::format("{} holds no fluid particle inside the walls", key));
    if (lagrangian) kept = apply_solitary_wave(*wave, kept, dx);
    fluid.insert(fluid.end(), kept.begin(), kept.end());
    out.fluid_per_region.push_back(static_cast<long>(kept.size()));
  };
  for (std::size_t i = 0; i < c.fluid_blocks.size(); ++i)
    add_region(block_lattice(c.fluid_blocks[i], dx), fmt::format("fluid_block[{}]", i));
  for (std::size_t i = 0; i < c.fluid_polygons.size(); ++i)
    add_region(polygon_lattice(c.fluid_polygons[i], dx), fmt::format("fluid_polygon[{}]", i));

  const double ds = dx * c.boundary.spacing_ratio;
  const BoundarySet bset =
      build_boundary(out.segments, c.walls, ds, c.boundary.dummy_layers, c.boundary.wall_offset);

  Particles& p = out.particles;
  p.n_fluid = fluid.size();
  p.n_wall = bset.wall_position.size();
  p.n_dummy = bset.dummy_position.size();
  p.resize(p.n_fluid + p.n_wall + p.n_dummy);
  for (std::size_t i = 0; i < p.n_fluid; ++i) {
    p.position[i] = fluid[i];
    p.kind[i] = Kind::fluid;
    if (wave) {
      p.velocity[i] = wave->velocity(fluid[i]);
      if (auto pi = wave->pressure(fluid[i], c.fluid.rest_density)) p.pressure[i] = *pi;
    }
  }
  if (c.taylor_green) {  // [domain] is periodic in x and y with a square period (case_reader)
    const TaylorGreenVortex tg{c.taylor_green->speed,
                               c.domain.periodic_x[1] - c.domain.periodic_x[0],
                               c.fluid.viscosity,
                               c.fluid.rest_density,
                               {c.domain.periodic_x[0], c.domain.periodic_y[0]}};
    for (std::size_t i = 0; i < p.n_fluid; ++i) {
      p.velocity[i] = tg.velocity(fluid[i], 0.0);
      p.pressure[i] = tg.pressure(fluid[i], 0.0);
    }
  }
  if (c.elliptic_drop) {
    const EllipticDropSpec& d = *c.elliptic_drop;
    const double rho0 = c.fluid.rest_density;
    for (std::size_t i = 0; i < p.n_fluid; ++i) {
      const Vec2 r = fluid[i] - d.centre;
      p.velocity[i] = {-d.a0 * r.x, d.a0 * r.y};
      p.pressure[i] = 0.5 * rho0 * d.a0 * d.a0 * (d.radius * d.radius - norm2(r));
    }
  }
  for (std::size_t i = 0; i < p.n_wall; ++i) {
    const std::size_t k = p.first_wall() + i;
    p.position[k] = bset.wall_position[i];
    p.kind[k] = Kind::wall;
    p.wall_normal[k] = bset.wall_normal[i];
    p.segment[k] = bset.wall_segment[i];
    p.wall_length[k] = bset.wall_length[i];
    if (bset.wall_segment[i] >= 0)  // a sliding wall's velocity; corner particles stay at rest
      p.velocity[k] =
          c.walls[static_cast<std::size_t>(
                      out.segments[static_cast<std::size_t>(bset.wall_segment[i])].wall)]
              .velocity;
  }
  for (std::size_t i = 0; i < p.n_dummy; ++i) {
    const std::size_t k = p.first_dummy() + i;
    p.position[k] = bset.dummy_position[i];
    p.kind[k] = Kind::dummy;
    p.wall_normal[k] = bset.dummy_normal[i];
    p.segment[k] = bset.dummy_segment[i];
    p.owner[k] = static_cast<int>(p.first_wall()) + bset.dummy_owner[i];
    p.velocity[k] = p.velocity[static_cast<std::size_t>(p.owner[k])];
  }

  // Mass: each particle stands for the square of its own spacing, scaled so that an
  // interior particle of the initial lattice sums to exactly rho0 (Eq. 16) instead of
  // carrying the lattice bias of the kernel.
  const Kernel kernel = c.kernel();
  auto lattice_sum = [&](double spacing) {
    double sum = 0.0;
    const int n = static_cast<int>(std::ceil(kernel.support() / spacing)) + 1;
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j) sum += kernel.value(spacing * std::hypot(i, j));
    return sum;
  };
  const double rho0 = c.fluid.rest_density;
  const double fluid_mass = rho0 / lattice_sum(dx);
  const double boundary_mass = fluid_mass * (ds * ds) / (dx * dx);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.mass[i] = p.kind[i] == Kind::fluid ? fluid_mass : boundary_mass;
    p.density[i] = rho0;
  }
  return out;
}

}  // namespace isph
