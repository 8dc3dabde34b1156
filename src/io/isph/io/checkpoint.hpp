#pragma once
// Checkpoints: the state of a run between two steps, written so that `isph run --resume DIR`
// continues it and ends with the same CSV files, bit for bit, as a run never stopped.
//
// A checkpoint file is binary: the magic "ISPHCKPT", a format version, the size of the
// whole file, then sections of counted arrays, and an FNV-1a checksum of everything before
// it. read_checkpoint() checks all of these and every count, so a damaged or cut file is an
// error that names it, never a wrong state.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "isph/core/errors.hpp"
#include "isph/solver/simulation.hpp"

namespace isph {

// The runner's bookkeeping at the checkpoint: what the output folder held and what comes next.
struct RunProgress {
  double next_snapshot_time = 0.0;
  double next_checkpoint_time = 0.0;  // simulated; only with time.checkpoint_interval > 0
  long last_snapshot_step = -1;
  std::vector<double> snapshot_times;  // the snapshots written so far, in order
  std::vector<std::string> snapshot_files;
  std::vector<std::string> csv_files;  // each CSV file's name and its size in bytes then
  std::vector<std::uint64_t> csv_bytes;
};

struct Checkpoint {
  // How the run was started (run.json records them too): the case file's absolute path and
  // the --set overrides in order, which --resume applies again before its own.
  std::string case_file;
  std::vector<std::string> overrides;
  std::string configuration;  // the resolved case (case_to_table) as TOML text
  SimulationState simulation;
  RunProgress progress;
};

// The two files a run alternates between, so that the older one survives a damaged newer one.
inline constexpr const char* kCheckpointFiles[] = {"checkpoint_A.bin", "checkpoint_B.bin"};
inline constexpr std::uint32_t kCheckpointVersion = 1;

// Written whole or not at all (write_file_atomically). Throws std::runtime_error naming it.
void write_checkpoint(const std::filesystem::path& file, const Checkpoint& c);
// Throws CheckpointError naming the file and what is wrong.
Checkpoint read_checkpoint(const std::filesystem::path& file);

}  // namespace isph
