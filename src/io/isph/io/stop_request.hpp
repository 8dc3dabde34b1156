#pragma once
// SIGINT and SIGTERM as a request to stop cleanly. The first one only sets a flag: a run
// ends its current step, flushes and closes every output, records "interrupted" in run.json
// and the program exits with 128 + the signal (130, 143). A second one ends the program at
// once with the same code, after passing the signal on to the child processes registered
// here (the runs of `isph study`).
#include <sys/types.h>

#include <atomic>

namespace isph {

void install_stop_handlers();

// 0, or the signal (SIGINT, SIGTERM) that asked for a stop. A run polls it between steps.
const std::atomic<int>& stop_request();

// Children that a second signal is passed on to (at most 256 at a time).
void add_stop_child(pid_t pid);
void remove_stop_child(pid_t pid);

}  // namespace isph
