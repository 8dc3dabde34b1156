#pragma once
// Output files of a run: diagnostics.csv, probes.csv, forces.csv, gauges.csv (surface height
// y in m per [[wave_gauge]], with a first row at the initial time), particles_NNNNNN.vtu with
// particles.pvd, and run.json. Only this layer touches the output folder.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "isph/solver/simulation.hpp"

namespace isph {

// VTK XML unstructured grid of particles (binary, appended raw data).
void write_vtu(const std::filesystem::path& file, const Particles& p);

class RunWriter {
 public:
  // Creates the folder and opens the CSV files (truncating this run's own files only).
  RunWriter(const std::filesystem::path& dir, const Simulation& sim);

  void write_step(const Simulation& sim);
  void write_snapshot(const Simulation& sim);
  void flush();
  const std::filesystem::path& dir() const { return dir_; }
  int snapshots() const { return static_cast<int>(snapshot_times_.size()); }

 private:
  void write_pvd() const;

  std::filesystem::path dir_;
  std::ofstream diagnostics_, probes_, forces_, gauges_;
  std::vector<double> snapshot_times_;
  std::vector<std::string> snapshot_files_;
};

// Writes a file by writing a temporary beside it and renaming, so readers never see half.
void write_file_atomically(const std::filesystem::path& file, const std::string& content);

}  // namespace isph
