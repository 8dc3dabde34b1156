#pragma once
// Case files (TOML) -> Case, with every error naming the file, the line and the key.
#include <toml++/toml.h>

#include <string>
#include <vector>

#include "isph/core/errors.hpp"
#include "isph/io/case_file.hpp"

namespace isph {

// Reads a case file and applies `overrides` ("dotted.key=value"; a value is read as TOML and
// otherwise taken as a string; a numeric path part indexes an array of tables, e.g.
// "probe.0.position=[1.6,0.03]"). Unknown keys are errors, so a typo never goes unnoticed.
CaseFile read_case(const std::string& path, const std::vector<std::string>& overrides = {});

// Bad input found after reading, by the particle builder or the memory check, at `key` (a
// path as they name it: "fluid_block[0]", "wave_gauge[2]", "particles.spacing"). The message
// names the file and the key's line there, or the --set option that gave the key its value:
// "case.toml:12: fluid_block[0]: what" or "case.toml: --set particles.spacing: what".
InputError key_error(const std::string& file, const std::vector<std::string>& overrides,
                     const std::string& key, const std::string& what);

// The case with every default filled in, as a TOML table (for run.json and `isph check`).
// With resolved_paths, each [[reference]] also carries the absolute path found at read time
// (run.json, for the plots); without, the table reads back as a case file (`isph check`).
toml::table case_to_table(const CaseFile& c, bool resolved_paths = true);

}  // namespace isph
