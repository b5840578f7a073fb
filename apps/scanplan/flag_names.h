#pragma once

// The library's option errors name struct fields ("SurveyOptions::speed_mps
// = nan must be > 0"); the user typed a flag (--speed). Each command lists
// which of its flags each field is, and the CLI rewrites a failed command's
// message with that list before printing it, so every option error names
// the flag.

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "command.h"

namespace scanplan::cli {

// Field (the last part of a C++ path: "speed_mps", or a dotted one:
// "selection.gsd_tolerance") or phrase ("gimbal pitch range") -> flag.
using FlagNames = std::vector<std::pair<std::string, std::string>>;

// `message` with each "<Struct>::" qualifier and a leading "<Struct>: "
// dropped and each field of `names` (as a whole word, dotted prefixes
// included) replaced by its flag. A message without such a qualifier or
// prefix is an error about input files (a views.json field is not a flag)
// and is returned unchanged. Deterministic; longer names first.
std::string NameFlags(std::string message, const FlagNames& names);

// `run` with its error's message passed through NameFlags (the code kept):
// what each command's Register returns as its run function.
RunFunction NamingFlags(RunFunction run, FlagNames names);

}  // namespace scanplan::cli
