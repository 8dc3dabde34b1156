#include "isph/io/runner.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <optional>
#include <sstream>

#include "isph/io/case_reader.hpp"
#include "isph/io/output_folder.hpp"
#include "isph/io/threads.hpp"
#include "isph/io/writers.hpp"
#include "isph/solver/simulation.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace isph {

namespace {

using Clock = std::chrono::steady_clock;

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

// One line on stderr for each fluid particle that left the flow since the last call, for the
// first kEscapeLines of the run; diagnostics.csv counts them all.
constexpr std::size_t kEscapeLines = 20;

void report_escapes(const Simulation& sim, std::size_t& reported, bool progress) {
  const std::vector<Escape>& escapes = sim.escapes();
  if (reported >= escapes.size()) return;
  if (progress) std::fprintf(stderr, "\r%80s\r", "");
  for (; reported < escapes.size(); ++reported) {
    if (reported == kEscapeLines) {
      std::fprintf(stderr,
                   "isph: further particles that leave are counted in diagnostics.csv "
                   "(escaped) but not listed\n");
    }
    if (reported >= kEscapeLines) continue;
    const Escape& e = escapes[reported];
    const auto wall = [&] { return sim.config().walls[static_cast<std::size_t>(e.wall)].name; };
    std::string how;
    switch (e.route) {
      case Escape::Route::through_a_wall:
        how = fmt::format("behind wall \"{}\"", wall());
        break;
      case Escape::Route::over_a_wall_end:
        how = fmt::format("over the end of wall \"{}\"", wall());
        break;
      case Escape::Route::out_of_the_domain:
        how = "out of the domain box";
        break;
      case Escape::Route::not_finite:
        how = "with a position that is not finite";
        break;
    }
    std::fprintf(
        stderr,
        "isph: fluid particle %d left the flow at step %ld (t = %.6g s), %s, at (%.4g, %.4g) m\n",
        e.id, e.step, e.time, how.c_str(), e.position.x, e.position.y);
  }
}

std::string run_json(const CaseFile& c, const Simulation& sim, const char* status,
                     const RunSummary& s, const std::string& started_at, double output_seconds) {
  const Particles& p = sim.particles();
  const StageTimes& t = sim.stage_times();
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  toml::table root;
  root.insert("program", "isph");
  root.insert("version", ISPH_VERSION);
  root.insert("status", status);
  if (s.status == RunStatus::failed) root.insert("error", s.error);
  if (s.status == RunStatus::interrupted) root.insert("signal", s.stop_signal);
  root.insert("started_at", started_at);
  root.insert("pid", static_cast<int64_t>(::getpid()));  // "running" with no such process: killed
  root.insert("case_file", c.source_file);
  toml::array overrides;
  for (const auto& o : s.overrides) overrides.push_back(o);
  root.insert("overrides", overrides);
  if (s.resumed_at_step >= 0)
    root.insert("resumed_at_step", static_cast<int64_t>(s.resumed_at_step));
  root.insert("configuration", case_to_table(c));
  root.insert("particles", toml::table{{"fluid", static_cast<int64_t>(p.n_fluid)},
                                       {"wall", static_cast<int64_t>(p.n_wall)},
                                       {"dummy", static_cast<int64_t>(p.n_dummy)},
                                       {"escaped", static_cast<int64_t>(sim.diagnostics().escaped)},
                                       {"fluid_dropped_near_walls",
                                        static_cast<int64_t>(sim.fluid_dropped_near_walls())}});
  root.insert("ppe_density_weight", sim.mean_density_weight());
  root.insert("steps", static_cast<int64_t>(s.steps));
  root.insert("simulated_time", s.simulated_time);
  root.insert("wall_clock_seconds", s.wall_seconds);
  root.insert("threads", threads);
  root.insert("threads_follow_load", s.threads_follow_load);
  root.insert("linear_solver", sim.solver_name());
  root.insert("neighbour_builds", static_cast<int64_t>(sim.neighbour_builds()));
  // The six original keys keep their sums (density_and_free_surface includes the source term,
  // predict_and_correct the viscous term and shifting); the finer keys split them.
  root.insert("stage_seconds",
              toml::table{{"neighbours", t.neighbours},
                          {"density_and_free_surface", t.density_and_free_surface + t.source},
                          {"assembly", t.assembly},
                          {"solve", t.solve},
                          {"predict_and_correct", t.predict + t.correct},
                          {"diagnostics", t.diagnostics},
                          {"output", output_seconds},
                          {"predict", t.predict},
                          {"source", t.source},
                          {"correct", t.correct}});
  std::ostringstream out;
  out << toml::json_formatter{root} << "\n";
  return out.str();
}

// The time of the first snapshot (or checkpoint) after `time`: the next multiple of the
// interval (0: only the first and the last state). Counted in multiples rather than summed,
// so that an interval too small to move a double still ends the search.
double next_snapshot_time(double time, double interval, double end) {
  if (!(interval > 0.0)) return end;
  const double next = interval * (std::floor(time / interval * (1.0 + 1e-9)) + 1.0);
  return next > time ? next : std::nextafter(time, end + 1.0);
}

}  // namespace

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::completed:
      return "completed";
    case RunStatus::failed:
      return "failed";
    case RunStatus::interrupted:
      return "interrupted";
  }
  return "failed";
}

RunSummary run_case(const CaseFile& c, Simulation& sim, const std::filesystem::path& out,
                    const RunOptions& options) {
  const auto t0 = Clock::now();
  const RunProgress* resume = options.resume;
  // Refused before anything is written; with overwrite, the earlier run's files go here.
  if (!resume) prepare_output_folder(out, options.overwrite);
  sim.start_solver();
  std::unique_ptr<RunWriter> opened;
  RunSummary summary;
  summary.overrides = options.overrides;
  if (resume) summary.resumed_at_step = sim.step_count();
  // The thread count is chosen before run.json first records it.
  std::optional<ThreadGovernor> governor;
  if (options.follow_load) {
    const Particles& p = sim.particles();
    governor.emplace(static_cast<long>(p.n_fluid + p.n_wall + p.n_dummy));
    summary.threads_follow_load = governor->automatic();
  }
  const std::string started_at = utc_now();
  double output_seconds = 0.0;
  auto timed_output = [&](auto&& f) {
    const auto s0 = Clock::now();
    f();
    output_seconds += std::chrono::duration<double>(Clock::now() - s0).count();
  };
  auto write_run_json = [&](const char* status) {
    summary.steps = sim.step_count();
    summary.simulated_time = sim.time();
    summary.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    write_file_atomically(out / "run.json",
                          run_json(c, sim, status, summary, started_at, output_seconds));
  };
  // What the exact solution takes of the initial state (its kinetic energy, the drop's
  // radius); a resumed run builds that state again from the case.
  std::optional<ExactErrors> exact;
  if (const auto problem = problem_named(c.report.exact_solution))
    exact = ExactErrors{*problem, resume ? initial_state(Simulation(c)) : initial_state(sim)};
  try {
    opened = resume ? std::make_unique<RunWriter>(out, sim, *resume, exact)
                    : std::make_unique<RunWriter>(out, sim, exact);
    write_run_json("running");
  } catch (const std::runtime_error& e) {
    throw InputError(fmt::format("--out {}: {}", out.string(), e.what()));  // a read-only folder
  }
  RunWriter& writer = *opened;
  long last_snapshot_step = resume ? resume->last_snapshot_step : -1;
  auto snapshot = [&] {
    writer.write_snapshot(sim);
    last_snapshot_step = sim.step_count();
  };
  auto fail = [&](const std::string& error) {
    summary.status = RunStatus::failed;
    summary.error = error;
  };
  try {
    if (options.snapshots && !resume) timed_output(snapshot);
  } catch (const std::exception& e) {
    fail(fmt::format("writing the outputs failed: {}", e.what()));
  }

  const double end = c.time.end;
  const double interval = c.time.output_interval;
  const double checkpoint_interval = c.time.checkpoint_interval;
  // Without an interval the next snapshot is the last state: at the end, which a resumed
  // run may have moved.
  double next_output = resume && interval > 0.0 ? resume->next_snapshot_time
                                                : next_snapshot_time(0.0, interval, end);
  double next_checkpoint = resume && checkpoint_interval > 0.0
                               ? resume->next_checkpoint_time
                               : next_snapshot_time(0.0, checkpoint_interval, end);
  // A checkpoint holds the state and the outputs' bookkeeping at the end of a step (the CSV
  // files flushed first, so their sizes count whole rows). The PPE preconditioner is
  // rebuilt at the next step, as it is in a run resumed from here: both take the same path.
  int slot = options.checkpoint_slot;
  auto last_checkpoint = Clock::now();
  long checkpoint_step = resume ? sim.step_count() : -1;  // the step of the newest checkpoint
  std::string configuration;
  {
    std::ostringstream text;
    text << case_to_table(c, false);
    configuration = text.str();
  }
  auto progress_now = [&] {
    RunProgress r;
    writer.progress(r);
    r.next_snapshot_time = next_output;
    r.next_checkpoint_time = next_checkpoint;
    r.last_snapshot_step = last_snapshot_step;
    return r;
  };
  auto checkpoint = [&](RunProgress progress) {
    Checkpoint cp;
    cp.case_file = std::filesystem::absolute(c.source_file).string();
    cp.overrides = options.overrides;
    cp.configuration = configuration;
    cp.simulation = sim.checkpoint_state();
    cp.progress = std::move(progress);
    write_checkpoint(out / kCheckpointFiles[slot], cp);
    slot = 1 - slot;
    sim.reset_solver_setup();
    last_checkpoint = Clock::now();
    checkpoint_step = sim.step_count();
  };
  auto last_progress = Clock::now();
  std::size_t escapes_reported = 0;
  while (summary.status == RunStatus::completed && sim.time() < end * (1.0 - 1e-12) &&
         (c.time.max_steps < 0 || sim.step_count() < c.time.max_steps)) {
    if (options.stop && options.stop->load() != 0) {
      summary.status = RunStatus::interrupted;
      summary.stop_signal = options.stop->load();
      break;
    }
    if (governor) governor->between_steps();
    try {
      sim.step();
      report_escapes(sim, escapes_reported, options.progress);
    } catch (const SimulationError& e) {
      report_escapes(sim, escapes_reported, options.progress);
      fail(e.what());
      break;
    } catch (const std::exception& e) {
      // Not a failure the solver foresaw (an allocation, a library error): the state before
      // the step is still there to write.
      fail(fmt::format("step {} failed: {}", sim.step_count() + 1, e.what()));
      break;
    }
    try {
      timed_output([&] {
        writer.write_step(sim);
        if (options.snapshots && sim.time() >= next_output * (1.0 - 1e-9)) {
          snapshot();
          next_output = next_snapshot_time(sim.time(), interval, end);
        }
        const bool by_time =
            checkpoint_interval > 0.0 && sim.time() >= next_checkpoint * (1.0 - 1e-9);
        const bool by_clock =
            std::chrono::duration<double>(Clock::now() - last_checkpoint).count() >=
            options.checkpoint_wall_seconds;
        if (by_time) next_checkpoint = next_snapshot_time(sim.time(), checkpoint_interval, end);
        if (by_time || by_clock) {
          writer.flush();
          checkpoint(progress_now());
        }
      });
    } catch (const std::exception& e) {
      fail(fmt::format("writing the outputs failed: {}", e.what()));
      break;
    }
    if (options.progress && Clock::now() - last_progress > std::chrono::milliseconds(500)) {
      last_progress = Clock::now();
      const double elapsed = std::chrono::duration<double>(last_progress - t0).count();
      const double rate = sim.step_count() / elapsed;
      const double remaining = sim.time() > 0 ? elapsed * (end - sim.time()) / sim.time() : 0.0;
      std::fprintf(stderr, "\r  t = %.4f / %.4g s   step %ld   %.0f steps/s   %.0f s left   ",
                   sim.time(), end, sim.step_count(), rate, remaining);
    }
  }
  if (options.progress) std::fprintf(stderr, "\r%80s\r", "");
  // Whatever ended the run, the outputs are completed: the CSV rows, the last (good) state
  // unless it was just written, and run.json with the outcome. A completed or stopped run
  // ends with a checkpoint (before run.json, so that `isph run --resume DIR` finds it when
  // run.json says so) unless one holds this step already (the other file keeps the one
  // before), taken before the extra last snapshot: a resumed run removes that one, as a run
  // never stopped would not have written it.
  try {
    timed_output([&] {
      writer.flush();
      const RunProgress progress = progress_now();
      if (options.snapshots && last_snapshot_step != sim.step_count()) snapshot();
      if (summary.status != RunStatus::failed && checkpoint_step != sim.step_count())
        checkpoint(progress);
    });
  } catch (const std::exception& e) {
    if (summary.status != RunStatus::failed)
      fail(fmt::format("writing the outputs failed: {}", e.what()));
  }
  try {
    write_run_json(to_string(summary.status));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "isph: %s\n", e.what());
    if (summary.status == RunStatus::completed) fail(e.what());
  }
  return summary;
}

}  // namespace isph
