#pragma once
// Runs a case to its end, writing every output; the CLI and the tests both use it.
#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include "isph/io/case_file.hpp"
#include "isph/io/checkpoint.hpp"
#include "isph/solver/simulation.hpp"

namespace isph {

struct RunOptions {
  bool progress = false;  // a progress line on stderr (the CLI sets it on a terminal)
  bool snapshots = true;
  bool overwrite = false;  // replace an earlier run in the folder instead of refusing
  // Polled between steps: non-zero (the signal number) ends the run cleanly after the step.
  const std::atomic<int>* stop = nullptr;
  // The --set overrides the case was read with, recorded in run.json and the checkpoints.
  std::vector<std::string> overrides;
  // Wall-clock seconds between checkpoints (besides time.checkpoint_interval and the one
  // written when the run ends or is stopped).
  double checkpoint_wall_seconds = 300.0;
  // Resuming: the checkpoint's bookkeeping (the simulation is already restored) and the
  // checkpoint file to write next (an index into kCheckpointFiles: not the one resumed from).
  const RunProgress* resume = nullptr;
  int checkpoint_slot = 0;
  // Unless OMP_NUM_THREADS is set: the thread count follows the particles and the other jobs
  // on the machine, re-chosen between steps (isph/io/threads.hpp). The CLI sets it.
  bool follow_load = false;
};

// How a run ended; the word run.json records in "status" ("running" while it goes on).
enum class RunStatus { completed, failed, interrupted };
const char* to_string(RunStatus s);

struct RunSummary {
  RunStatus status = RunStatus::completed;
  std::string error;    // the failure when failed
  int stop_signal = 0;  // the signal when interrupted
  long steps = 0;
  double simulated_time = 0.0;
  double wall_seconds = 0.0;
  std::vector<std::string> overrides;  // as given (RunOptions)
  long resumed_at_step = -1;           // the checkpoint's step when resumed
  bool threads_follow_load = false;    // RunOptions::follow_load, without OMP_NUM_THREADS
};

// Runs `sim`, a freshly built case `c` (prepare_case), writing into `out`. Refuses, with an
// InputError and before writing anything, a folder that holds an earlier run unless
// options.overwrite (prepare_output_folder). run.json is written first with "status":
// "running" and rewritten at the end. When the run fails (exit code 3 in the CLI) or is
// stopped, the last good state is written as the final snapshot and run.json records why.
// Checkpoints are written every time.checkpoint_interval simulated seconds, every
// options.checkpoint_wall_seconds, and when the run completes or is stopped; with
// options.resume, the run continues the outputs in `out` from its checkpoint instead.
RunSummary run_case(const CaseFile& c, Simulation& sim, const std::filesystem::path& out,
                    const RunOptions& options);

}  // namespace isph
