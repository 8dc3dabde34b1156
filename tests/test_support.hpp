#pragma once
// Helpers shared by the tests: temporary folders, small cases built in code, running the
// `isph` binary and reading files back.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "isph/cases/case.hpp"
#include "isph/kernel/kernel.hpp"
#include "isph/neighbours/neighbour_list.hpp"
#include "isph/ppe/assembly.hpp"
#include "isph/sph/operators.hpp"

extern "C" char** environ;

namespace isph::test {

namespace fs = std::filesystem;

// A folder under the system temp directory, removed with everything in it at scope exit.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "isph_test_XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

inline std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
}

// Single-quotes an argument for /bin/sh.
inline std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// A CSV file without its timing columns (those whose header ends in "_s"), which alone may
// differ between two runs of the same case.
inline std::string without_timings(const fs::path& file) {
  std::stringstream in(read_text(file));
  std::string line, out;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    if (keep.empty())
      for (const auto& c : cells)
        keep.push_back(!(c.size() > 2 && c.compare(c.size() - 2, 2, "_s") == 0));
    for (std::size_t i = 0; i < cells.size(); ++i)
      if (i >= keep.size() || keep[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

// The data rows of a CSV file (its lines less the header).
inline long rows(const fs::path& csv) {
  const std::string text = read_text(csv);
  return static_cast<long>(std::count(text.begin(), text.end(), '\n')) - 1;
}

// Runs a command line (already quoted) with stdout and stderr captured in `scratch`.
inline CommandResult run_command(const std::string& command, const fs::path& scratch) {
  const fs::path out = scratch / "cmd_stdout.txt", err = scratch / "cmd_stderr.txt";
  const std::string line =
      command + " >" + shell_quote(out.string()) + " 2>" + shell_quote(err.string());
  const int status = std::system(line.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

// Runs the built `isph` binary with the given arguments (each quoted).
inline CommandResult run_isph(const std::vector<std::string>& args, const fs::path& scratch) {
  std::string command = shell_quote(ISPH_BINARY);
  for (const auto& a : args) {
    command += ' ';  // (appended piecewise: "x" + std::string&& trips GCC 12's -Wrestrict)
    command += shell_quote(a);
  }
  return run_command(command, scratch);
}

// `isph ARGS` in the background, stdout and stderr into `log`.
inline pid_t start_isph(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all = {ISPH_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, all[0].c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// The wait status of `pid`, killing it after `timeout` seconds (then the test fails).
inline int wait_for(pid_t pid, double timeout) {
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout) {
      ADD_FAILURE() << "isph did not end within " << timeout << " s";
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return status;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return status;
}

inline bool wait_until(const std::function<bool()>& condition, double timeout) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!condition()) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout)
      return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// Still water in an open tank: walls [0, width] x [0, wall_height] as one polyline (left
// wall down, bed, right wall up; fluid on its left side), water [0, width] x [0, depth].
inline Case still_water_case(double width, double depth, double dx, double wall_height) {
  Case c;
  c.name = "still_water_test";
  c.particles.spacing = dx;
  c.particles.h_over_spacing = 1.3;
  c.time.end = 1.0;
  c.boundary.dummy_layers = 2;
  c.fluid_blocks.push_back({{0.0, 0.0}, {width, depth}});
  WallSpec w;
  w.name = "tank";
  w.points = {{0.0, wall_height}, {0.0, 0.0}, {width, 0.0}, {width, wall_height}};
  w.fluid_side = FluidSide::left;
  c.walls.push_back(w);
  return c;
}

// The PPE of the first step of still water, as Simulation assembles it but with the density
// criterion for the free surface (rho < beta rho0; on the initial lattice both criteria flag
// the top row), u* = g dt for fluid particles (walls at rest) and the
// divergence source. With dt = 1e-3; the solution does not depend on it (source and u* scale
// alike). Fills the particles' densities and free-surface flags and the neighbour list.
inline void assemble_still_water_ppe(const Case& c, Particles& p, const Kernel& kernel,
                                     NeighbourList& nbr, PpeSystem& sys) {
  const double rho0 = c.fluid.rest_density;
  const double dt = 1e-3;
  nbr.build(p.position, p.active, p.n_rows(), kernel.support());
  KernelPairs pairs;
  pairs.build(nbr, kernel, p.position, p.mass, std::span<double>(p.density.data(), p.n_rows()));
  const double limit = c.ppe.free_surface_threshold * rho0;
  for (std::size_t a = 0; a < p.n_rows(); ++a) p.free_surface[a] = p.density[a] < limit;
  std::vector<Vec2> u_star(p.size());
  for (std::size_t a = 0; a < p.n_fluid; ++a) u_star[a] = dt * c.fluid.gravity;
  std::vector<double> div(p.n_rows()), source(p.n_rows());
  velocity_divergence(pairs, {p.position, p.mass, p.density}, u_star, div);
  for (std::size_t a = 0; a < p.n_rows(); ++a)
    source[a] = ppe_source(0.0, rho0, p.density[a], div[a], dt);
  const double eta = c.ppe.eta_over_h * kernel.smoothing_length();
  assemble_ppe({p, pairs, source, rho0, eta * eta, c.boundary.dummy_pressure, c.fluid.gravity},
               sys);
}

}  // namespace isph::test
