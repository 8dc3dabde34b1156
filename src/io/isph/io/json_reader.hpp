#pragma once
// JSON text (run.json, study.json) read back into toml++ nodes, so that what isph wrote with
// toml::json_formatter can be read and compared with the same code as a case: an object
// becomes a table, an array an array, a number without '.', 'e' or 'E' that fits an int64_t
// an integer and any other a float; null values are left out (TOML has none).
#include <toml++/toml.h>

#include <string>
#include <string_view>

namespace isph {

// The JSON object in `text`. Throws InputError "source:line: what" on anything that is not
// one JSON object (RFC 8259), or nested more than 200 deep.
toml::table read_json_object(std::string_view text, const std::string& source);

// The same for a file; its absence or a read error is an InputError naming it.
toml::table read_json_file(const std::string& path);

}  // namespace isph
