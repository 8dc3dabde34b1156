// Checkpoints and `isph run --resume DIR`: a run killed with SIGKILL and resumed, several
// times, ends with the CSV files of a run never stopped, byte for byte apart from the timing
// columns; a changed case is refused; a damaged checkpoint falls back to the older one.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <sstream>

#include "isph/io/case_reader.hpp"
#include "isph/io/checkpoint.hpp"
#include "isph/io/resume.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using isph::test::CommandResult;
using isph::test::read_text;
using isph::test::rows;
using isph::test::run_isph;
using isph::test::start_isph;
using isph::test::TempDir;
using isph::test::wait_for;
using isph::test::wait_until;
using isph::test::without_timings;
using isph::test::write_text;

const fs::path kCases = fs::path(ISPH_SOURCE_DIR) / "cases";
const char* const kCsvFiles[] = {"diagnostics.csv", "probes.csv", "forces.csv", "gauges.csv"};

// Every CSV file of `a` is in `b` with the same content, timing columns apart.
void expect_same_csv(const fs::path& a, const fs::path& b) {
  int compared = 0;
  for (const char* name : kCsvFiles) {
    ASSERT_EQ(fs::exists(a / name), fs::exists(b / name)) << name;
    if (!fs::exists(a / name)) continue;
    ++compared;
    const std::string x = without_timings(a / name), y = without_timings(b / name);
    EXPECT_EQ(rows(a / name), rows(b / name)) << name;
    EXPECT_TRUE(x == y) << name << " differs";
  }
  EXPECT_GE(compared, 2);  // diagnostics.csv and at least one other
}

std::vector<std::string> with_sets(std::vector<std::string> args,
                                   const std::vector<std::string>& sets) {
  for (const auto& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  return args;
}

// Runs the case to its end uninterrupted, then again killed with SIGKILL three times (each
// time once the CSV files hold a random number of rows more, so at a random step, whatever
// it is doing: stepping, flushing, writing a checkpoint) and resumed each time. With
// `clean_stop`, the second stop is a SIGTERM instead (exit 143, a checkpoint at that step).
void kill_and_resume(const std::string& case_file, const std::vector<std::string>& sets,
                     bool clean_stop) {
  TempDir tmp;
  const fs::path whole = tmp / "whole", killed = tmp / "killed";
  ASSERT_EQ(
      run_isph(with_sets({"run", case_file, "--out", whole.string()}, sets), tmp.path()).exit_code,
      0);
  const long total = rows(whole / "diagnostics.csv");
  ASSERT_GT(total, 400);

  std::random_device device;
  const unsigned seed = device();
  std::mt19937 random(seed);
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::vector<long> targets;
  // The last third is left out: the CSV files lag the run by up to a checkpoint interval, and a
  // run that ends before the signal lands (a loaded machine delays this process) tests nothing.
  std::uniform_int_distribution<long> at(100, total - total / 3);
  for (int k = 0; k < 3; ++k) targets.push_back(at(random));
  std::sort(targets.begin(), targets.end());

  std::vector<std::string> args = with_sets({"run", case_file, "--out", killed.string()}, sets);
  for (std::size_t k = 0; k < targets.size(); ++k) {
    // A resumed run starts from a file that may already hold more rows than the target (the
    // killed run's, before the resumed one cuts them back to its checkpoint): wait for rows it
    // wrote itself, or the signal could land before its handlers are installed.
    const fs::path csv = killed / "diagnostics.csv";
    const long target = std::max(targets[k], fs::exists(csv) ? rows(csv) + 20 : 0L);
    const int sig = clean_stop && k == 1 ? SIGTERM : SIGKILL;
    SCOPED_TRACE("signal " + std::to_string(sig) + " at " + std::to_string(target) + " rows");
    const pid_t pid = start_isph(args, tmp / "log.txt");
    ASSERT_GT(pid, 0);
    const bool reached = wait_until([&] { return fs::exists(csv) && rows(csv) >= target; }, 60.0);
    kill(pid, sig);
    const int status = wait_for(pid, 20.0);
    const std::string log = read_text(tmp / "log.txt");
    // A run that ended before the kill is no test of resuming: the target was too late.
    ASSERT_TRUE(reached) << log;
    if (sig == SIGKILL)
      ASSERT_TRUE(WIFSIGNALED(status)) << log;
    else
      ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 143) << log;
    args = {"run", "--resume", killed.string()};
  }
  const CommandResult last = run_isph(args, tmp.path());
  ASSERT_EQ(last.exit_code, 0) << last.err;
  EXPECT_NE(last.err.find("resuming"), std::string::npos) << last.err;
  expect_same_csv(whole, killed);
  EXPECT_NE(read_text(killed / "run.json").find("\"completed\""), std::string::npos);
}

const std::vector<std::string> kStillWater = {"particles.spacing=0.05", "time.end=1.0",
                                              "time.checkpoint_interval=0.02",
                                              "time.output_interval=0.1"};

// A checkpoint saved before particles.short_range_gradient (or ppe.wall_contact, or
// ppe.wall_compression_weight) existed resumes when the case asks for what the older build did
// ("kernel", "criterion", 0), and only then; any other new key is a change.
TEST(Resume, AKeyAddedSinceTheCheckpointCountsAtItsOldBehaviour) {
  const toml::table was{{"particles", toml::table{{"spacing", 0.01}}}};
  auto now = [](const char* key, const char* value) {
    return toml::table{{"particles", toml::table{{"spacing", 0.01}, {key, value}}}};
  };
  EXPECT_TRUE(isph::changed_keys(was, now("short_range_gradient", "kernel")).empty());
  const auto changed = isph::changed_keys(was, now("short_range_gradient", "peak"));
  ASSERT_EQ(changed.size(), 1u);
  EXPECT_NE(changed[0].find("particles.short_range_gradient"), std::string::npos) << changed[0];
  EXPECT_EQ(isph::changed_keys(was, now("kernel", "cubic_spline")).size(), 1u);

  // ppe.wall_contact, added later, likewise resumes as "criterion" only.
  const toml::table ppe_was{{"ppe", toml::table{{"theta", 0.03}}}};
  auto ppe_now = [](const char* value) {
    return toml::table{{"ppe", toml::table{{"theta", 0.03}, {"wall_contact", value}}}};
  };
  EXPECT_TRUE(isph::changed_keys(ppe_was, ppe_now("criterion")).empty());
  EXPECT_EQ(isph::changed_keys(ppe_was, ppe_now("approach")).size(), 1u);

  // ppe.wall_compression_weight, added later still, resumes at 0 only.
  auto weight_now = [](double value) {
    return toml::table{{"ppe", toml::table{{"theta", 0.03}, {"wall_compression_weight", value}}}};
  };
  EXPECT_TRUE(isph::changed_keys(ppe_was, weight_now(0.0)).empty());
  EXPECT_EQ(isph::changed_keys(ppe_was, weight_now(0.03)).size(), 1u);
}

TEST(Resume, KilledThreeTimesGivesTheCsvOfAWholeRun) {
  kill_and_resume((kCases / "hydrostatic.toml").string(), kStillWater, true);
}

// hypre keeps its AMG hierarchy from step to step: a checkpoint rebuilds it at the next
// step, as the resumed run does, so both take the same path. (Not so for a checkpoint the
// whole run does not write, as at a SIGTERM: there the two agree to the solver tolerance.)
TEST(Resume, KilledThreeTimesWithHypreGivesTheCsvOfAWholeRun) {
  std::vector<std::string> sets = kStillWater;
  sets.push_back("ppe.solver=hypre");
  kill_and_resume((kCases / "hydrostatic.toml").string(), sets, false);
}

// A finished run extended with --set time.end continues as a longer run would have gone on:
// a dam break (particles re-sorted, escaping, neighbour lists rebuilt often) and a solitary
// wave (gauges.csv). The first part ends on a checkpoint time, as the longer run has one
// there (which matters with hypre only).
void extend(const std::string& case_file, const std::vector<std::string>& sets, double first_end,
            double end) {
  TempDir tmp;
  const fs::path whole = tmp / "whole", parts = tmp / "parts";
  auto end_set = [](double t) { return "time.end=" + std::to_string(t); };
  std::vector<std::string> all = sets;
  all.push_back(end_set(end));
  ASSERT_EQ(
      run_isph(with_sets({"run", case_file, "--out", whole.string()}, all), tmp.path()).exit_code,
      0);
  std::vector<std::string> first = sets;
  first.push_back(end_set(first_end));
  ASSERT_EQ(
      run_isph(with_sets({"run", case_file, "--out", parts.string()}, first), tmp.path()).exit_code,
      0);
  const CommandResult r =
      run_isph({"run", "--resume", parts.string(), "--set", end_set(end)}, tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_csv(whole, parts);
  // The snapshots of the longer run, and not the first part's last state.
  EXPECT_EQ(read_text(whole / "particles.pvd"), read_text(parts / "particles.pvd"));
}

TEST(Resume, FinishedDamBreakExtendedByTimeEnd) {
  extend((kCases / "dambreak_lee2011.toml").string(),
         {"particles.spacing=0.04", "time.checkpoint_interval=0.1", "time.output_interval=0.05"},
         0.2, 0.4);
}

TEST(Resume, FinishedSolitaryWaveExtendedByTimeEnd) {
  extend((kCases / "solitary_robertson2013_h0532.toml").string(),
         {"particles.spacing=0.2", "time.checkpoint_interval=0.1", "time.output_interval=0.1"}, 0.1,
         0.2);
}

// In process: a simulation restored from another's state between two steps takes the same
// steps, bit for bit (every particle array and the diagnostics), and a state that does not
// fit the case is refused.
TEST(SimulationRestore, TakesTheSameStepsAsTheOriginal) {
  const isph::Case c =
      isph::read_case((kCases / "dambreak_lee2011.toml").string(), {"particles.spacing=0.04"});
  isph::Simulation original(c);
  while (original.step_count() < 23) original.step();  // not at a re-sort (every 20 steps)
  isph::SimulationState saved = original.checkpoint_state();
  EXPECT_TRUE(saved.neighbours_valid);
  isph::Simulation restored(c);
  restored.restore(saved);
  EXPECT_EQ(restored.step_count(), 23);
  while (original.step_count() < 65) {
    original.step();
    restored.step();
  }
  const isph::Particles &a = original.particles(), &b = restored.particles();
  auto same = [](auto, const auto& x, const auto& y) {
    ASSERT_EQ(x.size(), y.size());
    EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])), 0);
  };
  isph::Particles::for_each_step_field(same, a, b);
  isph::Particles::for_each_fixed_field(same, a, b);
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(original.diagnostics().e_den, restored.diagnostics().e_den);
  EXPECT_EQ(original.diagnostics().ppe_iterations, restored.diagnostics().ppe_iterations);
  EXPECT_EQ(original.diagnostics().ppe_residual, restored.diagnostics().ppe_residual);

  isph::Simulation other(
      isph::read_case((kCases / "dambreak_lee2011.toml").string(), {"particles.spacing=0.05"}));
  EXPECT_THROW(other.restore(saved), std::runtime_error);
  saved.particles.pressure.pop_back();
  EXPECT_THROW(restored.restore(saved), std::runtime_error);
}

// A run still going on is not resumed (two runs would write one folder); once stopped it is,
// here with a new time.max_steps, the other key that may change.
TEST(Resume, ARunStillGoingOnIsRefused) {
  TempDir tmp;
  const fs::path out = tmp / "out";
  const pid_t pid =
      start_isph({"run", (kCases / "hydrostatic.toml").string(), "--out", out.string(), "--set",
                  "particles.spacing=0.05", "--set", "time.end=1000"},
                 tmp / "log.txt");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(wait_until(
      [&] { return fs::exists(out / "diagnostics.csv") && rows(out / "diagnostics.csv") > 50; },
      30.0));
  CommandResult r = run_isph({"run", "--resume", out.string()}, tmp.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("still going on (isph, pid " + std::to_string(pid) + ")"), std::string::npos)
      << r.err;
  kill(pid, SIGTERM);
  const int status = wait_for(pid, 20.0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 143) << read_text(tmp / "log.txt");
  const long stopped = rows(out / "diagnostics.csv");
  r = run_isph(
      {"run", "--resume", out.string(), "--set", "time.max_steps=" + std::to_string(stopped + 7)},
      tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(rows(out / "diagnostics.csv"), stopped + 7);
}

// A short finished still-water run, with a checkpoint at 0.1 s and one at its end.
class ResumeInput : public ::testing::Test {
 protected:
  void SetUp() override {
    const CommandResult r = run_isph({"run", (kCases / "hydrostatic.toml").string(), "--out",
                                      dir.string(), "--set", "particles.spacing=0.05", "--set",
                                      "time.end=0.15", "--set", "time.checkpoint_interval=0.1"},
                                     tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_TRUE(fs::exists(dir / "checkpoint_A.bin") && fs::exists(dir / "checkpoint_B.bin"));
  }
  CommandResult resume(const std::vector<std::string>& sets) {
    return run_isph(with_sets({"run", "--resume", dir.string()}, sets), tmp.path());
  }
  TempDir tmp;
  fs::path dir = tmp / "run";
};

TEST_F(ResumeInput, AChangedKeyIsRefusedANewEndIsAccepted) {
  const std::string before = read_text(dir / "diagnostics.csv");
  CommandResult r = resume({"ppe.source_term=density"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("ppe.source_term: was 'mixed', now 'density'"), std::string::npos) << r.err;
  r = resume({"particles.spacing=0.04", "time.end=0.3"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("particles.spacing"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("\n  time.end:"), std::string::npos) << r.err;  // that one may change
  EXPECT_EQ(read_text(dir / "diagnostics.csv"), before);  // refused before touching anything
  r = resume({"time.end=0.2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(rows(dir / "diagnostics.csv"), 200);
  EXPECT_EQ(read_text(dir / "diagnostics.csv").substr(0, before.size()), before);
}

TEST_F(ResumeInput, ADamagedNewestCheckpointFallsBackToTheOlder) {
  // The newest is B, written at the end (step 150); the one at 0.1 s went to A.
  const fs::path newest = dir / "checkpoint_B.bin";
  std::string bytes = read_text(newest);
  bytes[bytes.size() / 2] ^= 0x10;
  write_text(newest, bytes);
  CommandResult r = resume({});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find(newest.string() + ": damaged checkpoint: checksum mismatch"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("resuming " + dir.string() + " from checkpoint_A.bin (t = 0.1 s, step 100)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(rows(dir / "diagnostics.csv"), 150);
  // Both unreadable: bad input naming each.
  fs::resize_file(dir / "checkpoint_A.bin", 100);
  fs::resize_file(dir / "checkpoint_B.bin", 5);
  r = resume({});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("checkpoint_A.bin: damaged checkpoint"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("checkpoint_B.bin: damaged checkpoint"), std::string::npos) << r.err;
  // None at all.
  fs::remove(dir / "checkpoint_A.bin");
  fs::remove(dir / "checkpoint_B.bin");
  r = resume({});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("no checkpoint to resume from"), std::string::npos) << r.err;
  EXPECT_EQ(run_isph({"run", "--resume", (tmp / "nowhere").string()}, tmp.path()).exit_code, 2);
  EXPECT_EQ(run_isph({"run", "--resume", dir.string(), (kCases / "hydrostatic.toml").string()},
                     tmp.path())
                .exit_code,
            2);
}

// Any one damaged byte of a checkpoint is found (the checksum covers all of them) and any cut.
TEST_F(ResumeInput, EveryDamagedByteAndEveryCutIsFound) {
  const fs::path file = dir / "checkpoint_A.bin";
  const isph::Checkpoint good = isph::read_checkpoint(file);
  EXPECT_EQ(good.simulation.diagnostics.step, 100);
  EXPECT_EQ(good.simulation.particles.size(), good.simulation.neighbour_reference.size());
  const std::string bytes = read_text(file);
  std::mt19937 random(12);
  std::uniform_int_distribution<std::size_t> where(0, bytes.size() - 1);
  const fs::path bad = tmp / "bad.bin";
  for (int k = 0; k < 200; ++k) {
    std::string damaged = bytes;
    const std::size_t i =
        k < 24 ? static_cast<std::size_t>(k) : where(random);  // the header, then anywhere
    damaged[i] = static_cast<char>(damaged[i] ^ (1 << (k % 8)));
    write_text(bad, damaged);
    EXPECT_THROW(isph::read_checkpoint(bad), isph::CheckpointError) << "byte " << i;
    write_text(bad, bytes.substr(0, where(random)));
    EXPECT_THROW(isph::read_checkpoint(bad), isph::CheckpointError);
  }
}

}  // namespace
