// Helpers shared by the libFuzzer harnesses of fuzz/: most readers take a
// path, so each input is written to files in a folder private to the process.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

namespace scanplan::fuzz {

// A folder of this process's own (under $TMPDIR, else /tmp), created on first
// use and emptied of nothing: harnesses overwrite the same names each run.
const std::filesystem::path& WorkDir();

// Writes `bytes` to WorkDir()/name (replacing it) and returns that path.
// Aborts on a write error: the harness cannot go on without its file.
std::filesystem::path WriteInput(std::string_view name, std::string_view bytes);

// The input as text.
inline std::string_view AsText(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// `text` cut at each kPartSeparator into at most `max_parts` parts (the last
// keeps any further separators); always at least one part. How one input
// carries several files (an OBJ and its MTL, COLMAP's three model files).
inline constexpr std::string_view kPartSeparator = "\n--8<--\n";
std::vector<std::string_view> SplitParts(std::string_view text, size_t max_parts);

// Silences the project's logging (spdlog) so the fuzzer's output stays readable.
void QuietLogs();

}  // namespace scanplan::fuzz
