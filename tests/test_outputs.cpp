// The outputs of `isph run` under stress: a folder holding an earlier run, a run killed with
// SIGKILL at random moments, clean stops on SIGINT and SIGTERM.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <functional>
#include <random>
#include <regex>
#include <thread>

#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using isph::test::CommandResult;
using isph::test::read_text;
using isph::test::run_isph;
using isph::test::start_isph;
using isph::test::TempDir;
using isph::test::wait_for;
using isph::test::wait_until;
using isph::test::write_text;

const std::string kHydrostatic =
    (fs::path(ISPH_SOURCE_DIR) / "cases" / "hydrostatic.toml").string();

std::string json_status(const fs::path& run_json) {
  std::smatch m;
  const std::string text = read_text(run_json);
  static const std::regex status(R"re("status"\s*:\s*"([a-z]+)")re");
  return std::regex_search(text, m, status) ? m[1].str() : "";
}

struct Csv {
  int rows = 0;           // data rows
  double last_time = -1;  // first field of the last row
};

// A CSV file that ends with a complete row: every line has the header's number of fields
// and the file ends with a newline.
Csv check_csv(const fs::path& file) {
  Csv csv;
  const std::string text = read_text(file);
  EXPECT_FALSE(text.empty()) << file;
  if (text.empty()) return csv;
  EXPECT_EQ(text.back(), '\n') << file << " ends inside a row";
  std::stringstream lines(text);
  std::string line;
  std::getline(lines, line);
  const auto fields = std::count(line.begin(), line.end(), ',');
  while (std::getline(lines, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), fields) << file << ": " << line;
    ++csv.rows;
    csv.last_time = std::stod(line.substr(0, line.find(',')));
  }
  return csv;
}

struct Series {
  std::vector<double> times;
};

// particles.pvd is the complete document isph writes, and lists only snapshots that exist,
// each a complete VTU file.
Series check_pvd(const fs::path& dir) {
  Series s;
  const std::string pvd = read_text(dir / "particles.pvd");
  static const std::regex document(
      "<\\?xml version=\"1.0\"\\?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n"
      "(    <DataSet timestep=\"[^\"]+\" file=\"particles_[0-9]{6}\\.vtu\"/>\n)*"
      "  </Collection>\n</VTKFile>\n");
  EXPECT_TRUE(std::regex_match(pvd, document)) << pvd;
  static const std::regex dataset("timestep=\"([^\"]+)\" file=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), dataset);
       it != std::sregex_iterator(); ++it) {
    s.times.push_back(std::stod((*it)[1].str()));
    const fs::path vtu = dir / (*it)[2].str();
    EXPECT_TRUE(fs::is_regular_file(vtu)) << vtu << " listed but missing";
    const std::string text = read_text(vtu);
    const std::string tail = "</AppendedData>\n</VTKFile>\n";
    EXPECT_TRUE(text.size() > tail.size() &&
                text.compare(text.size() - tail.size(), tail.size(), tail) == 0)
        << vtu << " is incomplete";
  }
  return s;
}

// ---------------------------------------------------------------------------------------
// A folder holding an earlier run.

TEST(OutputFolder, RefusesAnEarlierRunUnlessOverwrite) {
  TempDir tmp;
  const fs::path out = tmp / "out";
  const std::vector<std::string> run = {"run",        kHydrostatic,      "--out",
                                        out.string(), "--set",           "particles.spacing=0.05",
                                        "--set",      "time.max_steps=3"};
  ASSERT_EQ(run_isph(run, tmp.path()).exit_code, 0);
  const std::string diagnostics = read_text(out / "diagnostics.csv");
  write_text(out / "notes.txt", "mine\n");

  const CommandResult again = run_isph(run, tmp.path());
  EXPECT_EQ(again.exit_code, 2) << again.err;
  for (const char* f : {"earlier run", "--overwrite", "run.json (status \"completed\")",
                        "diagnostics.csv", "2 particles_*.vtu"})
    EXPECT_NE(again.err.find(f), std::string::npos) << "stderr lacks " << f << ":\n" << again.err;
  EXPECT_EQ(read_text(out / "diagnostics.csv"), diagnostics) << "the refused run wrote";

  // --overwrite: the earlier run's files go, a stale snapshot and temporary among them; what
  // isph does not write stays.
  write_text(out / "particles_000007.vtu", "stale");
  write_text(out / "run.json.tmp", "stale");
  std::vector<std::string> replace = run;
  replace.back() = "time.max_steps=2";
  replace.push_back("--overwrite");
  const CommandResult r = run_isph(replace, tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(check_csv(out / "diagnostics.csv").rows, 2);
  EXPECT_FALSE(fs::exists(out / "particles_000007.vtu"));
  EXPECT_FALSE(fs::exists(out / "run.json.tmp"));
  EXPECT_EQ(read_text(out / "notes.txt"), "mine\n");
  EXPECT_EQ(json_status(out / "run.json"), "completed");

  // Any file isph writes counts as an earlier run, not only run.json.
  const fs::path other = tmp / "other";
  fs::create_directories(other);
  write_text(other / "probes.csv", "time,p\n");
  const std::vector<std::string> into_other = {"run",          kHydrostatic, "--out",
                                               other.string(), "--set",      "time.max_steps=1"};
  const CommandResult refused = run_isph(into_other, tmp.path());
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("probes.csv"), std::string::npos) << refused.err;
  // A folder with other files only is not a run.
  const fs::path foreign = tmp / "foreign";
  fs::create_directories(foreign);
  write_text(foreign / "case.toml", "x");
  EXPECT_EQ(run_isph({"run", kHydrostatic, "--out", foreign.string(), "--set", "time.max_steps=1"},
                     tmp.path())
                .exit_code,
            0);
}

TEST(OutputFolder, StudyRefusesAnEarlierStudyUnlessOverwrite) {
  TempDir tmp;
  const fs::path out = tmp / "study";
  std::vector<std::string> study = {"study",
                                    kHydrostatic,
                                    "--out",
                                    out.string(),
                                    "--no-report",
                                    "--set",
                                    "particles.spacing=0.05",
                                    "--set",
                                    "time.max_steps=2"};
  std::vector<std::string> with_theta = study;
  with_theta.insert(with_theta.end(), {"--theta", "0.5"});
  const CommandResult first = run_isph(with_theta, tmp.path());
  ASSERT_EQ(first.exit_code, 0) << first.err;
  ASSERT_TRUE(fs::exists(out / "mixed_theta0.5" / "run.json"));
  EXPECT_EQ(json_status(out / "study.json"), "completed");
  write_text(out / "mixed_theta0.5" / "notes.txt", "mine\n");

  const CommandResult again = run_isph(study, tmp.path());
  EXPECT_EQ(again.exit_code, 2) << again.err;
  EXPECT_NE(again.err.find("earlier study"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("study.json"), std::string::npos) << again.err;

  study.push_back("--overwrite");
  const CommandResult r = run_isph(study, tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* v : {"density", "divergence", "mixed"}) {
    EXPECT_EQ(json_status(out / v / "run.json"), "completed") << v;
    EXPECT_EQ(check_csv(out / v / "diagnostics.csv").rows, 2) << v;
  }
  // The earlier study's extra variant is gone, but not the file isph did not write.
  EXPECT_FALSE(fs::exists(out / "mixed_theta0.5" / "run.json"));
  EXPECT_EQ(read_text(out / "mixed_theta0.5" / "notes.txt"), "mine\n");
  EXPECT_EQ(read_text(out / "study.json").find("mixed_theta0.5"), std::string::npos);
}

// ---------------------------------------------------------------------------------------
// Killed with SIGKILL: whatever the moment, every CSV ends with a complete row, the CSV
// files end at the same step, and at or after the last snapshot; particles.pvd lists only
// complete snapshots; run.json is complete and says "running".

TEST(CrashConsistency, SigkillAtRandomMoments) {
  TempDir tmp;
  const fs::path out = tmp / "out";
  std::random_device device;
  const unsigned seed = device();
  std::mt19937 random(seed);
  SCOPED_TRACE("seed " + std::to_string(seed));
  // A run that lasts until it is killed (about 1000 steps per second), a snapshot every
  // 50 steps.
  const std::vector<std::string> args = {"run",
                                         kHydrostatic,
                                         "--out",
                                         out.string(),
                                         "--overwrite",
                                         "--set",
                                         "particles.spacing=0.05",
                                         "--set",
                                         "time.end=1000",
                                         "--set",
                                         "time.output_interval=0.05"};
  std::uniform_real_distribution<double> moment(0.05, 2.5);
  for (int kill_number = 0; kill_number < 4; ++kill_number) {
    // The first kill comes early, while the run is starting.
    const double after = kill_number == 0 ? 0.02 * moment(random) : moment(random);
    SCOPED_TRACE("killed after " + std::to_string(after) + " s");
    const pid_t pid = start_isph(args, tmp / "log.txt");
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::duration<double>(after));
    kill(pid, SIGKILL);
    const int status = wait_for(pid, 10.0);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << read_text(tmp / "log.txt");
    if (!fs::exists(out / "run.json")) continue;  // killed before the run began writing
    EXPECT_EQ(json_status(out / "run.json"), "running");
    EXPECT_EQ(read_text(out / "run.json").back(), '\n');
    const Csv diagnostics = check_csv(out / "diagnostics.csv");
    const Csv probes = check_csv(out / "probes.csv");
    const Csv forces = check_csv(out / "forces.csv");
    // Flushed together: a kill lands between two files' writes only within microseconds.
    EXPECT_EQ(probes.rows, diagnostics.rows);
    EXPECT_EQ(forces.rows, diagnostics.rows);
    if (fs::exists(out / "particles.pvd")) {
      const Series series = check_pvd(out);
      // The CSV files are flushed before each snapshot is written.
      if (!series.times.empty() && diagnostics.rows > 0) {
        EXPECT_GE(diagnostics.last_time, series.times.back() - 1e-9);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// SIGINT and SIGTERM: the step ends, the outputs are completed, run.json says
// "interrupted", and the exit code is 130 / 143.

TEST(CleanStop, SigintAndSigterm) {
  for (int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGTERM");
    TempDir tmp;
    const fs::path out = tmp / "out";
    const pid_t pid = start_isph({"run", kHydrostatic, "--out", out.string(), "--set",
                                  "particles.spacing=0.05", "--set", "time.end=1000"},
                                 tmp / "log.txt");
    ASSERT_GT(pid, 0);
    // Stepping: run.json says "running" and rows have reached the disk.
    ASSERT_TRUE(wait_until(
        [&] {
          return json_status(out / "run.json") == "running" &&
                 check_csv(out / "diagnostics.csv").rows > 100;
        },
        20.0));
    kill(pid, sig);
    const int status = wait_for(pid, 20.0);
    const std::string log = read_text(tmp / "log.txt");
    ASSERT_TRUE(WIFEXITED(status)) << log;
    EXPECT_EQ(WEXITSTATUS(status), 128 + sig) << log;
    EXPECT_NE(log.find("stopped by"), std::string::npos) << log;
    const std::string json = read_text(out / "run.json");
    EXPECT_EQ(json_status(out / "run.json"), "interrupted");
    EXPECT_TRUE(std::regex_search(json, std::regex("\"signal\"\\s*:\\s*" + std::to_string(sig))));
    const Csv diagnostics = check_csv(out / "diagnostics.csv");
    EXPECT_EQ(check_csv(out / "probes.csv").rows, diagnostics.rows);
    EXPECT_EQ(check_csv(out / "forces.csv").rows, diagnostics.rows);
    // Every step is in the CSV files, and the last state is the last snapshot.
    std::smatch m;
    ASSERT_TRUE(std::regex_search(json, m, std::regex(R"re("steps"\s*:\s*([0-9]+))re")));
    EXPECT_EQ(diagnostics.rows, std::stoi(m[1].str()));
    const Series series = check_pvd(out);
    ASSERT_FALSE(series.times.empty());
    EXPECT_NEAR(series.times.back(), diagnostics.last_time, 1e-9);
  }
}

// `isph study` passes a SIGTERM on to its running variants, which stop cleanly; no other
// variant starts, and study.json records it all.
TEST(CleanStop, StudyPassesTheSignalOn) {
  TempDir tmp;
  const fs::path out = tmp / "study";
  const pid_t pid =
      start_isph({"study", kHydrostatic, "--out", out.string(), "--no-report", "--jobs", "1",
                  "--set", "particles.spacing=0.05", "--set", "time.end=1000"},
                 tmp / "log.txt");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(
      wait_until([&] { return json_status(out / "density" / "run.json") == "running"; }, 20.0));
  kill(pid, SIGTERM);
  const int status = wait_for(pid, 20.0);
  const std::string log = read_text(tmp / "log.txt");
  ASSERT_TRUE(WIFEXITED(status)) << log;
  EXPECT_EQ(WEXITSTATUS(status), 143) << log;
  EXPECT_EQ(json_status(out / "density" / "run.json"), "interrupted");
  EXPECT_FALSE(fs::exists(out / "divergence" / "run.json"));
  const std::string study = read_text(out / "study.json");
  EXPECT_EQ(json_status(out / "study.json"), "interrupted");
  EXPECT_NE(study.find("\"interrupted (exit 143)\""), std::string::npos) << study.substr(0, 2000);
  EXPECT_NE(study.find("\"not run\""), std::string::npos);
}

// A second signal ends the run at once, without waiting for the step: in a case whose steps
// take about half a second (the Lee dam break with 220,000 particles), the second SIGINT,
// 20 ms after the first, ends the process before the clean stop could write run.json.
// Whether `sig` waits for delivery to `pid` (the SigPnd and ShdPnd masks of /proc/PID/status).
bool signal_pending(pid_t pid, int sig) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  const unsigned long long bit = 1ULL << (sig - 1);
  while (std::getline(status, line))
    if (line.rfind("SigPnd:", 0) == 0 || line.rfind("ShdPnd:", 0) == 0)
      if (std::stoull(line.substr(7), nullptr, 16) & bit) return true;
  return false;
}

TEST(CleanStop, SecondSignalExitsAtOnce) {
  TempDir tmp;
  const fs::path out = tmp / "out";
  const std::string lee = (fs::path(ISPH_SOURCE_DIR) / "cases" / "dambreak_lee2011.toml").string();
  const pid_t pid = start_isph(
      {"run", lee, "--out", out.string(), "--set", "particles.spacing=0.00125"}, tmp / "log.txt");
  ASSERT_GT(pid, 0);
  // The first snapshot is written (particles.pvd lists it): the first step has begun.
  ASSERT_TRUE(wait_until([&] { return fs::exists(out / "particles.pvd"); }, 60.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // inside the first step
  kill(pid, SIGINT);
  // Two SIGINTs that are both pending at once are delivered as one: the second is sent once
  // the process has taken the first (on a loaded machine that can take longer than 20 ms).
  ASSERT_TRUE(wait_until([&] { return !signal_pending(pid, SIGINT); }, 10.0));
  const auto t0 = Clock::now();
  kill(pid, SIGINT);
  const int status = wait_for(pid, 20.0);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_TRUE(WIFEXITED(status)) << read_text(tmp / "log.txt");
  EXPECT_EQ(WEXITSTATUS(status), 130);
  // A clean stop would first end the step, which at this resolution takes seconds (7 s
  // measured); 0.2 s was missed by 7 ms on a machine with a load average of 7 on 2 cores.
  EXPECT_LT(seconds, 1.0);
  EXPECT_EQ(json_status(out / "run.json"), "running");  // the clean stop did not get to it
}

// A snapshot interval too small to move the time: once an endless loop after the first step.
TEST(OutputFolder, TinySnapshotIntervalEnds) {
  TempDir tmp;
  const fs::path out = tmp / "out";
  const pid_t pid =
      start_isph({"run", kHydrostatic, "--out", out.string(), "--set", "particles.spacing=0.05",
                  "--set", "time.max_steps=3", "--set", "time.output_interval=1e-300"},
                 tmp / "log.txt");
  ASSERT_GT(pid, 0);
  const int status = wait_for(pid, 30.0);
  ASSERT_TRUE(WIFEXITED(status)) << read_text(tmp / "log.txt");
  EXPECT_EQ(WEXITSTATUS(status), 0) << read_text(tmp / "log.txt");
  EXPECT_EQ(check_pvd(out).times.size(), 4u);  // t = 0 and every step
}

}  // namespace
