#include "isph/io/case_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "isph/cases/names.hpp"
#include "isph/verification/problems.hpp"

namespace isph {

namespace {

struct Context {
  std::string file;
  std::set<std::string> overridden;  // dotted paths set on the command line
};

std::string where(const Context& ctx, const std::string& key, const toml::node* node) {
  // The key was set, or the array or table it lies in ("fluid.gravity[1]" of
  // --set fluid.gravity=[0,-inf]).
  for (const auto& set : ctx.overridden)
    if (key == set || (key.size() > set.size() && key.compare(0, set.size(), set) == 0 &&
                       (key[set.size()] == '.' || key[set.size()] == '[')))
      return fmt::format("{}: --set {}", ctx.file, key);
  if (node && node->source().begin.line > 0)
    return fmt::format("{}:{}: {}", ctx.file, node->source().begin.line, key);
  return fmt::format("{}: {}", ctx.file, key);
}

[[noreturn]] void fail(const Context& ctx, const std::string& key, const toml::node* node,
                       const std::string& what) {
  throw InputError(fmt::format("{}: {}", where(ctx, key, node), what));
}

// Reads the keys of one table, remembering which were used so unknown ones are reported.
class TableReader {
 public:
  TableReader(const Context& ctx, const toml::table* table, std::string prefix)
      : ctx_(ctx), table_(table), prefix_(std::move(prefix)) {}

  std::string path(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }
  const toml::node* node(const std::string& key) {
    used_.insert(key);
    return table_ ? table_->get(key) : nullptr;
  }

  double number(const std::string& key, std::optional<double> fallback = std::nullopt) {
    const toml::node* n = node(key);
    if (!n) {
      if (fallback) return *fallback;
      fail(ctx_, path(key), table_, "required key is missing (a number)");
    }
    if (auto v = n->value<double>()) return finite(*v, path(key), n);
    fail(ctx_, path(key), n, "must be a number");
  }
  // NaN and infinity are valid TOML (nan, inf) but no valid value of any key: an infinite
  // time.end would never end, a NaN passes no range check and poisons everything after.
  double finite(double v, const std::string& p, const toml::node* n) const {
    if (!std::isfinite(v)) fail(ctx_, p, n, fmt::format("must be a finite number, got {}", v));
    return v;
  }
  double positive(const std::string& key, std::optional<double> fallback = std::nullopt) {
    const double v = number(key, fallback);
    if (!(v > 0.0))
      fail(ctx_, path(key), table_ ? table_->get(key) : nullptr,
           fmt::format("must be positive, got {}", v));
    return v;
  }
  double in_range(const std::string& key, double lo, double hi, std::optional<double> fallback) {
    const double v = number(key, fallback);
    if (!(v >= lo && v <= hi))
      fail(ctx_, path(key), table_ ? table_->get(key) : nullptr,
           fmt::format("must lie in [{}, {}], got {}", lo, hi, v));
    return v;
  }
  long integer(const std::string& key, long fallback) {
    const toml::node* n = node(key);
    if (!n) return fallback;
    if (auto v = n->value_exact<int64_t>()) return static_cast<long>(*v);
    fail(ctx_, path(key), n, "must be an integer");
  }
  int integer_in_range(const std::string& key, long lo, long hi, long fallback) {
    const long v = integer(key, fallback);
    if (v < lo || v > hi)
      fail(ctx_, path(key), table_ ? table_->get(key) : nullptr,
           fmt::format("must lie in [{}, {}], got {}", lo, hi, v));
    return static_cast<int>(v);
  }
  bool boolean(const std::string& key, bool fallback) {
    const toml::node* n = node(key);
    if (!n) return fallback;
    if (auto v = n->value_exact<bool>()) return *v;
    fail(ctx_, path(key), n, "must be true or false");
  }
  std::string string(const std::string& key, std::optional<std::string> fallback = std::nullopt) {
    const toml::node* n = node(key);
    if (!n) {
      if (fallback) return *fallback;
      fail(ctx_, path(key), table_, "required key is missing (a string)");
    }
    if (auto v = n->value_exact<std::string>()) return *v;
    fail(ctx_, path(key), n, "must be a string");
  }
  template <class Enum>
  Enum choice(const std::string& key, const std::map<std::string, Enum>& names, Enum fallback) {
    const toml::node* n = table_ ? table_->get(key) : nullptr;
    if (!n) {
      used_.insert(key);
      return fallback;
    }
    const std::string s = string(key);
    auto it = names.find(s);
    if (it != names.end()) return it->second;
    std::string allowed;
    for (const auto& [name, value] : names)
      allowed += (allowed.empty() ? "\"" : ", \"") + name + "\"";
    fail(ctx_, path(key), n, fmt::format("unknown value \"{}\" (expected one of {})", s, allowed));
  }
  // A named choice of cases/names.hpp.
  template <class Enum>
  Enum choice(const std::string& key, Enum fallback) {
    std::map<std::string, Enum> names;
    for (const auto& [name, value] : NameTable<Enum>::entries) names.emplace(name, value);
    return choice(key, names, fallback);
  }
  Vec2 vec2(const std::string& key, std::optional<Vec2> fallback = std::nullopt) {
    const toml::node* n = node(key);
    if (!n) {
      if (fallback) return *fallback;
      fail(ctx_, path(key), table_, "required key is missing (a pair [x, y])");
    }
    return to_vec2(n, path(key));
  }
  Vec2 to_vec2(const toml::node* n, const std::string& p) const {
    const toml::array* a = n->as_array();
    if (!a || a->size() != 2 || !a->get(0)->value<double>() || !a->get(1)->value<double>())
      fail(ctx_, p, n, "must be a pair of numbers [x, y]");
    return {finite(*a->get(0)->value<double>(), p + "[0]", a->get(0)),
            finite(*a->get(1)->value<double>(), p + "[1]", a->get(1))};
  }
  std::vector<Vec2> points(const std::string& key) {
    const toml::node* n = node(key);
    if (!n) fail(ctx_, path(key), table_, "required key is missing (a list of [x, y] points)");
    const toml::array* a = n->as_array();
    if (!a) fail(ctx_, path(key), n, "must be a list of [x, y] points");
    std::vector<Vec2> out;
    for (std::size_t i = 0; i < a->size(); ++i)
      out.push_back(to_vec2(a->get(i), fmt::format("{}[{}]", path(key), i)));
    return out;
  }
  std::vector<double> numbers(const std::string& key) {
    const toml::node* n = node(key);
    std::vector<double> out;
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a) fail(ctx_, path(key), n, "must be a list of numbers");
    for (std::size_t i = 0; i < a->size(); ++i) {
      auto v = a->get(i)->value<double>();
      if (!v) fail(ctx_, fmt::format("{}[{}]", path(key), i), a->get(i), "must be a number");
      out.push_back(finite(*v, fmt::format("{}[{}]", path(key), i), a->get(i)));
    }
    return out;
  }
  // A column of a CSV file: its header name (a string) or its 0-based index (an integer).
  std::string column(const std::string& key) {
    const toml::node* n = node(key);
    if (!n)
      fail(ctx_, path(key), table_, "required key is missing (a column name or 0-based index)");
    if (auto v = n->value_exact<std::string>()) return *v;
    if (auto v = n->value_exact<int64_t>()) {
      if (*v < 0) fail(ctx_, path(key), n, "a column index must not be negative");
      return std::to_string(*v);
    }
    fail(ctx_, path(key), n, "must be a column name (string) or a 0-based index (integer)");
  }
  // Sub-table (absent gives an empty reader).
  TableReader table(const std::string& key) {
    const toml::node* n = node(key);
    if (n && !n->is_table()) fail(ctx_, path(key), n, "must be a table");
    return TableReader(ctx_, n ? n->as_table() : nullptr, path(key));
  }
  // Array of tables: one reader per element.
  std::vector<TableReader> tables(const std::string& key) {
    const toml::node* n = node(key);
    std::vector<TableReader> out;
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a) fail(ctx_, path(key), n, fmt::format("must be an array of tables ([[{}]])", key));
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node* e = a->get(i);
      if (!e->is_table()) fail(ctx_, fmt::format("{}[{}]", path(key), i), e, "must be a table");
      out.emplace_back(ctx_, e->as_table(), fmt::format("{}[{}]", path(key), i));
    }
    return out;
  }
  const toml::node* self() const { return table_; }
  const std::string& prefix() const { return prefix_; }

  // Every key present must have been read.
  void finish() const {
    if (!table_) return;
    for (const auto& [k, v] : *table_) {
      const std::string key(k.str());
      if (!used_.count(key)) fail(ctx_, path(key), &v, "unknown key");
    }
  }

 private:
  const Context& ctx_;
  const toml::table* table_;
  std::string prefix_;
  std::set<std::string> used_;
};

bool is_index(const std::string& s, std::size_t& index) {
  if (s.empty()) return false;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), index);
  return ec == std::errc() && ptr == s.data() + s.size();
}

void apply_override(toml::table& root, const std::string& assignment, Context& ctx) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(fmt::format("{}: --set {}: expected dotted.key=value", ctx.file, assignment));
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);

  // The value as TOML (number, bool, array, quoted string); otherwise a bare string.
  std::optional<toml::table> parsed;
  try {
    parsed = toml::parse("value = " + text);
  } catch (const toml::parse_error&) {
  }
  toml::table holder;
  if (parsed && parsed->contains("value")) {
    holder = *parsed;
  } else {
    holder.insert_or_assign("value", text);
  }

  toml::node* cursor = &root;
  std::string canonical;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    std::size_t index = 0;
    if (toml::array* arr = cursor->as_array(); arr && is_index(parts[i], index)) {
      if (index >= arr->size())
        throw InputError(fmt::format("{}: --set {}: index {} out of range ({} entries)", ctx.file,
                                     key, index, arr->size()));
      cursor = arr->get(index);
      canonical += fmt::format("[{}]", index);
      continue;
    }
    toml::table* t = cursor->as_table();
    if (!t)
      throw InputError(fmt::format("{}: --set {}: '{}' is not a table", ctx.file, key, parts[i]));
    if (!t->contains(parts[i])) t->insert(parts[i], toml::table{});
    cursor = t->get(parts[i]);
    canonical += (canonical.empty() ? "" : ".") + parts[i];
  }
  toml::table* t = cursor->as_table();
  if (!t)
    throw InputError(fmt::format("{}: --set {}: the parent of '{}' is not a table", ctx.file, key,
                                 parts.back()));
  t->insert_or_assign(parts.back(), *holder.get("value"));
  canonical += (canonical.empty() ? "" : ".") + parts.back();
  ctx.overridden.insert(canonical);
}

}  // namespace

// The case file's folder, then ../shared/reference beside the project (the case file's
// folder's parent), then each folder of ISPH_REFERENCE_PATH.
std::string reference_path(const std::string& case_file, const std::string& file) {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  const fs::path f(file);
  if (f.is_absolute()) {
    candidates.push_back(f);
  } else {
    const fs::path dir = fs::absolute(fs::path(case_file)).parent_path();
    candidates.push_back(dir / f);
    candidates.push_back(dir.parent_path().parent_path() / "shared" / "reference" / f);
    candidates.push_back(dir.parent_path() / "shared" / "reference" / f);
    if (const char* env = std::getenv("ISPH_REFERENCE_PATH")) {
      std::stringstream ss(env);
      for (std::string part; std::getline(ss, part, ':');)
        if (!part.empty()) candidates.push_back(fs::path(part) / f);
    }
  }
  for (const auto& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return fs::weakly_canonical(c, ec).string();
  }
  return "";
}

namespace {

// Why a fluid polygon cannot be filled, or "" when it can: after dropping repeated
// consecutive points (and a last point that closes it), it needs 3 distinct vertices, not
// all on one line, and no two edges that cross or touch other than neighbours at their
// shared vertex. A self-crossing polygon has no well-defined inside (and its area, which the
// memory estimate uses, is not what the lattice fills).
bool same_point(Vec2 a, Vec2 b) { return a.x == b.x && a.y == b.y; }

std::string polygon_defect(std::vector<Vec2> pts) {
  pts.erase(std::unique(pts.begin(), pts.end(), same_point), pts.end());
  while (pts.size() > 1 && same_point(pts.back(), pts.front())) pts.pop_back();
  if (pts.size() < 3) return "needs at least 3 distinct points";
  const std::size_t n = pts.size();
  if (std::all_of(pts.begin(), pts.end(),
                  [&](Vec2 p) { return cross(pts[1] - pts[0], p - pts[0]) == 0.0; }))
    return "encloses no area (its points are collinear)";
  auto orient = [](Vec2 a, Vec2 b, Vec2 c) {
    const double v = cross(b - a, c - a);
    return (v > 0.0) - (v < 0.0);
  };
  auto on_segment = [](Vec2 a, Vec2 b, Vec2 c) {  // c collinear with a-b: between them?
    return std::min(a.x, b.x) <= c.x && c.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= c.y &&
           c.y <= std::max(a.y, b.y);
  };
  auto meet = [&](Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
    const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a),
              o4 = orient(c, d, b);
    if (o1 != o2 && o3 != o4) return true;
    return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
           (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
  };
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool neighbours = j == i + 1 || (i == 0 && j == n - 1);
      const Vec2 a = pts[i], b = pts[(i + 1) % n], c = pts[j], d = pts[(j + 1) % n];
      // Neighbouring edges share a vertex; they are a defect only when they fold back
      // onto each other.
      if (neighbours) {
        const Vec2 shared = j == i + 1 ? b : a;
        const Vec2 p = j == i + 1 ? a : b, q = j == i + 1 ? d : c;
        if (orient(p, shared, q) == 0 && dot(p - shared, q - shared) > 0.0)
          return fmt::format("edges {} and {} fold back onto each other", i, j);
        continue;
      }
      if (meet(a, b, c, d))
        return fmt::format("edges {} and {} cross or touch (a fluid polygon must be simple)", i, j);
    }
  return "";
}

// The text of a case file as TOML; `source` names it in messages.
toml::table parse_case_text(std::string_view text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    if (e.source().begin.line == 0)
      throw InputError(fmt::format("{}: cannot read the case file: {}", source, e.description()));
    throw InputError(fmt::format("{}:{}:{}: {}", source, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
}

// The case file as TOML. What is not a readable regular file is named as such: toml++ reads
// a directory as an empty document (which then lacked `name`), and a FIFO would block.
toml::table parse_case_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw InputError(fmt::format("{}: cannot read the case file: {}", path, ec.message()));
  if (!fs::exists(st)) throw InputError(fmt::format("{}: no such case file", path));
  if (fs::is_directory(st))
    throw InputError(fmt::format("{}: is a directory, not a case file (a TOML file)", path));
  if (!fs::is_regular_file(st))
    throw InputError(fmt::format("{}: is not a regular file, not a case file (a TOML file)", path));
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(fmt::format("{}: cannot read the case file: {}", path, std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
    throw InputError(fmt::format("{}: cannot read the case file: {}", path, std::strerror(errno)));
  return parse_case_text(text.str(), path);
}

// What report.exact_solution's problem needs of the case (isph/verification/problems.hpp).
void check_exact_solution(const CaseFile& c, const Context& ctx, const toml::table& root) {
  const auto problem = problem_named(c.report.exact_solution);
  if (!problem) return;
  const toml::node* node = root["report"]["exact_solution"].node();
  auto need = [&](bool ok, const char* what) {
    if (!ok)
      fail(ctx, "report.exact_solution", node,
           fmt::format("\"{}\" needs {}", c.report.exact_solution, what));
  };
  switch (*problem) {
    case Problem::taylor_green:
      need(c.taylor_green.has_value() && c.domain.periodic_x.size() == 2 &&
               c.domain.periodic_y.size() == 2,
           "[initial.taylor_green] and a domain periodic in x and y");
      break;
    case Problem::elliptic_drop:
      need(c.elliptic_drop.has_value(), "[initial.elliptic_drop]");
      break;
    case Problem::couette: {
      bool top = false;
      for (const auto& w : c.walls) top = top || w.name == "top";
      need(!c.fluid_blocks.empty() && top, "a [[fluid_block]] and a [[wall]] named \"top\"");
      break;
    }
    case Problem::poiseuille:
    case Problem::hydrostatic:
      need(!c.fluid_blocks.empty(), "a [[fluid_block]]");
      break;
  }
}

CaseFile read_case_table(toml::table root, const std::string& path,
                         const std::vector<std::string>& overrides) {
  Context ctx{path, {}};
  for (const auto& o : overrides) apply_override(root, o, ctx);

  TableReader top(ctx, &root, "");
  // Every default below comes from the scheme's preset (cases/case.hpp).
  const CaseFile d(scheme_defaults(top.choice("scheme", Case{}.scheme)));
  CaseFile c = d;
  c.source_file = path;
  c.name = top.string("name");

  {
    TableReader t = top.table("fluid");
    c.fluid.rest_density = t.positive("rest_density", d.fluid.rest_density);
    c.fluid.viscosity = t.number("viscosity", d.fluid.viscosity);
    if (c.fluid.viscosity < 0.0)
      fail(ctx, "fluid.viscosity", t.node("viscosity"), "must not be negative");
    c.fluid.gravity = t.vec2("gravity", d.fluid.gravity);
    t.finish();
  }
  {
    TableReader t = top.table("particles");
    c.particles.spacing = t.positive("spacing");
    c.particles.h_over_spacing = t.in_range("h_over_spacing", 0.8, 2.0, d.particles.h_over_spacing);
    c.particles.kernel = t.choice("kernel", d.particles.kernel);
    c.particles.short_range_gradient =
        t.choice("short_range_gradient", d.particles.short_range_gradient);
    t.finish();
  }
  bool cfl_set = false, tolerance_set = false, share_set = false;
  {
    TableReader t = top.table("time");
    c.time.end = t.positive("end");
    c.time.output_interval = t.number("output_interval", d.time.output_interval);
    if (c.time.output_interval < 0.0)
      fail(ctx, "time.output_interval", t.node("output_interval"), "must not be negative");
    c.time.max_steps = t.integer("max_steps", d.time.max_steps);
    c.time.checkpoint_interval = t.number("checkpoint_interval", d.time.checkpoint_interval);
    if (c.time.checkpoint_interval < 0.0)
      fail(ctx, "time.checkpoint_interval", t.node("checkpoint_interval"),
           "must not be negative (0 writes checkpoints only by wall-clock time and on a stop)");
    c.time.dt = t.number("dt", d.time.dt);
    if (c.time.dt < 0.0) fail(ctx, "time.dt", t.node("dt"), "must not be negative (0 chooses dt)");
    cfl_set = t.node("cfl") != nullptr;  // else it follows the source term (below)
    c.time.cfl = t.in_range("cfl", 1e-4, 1.0, d.time.cfl);
    c.time.viscous_number = t.positive("viscous_number", d.time.viscous_number);
    c.time.body_force_number = t.positive("body_force_number", d.time.body_force_number);
    c.time.depth_number = t.positive("depth_number", d.time.depth_number);
    c.time.dt_max = t.positive("dt_max", d.time.dt_max);
    c.time.dt_min = t.positive("dt_min", d.time.dt_min);
    t.finish();
  }
  {
    TableReader t = top.table("ppe");
    c.ppe.source_term = t.choice("source_term", d.ppe.source_term);
    c.ppe.theta = t.in_range("theta", 0.0, 1.0, d.ppe.theta);
    c.ppe.theta_reference_cfl =
        t.in_range("theta_reference_cfl", 0.0, 1.0, d.ppe.theta_reference_cfl);
    share_set = t.node("laplacian_share") != nullptr;  // else it follows the source (below)
    c.ppe.laplacian_share = t.in_range("laplacian_share", 0.0, 1.0, d.ppe.laplacian_share);
    c.ppe.wall_tangent = t.choice("wall_tangent", d.ppe.wall_tangent);
    c.ppe.wall_contact = t.choice("wall_contact", d.ppe.wall_contact);
    c.ppe.wall_compression_weight =
        t.in_range("wall_compression_weight", 0.0, 1.0, d.ppe.wall_compression_weight);
    c.ppe.free_surface_criterion = t.choice("free_surface_criterion", d.ppe.free_surface_criterion);
    c.ppe.free_surface_threshold =
        t.in_range("free_surface_threshold", 0.5, 1.0, d.ppe.free_surface_threshold);
    if (const toml::node* n = t.node("free_surface_position_divergence");
        n && n->value<double>() == 0.0)
      fail(ctx, "ppe.free_surface_position_divergence", n,
           "0 no longer turns the position-divergence criterion off; choose the criterion with "
           "free_surface_criterion = \"density\" (or \"position_divergence\", \"either\")");
    c.ppe.free_surface_position_divergence = t.in_range(
        "free_surface_position_divergence", 0.5, 2.0, d.ppe.free_surface_position_divergence);
    c.ppe.free_surface_gradient = t.choice("free_surface_gradient", d.ppe.free_surface_gradient);
    c.ppe.gradient_correction = t.choice("gradient_correction", d.ppe.gradient_correction);
    c.ppe.solver = t.choice("solver", d.ppe.solver);
    c.ppe.preconditioner = t.choice("preconditioner", d.ppe.preconditioner);
    c.ppe.krylov = t.choice("krylov", d.ppe.krylov);
    c.ppe.auto_crossover =
        t.integer_in_range("auto_crossover", 0, 2000000000L, d.ppe.auto_crossover);
    c.ppe.amg_reuse = t.boolean("amg_reuse", d.ppe.amg_reuse);
    c.ppe.solver_ranks = t.integer_in_range("solver_ranks", 1, 256, d.ppe.solver_ranks);
    if (c.ppe.solver_ranks > 1 && c.ppe.solver == PpeSolver::eigen)
      fail(ctx, "ppe.solver_ranks", t.node("solver_ranks"),
           "more than one rank needs solver = \"hypre\" or \"auto\" (Eigen solves in this "
           "process, with OpenMP threads)");
    tolerance_set = t.node("tolerance") != nullptr;  // else it follows the source term (below)
    c.ppe.tolerance = t.in_range("tolerance", 1e-14, 1e-1, d.ppe.tolerance);
    c.ppe.max_iterations =
        t.integer_in_range("max_iterations", 1, 1000000000L, d.ppe.max_iterations);
    c.ppe.eta_over_h = t.in_range("eta_over_h", 1e-6, 1.0, d.ppe.eta_over_h);
    t.finish();
  }
  if (!cfl_set) c.time.cfl = default_cfl(c.ppe);
  if (!tolerance_set) c.ppe.tolerance = default_tolerance(c.ppe, c.time);
  if (!share_set) c.ppe.laplacian_share = default_laplacian_share(c.scheme, c.ppe);
  {
    TableReader t = top.table("boundary");
    c.boundary.spacing_ratio = t.in_range("spacing_ratio", 0.2, 2.0, d.boundary.spacing_ratio);
    // Unset, the layers follow h and the boundary spacing (the scheme's default is the value
    // at its own h and spacing).
    c.boundary.dummy_layers = t.integer_in_range(
        "dummy_layers", 0, 10,
        full_support_dummy_layers(c.particles.h_over_spacing, c.boundary.spacing_ratio));
    c.boundary.wall_offset = t.in_range("wall_offset", 0.0, 1.0, d.boundary.wall_offset);
    c.boundary.dummy_pressure = t.choice("dummy_pressure", d.boundary.dummy_pressure);
    c.boundary.max_escaped_fraction =
        t.in_range("max_escaped_fraction", 0.0, 1.0, d.boundary.max_escaped_fraction);
    t.finish();
  }
  {
    TableReader t = top.table("stabilisation");
    c.stabilisation.shifting = t.choice("shifting", d.stabilisation.shifting);
    c.stabilisation.shifting_coefficient =
        t.positive("shifting_coefficient", d.stabilisation.shifting_coefficient);
    c.stabilisation.shifting_max_fraction =
        t.in_range("shifting_max_fraction", 0.0, 1.0, d.stabilisation.shifting_max_fraction);
    c.stabilisation.clamp_negative_pressure =
        t.boolean("clamp_negative_pressure", d.stabilisation.clamp_negative_pressure);
    c.stabilisation.wall_guard = t.boolean("wall_guard", d.stabilisation.wall_guard);
    c.stabilisation.wall_guard_distance =
        t.in_range("wall_guard_distance", 0.0, 0.5, d.stabilisation.wall_guard_distance);
    t.finish();
  }
  {
    TableReader t = top.table("domain");
    // A period is a whole number of particle spacings (the lattice and a wall along it then
    // join without a seam) and longer than the neighbour search radius twice over (5 h), so
    // that one image of each pair is in range.
    auto period = [&](const std::string& key) {
      std::vector<double> v = t.numbers(key);
      if (v.empty()) return v;
      const std::string name = "domain." + key;
      if (v.size() != 2 || !(v[1] > v[0]))
        fail(ctx, name, t.node(key), "must be [lo, hi] with hi > lo");
      const double cells = (v[1] - v[0]) / c.particles.spacing;
      if (std::abs(cells - std::round(cells)) > 1e-6 * cells)
        fail(ctx, name, t.node(key),
             fmt::format("the period {:.6g} m is not a whole number of particle spacings ({:.6g} "
                         "m): {:.6g} spacings",
                         v[1] - v[0], c.particles.spacing, cells));
      if (v[1] - v[0] < 5.0 * c.smoothing_length())
        fail(ctx, name, t.node(key),
             fmt::format("the period {:.6g} m is shorter than 5 h = {:.6g} m", v[1] - v[0],
                         5.0 * c.smoothing_length()));
      return v;
    };
    c.domain.periodic_x = period("periodic_x");
    c.domain.periodic_y = period("periodic_y");
    const toml::node* lo = t.node("min");
    const toml::node* hi = t.node("max");
    if (lo || hi) {
      if (!lo || !hi)
        fail(ctx, lo ? "domain.max" : "domain.min", t.self(),
             "the domain box needs both min and max");
      const Vec2 a = t.vec2("min"), b = t.vec2("max");
      if (!(b.x > a.x && b.y > a.y))
        fail(ctx, "domain.max", hi, "must exceed domain.min in x and y");
      c.domain.min = {a.x, a.y};
      c.domain.max = {b.x, b.y};
    }
    t.finish();
  }
  for (auto& t : top.tables("fluid_block")) {
    FluidBlock b{t.vec2("min"), t.vec2("max")};
    if (!(b.max.x > b.min.x && b.max.y > b.min.y))
      fail(ctx, t.prefix(), t.self(), "max must exceed min in x and y");
    c.fluid_blocks.push_back(b);
    t.finish();
  }
  for (auto& t : top.tables("fluid_polygon")) {
    FluidPolygon poly{t.points("points")};
    if (poly.points.size() < 3) fail(ctx, t.path("points"), t.self(), "needs at least 3 points");
    if (const std::string why = polygon_defect(poly.points); !why.empty())
      fail(ctx, t.path("points"), t.node("points"), why);
    c.fluid_polygons.push_back(poly);
    t.finish();
  }
  for (auto& t : top.tables("wall")) {
    WallSpec w;
    w.name = t.string("name");
    w.points = t.points("points");
    if (w.points.size() < 2) fail(ctx, t.path("points"), t.self(), "needs at least 2 points");
    if (std::all_of(w.points.begin(), w.points.end(),
                    [&](Vec2 q) { return same_point(q, w.points[0]); }))
      fail(ctx, t.path("points"), t.node("points"), "has zero length (all its points coincide)");
    w.fluid_side = t.choice("fluid_side", WallSpec{}.fluid_side);
    w.velocity = t.vec2("velocity", Vec2{});
    for (std::size_t i = 0; i + 1 < w.points.size(); ++i) {
      const Vec2 d = w.points[i + 1] - w.points[i];
      if (std::abs(cross(d, w.velocity)) > 1e-9 * norm(d) * norm(w.velocity))
        fail(ctx, t.path("velocity"), t.node("velocity"),
             fmt::format("must be along every segment of the wall (the wall slides along itself; "
                         "segment {} is not parallel to it)",
                         i));
    }
    for (const auto& other : c.walls)
      if (other.name == w.name) fail(ctx, t.path("name"), t.self(), "duplicate wall name");
    c.walls.push_back(w);
    t.finish();
  }
  // Probes, force gauges and wave gauges name CSV columns and are what [[reference]] points
  // at, so their names must be distinct across all three.
  std::vector<std::string> measurement_names;
  auto distinct = [&](TableReader& t, const std::string& name) {
    for (const auto& other : measurement_names)
      if (other == name)
        fail(ctx, t.path("name"), t.node("name"),
             fmt::format("duplicate name '{}': probes, force gauges and wave gauges need distinct "
                         "names (they head the CSV columns and [[reference]] refers to them)",
                         name));
    measurement_names.push_back(name);
  };
  for (auto& t : top.tables("probe")) {
    c.probes.push_back({t.string("name"), t.vec2("position")});
    distinct(t, c.probes.back().name);
    t.finish();
  }
  for (auto& t : top.tables("force_gauge")) {
    ForceGaugeSpec g;
    g.name = t.string("name");
    g.wall = t.string("wall");
    g.from = t.vec2("from");
    g.to = t.vec2("to");
    g.width = t.positive("width", g.width);
    distinct(t, g.name);
    c.force_gauges.push_back(g);
    t.finish();
  }
  for (auto& t : top.tables("wave_gauge")) {
    WaveGaugeSpec g{t.string("name"), t.number("x")};
    distinct(t, g.name);
    c.wave_gauges.push_back(g);
    t.finish();
  }
  {
    TableReader initial = top.table("initial");
    TableReader t = initial.table("solitary_wave");
    if (t.self()) {
      SolitaryWaveSpec w;
      w.height = t.positive("height");
      w.depth = t.positive("depth");
      w.crest_x = t.number("crest_x");
      w.still_water_level = t.number("still_water_level", w.depth);
      w.theory = t.choice("theory", w.theory);
      w.layout = t.choice("layout", w.layout);
      if (w.theory == SolitaryTheory::fully_nonlinear && w.height > 0.6 * w.depth)
        fail(ctx, "initial.solitary_wave.height", t.node("height"),
             fmt::format("H/d = {:.3g} exceeds 0.6, the highest wave theory = \"fully_nonlinear\" "
                         "computes; use theory = \"first_order\"",
                         w.height / w.depth));
      if (w.height > 0.8 * w.depth)
        fail(ctx, "initial.solitary_wave.height", t.node("height"),
             fmt::format("H/d = {:.3g} exceeds 0.8 (no solitary wave that high exists)",
                         w.height / w.depth));
      c.solitary_wave = w;
      t.finish();
    }
    TableReader tg = initial.table("taylor_green");
    if (tg.self()) {
      TaylorGreenSpec v;
      v.speed = tg.positive("speed");
      const auto& px = c.domain.periodic_x;
      const auto& py = c.domain.periodic_y;
      if (px.empty() || py.empty() ||
          std::abs((px[1] - px[0]) - (py[1] - py[0])) > 1e-9 * (px[1] - px[0]))
        fail(ctx, "initial.taylor_green", tg.self(),
             "needs a square period: [domain] periodic_x and periodic_y of one length");
      if (c.solitary_wave)
        fail(ctx, "initial.taylor_green", tg.self(),
             "cannot be combined with [initial.solitary_wave]");
      c.taylor_green = v;
      tg.finish();
    }
    TableReader ed = initial.table("elliptic_drop");
    if (ed.self()) {
      EllipticDropSpec d;
      d.a0 = ed.positive("a0");
      d.radius = ed.positive("radius");
      d.centre = ed.vec2("centre", Vec2{});
      if (c.solitary_wave || c.taylor_green)
        fail(ctx, "initial.elliptic_drop", ed.self(),
             "cannot be combined with [initial.solitary_wave] or [initial.taylor_green]");
      // The drop is a disc: some block must cover it, or the cut would leave another shape.
      bool covered = false;
      for (const FluidBlock& b : c.fluid_blocks)
        covered =
            covered || (b.min.x <= d.centre.x - d.radius && b.min.y <= d.centre.y - d.radius &&
                        b.max.x >= d.centre.x + d.radius && b.max.y >= d.centre.y + d.radius);
      if (!covered)
        fail(ctx, "initial.elliptic_drop", ed.self(),
             fmt::format("no [[fluid_block]] covers the disc of radius {:.6g} m about [{:.6g}, "
                         "{:.6g}] (the fluid regions are cut to it)",
                         d.radius, d.centre.x, d.centre.y));
      c.elliptic_drop = d;
      ed.finish();
    }
    initial.finish();
  }
  {
    TableReader t = top.table("report");
    c.report.time_scale = t.positive("time_scale", d.report.time_scale);
    c.report.time_label = t.string("time_label", d.report.time_label);
    c.report.pressure_scale = t.positive("pressure_scale", d.report.pressure_scale);
    c.report.pressure_label = t.string("pressure_label", d.report.pressure_label);
    c.report.force_scale = t.positive("force_scale", d.report.force_scale);
    c.report.force_label = t.string("force_label", d.report.force_label);
    c.report.elevation_scale = t.positive("elevation_scale", d.report.elevation_scale);
    c.report.elevation_label = t.string("elevation_label", d.report.elevation_label);
    c.report.snapshot_times = t.numbers("snapshot_times");
    // An optional [t0, t1] with t1 > t0 (empty when the key is not given).
    auto window = [&](const char* key) {
      std::vector<double> w = t.numbers(key);
      if (!w.empty() && (w.size() != 2 || !(w[1] > w[0])))
        fail(ctx, std::string("report.") + key, t.node(key), "must be [t0, t1] with t1 > t0");
      return w;
    };
    c.report.rms_window = window("rms_window");
    c.report.snapshot_colour = t.choice<std::string>(
        "snapshot_colour", {{"velocity", "velocity"}, {"pressure", "pressure"}},
        d.report.snapshot_colour);
    c.report.score_reference = t.string("score_reference", d.report.score_reference);
    if (const toml::node* n = t.node("score_windows")) {
      const toml::array* a = n->as_array();
      if (!a || a->empty())
        fail(ctx, "report.score_windows", n, "must be a list of [t0, t1] pairs");
      for (const toml::node& w : *a) {
        const toml::array* pair = w.as_array();
        std::vector<double> v;
        if (pair)
          for (const toml::node& x : *pair)
            if (auto d = x.value<double>(); d && std::isfinite(*d)) v.push_back(*d);
        if (!pair || pair->size() != 2 || v.size() != 2 || !(v[1] > v[0]))
          fail(ctx, "report.score_windows", &w, "each window must be [t0, t1] with t1 > t0");
        c.report.score_windows.push_back(v);
      }
    }
    c.report.score_step = t.positive("score_step", d.report.score_step);
    c.report.plateau_window = window("plateau_window");
    {
      std::map<std::string, std::string> names = {{"none", "none"}};
      for (const auto& [name, problem] : kProblemNames) names.emplace(name, name);
      c.report.exact_solution =
          t.choice<std::string>("exact_solution", names, d.report.exact_solution);
    }
    t.finish();
  }
  for (auto& t : top.tables("reference")) {
    ReferenceSpec r;
    r.name = t.string("name");
    r.file = t.string("file");
    r.probe = t.string("probe");
    r.time_column = t.column("time_column");
    r.value_column = t.column("value_column");
    r.time_scale = t.number("time_scale", ReferenceSpec{}.time_scale);
    r.value_scale = t.number("value_scale", ReferenceSpec{}.value_scale);
    r.resolved_file = reference_path(path, r.file);
    bool known = false;
    for (const auto& p : c.probes) known = known || p.name == r.probe;
    for (const auto& g : c.force_gauges) known = known || g.name == r.probe;
    for (const auto& g : c.wave_gauges) known = known || g.name == r.probe;
    if (!known)
      fail(ctx, t.path("probe"), t.node("probe"),
           fmt::format(
               "names '{}', which is no [[probe]], [[force_gauge]] or [[wave_gauge]] of the case",
               r.probe));
    c.references.push_back(r);
    t.finish();
  }
  if (!c.report.score_reference.empty()) {
    bool known = false;
    for (const auto& r : c.references) known = known || r.name == c.report.score_reference;
    if (!known)
      fail(ctx, "report.score_reference", root["report"]["score_reference"].node(),
           fmt::format("names '{}', which is no [[reference]] of the case",
                       c.report.score_reference));
  }
  top.finish();

  if (c.fluid_blocks.empty() && c.fluid_polygons.empty())
    fail(ctx, "fluid_block", nullptr,
         "the case defines no fluid ([[fluid_block]] or [[fluid_polygon]])");
  // A domain periodic in both directions needs no wall (the Taylor-Green vortex), nor does one
  // with a box (the elliptic drop); otherwise a case without walls is most likely a mistake.
  const bool closed = !c.domain.periodic_x.empty() && !c.domain.periodic_y.empty();
  if (c.walls.empty() && !closed && !c.domain.has_box())
    fail(ctx, "wall", nullptr,
         "the case defines no wall ([[wall]]; only a domain periodic in x and y, or one with a box "
         "[domain] min and max, may have none)");
  check_exact_solution(c, ctx, root);
  return c;
}

}  // namespace

CaseFile read_case(const std::string& path, const std::vector<std::string>& overrides) {
  return read_case_table(parse_case_file(path), path, overrides);
}

CaseFile read_case_text(std::string_view text, const std::string& source,
                        const std::vector<std::string>& overrides) {
  return read_case_table(parse_case_text(text, source), source, overrides);
}

InputError key_error(const std::string& file, const std::vector<std::string>& overrides,
                     const std::string& key, const std::string& what,
                     std::optional<std::string_view> text) {
  // An override's key in the builder's notation: "probe.0.position" -> "probe[0].position".
  auto canonical = [](const std::string& dotted) {
    std::string out;
    std::stringstream ss(dotted);
    std::size_t index = 0;
    for (std::string part; std::getline(ss, part, '.');)
      out += is_index(part, index) && !out.empty() ? "[" + part + "]"
                                                   : (out.empty() ? "" : ".") + part;
    return out;
  };
  // The key, a part of it (the table it lies in) or a key inside it was set.
  auto related = [](const std::string& a, const std::string& b) {
    return a == b || (a.size() > b.size() && a.compare(0, b.size(), b) == 0 &&
                      (a[b.size()] == '.' || a[b.size()] == '['));
  };
  for (const auto& o : overrides) {
    const std::string set = canonical(o.substr(0, o.find('=')));
    if (related(set, key) || related(key, set))
      return InputError(fmt::format("{}: --set {}: {}", file, set, what));
  }
  try {
    const toml::table root = text ? parse_case_text(*text, file) : parse_case_file(file);
    if (const toml::node* n = root.at_path(key).node(); n && n->source().begin.line > 0)
      return InputError(fmt::format("{}:{}: {}: {}", file, n->source().begin.line, key, what));
  } catch (const InputError&) {
  }
  return InputError(fmt::format("{}: {}: {}", file, key, what));
}

toml::table case_to_table(const CaseFile& c, bool resolved_paths) {
  auto pair = [](Vec2 v) { return toml::array{v.x, v.y}; };
  auto pts = [&](const std::vector<Vec2>& v) {
    toml::array a;
    for (Vec2 p : v) a.push_back(pair(p));
    return a;
  };
  toml::table t;
  t.insert("name", c.name);
  t.insert("fluid", toml::table{{"rest_density", c.fluid.rest_density},
                                {"viscosity", c.fluid.viscosity},
                                {"gravity", pair(c.fluid.gravity)}});
  t.insert("scheme", to_string(c.scheme));
  t.insert("particles",
           toml::table{{"spacing", c.particles.spacing},
                       {"h_over_spacing", c.particles.h_over_spacing},
                       {"kernel", name_of(c.particles.kernel)},
                       {"short_range_gradient", name_of(c.particles.short_range_gradient)}});
  t.insert("time", toml::table{{"end", c.time.end},
                               {"output_interval", c.time.output_interval},
                               {"max_steps", static_cast<int64_t>(c.time.max_steps)},
                               {"checkpoint_interval", c.time.checkpoint_interval},
                               {"dt", c.time.dt},
                               {"cfl", c.time.cfl},
                               {"viscous_number", c.time.viscous_number},
                               {"body_force_number", c.time.body_force_number},
                               {"depth_number", c.time.depth_number},
                               {"dt_max", c.time.dt_max},
                               {"dt_min", c.time.dt_min}});
  t.insert("ppe",
           toml::table{{"source_term", to_string(c.ppe.source_term)},
                       {"theta", c.ppe.theta},
                       {"theta_reference_cfl", c.ppe.theta_reference_cfl},
                       {"free_surface_criterion", to_string(c.ppe.free_surface_criterion)},
                       {"free_surface_threshold", c.ppe.free_surface_threshold},
                       {"free_surface_position_divergence", c.ppe.free_surface_position_divergence},
                       {"free_surface_gradient", name_of(c.ppe.free_surface_gradient)},
                       {"gradient_correction", name_of(c.ppe.gradient_correction)},
                       {"solver", to_string(c.ppe.solver)},
                       {"preconditioner", name_of(c.ppe.preconditioner)},
                       {"krylov", to_string(c.ppe.krylov)},
                       {"auto_crossover", c.ppe.auto_crossover},
                       {"amg_reuse", c.ppe.amg_reuse},
                       {"solver_ranks", c.ppe.solver_ranks},
                       {"tolerance", c.ppe.tolerance},
                       {"max_iterations", c.ppe.max_iterations},
                       {"eta_over_h", c.ppe.eta_over_h},
                       {"laplacian_share", c.ppe.laplacian_share},
                       {"wall_tangent", name_of(c.ppe.wall_tangent)},
                       {"wall_contact", name_of(c.ppe.wall_contact)},
                       {"wall_compression_weight", c.ppe.wall_compression_weight}});
  t.insert("boundary", toml::table{{"dummy_layers", c.boundary.dummy_layers},
                                   {"spacing_ratio", c.boundary.spacing_ratio},
                                   {"wall_offset", c.boundary.wall_offset},
                                   {"dummy_pressure", name_of(c.boundary.dummy_pressure)},
                                   {"max_escaped_fraction", c.boundary.max_escaped_fraction}});
  t.insert("stabilisation",
           toml::table{{"shifting", name_of(c.stabilisation.shifting)},
                       {"shifting_coefficient", c.stabilisation.shifting_coefficient},
                       {"shifting_max_fraction", c.stabilisation.shifting_max_fraction},
                       {"clamp_negative_pressure", c.stabilisation.clamp_negative_pressure},
                       {"wall_guard", c.stabilisation.wall_guard},
                       {"wall_guard_distance", c.stabilisation.wall_guard_distance}});
  if (c.domain.periodic() || c.domain.has_box()) {
    toml::table domain;
    for (auto [key, v] : {std::pair{"periodic_x", &c.domain.periodic_x},
                          std::pair{"periodic_y", &c.domain.periodic_y},
                          std::pair{"min", &c.domain.min}, std::pair{"max", &c.domain.max}})
      if (!v->empty()) domain.insert(key, toml::array{(*v)[0], (*v)[1]});
    t.insert("domain", domain);
  }
  toml::array blocks, polys, walls, probes, gauges;
  for (const auto& b : c.fluid_blocks)
    blocks.push_back(toml::table{{"min", pair(b.min)}, {"max", pair(b.max)}});
  for (const auto& p : c.fluid_polygons) polys.push_back(toml::table{{"points", pts(p.points)}});
  for (const auto& w : c.walls) {
    toml::table wall{
        {"name", w.name}, {"points", pts(w.points)}, {"fluid_side", name_of(w.fluid_side)}};
    if (w.velocity.x != 0.0 || w.velocity.y != 0.0) wall.insert("velocity", pair(w.velocity));
    walls.push_back(std::move(wall));
  }
  for (const auto& p : c.probes)
    probes.push_back(toml::table{{"name", p.name}, {"position", pair(p.position)}});
  for (const auto& g : c.force_gauges)
    gauges.push_back(toml::table{{"name", g.name},
                                 {"wall", g.wall},
                                 {"from", pair(g.from)},
                                 {"to", pair(g.to)},
                                 {"width", g.width}});
  if (!blocks.empty()) t.insert("fluid_block", blocks);
  if (!polys.empty()) t.insert("fluid_polygon", polys);
  t.insert("wall", walls);
  if (!probes.empty()) t.insert("probe", probes);
  if (!gauges.empty()) t.insert("force_gauge", gauges);
  if (!c.wave_gauges.empty()) {
    toml::array wg;
    for (const auto& g : c.wave_gauges) wg.push_back(toml::table{{"name", g.name}, {"x", g.x}});
    t.insert("wave_gauge", wg);
  }
  toml::table initial;
  if (c.solitary_wave) {
    const auto& w = *c.solitary_wave;
    initial.insert("solitary_wave", toml::table{{"height", w.height},
                                                {"depth", w.depth},
                                                {"crest_x", w.crest_x},
                                                {"still_water_level", w.still_water_level},
                                                {"theory", name_of(w.theory)},
                                                {"layout", name_of(w.layout)}});
  }
  if (c.taylor_green) initial.insert("taylor_green", toml::table{{"speed", c.taylor_green->speed}});
  if (c.elliptic_drop) {
    const auto& d = *c.elliptic_drop;
    initial.insert("elliptic_drop",
                   toml::table{{"a0", d.a0}, {"radius", d.radius}, {"centre", pair(d.centre)}});
  }
  if (!initial.empty()) t.insert("initial", initial);
  {
    auto nums = [](const std::vector<double>& v) {
      toml::array a;
      for (double x : v) a.push_back(x);
      return a;
    };
    const ReportParams& r = c.report;
    toml::array windows;
    for (const auto& w : r.score_windows) windows.push_back(nums(w));
    t.insert("report", toml::table{{"time_scale", r.time_scale},
                                   {"time_label", r.time_label},
                                   {"pressure_scale", r.pressure_scale},
                                   {"pressure_label", r.pressure_label},
                                   {"force_scale", r.force_scale},
                                   {"force_label", r.force_label},
                                   {"elevation_scale", r.elevation_scale},
                                   {"elevation_label", r.elevation_label},
                                   {"snapshot_times", nums(r.snapshot_times)},
                                   {"rms_window", nums(r.rms_window)},
                                   {"snapshot_colour", r.snapshot_colour},
                                   {"score_reference", r.score_reference},
                                   {"score_windows", windows},
                                   {"score_step", r.score_step},
                                   {"plateau_window", nums(r.plateau_window)},
                                   {"exact_solution", r.exact_solution}});
  }
  if (!c.references.empty()) {
    toml::array refs;
    for (const auto& r : c.references) {
      toml::table ref{{"name", r.name},
                      {"file", r.file},
                      {"probe", r.probe},
                      {"time_column", r.time_column},
                      {"value_column", r.value_column},
                      {"time_scale", r.time_scale},
                      {"value_scale", r.value_scale}};
      if (resolved_paths) ref.insert("resolved_file", r.resolved_file);
      refs.push_back(std::move(ref));
    }
    t.insert("reference", refs);
  }
  return t;
}

}  // namespace isph
