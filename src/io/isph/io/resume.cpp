#include "isph/io/resume.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string_view>
#include <utility>

#include "isph/io/case_reader.hpp"
#include "isph/io/preflight.hpp"

namespace isph {

namespace fs = std::filesystem;

namespace {

// A node's value as TOML text ("0.5", "[1, 2]", "'mixed'"), for comparing and reporting.
std::string value_text(const toml::node* node) {
  if (!node) return "(not set)";
  toml::table holder;
  holder.insert("v", *node);
  std::ostringstream s;
  s << holder;
  std::string text = s.str();
  const auto eq = text.find('=');
  text = eq == std::string::npos ? text : text.substr(eq + 1);
  while (!text.empty() && (text.front() == ' ')) text.erase(text.begin());
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

// Keys that only decide when the run stops: a resumed run may move them (to extend a run).
bool may_change(const std::string& key) { return key == "time.end" || key == "time.max_steps"; }

// Keys added after runs had been saved without them, each with the value (as value_text
// prints it) that does what the older build did: a checkpoint without the key resumes when the
// case now resolves to that value.
constexpr std::pair<std::string_view, std::string_view> kAddedKeys[] = {
    {"particles.short_range_gradient", "'kernel'"},
    {"ppe.wall_contact", "'criterion'"},
    {"ppe.wall_compression_weight", "0.0"}};

bool as_before_the_key(const std::string& key, const std::string& now) {
  return std::ranges::any_of(kAddedKeys,
                             [&](const auto& k) { return key == k.first && now == k.second; });
}

}  // namespace

long live_run(const fs::path& run_json) {
  std::ifstream in(run_json);
  std::stringstream text;
  text << in.rdbuf();
  const std::string json = text.str();
  std::smatch status, pid;
  if (!std::regex_search(json, status, std::regex(R"re("status"\s*:\s*"running")re")) ||
      !std::regex_search(json, pid, std::regex(R"re("pid"\s*:\s*([0-9]+))re")))
    return 0;
  long id = 0;
  const std::string digits = pid[1].str();
  if (std::from_chars(digits.data(), digits.data() + digits.size(), id).ec != std::errc() ||
      id == static_cast<long>(::getpid()))
    return 0;
  // A killed run's pid may be reused, and a killed run whose parent is gone may stay a zombie
  // until its new parent reaps it: only a live process named isph counts.
  std::ifstream stat(fmt::format("/proc/{}/stat", id));
  std::string line;
  if (!stat || !std::getline(stat, line)) return 0;
  const auto open = line.find('('), close = line.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close + 2 >= line.size()) return 0;
  const char state = line[close + 2];
  return line.substr(open + 1, close - open - 1) == "isph" && state != 'Z' && state != 'X' ? id : 0;
}

std::vector<std::string> changed_keys(const toml::table& was, const toml::table& now,
                                      const std::string& prefix) {
  std::set<std::string> keys;
  for (const auto& [k, v] : was) keys.insert(std::string(k.str()));
  for (const auto& [k, v] : now) keys.insert(std::string(k.str()));
  std::vector<std::string> out;
  for (const auto& k : keys) {
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    const toml::node* a = was.get(k);
    const toml::node* b = now.get(k);
    if (a && b && a->is_table() && b->is_table()) {
      for (auto& c : changed_keys(*a->as_table(), *b->as_table(), key)) out.push_back(std::move(c));
      continue;
    }
    const std::string ta = value_text(a), tb = value_text(b);
    if (!a && as_before_the_key(key, tb)) continue;
    if (ta != tb && !may_change(key)) out.push_back(fmt::format("{}: was {}, now {}", key, ta, tb));
  }
  return out;
}

ResumedRun prepare_resume(const fs::path& dir, const std::vector<std::string>& extra_overrides) {
  if (!fs::is_directory(dir))
    throw InputError(fmt::format("--resume {}: no such folder", dir.string()));
  if (const long pid = live_run(dir / "run.json"))
    throw InputError(
        fmt::format("--resume {}: the run there is still going on (isph, pid {}); stop "
                    "it first (SIGINT or SIGTERM also writes a checkpoint)",
                    dir.string(), pid));
  // Newest first by the step each holds; a file that cannot be read goes last and is only
  // reported, so that a damaged newer checkpoint falls back to the older one.
  struct Found {
    int slot;
    fs::path file;
    fs::file_time_type modified;
  };
  std::vector<Found> found;
  for (int slot = 0; slot < 2; ++slot) {
    const fs::path f = dir / kCheckpointFiles[slot];
    std::error_code ec;
    if (fs::exists(f, ec)) found.push_back({slot, f, fs::last_write_time(f, ec)});
  }
  if (found.empty())
    throw InputError(
        fmt::format("--resume {}: no checkpoint to resume from ({} or {}); a run writes "
                    "one every time.checkpoint_interval, every 5 minutes and when it "
                    "ends or is stopped",
                    dir.string(), kCheckpointFiles[0], kCheckpointFiles[1]));
  std::sort(found.begin(), found.end(),
            [](const Found& a, const Found& b) { return a.modified > b.modified; });
  std::vector<std::pair<Found, Checkpoint>> readable;
  std::vector<std::string> damaged;
  for (const Found& f : found) {
    try {
      readable.emplace_back(f, read_checkpoint(f.file));
    } catch (const CheckpointError& e) {
      damaged.push_back(e.what());
    }
  }
  std::stable_sort(readable.begin(), readable.end(), [](const auto& a, const auto& b) {
    return a.second.simulation.diagnostics.step > b.second.simulation.diagnostics.step;
  });
  if (readable.empty()) {
    std::string all;
    for (const auto& d : damaged) all += (all.empty() ? "" : "; ") + d;
    throw InputError(fmt::format("--resume {}: no readable checkpoint: {}", dir.string(), all));
  }
  for (const auto& d : damaged)
    std::fprintf(stderr, "isph: %s; resuming from the other checkpoint, %s\n", d.c_str(),
                 readable.front().first.file.filename().c_str());

  ResumedRun r;
  r.file = readable.front().first.file;
  r.next_slot = 1 - readable.front().first.slot;
  r.checkpoint = std::move(readable.front().second);
  const Checkpoint& cp = r.checkpoint;
  r.overrides = cp.overrides;
  r.overrides.insert(r.overrides.end(), extra_overrides.begin(), extra_overrides.end());
  PreparedCase prepared = prepare_case(cp.case_file, r.overrides);

  toml::table was;
  try {
    was = toml::parse(cp.configuration, r.file.string());
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}: damaged checkpoint: its configuration does not read back: {}",
                                 r.file.string(), e.description()));
  }
  const std::vector<std::string> changed = changed_keys(was, case_to_table(prepared.config, false));
  if (!changed.empty()) {
    std::string list;
    for (const auto& c : changed) list += "\n  " + c;
    throw InputError(fmt::format(
        "--resume {}: the case ({} with the recorded --set) no longer resolves to the "
        "configuration of the checkpoint; only time.end and time.max_steps may change:{}",
        dir.string(), cp.case_file, list));
  }
  r.config = std::move(prepared.config);
  r.simulation = std::move(prepared.simulation);
  try {
    r.simulation->restore(std::move(r.checkpoint.simulation));
  } catch (const std::runtime_error& e) {
    throw InputError(fmt::format("{}: does not fit the case: {}", r.file.string(), e.what()));
  }
  return r;
}

}  // namespace isph
