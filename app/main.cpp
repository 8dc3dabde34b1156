// isph: incompressible SPH for violent free-surface flows. The command line only.
#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include "isph/cases/names.hpp"
#include "isph/core/errors.hpp"
#include "isph/hypre/solver_ranks.hpp"
#include "isph/io/case_reader.hpp"
#include "isph/io/output_folder.hpp"
#include "isph/io/preflight.hpp"
#include "isph/io/resume.hpp"
#include "isph/io/runner.hpp"
#include "isph/io/stop_request.hpp"
#include "isph/io/writers.hpp"
#include "isph/solver/simulation.hpp"

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitFailed = 3;

int finish(const isph::RunSummary& s, const std::string& out);

int run(const std::string& file, const std::string& out, const std::vector<std::string>& sets,
        bool no_snapshots, bool overwrite) {
  // Everything that can be bad input is found before the output folder is touched.
  isph::PreparedCase prepared = isph::prepare_case(file, sets);
  const isph::CaseFile& c = prepared.config;
  // Stopped while the case was being built: nothing written, nothing removed.
  if (const int sig = isph::stop_request().load()) return 128 + sig;
  // The folder is checked (or cleared) before saying that the run starts; run_case checks it
  // too, finding it ready.
  isph::prepare_output_folder(out, overwrite);
  isph::RunOptions options;
  options.progress = isatty(STDERR_FILENO) != 0;
  options.snapshots = !no_snapshots;
  options.overwrite = overwrite;
  options.stop = &isph::stop_request();
  options.overrides = sets;
  options.follow_load = true;
  std::fprintf(stderr, "isph: %s (%s), output in %s\n", c.name.c_str(),
               isph::to_string(c.ppe.source_term).c_str(), out.c_str());
  return finish(isph::run_case(prepared.config, *prepared.simulation, out, options), out);
}

// isph run --resume DIR: the run in DIR from its newest readable checkpoint, with `sets`
// applied after the overrides it was started with (only time.end and time.max_steps may
// change).
int resume(const std::string& dir, const std::vector<std::string>& sets, bool no_snapshots) {
  isph::ResumedRun r = isph::prepare_resume(dir, sets);
  if (const int sig = isph::stop_request().load()) return 128 + sig;
  isph::RunOptions options;
  options.progress = isatty(STDERR_FILENO) != 0;
  options.snapshots = !no_snapshots;
  options.stop = &isph::stop_request();
  options.overrides = r.overrides;
  options.follow_load = true;
  options.resume = &r.checkpoint.progress;
  options.checkpoint_slot = r.next_slot;
  std::fprintf(stderr, "isph: resuming %s from %s (t = %.6g s, step %ld)\n", dir.c_str(),
               r.file.filename().c_str(), r.simulation->time(), r.simulation->step_count());
  return finish(isph::run_case(r.config, *r.simulation, dir, options), dir);
}

// The exit code of a run, with the line that says how it ended.
int finish(const isph::RunSummary& s, const std::string& out) {
  switch (s.status) {
    case isph::RunStatus::failed:
      std::fprintf(stderr,
                   "isph: simulation failed: %s\nisph: last good state (t = %.6g s, step %ld) "
                   "written to %s\n",
                   s.error.c_str(), s.simulated_time, s.steps, out.c_str());
      return kExitFailed;
    case isph::RunStatus::interrupted:
      std::fprintf(stderr, "isph: stopped by %s at t = %.6g s, step %ld; outputs written to %s\n",
                   s.stop_signal == SIGINT ? "SIGINT" : "SIGTERM", s.simulated_time, s.steps,
                   out.c_str());
      return 128 + s.stop_signal;
    case isph::RunStatus::completed:
      break;
  }
  std::fprintf(stderr, "isph: done, %ld steps to t = %.6g s in %.1f s\n", s.steps, s.simulated_time,
               s.wall_seconds);
  return 0;
}

int check(const std::string& file, const std::vector<std::string>& sets) {
  const isph::PreparedCase prepared = isph::prepare_case(file, sets);
  const isph::CaseFile& c = prepared.config;
  const auto& p = prepared.simulation->particles();
  const isph::ResourceEstimate& e = prepared.estimate;
  std::cout << fmt::format("{}: {} fluid, {} wall, {} dummy particles; h = {:.4g} m\n", c.name,
                           p.n_fluid, p.n_wall, p.n_dummy, c.smoothing_length());
  // A TOML comment, so that what follows the first line still reads as a case file.
  std::cout << fmt::format(
      "# estimated before building: {:.0f} particles ({:.0f} fluid, {:.0f} "
      "wall and dummy), {} of memory for a run; {} available\n",
      e.particles(), e.fluid, e.boundary, isph::format_bytes(e.bytes),
      isph::format_bytes(prepared.available_bytes));
  std::cout << isph::case_to_table(c, false) << "\n";
  return 0;
}

// ---- study and plot -------------------------------------------------------------------

namespace fs = std::filesystem;

// The report script: $ISPH_TOOLS_DIR, then tools/ beside the build folder or the install
// prefix, then the source tree this binary was built from.
fs::path find_tool(const std::string& name) {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("ISPH_TOOLS_DIR")) dirs.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path().parent_path() / "tools");
    dirs.push_back(exe.parent_path().parent_path() / "share" / "isph" / "tools");
  }
#ifdef ISPH_SOURCE_DIR
  dirs.push_back(fs::path(ISPH_SOURCE_DIR) / "tools");
#endif
  for (const auto& d : dirs)
    if (fs::is_regular_file(d / name, ec)) return d / name;
  return {};
}

// Debian's python3 (with matplotlib and numpy), unless $ISPH_PYTHON names another.
std::string python() {
  if (const char* env = std::getenv("ISPH_PYTHON")) return env;
  if (fs::exists("/usr/bin/python3")) return "/usr/bin/python3";
  return "python3";
}

extern "C" char** environ;

// Starts a child with its output in `log` (appending) and OMP_NUM_THREADS=1 when asked. With
// own_group the child leads a process group of its own, so a Ctrl-C at the terminal reaches
// only this process, which passes it on once (a second SIGINT would stop a run at once).
pid_t spawn(const std::vector<std::string>& args, const fs::path& log, bool single_thread,
            bool own_group = false) {
  std::vector<std::string> env_store;
  for (char** e = environ; *e; ++e) {
    const std::string kv(*e);
    if (single_thread && kv.rfind("OMP_NUM_THREADS=", 0) == 0) continue;
    env_store.push_back(kv);
  }
  if (single_thread) env_store.push_back("OMP_NUM_THREADS=1");
  std::vector<char*> argv, envp;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  for (auto& e : env_store) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (!log.empty()) {
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                     O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  }
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  if (own_group) {
    posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attributes, 0);
  }
  pid_t pid = -1;
  const int rc =
      posix_spawn(&pid, args[0].c_str(), &actions, &attributes, argv.data(), envp.data());
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  return pid;
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) {
    switch (WEXITSTATUS(status)) {
      case 0:
        return "completed";
      case kExitBadInput:
        return "bad input (exit 2)";
      case kExitFailed:
        return "failed (exit 3)";
      case 128 + SIGINT:
        return "interrupted (exit 130)";
      case 128 + SIGTERM:
        return "interrupted (exit 143)";
      default:
        return fmt::format("failed (exit {})", WEXITSTATUS(status));
    }
  }
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {}", WTERMSIG(status));
  return "unknown";
}

int run_report(const fs::path& dir) {
  const fs::path script = find_tool("study_report.py");
  if (script.empty()) {
    std::fprintf(stderr, "isph: tools/study_report.py not found (set ISPH_TOOLS_DIR); no report\n");
    return kExitFailed;
  }
  const pid_t pid = spawn({python(), script.string(), dir.string()}, {}, false);
  if (pid < 0) {
    std::fprintf(stderr, "isph: cannot start %s\n", python().c_str());
    return kExitFailed;
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
    std::fprintf(stderr, "isph: the report script failed (%s)\n", describe_status(status).c_str());
    return kExitFailed;
  }
  return 0;
}

struct Variant {
  std::string name;
  std::vector<std::string> sets;
  std::string source_term;
  double theta = 0.0;
  pid_t pid = -1;
  int status = -1;
  std::string outcome = "not run";
  double seconds = 0.0;
  std::chrono::steady_clock::time_point start;
};

Variant make_variant(std::string name, std::vector<std::string> sets, std::string term,
                     double theta) {
  Variant v;
  v.name = std::move(name);
  v.sets = std::move(sets);
  v.source_term = std::move(term);
  v.theta = theta;
  return v;
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string part; std::getline(ss, part, ',');) {
    const auto b = part.find_first_not_of(" \t"), e = part.find_last_not_of(" \t");
    if (b != std::string::npos) out.push_back(part.substr(b, e - b + 1));
  }
  return out;
}

// The variant folders of the study recorded in DIR/study.json, or none.
std::vector<std::string> recorded_variant_dirs(const fs::path& dir) {
  std::vector<std::string> out;
  try {
    // JSON is not TOML, but the study.json isph writes is flat enough to scan for "dir".
    std::ifstream in(dir / "study.json");
    std::stringstream text;
    text << in.rdbuf();
    const std::string s = text.str();
    const std::string key = "\"dir\" : \"";
    for (std::size_t at = s.find(key); at != std::string::npos; at = s.find(key, at + 1)) {
      const std::size_t b = at + key.size(), e = s.find('"', b);
      const std::string name = s.substr(b, e - b);
      // Only a plain name: a study writes its variants into DIR/<name>, nothing else.
      if (e != std::string::npos && !name.empty() && name.find('/') == std::string::npos &&
          name != "." && name != "..")
        out.push_back(name);
    }
  } catch (const std::exception&) {
  }
  return out;
}

// A study folder holding an earlier study (study.json, its report, variant folders with
// runs) is refused unless `overwrite`, which removes those files: what isph study and the
// runs wrote, nothing else; a variant folder left empty goes too.
void prepare_study_folder(const fs::path& dir, const std::vector<Variant>& variants,
                          bool overwrite) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw isph::InputError(fmt::format("--out {}: is a file, not a folder", dir.string()));
  std::vector<std::string> names = recorded_variant_dirs(dir);
  for (const auto& v : variants) names.push_back(v.name);
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  std::vector<std::string> found;
  for (const char* f : {"study.json", "study.json.tmp", "report.html", "summary.md"})
    if (fs::exists(dir / f, ec)) found.push_back(f);
  if (const auto files = isph::earlier_run_files(dir); !files.empty())
    found.push_back("a run (" + isph::describe_run_files(dir, files) + ")");
  std::string with_runs;
  for (const auto& n : names)
    if (!isph::earlier_run_files(dir / n).empty()) with_runs += (with_runs.empty() ? "" : ", ") + n;
  if (!with_runs.empty()) found.push_back("runs in " + with_runs);
  if (found.empty()) return;
  std::string listed;
  for (const auto& f : found) listed += (listed.empty() ? "" : ", ") + f;
  if (!overwrite)
    throw isph::InputError(fmt::format(
        "--out {}: the folder holds an earlier study ({}); give --overwrite to replace it, or "
        "choose another folder",
        dir.string(), listed));
  for (const char* f : {"study.json", "study.json.tmp"}) fs::remove(dir / f, ec);
  isph::remove_earlier_run(
      dir);  // a run there, and the report: report.html, summary.md, plots/*.png
  for (const auto& n : names) {
    const fs::path vdir = dir / n;
    if (!fs::is_directory(vdir, ec)) continue;
    isph::remove_earlier_run(vdir);
    fs::remove(vdir / "log.txt", ec);
    if (fs::is_empty(vdir, ec)) fs::remove(vdir, ec);
  }
}

std::string study_json(const isph::CaseFile& c, const std::string& file,
                       const std::vector<std::string>& sets, int jobs, const char* status,
                       double seconds, const std::vector<Variant>& variants) {
  toml::table root;
  root.insert("program", "isph");
  root.insert("version", ISPH_VERSION);
  root.insert("kind", "study");
  root.insert("status", status);
  root.insert("case_file", fs::absolute(file).string());
  root.insert("case_name", c.name);
  toml::array set_array;
  for (const auto& s : sets) set_array.push_back(s);
  root.insert("sets", set_array);
  root.insert("jobs", jobs);
  root.insert("wall_clock_seconds", seconds);
  toml::array vs;
  for (const auto& v : variants) {
    toml::array vsets;
    for (const auto& s : v.sets) vsets.push_back(s);
    vs.push_back(toml::table{
        {"name", v.name},
        {"source_term", v.source_term},
        {"theta", v.theta},
        {"sets", vsets},
        {"dir", v.name},
        {"status", v.outcome},
        {"exit_code", v.status >= 0 && WIFEXITED(v.status) ? WEXITSTATUS(v.status) : -1},
        {"wall_clock_seconds", v.seconds}});
  }
  root.insert("variants", vs);
  root.insert("configuration", isph::case_to_table(c));
  std::ostringstream json;
  json << toml::json_formatter{root} << "\n";
  return json.str();
}

// Runs density, divergence and mixed (and mixed at each theta) as separate `isph run`
// processes, `jobs` at a time, each single-threaded; then writes the report. SIGINT or
// SIGTERM is passed on to the running variants, which stop cleanly; no new one starts.
int study(const std::string& file, const std::string& out, const std::vector<std::string>& sets,
          const std::vector<std::string>& theta_args, int jobs, bool no_snapshots, bool no_report,
          bool overwrite) {
  // Bad input stops here, before any run.
  const isph::PreparedCase prepared = isph::prepare_case(file, sets);
  const isph::CaseFile& c = prepared.config;
  std::vector<Variant> variants;
  for (const isph::SourceTerm term : isph::kSourceTerms) {  // one variant per source term
    const std::string name = isph::to_string(term);
    isph::PpeParams ppe = c.ppe;
    ppe.source_term = term;
    const double weight = ppe.density_weight();
    variants.push_back(make_variant(name, {"ppe.source_term=" + name}, name, weight));
  }
  std::vector<std::string> thetas;
  for (const auto& a : theta_args)
    for (const auto& t : split_list(a)) thetas.push_back(t);
  for (const auto& t : thetas) {
    double v = 0.0;
    try {
      std::size_t used = 0;
      v = std::stod(t, &used);
      if (used != t.size()) throw std::invalid_argument(t);
    } catch (const std::exception&) {
      throw isph::InputError(fmt::format("--theta: '{}' is not a number", t));
    }
    if (!(v >= 0.0 && v <= 1.0))
      throw isph::InputError(fmt::format("--theta: {} is not in [0, 1]", t));
    variants.push_back(
        make_variant("mixed_theta" + t, {"ppe.source_term=mixed", "ppe.theta=" + t}, "mixed", v));
  }
  // Each variant's own case must be valid too (e.g. a theta override).
  for (const auto& v : variants) {
    std::vector<std::string> all = sets;
    all.insert(all.end(), v.sets.begin(), v.sets.end());
    isph::prepare_case(file, all);
  }

  const fs::path dir(out);
  prepare_study_folder(dir, variants, overwrite);
  fs::create_directories(dir);
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) exe = "/proc/self/exe";
  // Each variant with solver ranks is that many processes, whose collectives spin while they
  // wait: more processes than cores made a study 8x slower (measured), so the default leaves
  // one core per process; and no more at a time than the memory holds.
  if (jobs < 1) {
    jobs = std::max(
        1, static_cast<int>(std::thread::hardware_concurrency()) / std::max(1, c.ppe.solver_ranks));
    const double fit = std::floor(prepared.available_bytes / prepared.estimate.bytes);
    if (fit >= 1.0 && fit < jobs) jobs = static_cast<int>(fit);
  }
  std::fprintf(stderr, "isph study: %s, %zu variants, %d at a time, output in %s\n", c.name.c_str(),
               variants.size(), jobs, out.c_str());

  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  isph::write_file_atomically(dir / "study.json",
                              study_json(c, file, sets, jobs, "running", 0.0, variants));
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  int stop = 0;  // the signal passed on to the variants
  while ((next < variants.size() && stop == 0) || !running.empty()) {
    while (stop == 0 && next < variants.size() && static_cast<int>(running.size()) < jobs) {
      Variant& v = variants[next];
      const fs::path vdir = dir / v.name;
      fs::create_directories(vdir);
      std::vector<std::string> args = {exe.string(), "run", fs::absolute(file).string(), "--out",
                                       vdir.string()};
      for (const auto& s : sets) args.insert(args.end(), {"--set", s});
      for (const auto& s : v.sets) args.insert(args.end(), {"--set", s});
      if (no_snapshots) args.push_back("--no-snapshots");
      v.start = std::chrono::steady_clock::now();
      v.pid = spawn(args, vdir / "log.txt", true, true);
      if (v.pid < 0) {
        v.outcome = "could not start";
        std::fprintf(stderr, "  %-22s could not start %s\n", v.name.c_str(), exe.c_str());
      } else {
        isph::add_stop_child(v.pid);
        running[v.pid] = next;
        v.outcome = "running";
        std::fprintf(stderr, "  %-22s started (pid %d)\n", v.name.c_str(), static_cast<int>(v.pid));
      }
      ++next;
    }
    if (running.empty()) continue;
    if (stop == 0 && isph::stop_request().load() != 0) {
      stop = isph::stop_request().load();
      std::fprintf(stderr,
                   "isph study: stopping (signal %d): the running variants end their step\n", stop);
      for (const auto& [pid, index] : running) kill(pid, stop);
    }
    // Polled, so that a signal is passed on while the variants run.
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;
    isph::remove_stop_child(pid);
    Variant& v = variants[it->second];
    running.erase(it);
    v.status = status;
    v.outcome = describe_status(status);
    v.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - v.start).count();
    std::fprintf(stderr, "  %-22s %s after %.1f s (log: %s)\n", v.name.c_str(), v.outcome.c_str(),
                 v.seconds, (dir / v.name / "log.txt").c_str());
  }
  const double total = elapsed();
  bool all_ok = true;
  for (const auto& v : variants) all_ok = all_ok && v.outcome == "completed";
  const char* status = stop != 0 ? "interrupted" : all_ok ? "completed" : "failed";
  isph::write_file_atomically(dir / "study.json",
                              study_json(c, file, sets, jobs, status, total, variants));
  if (stop != 0) {
    std::fprintf(stderr,
                 "isph study: interrupted after %.1f s; no report (isph plot %s makes one)\n",
                 total, out.c_str());
    return 128 + stop;
  }
  std::fprintf(stderr, "isph study: %s in %.1f s\n",
               all_ok ? "all variants completed" : "some variants failed (see above)", total);
  int rc = all_ok ? 0 : kExitFailed;
  if (!no_report && run_report(dir) != 0)
    rc = kExitFailed;
  else if (!no_report)
    std::fprintf(stderr, "isph study: report in %s\n", (dir / "report.html").c_str());
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  if (auto rc = isph::maybe_run_solver_worker(argc, argv)) return *rc;
  CLI::App app{"isph: incompressible SPH for violent free-surface flows"};
  app.set_version_flag("--version", std::string("isph ") + ISPH_VERSION);
  app.require_subcommand(1);

  std::string case_file, out_dir;
  std::vector<std::string> sets;
  bool no_snapshots = false;
  auto* run_cmd = app.add_subcommand("run", "Run a case");
  auto* case_opt = run_cmd->add_option("case", case_file, "Case file (TOML)");
  auto* out_opt = run_cmd->add_option("--out", out_dir, "Output folder");
  run_cmd->add_option("--set", sets, "Override a case key: dotted.key=value (repeatable)");
  run_cmd->add_flag("--no-snapshots", no_snapshots, "Write no VTU particle snapshots");
  bool overwrite = false;
  auto* overwrite_opt = run_cmd->add_flag(
      "--overwrite", overwrite,
      "Replace an earlier run in the output folder (its files only; without this flag such a "
      "folder is refused)");
  std::string resume_dir;
  run_cmd
      ->add_option("--resume", resume_dir,
                   "Continue the run in this folder from its last checkpoint (no case argument; "
                   "--set time.end=... extends a finished run)")
      ->excludes(case_opt)
      ->excludes(out_opt)
      ->excludes(overwrite_opt);

  auto* check_cmd = app.add_subcommand("check", "Validate a case and print it with its defaults");
  check_cmd->add_option("case", case_file, "Case file (TOML)")->required();
  check_cmd->add_option("--set", sets, "Override a case key: dotted.key=value (repeatable)");

  std::vector<std::string> thetas;
  int jobs = 0;
  bool no_report = false;
  auto* study_cmd = app.add_subcommand(
      "study",
      "Run density, divergence and mixed (and mixed at each --theta) in parallel "
      "processes into OUT/<variant>/, then write OUT/report.html");
  study_cmd->add_option("case", case_file, "Case file (TOML)")->required();
  study_cmd->add_option("--out", out_dir, "Output folder")->required();
  study_cmd->add_option("--set", sets, "Override a case key for every variant (repeatable)");
  study_cmd->add_option("--theta", thetas,
                        "Extra mixed variants at these theta, e.g. 0.01,0.03,0.1");
  study_cmd->add_option("--jobs", jobs,
                        "Variants run at a time (default: number of cores / ppe.solver_ranks)");
  study_cmd->add_flag("--no-snapshots", no_snapshots, "Write no VTU particle snapshots");
  study_cmd->add_flag("--no-report", no_report, "Do not run tools/study_report.py");
  study_cmd->add_flag("--overwrite", overwrite,
                      "Replace an earlier study in the output folder (its files only)");

  std::string plot_dir;
  auto* plot_cmd =
      app.add_subcommand("plot", "Redraw the plots and report of a run or study folder");
  plot_cmd->add_option("dir", plot_dir, "Output folder of `isph run` or `isph study`")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitBadInput;
  }
  try {
    if (*run_cmd || *study_cmd) isph::install_stop_handlers();
    if (*run_cmd && !resume_dir.empty()) return resume(resume_dir, sets, no_snapshots);
    if (*run_cmd && (case_file.empty() || out_dir.empty()))
      throw isph::InputError("isph run: give a case file and --out DIR, or --resume DIR");
    if (*run_cmd) return run(case_file, out_dir, sets, no_snapshots, overwrite);
    if (*check_cmd) return check(case_file, sets);
    if (*study_cmd)
      return study(case_file, out_dir, sets, thetas, jobs, no_snapshots, no_report, overwrite);
    if (*plot_cmd) {
      if (!fs::exists(fs::path(plot_dir) / "run.json") &&
          !fs::exists(fs::path(plot_dir) / "study.json"))
        throw isph::InputError(fmt::format("{}: neither run.json nor study.json found", plot_dir));
      return run_report(plot_dir);
    }
  } catch (const isph::InputError& e) {
    std::fprintf(stderr, "isph: bad input: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "isph: bad input: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    // prepare_case refuses what its estimate says will not fit; this is what it missed.
    std::fprintf(stderr, "isph: out of memory\n");
    return kExitFailed;
  } catch (const std::exception& e) {
    // Never exit code 1 (docs: README, "Exit codes"): what is neither bad input nor a failed
    // simulation is reported as a failure.
    std::fprintf(stderr, "isph: internal error: %s\n", e.what());
    return kExitFailed;
  } catch (...) {
    std::fprintf(stderr, "isph: internal error (unknown exception)\n");
    return kExitFailed;
  }
  return 0;
}
