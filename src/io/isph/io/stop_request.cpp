#include "isph/io/stop_request.hpp"

#include <unistd.h>

#include <csignal>

namespace isph {

namespace {

std::atomic<int> g_stop{0};

// Read by the signal handler: plain lock-free atomics, no allocation.
constexpr int kMaxChildren = 256;
std::atomic<pid_t> g_children[kMaxChildren];

static_assert(std::atomic<int>::is_always_lock_free && std::atomic<pid_t>::is_always_lock_free,
              "the signal handler needs lock-free atomics");

extern "C" void on_stop_signal(int sig) {
  int none = 0;
  if (g_stop.compare_exchange_strong(none, sig)) return;  // the first: stop after this step
  for (auto& child : g_children)
    if (const pid_t pid = child.load(); pid > 0) ::kill(pid, sig);
  ::_exit(128 + sig);
}

}  // namespace

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  // Restarted system calls: a signal must not make a write or a wait in a library fail.
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

const std::atomic<int>& stop_request() { return g_stop; }

void add_stop_child(pid_t pid) {
  for (auto& child : g_children) {
    pid_t empty = 0;
    if (child.compare_exchange_strong(empty, pid)) return;
  }
}

void remove_stop_child(pid_t pid) {
  for (auto& child : g_children) {
    pid_t p = pid;
    if (child.compare_exchange_strong(p, 0)) return;
  }
}

}  // namespace isph
