#include "fuzz_input.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace scanplan::fuzz {

const std::filesystem::path& WorkDir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::filesystem::path d = std::filesystem::path(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") /
                              ("scanplan-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

std::filesystem::path WriteInput(std::string_view name, std::string_view bytes) {
  std::filesystem::path path = WorkDir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

std::vector<std::string_view> SplitParts(std::string_view text, size_t max_parts) {
  std::vector<std::string_view> parts;
  while (parts.size() + 1 < max_parts) {
    const size_t cut = text.find(kPartSeparator);
    if (cut == std::string_view::npos) break;
    parts.push_back(text.substr(0, cut));
    text.remove_prefix(cut + kPartSeparator.size());
  }
  parts.push_back(text);
  return parts;
}

std::filesystem::path WriteParts(std::string_view input, std::string_view folder,
                                 const std::vector<std::string_view>& names) {
  const std::vector<std::string_view> parts = SplitParts(input, names.size());
  std::filesystem::create_directories(WorkDir() / folder);
  for (size_t i = 0; i < names.size(); ++i) {
    WriteInput((std::filesystem::path(folder) / names[i]).string(),
               i < parts.size() ? parts[i] : std::string_view());
  }
  return WorkDir() / folder;
}

}  // namespace scanplan::fuzz

// libFuzzer's entry points, once for every harness.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  spdlog::set_level(spdlog::level::off);  // the fuzzer's own output stays readable
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  scanplan::fuzz::FuzzOne({reinterpret_cast<const char*>(data), size});
  return 0;
}
