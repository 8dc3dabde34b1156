// Robustness of the input path: about a thousand random mutations of the shipped case files
// (deleted keys, values of another type, extreme and non-finite numbers, garbage bytes,
// degenerate polygons, blocks and walls, broken --set options), each read, checked and
// built as `isph check` does (prepare_case). Each must be accepted or refused with an
// InputError (exit code 2) whose message names the case file; anything else (another
// exception, which the CLI reports as exit 3, a crash, a hang) fails the test and prints
// the mutation. The seed is fixed so a failure can be replayed; ISPH_MUTATION_SEED explores
// others.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <thread>

#include "isph/io/case_reader.hpp"
#include "isph/io/preflight.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using isph::test::read_text;
using isph::test::TempDir;
using isph::test::write_text;

// Memory given to prepare_case: a mutation that asks for more is refused like on a small
// machine (and the test never builds more than about 100,000 particles).
constexpr double kMemoryBudget = 300e6;
constexpr int kMutationsPerCase = 200;
constexpr double kSecondsPerMutation = 20.0;  // the watchdog's limit for one mutation

// AddressSanitizer (bench/sanitize.sh) reserves terabytes of shadow address space at start,
// which no `ulimit -v` leaves it: there the mutations go through the reader only.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

// What is being tried, for the crash handler and the watchdog (written before each try).
char g_current[8192];

extern "C" void report_crash(int sig) {
  const char head[] = "\nmutation test: crashed on this mutation:\n";
  (void)!::write(STDERR_FILENO, head, sizeof head - 1);
  (void)!::write(STDERR_FILENO, g_current, std::strlen(g_current));
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void remember(const std::string& what) {
  const std::size_t n = std::min(what.size(), sizeof g_current - 2);
  std::memcpy(g_current, what.data(), n);
  g_current[n] = '\n';
  g_current[n + 1] = '\0';
}

// ---------------------------------------------------------------------------------------
// Places in a parsed case where a mutation can act.

struct Slot {
  toml::node* parent;  // a table or an array
  std::string key;     // in a table
  std::size_t index;   // in an array
  toml::node* node;
  std::string path;
};

void collect(toml::node& n, const std::string& path, std::vector<Slot>& out) {
  if (toml::table* t = n.as_table()) {
    for (auto&& [k, v] : *t) {
      const std::string p = path.empty() ? std::string(k.str()) : path + "." + std::string(k.str());
      out.push_back({t, std::string(k.str()), 0, &v, p});
      collect(v, p, out);
    }
  } else if (toml::array* a = n.as_array()) {
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string p = path + "[" + std::to_string(i) + "]";
      out.push_back({a, "", i, a->get(i), p});
      collect(*a->get(i), p, out);
    }
  }
}

template <class V>
void assign(const Slot& s, V&& value) {
  if (toml::table* t = s.parent->as_table()) {
    t->insert_or_assign(s.key, std::forward<V>(value));
  } else {
    toml::array* a = s.parent->as_array();
    a->replace(a->cbegin() + static_cast<std::ptrdiff_t>(s.index), std::forward<V>(value));
  }
}

void erase(const Slot& s) {
  if (toml::table* t = s.parent->as_table()) {
    t->erase(s.key);
  } else {
    toml::array* a = s.parent->as_array();
    a->erase(a->cbegin() + static_cast<std::ptrdiff_t>(s.index));
  }
}

toml::array points(const std::vector<std::pair<double, double>>& pts) {
  toml::array a;
  for (auto [x, y] : pts) a.push_back(toml::array{x, y});
  return a;
}

class Mutator {
 public:
  explicit Mutator(unsigned seed) : random_(seed) {}

  std::size_t pick(std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(random_);
  }
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(random_);
  }

  // One mutation of the parsed case; returns what it did.
  std::string mutate_tree(toml::table& root) {
    std::vector<Slot> slots;
    collect(root, "", slots);
    switch (pick(6)) {
      case 0: {  // delete a key, a table or an array element
        const Slot& s = slots[pick(slots.size())];
        erase(s);
        return "deleted " + s.path;
      }
      case 1: {  // a value of another type
        const Slot& s = slots[pick(slots.size())];
        return "retyped " + s.path + " to " + retype(s);
      }
      case 2:
      case 3: {  // an extreme or non-finite number where a number is
        std::vector<const Slot*> numbers;
        for (const auto& s : slots)
          if (s.node->is_number()) numbers.push_back(&s);
        if (numbers.empty()) return "no number to change";
        const Slot& s = *numbers[pick(numbers.size())];
        return "set " + s.path + " = " + extreme(s);
      }
      case 4:
        return degenerate_region(root);
      default:
        return degenerate_wall(root);
    }
  }

  // Garbage in the text itself.
  std::string mutate_text(std::string& text) {
    if (text.empty()) return "empty";
    const std::size_t at = pick(text.size());
    switch (pick(6)) {
      case 0:
        text.resize(at);
        return "truncated at byte " + std::to_string(at);
      case 1: {
        std::string bytes;
        for (std::size_t i = 0, n = 1 + pick(16); i < n; ++i)
          bytes.push_back(static_cast<char>(pick(256)));
        text.insert(at, bytes);
        return "inserted " + std::to_string(bytes.size()) + " random bytes at " +
               std::to_string(at);
      }
      case 2:
        text[at] = static_cast<char>(pick(256));
        return "replaced byte " + std::to_string(at);
      case 3: {
        const char* tokens[] = {"[",   "]",           "[[",           "]]",       "=",  "\"",
                                "'''", "\n[fluid]\n", "\nname = 1\n", "{",        "}",  ",",
                                ".",   "#",           "\\",           "\xff\xfe", "\0", "1e99999",
                                "0x"};
        const std::string t = tokens[pick(std::size(tokens))];
        text.insert(at, t);
        return "inserted a token at " + std::to_string(at);
      }
      case 4: {  // delete a line
        const std::size_t b = text.rfind('\n', at), e = text.find('\n', at);
        text.erase(b == std::string::npos ? 0 : b,
                   e == std::string::npos ? std::string::npos : e - b);
        return "deleted the line around byte " + std::to_string(at);
      }
      default: {  // duplicate a line (a repeated key or table)
        const std::size_t b = text.rfind('\n', at), e = text.find('\n', at);
        const std::size_t from = b == std::string::npos ? 0 : b + 1;
        const std::string line =
            text.substr(from, e == std::string::npos ? std::string::npos : e - from);
        text.insert(from, line + "\n");
        return "duplicated the line around byte " + std::to_string(at);
      }
    }
  }

  // A broken or extreme --set option.
  std::string random_override(const std::vector<Slot>& slots) {
    const char* odd[] = {"=1",
                         "a..b=1",
                         ".=2",
                         "particles=3",
                         "particles.spacing.x=1",
                         "probe.99.position=[0,0]",
                         "wall.0.points.0=[1]",
                         "wall.-1.name=x",
                         "wall.18446744073709551616.name=x",
                         "fluid_block.0=5",
                         "time.end=inf",
                         "time.end=nan",
                         "particles.spacing=1e-300",
                         "particles.spacing=-0",
                         "name=",
                         "name=[",
                         "ppe={}",
                         "time.end=1\nname=2",
                         "initial.solitary_wave.height=1"};
    if (pick(2) == 0) return odd[pick(std::size(odd))];
    const Slot& s = slots[pick(slots.size())];
    std::string key;
    for (char c : s.path) key += c == '[' ? '.' : c == ']' ? '\0' : c;
    key.erase(std::remove(key.begin(), key.end(), '\0'), key.end());
    const char* values[] = {"0",
                            "-1",
                            "1e308",
                            "-inf",
                            "nan",
                            "\"text\"",
                            "true",
                            "[]",
                            "[1, 2]",
                            "{a = 1}",
                            "9223372036854775807",
                            "1979-05-27"};
    return key + "=" + values[pick(std::size(values))];
  }

 private:
  std::string retype(const Slot& s) {
    switch (pick(8)) {
      case 0:
        assign(s, "text");
        return "a string";
      case 1:
        assign(s, true);
        return "a boolean";
      case 2:
        assign(s, int64_t{7});
        return "an integer";
      case 3:
        assign(s, 0.5);
        return "a float";
      case 4:
        assign(s, toml::array{});
        return "an empty array";
      case 5:
        assign(s, toml::array{1.0, 2.0, 3.0});
        return "an array of three";
      case 6:
        assign(s, toml::table{{"a", 1}});
        return "a table";
      default:
        assign(s, toml::date{1979, 5, 27});
        return "a date";
    }
  }

  std::string extreme(const Slot& s) {
    const double d = std::numeric_limits<double>::max();
    const double values[] = {0.0,
                             -0.0,
                             -1.0,
                             1e-300,
                             -1e-300,
                             5e-324,
                             1e300,
                             -1e300,
                             d,
                             -d,
                             std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             1e-9,
                             1e9,
                             0.5,
                             2.0};
    const int64_t integers[] = {0,
                                -1,
                                1,
                                2147483647,
                                2147483648LL,
                                -2147483649LL,
                                std::numeric_limits<int64_t>::max(),
                                std::numeric_limits<int64_t>::min()};
    if (pick(3) == 0) {
      const int64_t v = integers[pick(std::size(integers))];
      assign(s, v);
      return std::to_string(v);
    }
    const double v = values[pick(std::size(values))];
    assign(s, v);
    return fmt::format("{}", v);
  }

  toml::array* array_of_tables(toml::table& root, const char* key) {
    toml::array* a = root[key].as_array();
    return a && !a->empty() ? a : nullptr;
  }

  std::string degenerate_region(toml::table& root) {
    const double big = 1e12;
    const std::vector<std::vector<std::pair<double, double>>> polygons = {
        {},
        {{0.1, 0.1}},
        {{0.1, 0.1}, {0.2, 0.2}},
        {{0.1, 0.1}, {0.1, 0.1}, {0.1, 0.1}},
        {{0.0, 0.1}, {0.1, 0.1}, {0.3, 0.1}},                                      // collinear
        {{0.0, 0.0}, {0.3, 0.3}, {0.3, 0.0}, {0.0, 0.3}},                          // bow tie
        {{0.0, 0.0}, {0.3, 0.0}, {0.3, 0.3}, {0.3, 0.0}},                          // folds back
        {{0.0, 0.0}, {0.3, 0.0}, {0.3, 0.0}, {0.3, 0.3}, {0.0, 0.3}, {0.0, 0.0}},  // repeats,
                                                                                   // closed
        {{0.0, 0.0}, {0.3, 0.0}, {0.3, 0.3}, {0.0, 0.3}},
        {{0.0, 0.0}, {big, 0.0}, {big, big}, {0.0, big}},
        {{-big, -big}, {big, -big}, {0.0, 1e-12}},  // a huge sliver
        {{0.0, 0.0}, {1e-9, 0.0}, {1e-9, 1e-9}},    // tinier than a particle
        {{0.0, 0.0}, {100.0, 0.0}, {100.0, 1e-3}},  // a long thin sliver
    };
    const auto& pts = polygons[pick(polygons.size())];
    if (pick(2) == 0) {
      toml::array* polys = array_of_tables(root, "fluid_polygon");
      if (!polys) {
        root.insert_or_assign("fluid_polygon", toml::array{toml::table{}});
        polys = root["fluid_polygon"].as_array();
      }
      toml::table* poly = polys->get(pick(polys->size()))->as_table();
      if (!poly) return "a fluid polygon that is no table";  // retyped before
      poly->insert_or_assign("points", points(pts));
      return "a fluid polygon of " + std::to_string(pts.size()) + " degenerate points (kind " +
             std::to_string(&pts - polygons.data()) + ")";
    }
    const std::vector<std::pair<std::pair<double, double>, std::pair<double, double>>> blocks = {
        {{0.1, 0.1}, {0.1, 0.1}},
        {{0.2, 0.2}, {0.1, 0.1}},
        {{0.0, 0.0}, {1e-12, 1e-12}},
        {{0.0, 0.0}, {big, big}},
        {{-big, 0.0}, {big, 1e-3}},
        {{0.0, 0.0}, {1e3, 1e3}},
        {{1e6, 1e6}, {1e6 + 0.1, 1e6 + 0.1}},
        {{0.0, -1.0}, {0.1, 0.0}}};
    const auto& [lo, hi] = blocks[pick(blocks.size())];
    toml::array* list = array_of_tables(root, "fluid_block");
    if (!list) {
      root.insert_or_assign("fluid_block", toml::array{toml::table{}});
      list = root["fluid_block"].as_array();
    }
    toml::table* b = list->get(pick(list->size()))->as_table();
    if (!b) return "a fluid block that is no table";
    b->insert_or_assign("min", toml::array{lo.first, lo.second});
    b->insert_or_assign("max", toml::array{hi.first, hi.second});
    return fmt::format("a fluid block [{}, {}] - [{}, {}]", lo.first, lo.second, hi.first,
                       hi.second);
  }

  std::string degenerate_wall(toml::table& root) {
    toml::array* walls = array_of_tables(root, "wall");
    if (!walls) return "no wall";
    toml::table* w = walls->get(pick(walls->size()))->as_table();
    if (!w) return "a wall that is no table";
    const double big = 1e12;
    switch (pick(9)) {
      case 0:
        w->insert_or_assign("points", points({{0.5, 0.5}, {0.5, 0.5}}));
        return "a wall of one point twice";
      case 1:
        w->insert_or_assign("points", points({{0.5, 0.5}}));
        return "a wall of one point";
      case 2:
        w->insert_or_assign("points",
                            points({{0.0, 0.0}, {0.0, 0.0}, {1.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}}));
        return "a wall with zero-length segments";
      case 3:
        w->insert_or_assign("points", points({{0.0, 0.0}, {1.0, 0.0}, {0.0, 0.0}, {1.0, 0.0}}));
        return "a wall folding back on itself";
      case 4:
        w->insert_or_assign("points", points({{0.0, 0.0}, {big, 0.0}, {big, big}}));
        return "a wall of 1e12 m";
      case 5:
        w->insert_or_assign("points", points({{0.0, 0.0}, {1e-9, 0.0}}));
        return "a wall of 1 nm";
      case 6: {
        const auto* side = w->get("fluid_side");
        const bool right = side && side->value<std::string>() == "right";
        w->insert_or_assign("fluid_side", right ? "left" : "right");
        return "the fluid on the other side of a wall";
      }
      case 7:
        w->insert_or_assign("points", points({{-1.0, 0.3}, {5.0, 0.3}}));
        return "a wall through the fluid";
      default: {
        toml::table far = *w;
        far.insert_or_assign("name", "far_away");
        far.insert_or_assign("points", points({{1e7, 0.0}, {1e7 + 1.0, 0.0}}));
        walls->push_back(std::move(far));
        return "an extra wall 10,000 km away";
      }
    }
  }

  std::mt19937 random_;
};

std::vector<fs::path> shipped_cases() {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(fs::path(ISPH_SOURCE_DIR) / "cases"))
    if (e.path().extension() == ".toml") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(InputRobustness, RandomMutationsOfTheShippedCases) {
  unsigned seed = 20240612;
  if (const char* env = std::getenv("ISPH_MUTATION_SEED"))
    seed = static_cast<unsigned>(std::stoul(env));
  Mutator mutator(seed);
  TempDir tmp;
  std::signal(SIGSEGV, report_crash);
  std::signal(SIGABRT, report_crash);
  std::signal(SIGFPE, report_crash);
  std::signal(SIGBUS, report_crash);

  // One watchdog for the whole loop: a mutation that takes too long (a hang) ends the test
  // with the mutation printed.
  std::atomic<long> started{0};
  std::atomic<bool> done{false};
  std::thread watchdog([&] {
    long seen = -1;
    auto since = std::chrono::steady_clock::now();
    while (!done) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (started != seen) {
        seen = started;
        since = std::chrono::steady_clock::now();
      } else if (std::chrono::steady_clock::now() - since >
                 std::chrono::duration<double>(kSecondsPerMutation)) {
        const char head[] = "\nmutation test: no answer within the time limit on this mutation:\n";
        (void)!::write(STDERR_FILENO, head, sizeof head - 1);
        (void)!::write(STDERR_FILENO, g_current, std::strlen(g_current));
        std::_Exit(1);
      }
    }
  });

  int accepted = 0, refused = 0, through_binary = 0;
  double slowest = 0.0;
  std::string slowest_what;
  long tried = 0;
  const auto cases = shipped_cases();
  ASSERT_GE(cases.size(), 5u);
  for (const auto& original : cases) {
    const std::string text = read_text(original);
    const toml::table parsed = toml::parse(text, original.string());
    for (int m = 0; m < kMutationsPerCase; ++m) {
      // A quarter garbage bytes, a tenth broken --set options, the rest one to three
      // mutations of the parsed case.
      std::string mutated, what;
      std::vector<std::string> overrides;
      toml::table root = parsed;
      const std::size_t kind = mutator.pick(20);
      if (kind < 5) {
        std::ostringstream s;
        s << root;
        mutated = s.str();
        what = mutator.mutate_text(mutated);
      } else {
        for (std::size_t i = 0, n = 1 + mutator.pick(3); i < n; ++i)
          what += (what.empty() ? "" : "; ") + mutator.mutate_tree(root);
        std::ostringstream s;
        s << root;
        mutated = s.str();
        if (kind < 7) {
          std::vector<Slot> slots;
          collect(root, "", slots);
          if (!slots.empty()) {
            overrides.push_back(mutator.random_override(slots));
            what += "; --set " + overrides.back();
          }
        }
      }
      const fs::path file = tmp / (original.stem().string() + "_mutant.toml");
      write_text(file, mutated);
      const std::string description =
          fmt::format("{} #{}: {}\n--- case file ---\n{}", original.filename().string(), m, what,
                      mutated.substr(0, 6000));
      remember(description);
      ++started;
      const auto t0 = std::chrono::steady_clock::now();
      try {
        const isph::PreparedCase prepared =
            isph::prepare_case(file.string(), overrides, kMemoryBudget);
        // What `isph check` prints: an accepted case holds finite numbers only.
        const toml::table printed = isph::case_to_table(prepared.config, false);
        std::vector<Slot> values;
        toml::table copy = printed;
        collect(copy, "", values);
        for (const auto& v : values)
          if (auto d = v.node->value_exact<double>(); d && !std::isfinite(*d))
            ADD_FAILURE() << "accepted with " << v.path << " = " << *d << "\n" << description;
        // Every fifth accepted case also takes two steps: it may fail as a simulation
        // (SimulationError, exit 3), but not otherwise.
        if (accepted % 5 == 0) {
          try {
            prepared.simulation->step();
            prepared.simulation->step();
          } catch (const isph::SimulationError&) {
          } catch (const std::exception& e) {
            ADD_FAILURE() << "a step threw " << e.what() << "\n" << description;
          }
        }
        ++accepted;
      } catch (const isph::InputError& e) {
        ++refused;
        const std::string message = e.what();
        EXPECT_NE(message.find(file.string()), std::string::npos)
            << "the message does not name the case file: " << message << "\n"
            << description;
      } catch (const std::exception& e) {
        ADD_FAILURE() << "not an input error (exit 3 in the CLI): " << e.what() << "\n"
                      << description;
      }
      // Every 25th mutation also goes through the binary: exit code 0 or 2 (with a message).
      // Under an address-space limit of 2 GB, which the memory estimate honours like a small
      // machine (the grid of a wall 10,000 km away takes 12 GB and fits this one).
      if (!kAddressSanitizer && tried % 25 == 0) {
        std::string command = "ulimit -v 2000000; exec " + isph::test::shell_quote(ISPH_BINARY) +
                              " check " + isph::test::shell_quote(file.string());
        for (const auto& o : overrides) command += " --set " + isph::test::shell_quote(o);
        const isph::test::CommandResult r = isph::test::run_command(command, tmp.path());
        EXPECT_TRUE(r.exit_code == 0 || (r.exit_code == 2 && r.err.find("isph: bad input: ") == 0))
            << "isph check: exit code " << r.exit_code << ": " << r.err << "\n"
            << description;
        ++through_binary;
      }
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (seconds > slowest) {
        slowest = seconds;
        slowest_what = description.substr(0, description.find('\n'));
      }
      ++tried;
    }
  }
  done = true;
  watchdog.join();
  std::signal(SIGSEGV, SIG_DFL);
  std::signal(SIGABRT, SIG_DFL);
  std::signal(SIGFPE, SIG_DFL);
  std::signal(SIGBUS, SIG_DFL);
  std::printf(
      "mutation test (seed %u): %ld mutations, %d accepted, %d refused as bad input, %d "
      "also through isph check; slowest %.2f s: %s\n",
      seed, tried, accepted, refused, through_binary, slowest, slowest_what.c_str());
  // Not vacuous: most mutations are refused, and some still read (a changed number in range,
  // a deleted optional key).
  EXPECT_EQ(tried, static_cast<long>(cases.size()) * kMutationsPerCase);
  EXPECT_GT(refused, tried / 3);
  EXPECT_GT(accepted, tried / 20);
}

}  // namespace
