// docs/case-file.md against the code: every key of the scheme-dependent tables is documented
// with the default the reader gives it under each scheme (cases/case.hpp, scheme_defaults),
// and every named choice lists exactly the names of cases/names.hpp. So the reference cannot
// drift from the code.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "isph/cases/names.hpp"
#include "isph/io/case_reader.hpp"

namespace {

struct Row {
  std::string type, fallback;  // the type and default cells, as written
};

// The rows of the key tables, by section ("" for the top level, else the table name).
std::map<std::string, std::map<std::string, Row>> documented_keys() {
  std::ifstream in(std::string(ISPH_SOURCE_DIR) + "/docs/case-file.md");
  std::map<std::string, std::map<std::string, Row>> out;
  std::string section, line;
  const std::regex heading(R"(^## `\[\[?([a-z_.]+)\]\]?`.*)"), top(R"(^## Top level.*)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, heading))
      section = m[1];
    else if (std::regex_match(line, top))
      section = "";
    else if (line.rfind("## ", 0) == 0)
      section = "?";
    if (line.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cells;  // split on | that is not escaped as \|
    std::string cell;
    for (std::size_t i = 1; i < line.size(); ++i) {
      if (line[i] == '|' && line[i - 1] != '\\') {
        cells.push_back(cell);
        cell.clear();
      } else {
        cell += line[i];
      }
    }
    if (cells.size() < 3) continue;
    auto trim = [](std::string s) {
      s.erase(0, s.find_first_not_of(' '));
      s.erase(s.find_last_not_of(' ') + 1);
      return s;
    };
    const std::string key = trim(cells[0]);
    out[section][key.substr(1, key.size() - 2)] = {trim(cells[1]), trim(cells[2])};
  }
  return out;
}

// Whether a documented default (e.g. `"mixed"`, 1.0e-6, [0.0, -9.81], true) is the value.
bool same_value(std::string text, const toml::node& value) {
  text.erase(std::remove(text.begin(), text.end(), '`'), text.end());
  if (auto s = value.value_exact<std::string>()) return text == "\"" + *s + "\"";
  if (auto b = value.value_exact<bool>()) return text == (*b ? "true" : "false");
  if (const toml::array* a = value.as_array()) {
    std::vector<double> want, got;
    const std::regex number(R"(-?[0-9.]+(e-?[0-9]+)?)");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), number);
         it != std::sregex_iterator(); ++it)
      want.push_back(std::stod(it->str()));
    for (std::size_t i = 0; i < a->size(); ++i)
      got.push_back(a->get(i)->value<double>().value_or(NAN));
    return want == got;
  }
  if (auto d = value.value<double>()) {
    try {
      std::size_t used = 0;
      const double v = std::stod(text, &used);
      return used == text.size() && std::abs(v - *d) <= 1e-12 * std::abs(*d);
    } catch (const std::exception&) {
      return false;
    }
  }
  return false;
}

TEST(CaseFileDocs, EveryKeyAndDefaultAsTheCodeHasThem) {
  const auto docs = documented_keys();
  const toml::table isph =
      isph::case_to_table(isph::CaseFile(isph::scheme_defaults(isph::Scheme::isph)));
  const toml::table paper =
      isph::case_to_table(isph::CaseFile(isph::scheme_defaults(isph::Scheme::paper)));
  const toml::table exact =
      isph::case_to_table(isph::CaseFile(isph::scheme_defaults(isph::Scheme::exact_projection)));
  const std::set<std::string> required = {"spacing", "end"};
  int checked = 0;
  for (const char* section : {"fluid", "particles", "time", "ppe", "boundary", "stabilisation"}) {
    ASSERT_TRUE(docs.count(section)) << "docs/case-file.md has no section [" << section << "]";
    const auto& rows = docs.at(section);
    for (const auto& [key, value] : *isph[section].as_table()) {
      const std::string k(key.str());
      ASSERT_TRUE(rows.count(k)) << "docs/case-file.md does not document " << section << "." << k;
      const std::string& text = rows.at(k).fallback;
      if (required.count(k)) {
        EXPECT_EQ(text, "**required**") << section << "." << k;
        continue;
      }
      const toml::node& p = *paper[section][k].node();
      const toml::node& e = *exact[section][k].node();
      std::smatch parts;
      // "isph: X, paper: Y[, exact_projection: Z]"; without Z the exact_projection preset has
      // isph's value.
      if (std::regex_match(text, parts,
                           std::regex(R"(isph: (.+?), paper: (.+?)(, exact_projection: (.+))?)"))) {
        EXPECT_TRUE(same_value(parts[1], value)) << section << "." << k << ": docs say " << text;
        EXPECT_TRUE(same_value(parts[2], p)) << section << "." << k << ": docs say " << text;
        EXPECT_TRUE(same_value(parts[4].matched ? parts[4].str() : parts[1].str(), e))
            << section << "." << k << ": docs say " << text;
      } else {
        EXPECT_TRUE(same_value(text, value)) << section << "." << k << ": docs say " << text;
        EXPECT_TRUE(same_value(text, p) && same_value(text, e))
            << section << "." << k << ": the default differs between the schemes, docs say "
            << text;
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 38);  // the keys of the six tables, required ones apart
}

template <class E>
void expect_names(const std::string& section, const std::string& key) {
  const auto docs = documented_keys();
  ASSERT_TRUE(docs.count(section) && docs.at(section).count(key)) << section << "." << key;
  const std::string& type = docs.at(section).at(key).type;
  std::set<std::string> documented, code;
  const std::regex quoted("\"([a-z_0-9]+)\"");
  for (auto it = std::sregex_iterator(type.begin(), type.end(), quoted);
       it != std::sregex_iterator(); ++it)
    documented.insert((*it)[1]);
  for (const auto& [name, value] : isph::NameTable<E>::entries) code.insert(std::string(name));
  EXPECT_EQ(documented, code) << section << "." << key << ": " << type;
}

TEST(CaseFileDocs, EveryNamedChoiceListsTheCodesNames) {
  expect_names<isph::Scheme>("", "scheme");
  expect_names<isph::KernelKind>("particles", "kernel");
  expect_names<isph::SourceTerm>("ppe", "source_term");
  expect_names<isph::SurfaceCriterion>("ppe", "free_surface_criterion");
  expect_names<isph::SurfaceGradient>("ppe", "free_surface_gradient");
  expect_names<isph::GradientCorrection>("ppe", "gradient_correction");
  expect_names<isph::PpeSolver>("ppe", "solver");
  expect_names<isph::Preconditioner>("ppe", "preconditioner");
  expect_names<isph::WallTangent>("ppe", "wall_tangent");
  expect_names<isph::WallContact>("ppe", "wall_contact");
  expect_names<isph::DummyPressure>("boundary", "dummy_pressure");
  expect_names<isph::Shifting>("stabilisation", "shifting");
  expect_names<isph::FluidSide>("wall", "fluid_side");
  expect_names<isph::SolitaryTheory>("initial.solitary_wave", "theory");
  expect_names<isph::SolitaryLayout>("initial.solitary_wave", "layout");
}

// The initial solitary wave's optional key with a fixed default (the others are required or
// default to another key's value).
TEST(CaseFileDocs, SolitaryWaveTheoryDefaultAsTheCodeHasIt) {
  const auto docs = documented_keys();
  ASSERT_TRUE(docs.count("initial.solitary_wave"));
  const std::string& text = docs.at("initial.solitary_wave").at("theory").fallback;
  EXPECT_EQ(text, "`\"" + std::string(isph::name_of(isph::SolitaryWaveSpec{}.theory)) + "\"`");
}

}  // namespace
