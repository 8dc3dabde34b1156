// libFuzzer target: the text of a case file read, validated and built as `isph check` does
// (prepare_case_text, then case_to_table). Leading lines "--set key=value" are taken as
// overrides. Bad input (InputError, with its message) is the reader's normal answer; any
// other exception that escapes, and every sanitizer report, crash, leak or hang, is a
// finding. Built and run by bench/fuzz.sh only (ISPH_BUILD_FUZZ, clang).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "isph/core/errors.hpp"
#include "isph/io/case_reader.hpp"
#include "isph/io/preflight.hpp"

namespace {

// The memory a case may ask for: kRunBaseBytes and about 20,000 particles, so that one input
// builds in well under a second with the sanitizers on; a larger case is refused, as on a
// small machine.
constexpr double kMemoryBytes = isph::kRunBaseBytes + 20000 * isph::kRunBytesPerParticle;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> sets;
  while (text.substr(0, 6) == "--set ") {
    const std::size_t end = text.find('\n');
    if (end == std::string_view::npos) break;
    sets.emplace_back(text.substr(6, end - 6));
    text.remove_prefix(end + 1);
  }
  try {
    const isph::PreparedCase prepared =
        isph::prepare_case_text(text, "fuzz.toml", sets, kMemoryBytes);
    (void)isph::case_to_table(prepared.config, false);
  } catch (const isph::InputError&) {
  }
  return 0;
}
