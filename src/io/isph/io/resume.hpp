#pragma once
// `isph run --resume DIR`: the run in DIR, rebuilt from its newest readable checkpoint.
#include <toml++/toml.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "isph/io/case_file.hpp"
#include "isph/io/checkpoint.hpp"
#include "isph/solver/simulation.hpp"

namespace isph {

struct ResumedRun {
  Checkpoint checkpoint;                   // the one resumed from (its simulation state moved out)
  std::filesystem::path file;              // and its file
  int next_slot = 0;                       // the checkpoint file to write next: the other one
  std::vector<std::string> overrides;      // the original overrides, then those of --resume
  CaseFile config;                         // the case file read with them
  std::unique_ptr<Simulation> simulation;  // restored; solver helpers not started
};

// Reads the checkpoints in `dir`, newest first (a damaged one is reported on stderr, naming
// the file, and the older one is tried), re-reads the case file with the recorded overrides
// followed by `extra_overrides`, refuses a resolved configuration that differs from the
// checkpoint's in any key but time.end and time.max_steps (they only say when to stop), and
// restores the simulation. Throws InputError (exit code 2) when there is no usable checkpoint
// or the case differs.
ResumedRun prepare_resume(const std::filesystem::path& dir,
                          const std::vector<std::string>& extra_overrides);

// The pid of a live isph process that `json` (a run.json or study.json) says is running the
// folder now, or 0: two runs writing one folder would interleave their rows. A pid that is
// not isph (reused) or a zombie does not count.
long live_run(const std::filesystem::path& json);

// The dotted keys whose values differ between two resolved configurations (case_to_table),
// each as "key: was A, now B"; arrays of tables are compared whole, under their own key. A key
// added after `was` was saved counts as unchanged at the value that does what older runs did
// (the table kAddedKeys in resume.cpp).
std::vector<std::string> changed_keys(const toml::table& was, const toml::table& now,
                                      const std::string& prefix = "");

}  // namespace isph
