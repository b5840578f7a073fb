#include "flag_names.h"

#include <algorithm>
#include <regex>

namespace scanplan::cli {
namespace {

bool IsWordChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

// Replaces every whole-word `from` in `text` by `to`; a word may be preceded
// by dotted path parts ("selection."), which go too.
void ReplaceWord(std::string& text, const std::string& from, const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at)) {
    const size_t end = at + from.size();
    if ((at > 0 && IsWordChar(text[at - 1])) || (end < text.size() && IsWordChar(text[end]))) {
      at = end;
      continue;
    }
    size_t start = at;  // swallow "a.b." before the field
    while (start > 0 && text[start - 1] == '.') {
      size_t word = start - 1;
      while (word > 0 && IsWordChar(text[word - 1])) --word;
      if (word == start - 1) break;
      start = word;
    }
    text.replace(start, end - start, to);
    at = start + to.size();
  }
}

}  // namespace

std::string NameFlags(std::string message, const FlagNames& names) {
  static const std::regex kQualifier("\\b[A-Z][A-Za-z0-9]*::");
  static const std::regex kPrefix("^[A-Z][A-Za-z0-9]*: ");
  const bool qualified = std::regex_search(message, kQualifier);
  const bool prefixed = std::regex_search(message, kPrefix);
  if (!qualified && !prefixed) return message;
  message = std::regex_replace(message, kPrefix, "");
  message = std::regex_replace(message, kQualifier, "");
  FlagNames sorted = names;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
  for (const auto& [field, flag] : sorted) ReplaceWord(message, field, flag);
  return message;
}

RunFunction NamingFlags(RunFunction run, FlagNames names) {
  return [run = std::move(run), names = std::move(names)]() -> Status {
    const Status status = run();
    if (status.ok()) return status;
    return Status(status.code(), NameFlags(std::string(status.message()), names));
  };
}

}  // namespace scanplan::cli
