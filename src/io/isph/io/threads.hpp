// The OpenMP thread count of a run when the user has not set OMP_NUM_THREADS: no more threads
// than the cores other jobs leave free, and none for fewer than kParticlesPerThread particles
// each, re-chosen between steps as the load changes (docs/performance.md, "Busy machine").
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace isph {

// Below this many particles per thread a second thread costs more than it gains, idle or busy.
inline constexpr long kParticlesPerThread = 10000;

// True when the user chose the thread count (OMP_NUM_THREADS set and not empty).
inline bool threads_set_by_user() {
  const char* v = std::getenv("OMP_NUM_THREADS");
  return v != nullptr && *v != '\0';
}

// Runnable tasks on the machine other than this process's threads: the running count of
// /proc/loadavg less this process's threads in state R. -1 when /proc cannot be read.
inline int other_runnable_tasks() {
  std::ifstream loadavg("/proc/loadavg");
  double avg1 = 0, avg5 = 0, avg15 = 0;
  int running = 0;
  if (!(loadavg >> avg1 >> avg5 >> avg15 >> running)) return -1;
  int ours = 0;
  std::error_code ec;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    std::ifstream stat(task.path() / "stat");
    std::string line;
    std::getline(stat, line);
    const auto paren = line.rfind(')');  // "pid (name) S ...": the name may hold spaces
    if (paren != std::string::npos && paren + 2 < line.size() && line[paren + 2] == 'R') ++ours;
  }
  return std::max(0, running - ours);
}

// The threads for `particles` particles on `cores` cores with `others` runnable tasks of other
// jobs: one per free core, at most one per kParticlesPerThread particles, at least one.
inline int choose_threads(long particles, int cores, double others) {
  const int free_cores = cores - static_cast<int>(others + 0.5);
  const long by_work = particles / kParticlesPerThread;
  return static_cast<int>(std::clamp<long>(std::min<long>(free_cores, by_work), 1, cores));
}

// Calls choose_threads between steps: the load is sampled at most every 50 ms and the thread
// count set from the mean of the last 0.5 s of samples. Does nothing when the user set
// OMP_NUM_THREADS or without OpenMP.
class ThreadGovernor {
 public:
  explicit ThreadGovernor(long particles) : particles_(particles) {
#ifdef _OPENMP
    active_ = !threads_set_by_user();
    cores_ = omp_get_num_procs();
#endif
    if (!active_) return;
    // The first choice, before the first step, from a few samples 2 ms apart.
    for (int i = 0; i < 5; ++i) {
      sample();
      if (i < 4) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    decide();
  }

  void between_steps() {
    if (!active_) return;
    const auto now = Clock::now();
    if (now - last_sample_ >= std::chrono::milliseconds(50)) sample();
    if (now - last_decision_ >= std::chrono::milliseconds(500) && samples_ > 0) decide();
  }

  bool automatic() const { return active_; }

 private:
  using Clock = std::chrono::steady_clock;
  void sample() {
    last_sample_ = Clock::now();
    const int n = other_runnable_tasks();
    if (n < 0) return;
    sum_ += n;
    ++samples_;
  }
  void decide() {
    last_decision_ = Clock::now();
    if (samples_ == 0) return;
#ifdef _OPENMP
    omp_set_num_threads(choose_threads(particles_, cores_, sum_ / samples_));
#endif
    sum_ = 0;
    samples_ = 0;
  }

  long particles_;
  bool active_ = false;
  int cores_ = 1;
  double sum_ = 0;
  int samples_ = 0;
  Clock::time_point last_sample_{}, last_decision_{};
};

}  // namespace isph
