#pragma once
// What `isph check`, `isph run` and `isph study` do with a case before they write anything:
// read and validate it, estimate the particles and the memory of a run and refuse what will
// not fit, then build the particles (geometry errors become input errors naming the key and
// the line). Every refusal is an InputError (exit code 2).
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "isph/cases/case.hpp"
#include "isph/io/case_file.hpp"
#include "isph/solver/simulation.hpp"

namespace isph {

// Peak memory of a run per particle (fluid, wall and dummy alike), and what a run needs
// whatever its size. Measured with /usr/bin/time -v (maximum resident set size) on `isph
// run cases/dambreak_lee2011.toml --set time.max_steps=5`, one thread, solver auto (hypre
// from 1500 unknowns):
//   particles    peak RSS (no snapshots)   with snapshots
//      16,676      38.7 MB
//      58,916      92.3 MB
//     220,196     342.2 MB                  412.0 MB
//     849,956    1299.3 MB
// that is 1.52-1.55 kB per particle from 59k particles up, plus 0.32 kB for writing a
// snapshot (the VTU is assembled in memory); Eigen's solver needs less (226 MB at 220k).
// 2000 bytes per particle covers the largest of these with a margin.
inline constexpr double kRunBytesPerParticle = 2000.0;
inline constexpr double kRunBaseBytes = 100e6;

// What building and running a case will take, from its geometry alone (no particle is
// made). Counts are doubles: a mistaken geometry can give counts beyond any integer type.
struct ResourceEstimate {
  double fluid = 0.0;            // fluid regions' areas / dx^2 (plus a solitary wave's volume)
  double boundary = 0.0;         // wall and dummy: per segment round(L / ds) x (1 + layers)
  double lattice_points = 0.0;   // points the builder visits (polygons: their bounding boxes)
  double neighbour_cells = 0.0;  // cells of the neighbour grid over the domain
  double bytes = 0.0;            // peak memory of a run
  double particles() const { return fluid + boundary; }
};

ResourceEstimate estimate_resources(const Case& c);

// Memory this process can still use without swapping: MemAvailable of /proc/meminfo,
// lowered to what a cgroup memory limit leaves (v2 memory.max, v1 memory.limit_in_bytes) and
// to what an address-space limit (ulimit -v) leaves; without /proc/meminfo, sysconf's
// available physical pages.
double available_memory_bytes();

// "1.5 GB", "320 MB".
std::string format_bytes(double bytes);

struct PreparedCase {
  CaseFile config;
  ResourceEstimate estimate;
  double available_bytes = 0.0;
  std::unique_ptr<Simulation> simulation;  // particles built; solver helpers not started
};

// Reads `file` with `overrides`, refuses a case whose estimate exceeds `memory_bytes`
// (negative: available_memory_bytes()) or the limits of the particle and neighbour-cell
// indices, and builds it. Throws InputError.
PreparedCase prepare_case(const std::string& file, const std::vector<std::string>& overrides,
                          double memory_bytes = -1.0);

// The same for the text of a case file held in memory (read_case_text), `source` naming it.
PreparedCase prepare_case_text(std::string_view text, const std::string& source,
                               const std::vector<std::string>& overrides,
                               double memory_bytes = -1.0);

}  // namespace isph
