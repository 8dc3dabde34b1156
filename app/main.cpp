// isph: incompressible SPH for violent free-surface flows. The command line only.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <unistd.h>

#include "isph/cases/builder.hpp"
#include "isph/io/case_reader.hpp"
#include "isph/io/runner.hpp"
#include "isph/solver/simulation.hpp"

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitFailed = 3;

// Reads a case and builds its particles, turning geometry errors into input errors.
isph::Case load(const std::string& file, const std::vector<std::string>& sets) {
  isph::Case c = isph::read_case(file, sets);
  try {
    isph::Simulation probe(c);
  } catch (const isph::GeometryError& e) {
    // The builder knows the key ("fluid_block[0]"), not the line: look it up in the file.
    std::string where = file;
    try {
      const toml::table root = toml::parse_file(file);
      if (const toml::node* n = root.at_path(e.key).node(); n && n->source().begin.line > 0)
        where = fmt::format("{}:{}", file, n->source().begin.line);
    } catch (const toml::parse_error&) {
    }
    throw isph::InputError(fmt::format("{}: {}: {}", where, e.key, e.what()));
  }
  return c;
}

int run(const std::string& file, const std::string& out, const std::vector<std::string>& sets,
        bool no_snapshots) {
  const isph::Case c = load(file, sets);
  isph::RunOptions options;
  options.progress = isatty(STDERR_FILENO) != 0;
  options.snapshots = !no_snapshots;
  std::fprintf(stderr, "isph: %s (%s), output in %s\n", c.name.c_str(),
               isph::to_string(c.ppe.source_term).c_str(), out.c_str());
  const isph::RunSummary s = isph::run_case(c, out, options);
  if (!s.ok) {
    std::fprintf(stderr, "isph: simulation failed: %s\nisph: last good state (t = %.6g s, step %ld) "
                 "written to %s\n", s.error.c_str(), s.simulated_time, s.steps, out.c_str());
    return kExitFailed;
  }
  std::fprintf(stderr, "isph: done, %ld steps to t = %.6g s in %.1f s\n", s.steps,
               s.simulated_time, s.wall_seconds);
  return 0;
}

int check(const std::string& file, const std::vector<std::string>& sets) {
  const isph::Case c = load(file, sets);
  const isph::Simulation sim(c);
  const auto& p = sim.particles();
  std::cout << fmt::format("{}: {} fluid, {} wall, {} dummy particles; h = {:.4g} m\n", c.name,
                           p.n_fluid, p.n_wall, p.n_dummy, c.smoothing_length());
  std::cout << isph::case_to_table(c) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"isph: incompressible SPH for violent free-surface flows"};
  app.set_version_flag("--version", std::string("isph ") + ISPH_VERSION);
  app.require_subcommand(1);

  std::string case_file, out_dir;
  std::vector<std::string> sets;
  bool no_snapshots = false;
  auto* run_cmd = app.add_subcommand("run", "Run a case");
  run_cmd->add_option("case", case_file, "Case file (TOML)")->required();
  run_cmd->add_option("--out", out_dir, "Output folder")->required();
  run_cmd->add_option("--set", sets, "Override a case key: dotted.key=value (repeatable)");
  run_cmd->add_flag("--no-snapshots", no_snapshots, "Write no VTU particle snapshots");

  auto* check_cmd = app.add_subcommand("check", "Validate a case and print it with its defaults");
  check_cmd->add_option("case", case_file, "Case file (TOML)")->required();
  check_cmd->add_option("--set", sets, "Override a case key: dotted.key=value (repeatable)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitBadInput;
  }
  try {
    if (*run_cmd) return run(case_file, out_dir, sets, no_snapshots);
    if (*check_cmd) return check(case_file, sets);
  } catch (const isph::InputError& e) {
    std::fprintf(stderr, "isph: bad input: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "isph: bad input: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "isph: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
