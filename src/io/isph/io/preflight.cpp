#include "isph/io/preflight.hpp"

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <fstream>
#include <limits>
#include <new>
#include <numbers>
#include <sstream>

#include "isph/cases/builder.hpp"
#include "isph/io/case_reader.hpp"

namespace isph {

namespace {

// The neighbour search radius over h: the kernel support 2h plus the Verlet skin 0.3h of
// solver/simulation.cpp (kSkinOverH).
constexpr double kNeighbourRadiusOverH = 2.3;

// The largest value an int index can take: particle ids, neighbour indices and the cell
// index of the neighbour grid are ints.
constexpr double kIntLimit = static_cast<double>(INT_MAX);

struct Box {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0;
  double x1 = -x0, y1 = -x0;
  void add(Vec2 p) {
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
};

// A number read from a file in /proc or /sys, or -1.
double read_number(const char* file, const char* label = nullptr) {
  std::ifstream in(file);
  if (!in) return -1.0;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    if (label) {
      std::string key;
      s >> key;
      if (key != label) continue;
    }
    double v = 0.0;
    if (s >> v) return v;
    return -1.0;  // "max": no limit
  }
  return -1.0;
}

}  // namespace

ResourceEstimate estimate_resources(const Case& c) {
  ResourceEstimate e;
  const double dx = c.particles.spacing;
  const double ds = dx * c.boundary.spacing_ratio;
  const double layers = c.boundary.dummy_layers;
  Box box;
  for (const auto& b : c.fluid_blocks) {
    const double n =
        std::max(0.0, (b.max.x - b.min.x) / dx) * std::max(0.0, (b.max.y - b.min.y) / dx);
    e.fluid += n;
    e.lattice_points += n;
    box.add(b.min);
    box.add(b.max);
  }
  for (const auto& poly : c.fluid_polygons) {
    Box pb;
    double twice_area = 0.0;
    for (std::size_t i = 0; i < poly.points.size(); ++i) {
      twice_area += cross(poly.points[i], poly.points[(i + 1) % poly.points.size()]);
      pb.add(poly.points[i]);
    }
    e.fluid += 0.5 * std::abs(twice_area) / (dx * dx);
    e.lattice_points += (pb.width() / dx + 1.0) * (pb.height() / dx + 1.0);
    box.add({pb.x0, pb.y0});
    box.add({pb.x1, pb.y1});
  }
  if (c.solitary_wave) {
    // The wave's volume above still water, 2H/k per unit width, k = sqrt(3H / (4 d^3)).
    const auto& w = *c.solitary_wave;
    const double k = std::sqrt(3.0 * w.height / (4.0 * w.depth * w.depth * w.depth));
    e.fluid += 2.0 * w.height / k / (dx * dx);
    box.y1 = std::max(box.y1, w.still_water_level + w.height);
  }
  if (c.elliptic_drop) {  // the regions are cut to the disc
    const double r = c.elliptic_drop->radius;
    e.fluid = std::min(e.fluid, std::numbers::pi * r * r / (dx * dx));
  }
  if (c.domain.has_box()) {
    box.add({c.domain.min[0], c.domain.min[1]});
    box.add({c.domain.max[0], c.domain.max[1]});
  }
  for (const auto& wall : c.walls) {
    for (std::size_t i = 0; i + 1 < wall.points.size(); ++i) {
      const double length = norm(wall.points[i + 1] - wall.points[i]);
      if (length > 0.0) e.boundary += std::max(1.0, std::round(length / ds)) * (1.0 + layers);
      // A corner filled with dummies: at most a (layers + 1)^2 block or fan.
      if (i > 0) e.boundary += (layers + 1.0) * (layers + 1.0);
    }
    for (Vec2 p : wall.points) box.add(p);
  }
  // The neighbour grid covers the particles, which stay in the domain: the particles'
  // bounding box with a margin of 4h (escaped particles beyond it are deactivated), plus the
  // dummy layers behind the wall lines.
  const double h = c.smoothing_length();
  const double radius = kNeighbourRadiusOverH * h;
  const double margin = 2.0 * (4.0 * h + (layers + 1.0) * ds);
  e.neighbour_cells =
      ((box.width() + margin) / radius + 1.0) * ((box.height() + margin) / radius + 1.0);
  // The builder's lattice points (16 bytes each, twice: the lattice and the points kept) and
  // the grid's two int arrays per cell come on top of the per-particle figure.
  e.bytes = kRunBaseBytes + kRunBytesPerParticle * e.particles() + 32.0 * e.lattice_points +
            8.0 * e.neighbour_cells;
  return e;
}

double available_memory_bytes() {
  double available = read_number("/proc/meminfo", "MemAvailable:");
  if (available >= 0.0) {
    available *= 1024.0;  // kB
  } else {
    const long pages = sysconf(_SC_AVPHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    available = pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page)
                                      : std::numeric_limits<double>::infinity();
  }
  // A container's memory limit (cgroup v2, then v1); "max" or a huge v1 value is no limit.
  const double limit2 = read_number("/sys/fs/cgroup/memory.max");
  const double used2 = read_number("/sys/fs/cgroup/memory.current");
  if (limit2 > 0.0 && used2 >= 0.0) available = std::min(available, std::max(0.0, limit2 - used2));
  const double limit1 = read_number("/sys/fs/cgroup/memory/memory.limit_in_bytes");
  const double used1 = read_number("/sys/fs/cgroup/memory/memory.usage_in_bytes");
  if (limit1 > 0.0 && limit1 < 1e18 && used1 >= 0.0)
    available = std::min(available, std::max(0.0, limit1 - used1));
  // An address-space limit (ulimit -v) of this process, less what it maps already.
  rlimit limit{};
  if (getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
    const double mapped =
        read_number("/proc/self/statm") * static_cast<double>(sysconf(_SC_PAGESIZE));
    available = std::min(
        available, std::max(0.0, static_cast<double>(limit.rlim_cur) - std::max(0.0, mapped)));
  }
  return available;
}

std::string format_bytes(double bytes) {
  if (!std::isfinite(bytes)) return "an unbounded amount";
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (bytes >= 1000.0 && u < 6) {
    bytes /= 1000.0;
    ++u;
  }
  if (bytes >= 1000.0) return fmt::format("{:.3g} {}", bytes, units[u]);
  return fmt::format("{:.{}f} {}", bytes, bytes < 10.0 && u > 0 ? 1 : 0, units[u]);
}

namespace {

PreparedCase prepare(CaseFile config, const std::string& file,
                     const std::vector<std::string>& overrides, double memory_bytes,
                     std::optional<std::string_view> text) {
  PreparedCase prepared;
  prepared.config = std::move(config);
  const Case& c = prepared.config;
  const ResourceEstimate& e = prepared.estimate = estimate_resources(c);
  prepared.available_bytes = memory_bytes >= 0.0 ? memory_bytes : available_memory_bytes();

  // Every comparison is written so that NaN (a geometry whose size overflowed) refuses.
  auto refuse = [&](const std::string& why) -> void {
    throw key_error(file, overrides, "particles.spacing",
                    fmt::format("{} Use a larger particles.spacing (or a smaller geometry).", why),
                    text);
  };
  if (!(e.neighbour_cells <= kIntLimit))
    refuse(fmt::format(
        "at {} m (h = {:.3g} m) the neighbour grid over the domain would have {:.3g} cells: more "
        "than the {} its indices can number (the walls and fluid regions span too large an area "
        "for this spacing).",
        c.particles.spacing, c.smoothing_length(), e.neighbour_cells, INT_MAX));
  if (!(e.bytes <= prepared.available_bytes)) {
    const double grid_bytes = 8.0 * e.neighbour_cells;
    refuse(fmt::format(
        "at {} m the case has about {:.3g} particles ({:.3g} fluid, {:.3g} wall and dummy), "
        "which need about {} of memory ({} per particle{}); {} is available.",
        c.particles.spacing, e.particles(), e.fluid, e.boundary, format_bytes(e.bytes),
        format_bytes(kRunBytesPerParticle),
        grid_bytes > 0.25 * e.bytes
            ? fmt::format(", and {} for the {:.3g} cells of the neighbour grid over the domain",
                          format_bytes(grid_bytes), e.neighbour_cells)
            : "",
        format_bytes(prepared.available_bytes)));
  }

  if (!(e.particles() <= kIntLimit))
    refuse(fmt::format(
        "at {} m the case would have {:.3g} particles ({:.3g} fluid, {:.3g} wall and dummy): "
        "more than the {} that particle indices can number.",
        c.particles.spacing, e.particles(), e.fluid, e.boundary, INT_MAX));
  try {
    prepared.simulation = std::make_unique<Simulation>(c);
  } catch (const GeometryError& g) {
    throw key_error(file, overrides, g.key, g.what(), text);
  } catch (const std::bad_alloc&) {
    refuse(
        fmt::format("building the particles ran out of memory (estimated {} for about "
                    "{:.3g} particles; {} available).",
                    format_bytes(e.bytes), e.particles(), format_bytes(prepared.available_bytes)));
  }
  return prepared;
}

}  // namespace

PreparedCase prepare_case(const std::string& file, const std::vector<std::string>& overrides,
                          double memory_bytes) {
  return prepare(read_case(file, overrides), file, overrides, memory_bytes, std::nullopt);
}

PreparedCase prepare_case_text(std::string_view text, const std::string& source,
                               const std::vector<std::string>& overrides, double memory_bytes) {
  return prepare(read_case_text(text, source, overrides), source, overrides, memory_bytes, text);
}

}  // namespace isph
