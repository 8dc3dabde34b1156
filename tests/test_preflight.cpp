// What is checked before a case is built: the particle and memory estimate against what the
// builder makes, and the refusal of what does not fit.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "isph/io/case_reader.hpp"
#include "isph/io/preflight.hpp"
#include "isph/io/threads.hpp"

namespace {

namespace fs = std::filesystem;

std::vector<std::string> shipped_cases() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(fs::path(ISPH_SOURCE_DIR) / "cases"))
    if (e.path().extension() == ".toml") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

// The estimate counts particles from areas and lengths. For every shipped case, at the
// shipped spacing and at twice it: fluid from 5 % under to 10 % over what the builder makes
// (blocks exactly; the lattice points dropped within dx/2 of sloping walls make the estimate
// of the Robertson polygons 6 % high at twice the spacing), wall and dummy within 5 %.
TEST(ResourceEstimate, CountsMatchTheBuiltCases) {
  const auto cases = shipped_cases();
  ASSERT_GE(cases.size(), 5u);
  for (const auto& file : cases) {
    for (const char* factor : {"1", "2"}) {
      SCOPED_TRACE(file + " spacing x " + factor);
      const isph::Case plain = isph::read_case(file);
      const std::string set =
          fmt::format("particles.spacing={}", plain.particles.spacing * std::stod(factor));
      const isph::PreparedCase prepared = isph::prepare_case(file, {set});
      const auto& p = prepared.simulation->particles();
      const isph::ResourceEstimate& e = prepared.estimate;
      const double fluid = static_cast<double>(p.n_fluid);
      EXPECT_GE(e.fluid, 0.95 * fluid);
      EXPECT_LE(e.fluid, 1.10 * fluid);
      const double boundary = static_cast<double>(p.n_wall + p.n_dummy);
      EXPECT_NEAR(e.boundary, boundary, 0.05 * boundary);
      EXPECT_GE(e.bytes, isph::kRunBaseBytes + isph::kRunBytesPerParticle * 0.95 * p.size());
    }
  }
}

TEST(ResourceEstimate, RefusesWhatExceedsTheMemoryGiven) {
  const std::string file = (fs::path(ISPH_SOURCE_DIR) / "cases" / "hydrostatic.toml").string();
  const isph::PreparedCase fits = isph::prepare_case(file, {}, 1e9);
  EXPECT_LT(fits.estimate.bytes, 1e9);
  // The same case with a budget just under its estimate: refused, naming the key and the count.
  try {
    isph::prepare_case(file, {}, fits.estimate.bytes * 0.99);
    FAIL() << "not refused";
  } catch (const isph::InputError& e) {
    const std::string what = e.what();
    // The line of `spacing = ...` in the file.
    std::ifstream in(file);
    std::string line;
    int spacing_line = 0;
    for (int n = 1; std::getline(in, line); ++n)
      if (line.rfind("spacing", 0) == 0) {
        spacing_line = n;
        break;
      }
    ASSERT_GT(spacing_line, 0);
    EXPECT_NE(what.find(fmt::format("{}:{}: particles.spacing", file, spacing_line)),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("1.63e+03 particles"), std::string::npos) << what;
  }
}

TEST(ResourceEstimate, AvailableMemoryIsPlausible) {
  const double available = isph::available_memory_bytes();
  EXPECT_GT(available, 10e6);
  EXPECT_LT(available, 1e15);
}

TEST(ResourceEstimate, FormatsBytes) {
  EXPECT_EQ(isph::format_bytes(512), "512 B");
  EXPECT_EQ(isph::format_bytes(2000), "2.0 kB");
  EXPECT_EQ(isph::format_bytes(103e6), "103 MB");
  EXPECT_EQ(isph::format_bytes(6.5e12), "6.5 TB");
}

}  // namespace

// The thread count of a run without OMP_NUM_THREADS (isph/io/threads.hpp): one per free core,
// none for fewer than kParticlesPerThread particles each, always at least one.
TEST(ThreadChoice, FollowsTheParticlesAndTheFreeCores) {
  const long n = isph::kParticlesPerThread;
  EXPECT_EQ(isph::choose_threads(1378, 2, 0.0), 1);       // the hydrostatic tank, idle
  EXPECT_EQ(isph::choose_threads(2 * n - 1, 2, 0.0), 1);  // not enough for two
  EXPECT_EQ(isph::choose_threads(2 * n, 2, 0.0), 2);      // enough, idle: every core
  EXPECT_EQ(isph::choose_threads(100 * n, 2, 0.0), 2);    // never more than the cores
  EXPECT_EQ(isph::choose_threads(100 * n, 2, 0.4), 2);    // a job now and then is no job
  EXPECT_EQ(isph::choose_threads(100 * n, 2, 0.6), 1);    // one busy core
  EXPECT_EQ(isph::choose_threads(100 * n, 2, 5.0), 1);    // more jobs than cores
  EXPECT_EQ(isph::choose_threads(100 * n, 8, 3.0), 5);    // the free cores
  EXPECT_EQ(isph::choose_threads(3 * n, 8, 0.0), 3);      // the work
}

// This process's own threads are not counted as other jobs: two busy loops here leave the count
// where it was without them, give or take one job of the machine's, which come and go (counted,
// they would add two).
TEST(ThreadChoice, OwnThreadsAreNotOtherJobs) {
  ASSERT_GE(isph::other_runnable_tasks(), 0) << "/proc/loadavg unreadable";
  const auto median_of_51 = [] {  // 51 samples 0.2 ms apart
    std::vector<int> n;
    for (int i = 0; i < 51; ++i) {
      n.push_back(isph::other_runnable_tasks());
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    std::nth_element(n.begin(), n.begin() + 25, n.end());
    return n[25];
  };
  std::atomic<bool> stop{false};
  std::atomic<int> started{0};
  std::vector<std::thread> spinners;
  for (int k = 0; k < 2; ++k)
    spinners.emplace_back([&] {
      ++started;
      while (!stop.load()) {
      }
    });
  while (started.load() < 2) std::this_thread::yield();
  const int with_spinners = median_of_51();
  stop = true;
  for (auto& t : spinners) t.join();
  const int alone = median_of_51();
  EXPECT_LE(with_spinners, alone + 1) << "alone " << alone;
}
