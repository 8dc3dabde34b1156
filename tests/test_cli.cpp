// The `isph` command line: bad input, shipped cases, outputs, --set overrides.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <regex>
#include <thread>
#include <vector>

#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using isph::test::CommandResult;
using isph::test::read_text;
using isph::test::run_isph;
using isph::test::TempDir;
using isph::test::write_text;

// ---------------------------------------------------------------------------------------
// Bad input: exit code 2, a message naming the file and line (file errors) or the key
// (--set errors), and nothing written to the output folder.

// A valid case; the tests replace numbered lines (1-based) to break it one way at a time.
const std::vector<std::string> kBaseCase = {
    R"(name = "bad_input_base")",                                 // 1
    "",                                                           // 2
    "[particles]",                                                // 3
    "spacing = 0.02",                                             // 4
    "",                                                           // 5
    "[time]",                                                     // 6
    "end = 0.01",                                                 // 7
    "",                                                           // 8
    "[ppe]",                                                      // 9
    R"(source_term = "divergence")",                              // 10
    "",                                                           // 11
    "[[fluid_block]]",                                            // 12
    "min = [0.0, 0.0]",                                           // 13
    "max = [0.2, 0.2]",                                           // 14
    "",                                                           // 15
    "[[wall]]",                                                   // 16
    R"(name = "tank")",                                           // 17
    "points = [[0.0, 0.4], [0.0, 0.0], [0.4, 0.0], [0.4, 0.4]]",  // 18
    "",                                                           // 19
    "[[probe]]",                                                  // 20
    R"(name = "bed")",                                            // 21
    "position = [0.2, 0.0]",                                      // 22
};

std::string case_text(const std::vector<std::pair<int, std::string>>& replace = {}) {
  std::vector<std::string> lines = kBaseCase;
  for (const auto& [line, text] : replace) lines.at(static_cast<std::size_t>(line - 1)) = text;
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    out_ = tmp_ / "out";
    fs::create_directories(out_);
    // An output folder that already holds results: a bad run must leave them untouched.
    write_text(out_ / "sentinel.txt", kSentinel);
    write_text(out_ / "diagnostics.csv", kOldDiagnostics);
  }
  void TearDown() override {
    EXPECT_EQ(read_text(out_ / "sentinel.txt"), kSentinel);
    EXPECT_EQ(read_text(out_ / "diagnostics.csv"), kOldDiagnostics);
    long entries = std::distance(fs::directory_iterator(out_), fs::directory_iterator{});
    EXPECT_EQ(entries, 2) << "the bad run wrote into the output folder";
  }

  fs::path write_case(const std::string& name, const std::string& text) {
    const fs::path file = tmp_ / name;
    write_text(file, text);
    return file;
  }
  CommandResult run(const fs::path& file, const std::vector<std::string>& sets = {}) {
    std::vector<std::string> args = {"run", file.string(), "--out", out_.string()};
    for (const auto& s : sets) {
      args.push_back("--set");
      args.push_back(s);
    }
    return run_isph(args, tmp_.path());
  }
  // Exit code 2 and every fragment present in stderr.
  static void expect_bad_input(const CommandResult& r, const std::vector<std::string>& fragments) {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    for (const auto& f : fragments)
      EXPECT_NE(r.err.find(f), std::string::npos) << "stderr lacks \"" << f << "\":\n" << r.err;
  }

  static constexpr const char* kSentinel = "do not touch\n";
  static constexpr const char* kOldDiagnostics = "time,step\n0.1,1\n";
  TempDir tmp_;
  fs::path out_;
};

TEST_F(BadInput, TheBaseCaseIsValid) {
  // Control: without a change the base case passes `isph check`, so the failures below are
  // caused by the one line each test breaks.
  const fs::path file = write_case("base.toml", case_text());
  const CommandResult r = run_isph({"check", file.string()}, tmp_.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_F(BadInput, MalformedToml) {
  const fs::path file = write_case("malformed.toml", case_text({{4, "spacing = = 0.02"}}));
  expect_bad_input(run(file), {file.string() + ":4:"});
  // The same through `isph check`.
  expect_bad_input(run_isph({"check", file.string()}, tmp_.path()), {file.string() + ":4:"});
}

TEST_F(BadInput, UnknownSourceTerm) {
  const fs::path file =
      write_case("source.toml", case_text({{10, R"(source_term = "vorticity")"}}));
  expect_bad_input(run(file), {file.string() + ":10:", "ppe.source_term", "vorticity"});
}

TEST_F(BadInput, NegativeSpacing) {
  const fs::path file = write_case("spacing.toml", case_text({{4, "spacing = -0.02"}}));
  expect_bad_input(run(file), {file.string() + ":4:", "particles.spacing"});
}

TEST_F(BadInput, FluidBlockOutsideEveryWall) {
  const fs::path file =
      write_case("outside.toml", case_text({{13, "min = [5.0, 5.0]"}, {14, "max = [5.2, 5.2]"}}));
  expect_bad_input(run(file), {file.string() + ":12:", "fluid_block[0]"});
}

TEST_F(BadInput, DuplicateMeasurementName) {
  // A wave gauge named like the probe: both would head a column "bed".
  const fs::path file = write_case(
      "names.toml",
      case_text({{22, "position = [0.2, 0.0]\n\n[[wave_gauge]]\nname = \"bed\"\nx = 0.1"}}));
  expect_bad_input(run(file),
                   {file.string() + ":25:", "wave_gauge[0].name", "duplicate name 'bed'"});
}

TEST_F(BadInput, UnknownKey) {
  const fs::path file = write_case("typo.toml", case_text({{5, "spasing = 0.01"}}));
  expect_bad_input(run(file), {file.string() + ":5:", "particles.spasing", "unknown key"});
}

TEST_F(BadInput, BadSetValue) {
  const fs::path file = write_case("base.toml", case_text());
  // Not a number, out of range, unknown key, no '=', index out of range, not a table.
  expect_bad_input(run(file, {"ppe.theta=abc"}), {"ppe.theta", "--set"});
  expect_bad_input(run(file, {"ppe.theta=2"}), {"ppe.theta"});
  expect_bad_input(run(file, {"ppe.thta=0.5"}), {"ppe.thta", "unknown key"});
  expect_bad_input(run(file, {"ppe.theta"}), {"ppe.theta"});
  expect_bad_input(run(file, {"probe.3.position=[1,1]"}), {"probe.3.position"});
  expect_bad_input(run(file, {"particles.spacing.x=1"}), {"particles.spacing.x"});
  expect_bad_input(run(file, {"particles.spacing=-1"}), {"particles.spacing"});
}

TEST_F(BadInput, MissingCaseFile) {
  const fs::path file = tmp_ / "no_such_case.toml";
  expect_bad_input(run(file), {file.string(), "no such case file"});
}

TEST_F(BadInput, CaseFileThatIsNoFile) {
  // A directory once read as an empty case ("name: required key is missing"); a FIFO would
  // block the reader.
  const fs::path dir = tmp_ / "a_folder.toml";
  fs::create_directories(dir);
  expect_bad_input(run(dir), {dir.string(), "is a directory"});
  const fs::path fifo = tmp_ / "fifo.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  expect_bad_input(run(fifo), {fifo.string(), "not a regular file"});
}

TEST_F(BadInput, UnreadableCaseFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads every file";
  const fs::path file = write_case("secret.toml", case_text());
  fs::permissions(file, fs::perms::none);
  expect_bad_input(run(file), {file.string(), "cannot read the case file"});
}

TEST_F(BadInput, NonFiniteNumbers) {
  // In the file: the key and its line.
  expect_bad_input(run(write_case("end.toml", case_text({{7, "end = inf"}}))),
                   {"end.toml:7:", "time.end", "finite"});
  expect_bad_input(run(write_case("spacing.toml", case_text({{4, "spacing = nan"}}))),
                   {"spacing.toml:4:", "particles.spacing", "finite"});
  expect_bad_input(run(write_case("min.toml", case_text({{13, "min = [0.0, -inf]"}}))),
                   {"min.toml:13:", "fluid_block[0].min[1]", "finite"});
  // From --set: an infinite end time was accepted and the run never ended.
  const fs::path file = write_case("base.toml", case_text());
  expect_bad_input(run(file, {"time.end=inf"}), {"--set time.end", "finite"});
  expect_bad_input(run(file, {"time.output_interval=-inf"}), {"--set time.output_interval"});
  expect_bad_input(run(file, {"ppe.theta=nan"}), {"--set ppe.theta", "finite"});
  expect_bad_input(run(file, {"fluid.gravity=[0, -inf]"}), {"--set fluid.gravity[1]", "finite"});
  expect_bad_input(run(file, {"report.snapshot_times=[0.1, nan]"}),
                   {"--set report.snapshot_times[1]", "finite"});
}

TEST_F(BadInput, IntegersBeyondTheirRange) {
  // 2^32 + 2 dummy layers once became 2 when cut to an int.
  const fs::path file = write_case("base.toml", case_text());
  expect_bad_input(run(file, {"boundary.dummy_layers=4294967298"}),
                   {"--set boundary.dummy_layers", "[0, 10]"});
  expect_bad_input(run(file, {"ppe.max_iterations=99999999999"}), {"--set ppe.max_iterations"});
}

TEST_F(BadInput, DegeneratePolygonsAndWalls) {
  const fs::path crossing = write_case(
      "bowtie.toml", case_text({{12, "[[fluid_polygon]]"},
                                {13, "points = [[0.0, 0.0], [0.2, 0.2], [0.2, 0.0], [0.0, 0.2]]"},
                                {14, ""}}));
  expect_bad_input(run(crossing), {"bowtie.toml:13:", "fluid_polygon[0].points", "cross"});
  const fs::path flat =
      write_case("flat.toml", case_text({{12, "[[fluid_polygon]]"},
                                         {13, "points = [[0.0, 0.1], [0.1, 0.1], [0.2, 0.1]]"},
                                         {14, ""}}));
  expect_bad_input(run(flat), {"flat.toml:13:", "fluid_polygon[0].points", "no area"});
  const fs::path point =
      write_case("point.toml", case_text({{18, "points = [[0.1, 0.0], [0.1, 0.0]]"}}));
  expect_bad_input(run(point), {"point.toml:18:", "wall[0].points", "zero length"});
}

TEST_F(BadInput, MoreParticlesThanMemory) {
  // Once `internal error: std::bad_alloc` and exit code 1. Refused before any particle is
  // made, with the count and the memory it would need.
  const fs::path file = write_case("base.toml", case_text());
  const CommandResult r = run(file, {"particles.spacing=1e-5"});
  expect_bad_input(r, {"--set particles.spacing", "4e+08 particles", "of memory", "available"});
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  // The same for `isph check`, and for a spacing in the file.
  const fs::path fine = write_case("fine.toml", case_text({{4, "spacing = 1e-5"}}));
  expect_bad_input(run_isph({"check", fine.string()}, tmp_.path()),
                   {"fine.toml:4:", "particles.spacing", "of memory"});
}

TEST_F(BadInput, DomainTooLargeForTheNeighbourGrid) {
  // Few particles, but a second fluid block a thousand kilometres away: the neighbour grid
  // over the domain would need more cells than its int index can number.
  const fs::path file = write_case(
      "wide.toml",
      case_text({{15, "[[fluid_block]]\nmin = [1.0e6, 1.0e6]\nmax = [1.00001e6, 1.00001e6]"}}));
  expect_bad_input(run(file), {"wide.toml:4:", "particles.spacing", "neighbour grid", "cells"});
}

// ---------------------------------------------------------------------------------------
// Every shipped case runs a few steps. One test loops over the files found in cases/ when
// it runs, so a new case is covered without re-running CMake or rebuilding (a test per case
// made by gtest's parametrisation would be fixed when ctest last discovered the tests).

std::vector<std::string> shipped_cases() {
  std::vector<std::string> out;
  const fs::path dir = fs::path(ISPH_SOURCE_DIR) / "cases";
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".toml") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

int count_data_rows(const std::string& csv) {
  int lines = 0;
  for (char c : csv) lines += c == '\n';
  return lines - 1;  // minus the header
}

TEST(ShippedCases, EachRunsThreeSteps) {
  const auto cases = shipped_cases();
  // Not vacuous: the two cases known to exist are among them.
  const auto has = [&](const std::string& stem) {
    return std::any_of(cases.begin(), cases.end(),
                       [&](const std::string& c) { return fs::path(c).stem() == stem; });
  };
  EXPECT_TRUE(has("hydrostatic"));
  EXPECT_TRUE(has("dambreak_lee2011"));
  for (const auto& file : cases) {
    SCOPED_TRACE(file);
    TempDir tmp;
    const fs::path out = tmp / "out";
    const CommandResult r =
        run_isph({"run", file, "--out", out.string(), "--set", "time.max_steps=3"}, tmp.path());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    if (r.exit_code != 0) continue;
    EXPECT_EQ(count_data_rows(read_text(out / "diagnostics.csv")), 3);
    const std::string json = read_text(out / "run.json");
    EXPECT_TRUE(std::regex_search(json, std::regex(R"("status"\s*:\s*"completed")")))
        << json.substr(0, 400);
    EXPECT_TRUE(std::regex_search(json, std::regex(R"("steps"\s*:\s*3\b)")));
    EXPECT_TRUE(fs::is_regular_file(out / "particles.pvd"));
    int vtu = 0;
    for (const auto& e : fs::directory_iterator(out)) vtu += e.path().extension() == ".vtu";
    EXPECT_GE(vtu, 1);
    EXPECT_TRUE(fs::is_regular_file(out / "particles_000000.vtu"));
  }
}

// ---------------------------------------------------------------------------------------
// VTU snapshots read by a real reader (VTK's Python bindings, python3-vtk9).

constexpr const char* kPython = "/usr/bin/python3";

bool python_has_vtk(const fs::path& scratch) {
  if (!fs::exists(kPython)) return false;
  const CommandResult r =
      isph::test::run_command(std::string(kPython) + " -c 'import vtkmodules.vtkIOXML'", scratch);
  return r.exit_code == 0;
}

// Reads the snapshot with vtkXMLUnstructuredGridReader and checks it against run.json:
// point count = fluid + wall + dummy, the arrays a user plots exist with one tuple per
// point, and the kind array matches the counts.
constexpr const char* kVtuCheck = R"PY(
import json, math, sys
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
vtu, run_json = sys.argv[1], sys.argv[2]
counts = json.load(open(run_json))["particles"]
expected = counts["fluid"] + counts["wall"] + counts["dummy"]
r = vtkXMLUnstructuredGridReader()
r.SetFileName(vtu)
r.Update()
grid = r.GetOutput()
errors = []
if grid.GetNumberOfPoints() != expected:
    errors.append(f"points {grid.GetNumberOfPoints()} != fluid+wall+dummy {expected}")
pd = grid.GetPointData()
components = {"pressure": 1, "velocity": 3, "density": 1, "kind": 1, "free_surface": 1,
              "density_error": 1, "velocity_divergence": 1}
for name, nc in components.items():
    a = pd.GetArray(name)
    if a is None:
        errors.append(f"array {name} missing")
        continue
    if a.GetNumberOfTuples() != expected or a.GetNumberOfComponents() != nc:
        errors.append(f"array {name}: {a.GetNumberOfTuples()} x {a.GetNumberOfComponents()}")
kind = pd.GetArray("kind")
if kind is not None:
    n = [0, 0, 0]
    for i in range(kind.GetNumberOfTuples()):
        n[int(kind.GetValue(i))] += 1
    if n != [counts["fluid"], counts["wall"], counts["dummy"]]:
        errors.append(f"kind counts {n} != run.json {counts}")
p = pd.GetArray("pressure")
if p is not None and not all(math.isfinite(p.GetValue(i)) for i in range(p.GetNumberOfTuples())):
    errors.append("non-finite pressure")
print("\n".join(errors) if errors else f"ok: {expected} points")
sys.exit(1 if errors else 0)
)PY";

TEST(VtuOutput, ReadableByVtk) {
  TempDir tmp;
  if (!python_has_vtk(tmp.path()))
    GTEST_SKIP() << "python3-vtk9 is not installed for /usr/bin/python3";
  const fs::path out = tmp / "out";
  const fs::path hydrostatic = fs::path(ISPH_SOURCE_DIR) / "cases" / "hydrostatic.toml";
  const CommandResult run =
      run_isph({"run", hydrostatic.string(), "--out", out.string(), "--set", "time.max_steps=1"},
               tmp.path());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const fs::path script = tmp / "check_vtu.py";
  write_text(script, kVtuCheck);
  for (const char* snapshot : {"particles_000000.vtu", "particles_000001.vtu"}) {
    ASSERT_TRUE(fs::exists(out / snapshot)) << snapshot;
    const CommandResult r = isph::test::run_command(
        std::string(kPython) + " " + isph::test::shell_quote(script.string()) + " " +
            isph::test::shell_quote((out / snapshot).string()) + " " +
            isph::test::shell_quote((out / "run.json").string()),
        tmp.path());
    EXPECT_EQ(r.exit_code, 0) << snapshot << ": " << r.out << r.err;
  }
}

// ---------------------------------------------------------------------------------------
// --set overrides, seen through `isph check` (which prints the resolved case as TOML after
// a one-line summary).

toml::table checked_case(const CommandResult& r) {
  const auto eol = r.out.find('\n');
  return toml::parse(r.out.substr(eol == std::string::npos ? 0 : eol + 1));
}

TEST(SetOverrides, ReplaceScalarValues) {
  TempDir tmp;
  const std::string file = (fs::path(ISPH_SOURCE_DIR) / "cases" / "hydrostatic.toml").string();
  const CommandResult plain = run_isph({"check", file}, tmp.path());
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const toml::table before = checked_case(plain);
  EXPECT_EQ(before["ppe"]["source_term"].value<std::string>(), "mixed");  // as in the file
  EXPECT_EQ(before["ppe"]["theta"].value<double>(), 0.03);

  const CommandResult r = run_isph(
      {"check", file, "--set", "ppe.source_term=divergence", "--set", "ppe.theta=0.5"}, tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const toml::table after = checked_case(r);
  EXPECT_EQ(after["ppe"]["source_term"].value<std::string>(), "divergence");
  EXPECT_EQ(after["ppe"]["theta"].value<double>(), 0.5);
  // Keys not overridden keep their values.
  EXPECT_EQ(after["particles"]["spacing"].value<double>(), 0.02);
}

TEST(SetOverrides, IndexIntoArrayOfTables) {
  TempDir tmp;
  const std::string file = (fs::path(ISPH_SOURCE_DIR) / "cases" / "dambreak_lee2011.toml").string();
  const CommandResult r =
      run_isph({"check", file, "--set", "probe.0.position=[1.6,0.03]"}, tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const toml::table t = checked_case(r);
  const toml::array* pos = t["probe"][0]["position"].as_array();
  ASSERT_NE(pos, nullptr) << r.out;
  ASSERT_EQ(pos->size(), 2u);
  EXPECT_EQ(pos->get(0)->value<double>(), 1.6);
  EXPECT_EQ(pos->get(1)->value<double>(), 0.03);  // was 0.02 in the file
  EXPECT_EQ(t["probe"][0]["name"].value<std::string>(), "P");
}

}  // namespace

namespace {

// What `isph check` prints after its first line is a case file: it reads back (references
// need not resolve) to the same table.
TEST(CheckOutput, ReadsBackAsTheSameCase) {
  TempDir tmp;
  const fs::path cases = fs::path(ISPH_SOURCE_DIR) / "cases";
  const CommandResult first =
      run_isph({"check", (cases / "dambreak_colagrossi2003.toml").string()}, tmp.path());
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_EQ(first.out.find("resolved_file"), std::string::npos);
  const fs::path copy = tmp.path() / "checked.toml";
  {
    std::ofstream out(copy);
    out << checked_case(first);
  }
  const CommandResult again = run_isph({"check", copy.string()}, tmp.path());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  std::ostringstream a, b;
  a << checked_case(first);
  b << checked_case(again);
  EXPECT_EQ(a.str(), b.str());
}

}  // namespace

namespace {

// `isph study`: the three source terms as separate runs, a study.json that lists them, and
// by default as many variants at a time as the cores hold solver ranks.
TEST(Study, RunsTheThreeSourceTermsAndRecordsThem) {
  TempDir tmp;
  const fs::path file = fs::path(ISPH_SOURCE_DIR) / "cases" / "dambreak_lee2011.toml";
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  for (int ranks : {1, 2}) {
    SCOPED_TRACE("solver_ranks = " + std::to_string(ranks));
    const fs::path out = tmp / ("study" + std::to_string(ranks));
    const CommandResult r =
        run_isph({"study", file.string(), "--out", out.string(), "--no-snapshots", "--no-report",
                  "--set", "particles.spacing=0.04", "--set", "time.max_steps=3", "--set",
                  "ppe.solver=hypre", "--set", "ppe.solver_ranks=" + std::to_string(ranks)},
                 tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string study = read_text(out / "study.json");
    const int jobs = std::max(1, cores / ranks);
    EXPECT_TRUE(
        std::regex_search(study, std::regex("\"jobs\"\\s*:\\s*" + std::to_string(jobs) + "\\b")))
        << study.substr(0, 400);
    for (const std::string variant : {"density", "divergence", "mixed"}) {
      const std::string run = read_text(out / variant / "run.json");
      EXPECT_TRUE(std::regex_search(run, std::regex(R"("status"\s*:\s*"completed")"))) << variant;
      EXPECT_TRUE(std::regex_search(run, std::regex(R"("steps"\s*:\s*3\b)"))) << variant;
    }
  }
}

}  // namespace

// Without OMP_NUM_THREADS a small case runs on one thread whatever the cores
// (isph/io/threads.hpp); OMP_NUM_THREADS is obeyed as given.
TEST(Threads, FollowTheWorkUnlessSet) {
  TempDir tmp;
  const std::string file = (fs::path(ISPH_SOURCE_DIR) / "cases" / "hydrostatic.toml").string();
  const auto run_json = [&](const std::string& env, const std::string& name) {
    const fs::path out = tmp / name;
    const CommandResult r = isph::test::run_command(
        env + " " + isph::test::shell_quote(ISPH_BINARY) + " run " + isph::test::shell_quote(file) +
            " --out " + isph::test::shell_quote(out.string()) +
            " --no-snapshots --set time.max_steps=2",
        tmp.path());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return read_text(out / "run.json");
  };
  const std::string chosen = run_json("env -u OMP_NUM_THREADS", "chosen");
  EXPECT_TRUE(std::regex_search(chosen, std::regex(R"("threads"\s*:\s*1\b)"))) << chosen;
  EXPECT_TRUE(std::regex_search(chosen, std::regex(R"("threads_follow_load"\s*:\s*true)")));
  const std::string given = run_json("env OMP_NUM_THREADS=2", "given");
  EXPECT_TRUE(std::regex_search(given, std::regex(R"("threads"\s*:\s*2\b)"))) << given;
  EXPECT_TRUE(std::regex_search(given, std::regex(R"("threads_follow_load"\s*:\s*false)")));
}
