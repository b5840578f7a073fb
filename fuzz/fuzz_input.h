// What the libFuzzer harnesses of fuzz/ share. fuzz_input.cc holds libFuzzer's
// entry points (logs silenced, then FuzzOne on each input); a harness defines
// FuzzOne only. Most readers take a path, so each input is written to files
// in a folder private to the process.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

namespace scanplan::fuzz {

// The harness: runs its readers on one input. Defined by each fuzz_*.cc.
void FuzzOne(std::string_view input);

// A folder of this process's own (under $TMPDIR, else /tmp), created on first
// use and emptied of nothing: harnesses overwrite the same names each run.
const std::filesystem::path& WorkDir();

// Writes `bytes` to WorkDir()/name (replacing it) and returns that path.
// Aborts on a write error: the harness cannot go on without its file.
std::filesystem::path WriteInput(std::string_view name, std::string_view bytes);

// `text` cut at each kPartSeparator into at most `max_parts` parts (the last
// keeps any further separators); always at least one part. How one input
// carries several files (an OBJ and its MTL, COLMAP's three model files).
inline constexpr std::string_view kPartSeparator = "\n--8<--\n";
std::vector<std::string_view> SplitParts(std::string_view text, size_t max_parts);

// Writes part i of `input` (SplitParts) to WorkDir()/folder/names[i], an
// empty file for a missing part, and returns the folder: a COLMAP model's
// three files from one input.
std::filesystem::path WriteParts(std::string_view input, std::string_view folder,
                                 const std::vector<std::string_view>& names);

}  // namespace scanplan::fuzz
