// `isph study --resume DIR`: a study stopped by SIGTERM, resumed, killed with SIGKILL (its
// running variant then stops by itself) and resumed again ends with the CSV files of a study never
// stopped, timing columns apart; a folder that holds no study, and a changed case, are refused.
#include <gtest/gtest.h>

#include <random>
#include <regex>
#include <sstream>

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

const char* const kVariants[] = {"density", "divergence", "mixed"};
const char* const kCsvFiles[] = {"diagnostics.csv", "probes.csv", "forces.csv"};

std::string json_string(const fs::path& json, const std::string& key) {
  std::smatch m;
  const std::string text = read_text(json);
  return std::regex_search(text, m, std::regex("\"" + key + "\"\\s*:\\s*\"([^\"]*)\"")) ? m[1].str()
                                                                                        : "";
}

long json_pid(const fs::path& json) {
  std::smatch m;
  const std::string text = read_text(json);
  return std::regex_search(text, m, std::regex(R"re("pid"\s*:\s*([0-9]+))re"))
             ? std::stol(m[1].str())
             : 0;
}

// A process that is gone, or a zombie that its new parent has not reaped yet.
bool gone(long pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!stat || !std::getline(stat, line)) return true;
  const auto close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'Z';
}

std::vector<std::string> study_args(const fs::path& case_file, const fs::path& out) {
  return {"study",          case_file.string(),
          "--out",          out.string(),
          "--jobs",         "1",
          "--set",          "particles.spacing=0.05",
          "--set",          "time.end=1.0",
          "--set",          "time.checkpoint_interval=0.02",
          "--set",          "time.output_interval=0.1",
          "--no-snapshots", "--no-report"};
}

TEST(StudyResume, StoppedAndKilledStudyResumedGivesTheCsvOfAWholeStudy) {
  TempDir tmp;
  // A copy of the case, to be edited at the end.
  const fs::path case_file = tmp / "hydrostatic.toml";
  fs::copy_file(fs::path(ISPH_SOURCE_DIR) / "cases" / "hydrostatic.toml", case_file);
  const fs::path whole = tmp / "whole", parts = tmp / "parts";
  const CommandResult w = run_isph(study_args(case_file, whole), tmp.path());
  ASSERT_EQ(w.exit_code, 0) << w.err;
  const long total = rows(whole / "mixed" / "diagnostics.csv");
  ASSERT_GT(total, 300);

  std::random_device device;
  const unsigned seed = device();
  std::mt19937 random(seed);
  SCOPED_TRACE("seed " + std::to_string(seed));
  // Each stop leaves a third of the run (about 0.2 s of stepping here) for the signal to reach
  // the running variant: 60 steps, as before, took only 40 ms once the steps got faster.
  std::uniform_int_distribution<long> at(60, total - total / 3);

  // One variant at a time: stopped by SIGTERM while the second runs, the first has completed
  // and the third has not started.
  const long first_stop = at(random);
  pid_t pid = start_isph(study_args(case_file, parts), tmp / "log1.txt");
  ASSERT_GT(pid, 0);
  const fs::path divergence = parts / "divergence" / "diagnostics.csv";
  bool reached =
      wait_until([&] { return fs::exists(divergence) && rows(divergence) >= first_stop; }, 60.0);
  kill(pid, SIGTERM);
  int status = wait_for(pid, 20.0);
  ASSERT_TRUE(reached) << read_text(tmp / "log1.txt");
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 143) << read_text(tmp / "log1.txt");
  EXPECT_EQ(json_string(parts / "study.json", "status"), "interrupted");
  EXPECT_EQ(json_string(parts / "density" / "run.json", "status"), "completed");
  EXPECT_EQ(json_string(parts / "divergence" / "run.json", "status"), "interrupted");
  EXPECT_FALSE(fs::exists(parts / "mixed"));

  // Resumed: density kept, divergence resumed, mixed started; the study killed with SIGKILL
  // while mixed runs, past a checkpoint. Its running variant sees the study gone and stops
  // as at a SIGTERM.
  const long second_stop = at(random);
  pid = start_isph({"study", "--resume", parts.string()}, tmp / "log2.txt");
  ASSERT_GT(pid, 0);
  const fs::path mixed = parts / "mixed" / "diagnostics.csv";
  reached = wait_until([&] { return fs::exists(mixed) && rows(mixed) >= second_stop; }, 60.0);
  const long child = json_pid(parts / "mixed" / "run.json");
  kill(pid, SIGKILL);
  status = wait_for(pid, 20.0);
  const std::string log2 = read_text(tmp / "log2.txt");
  ASSERT_TRUE(reached) << log2;
  ASSERT_GT(child, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << log2;
  EXPECT_NE(log2.find("1 variants kept, 1 resumed, 1 started afresh"), std::string::npos) << log2;
  ASSERT_TRUE(wait_until([&] { return gone(child); }, 20.0));
  EXPECT_EQ(json_string(parts / "study.json", "status"), "running");  // as the kill left it
  EXPECT_EQ(json_string(parts / "mixed" / "run.json", "status"), "interrupted")
      << read_text(parts / "mixed" / "log.txt");

  // Resumed again, to the end, with the report this time.
  const CommandResult r = run_isph({"study", "--resume", parts.string()}, tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("2 variants kept, 1 resumed, 0 started afresh"), std::string::npos) << r.err;
  EXPECT_EQ(json_string(parts / "study.json", "status"), "completed");
  EXPECT_TRUE(fs::exists(parts / "report.html"));
  for (const char* v : kVariants) {
    SCOPED_TRACE(v);
    EXPECT_EQ(json_string(parts / v / "run.json", "status"), "completed");
    EXPECT_FALSE(fs::exists(parts / v / "particles.pvd"));  // --no-snapshots was kept
    for (const char* csv : kCsvFiles) {
      EXPECT_EQ(rows(whole / v / csv), rows(parts / v / csv)) << csv;
      EXPECT_TRUE(without_timings(whole / v / csv) == without_timings(parts / v / csv))
          << csv << " differs";
    }
  }

  // The case edited since: refused, naming the key, before anything is run or removed.
  std::string text = read_text(case_file);
  text.replace(text.find("viscosity = 1.0e-6"), 18, "viscosity = 2.0e-6");
  write_text(case_file, text);
  const CommandResult changed = run_isph({"study", "--resume", parts.string()}, tmp.path());
  EXPECT_EQ(changed.exit_code, 2) << changed.err;
  EXPECT_NE(changed.err.find("\n  fluid.viscosity: was 9.99"), std::string::npos) << changed.err;
  EXPECT_TRUE(fs::exists(parts / "report.html"));
}

// A folder that holds no study (none at all, an empty one, a run's) is bad input.
TEST(StudyResume, AFolderWithoutAStudyIsRefused) {
  TempDir tmp;
  CommandResult r = run_isph({"study", "--resume", (tmp / "nowhere").string()}, tmp.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("no such folder"), std::string::npos) << r.err;
  fs::create_directories(tmp / "empty");
  r = run_isph({"study", "--resume", (tmp / "empty").string()}, tmp.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("not a study folder (no study.json)"), std::string::npos) << r.err;
  write_text(tmp / "empty" / "run.json", "{}\n");
  r = run_isph({"study", "--resume", (tmp / "empty").string()}, tmp.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("isph run --resume"), std::string::npos) << r.err;
  write_text(tmp / "empty" / "study.json", "{\"kind\": \"study\", \"case_file\": 3");
  r = run_isph({"study", "--resume", (tmp / "empty").string()}, tmp.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("study.json:1: not valid JSON"), std::string::npos) << r.err;
  write_text(tmp / "empty" / "study.json", "{\"kind\": \"study\", \"case_file\": 3}");
  r = run_isph({"study", "--resume", (tmp / "empty").string()}, tmp.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("case_file: missing or of the wrong type"), std::string::npos) << r.err;
  // --resume takes no case, --out, --set, --theta or --overwrite.
  r = run_isph({"study", "--resume", (tmp / "empty").string(), "--set", "time.end=1"}, tmp.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

}  // namespace
