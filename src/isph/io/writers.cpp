#include "isph/io/writers.hpp"

#include <cstdint>
#include <fmt/format.h>
#include <sstream>
#include <stdexcept>

namespace isph {

namespace fs = std::filesystem;

void write_file_atomically(const fs::path& file, const std::string& content) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error(fmt::format("cannot write {}", tmp.string()));
    out << content;
    if (!out) throw std::runtime_error(fmt::format("cannot write {}", tmp.string()));
  }
  fs::rename(tmp, file);
}

namespace {

struct AppendedArray {
  std::string name;
  std::string type;
  int components;
  std::string bytes;
};

template <class T>
std::string raw_bytes(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

}  // namespace

void write_vtu(const fs::path& file, const Particles& p) {
  const std::size_t n = p.size();
  std::vector<double> points(3 * n), velocity(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    points[3 * i] = p.position[i].x;
    points[3 * i + 1] = p.position[i].y;
    points[3 * i + 2] = 0.0;
    velocity[3 * i] = p.velocity[i].x;
    velocity[3 * i + 1] = p.velocity[i].y;
    velocity[3 * i + 2] = 0.0;
  }
  std::vector<std::uint8_t> kind(n), surface(n), active(n), types(n, 1);
  std::vector<std::int64_t> connectivity(n), offsets(n);
  for (std::size_t i = 0; i < n; ++i) {
    kind[i] = static_cast<std::uint8_t>(p.kind[i]);
    surface[i] = p.free_surface[i];
    active[i] = p.active[i];
    connectivity[i] = static_cast<std::int64_t>(i);
    offsets[i] = static_cast<std::int64_t>(i + 1);
  }
  std::vector<AppendedArray> point_data = {
      {"velocity", "Float64", 3, raw_bytes(velocity)},
      {"pressure", "Float64", 1, raw_bytes(p.pressure)},
      {"density", "Float64", 1, raw_bytes(p.density)},
      {"kind", "UInt8", 1, raw_bytes(kind)},
      {"free_surface", "UInt8", 1, raw_bytes(surface)},
      {"active", "UInt8", 1, raw_bytes(active)},
      {"density_error", "Float64", 1, raw_bytes(p.density_error)},
      {"velocity_divergence", "Float64", 1, raw_bytes(p.velocity_divergence)},
      {"id", "Int32", 1, raw_bytes(p.id)},
  };
  AppendedArray pts{"Points", "Float64", 3, raw_bytes(points)};
  std::vector<AppendedArray> cells = {{"connectivity", "Int64", 1, raw_bytes(connectivity)},
                                      {"offsets", "Int64", 1, raw_bytes(offsets)},
                                      {"types", "UInt8", 1, raw_bytes(types)}};
  std::ostringstream xml;
  std::uint64_t offset = 0;
  auto array_tag = [&](const AppendedArray& a) {
    xml << fmt::format(
        "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" "
        "offset=\"{}\"/>\n",
        a.type, a.name, a.components, offset);
    offset += sizeof(std::uint64_t) + a.bytes.size();
  };
  xml << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n"
      << "  <UnstructuredGrid>\n"
      << fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", n, n)
      << "      <PointData Scalars=\"pressure\" Vectors=\"velocity\">\n";
  for (const auto& a : point_data) array_tag(a);
  xml << "      </PointData>\n      <Points>\n";
  array_tag(pts);
  xml << "      </Points>\n      <Cells>\n";
  for (const auto& a : cells) array_tag(a);
  xml << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _";
  auto append = [&](const AppendedArray& a) {
    const std::uint64_t size = a.bytes.size();
    xml.write(reinterpret_cast<const char*>(&size), sizeof size);
    xml << a.bytes;
  };
  for (const auto& a : point_data) append(a);
  append(pts);
  for (const auto& a : cells) append(a);
  xml << "\n  </AppendedData>\n</VTKFile>\n";
  write_file_atomically(file, xml.str());
}

RunWriter::RunWriter(const fs::path& dir, const Simulation& sim) : dir_(dir) {
  fs::create_directories(dir_);
  auto open = [&](std::ofstream& f, const std::string& name) {
    f.open(dir_ / name, std::ios::trunc);
    if (!f) throw std::runtime_error(fmt::format("cannot write {}", (dir_ / name).string()));
    f.precision(10);
  };
  open(diagnostics_, "diagnostics.csv");
  diagnostics_ << "time,step,dt,E_den,E_div,ppe_iterations,ppe_residual,kinetic_energy,front_x,"
                  "max_speed,ppe_unknowns,ppe_anchored,free_surface,escaped,wall_corrections,ppe_setup_s,ppe_solve_s\n";
  const Case& c = sim.config();
  if (!c.probes.empty()) {
    open(probes_, "probes.csv");
    probes_ << "time";
    for (const auto& p : c.probes) probes_ << "," << p.name;
    probes_ << "\n";
  }
  if (!c.force_gauges.empty()) {
    open(forces_, "forces.csv");
    forces_ << "time";
    for (const auto& g : c.force_gauges) forces_ << "," << g.name;
    forces_ << "\n";
  }
  if (!c.wave_gauges.empty()) {
    open(gauges_, "gauges.csv");
    gauges_ << "time";
    for (const auto& g : c.wave_gauges) gauges_ << "," << g.name;
    gauges_ << "\n" << sim.time();  // the initial surface
    for (double v : sim.wave_elevations()) gauges_ << ',' << v;
    gauges_ << '\n';
  }
}

void RunWriter::write_step(const Simulation& sim) {
  const StepDiagnostics& d = sim.diagnostics();
  diagnostics_ << d.time << ',' << d.step << ',' << d.dt << ',' << d.e_den << ',' << d.e_div << ','
               << d.ppe_iterations << ',' << d.ppe_residual << ',' << d.kinetic_energy << ','
               << d.front_x << ',' << d.max_speed << ',' << d.ppe_unknowns << ','
               << d.ppe_anchored << ',' << d.free_surface << ',' << d.escaped << ',' << d.wall_corrections << ','
               << d.ppe_setup_seconds << ',' << d.ppe_solve_seconds << '\n';
  if (probes_.is_open()) {
    probes_ << d.time;
    for (double v : sim.probe_pressures()) probes_ << ',' << v;
    probes_ << '\n';
  }
  if (forces_.is_open()) {
    forces_ << d.time;
    for (double v : sim.wall_forces()) forces_ << ',' << v;
    forces_ << '\n';
  }
  if (gauges_.is_open()) {
    gauges_ << d.time;
    for (double v : sim.wave_elevations()) gauges_ << ',' << v;
    gauges_ << '\n';
  }
}

void RunWriter::write_snapshot(const Simulation& sim) {
  const std::string name = fmt::format("particles_{:06d}.vtu", snapshots());
  write_vtu(dir_ / name, sim.particles());
  snapshot_files_.push_back(name);
  snapshot_times_.push_back(sim.time());
  write_pvd();
}

void RunWriter::write_pvd() const {
  std::ostringstream s;
  s << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (std::size_t i = 0; i < snapshot_files_.size(); ++i)
    s << fmt::format("    <DataSet timestep=\"{:.9g}\" file=\"{}\"/>\n", snapshot_times_[i],
                     snapshot_files_[i]);
  s << "  </Collection>\n</VTKFile>\n";
  write_file_atomically(dir_ / "particles.pvd", s.str());
}

void RunWriter::flush() {
  diagnostics_.flush();
  if (probes_.is_open()) probes_.flush();
  if (forces_.is_open()) forces_.flush();
  if (gauges_.is_open()) gauges_.flush();
}

}  // namespace isph
