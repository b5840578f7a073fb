// libFuzzer harness: ReadColmapDatabase and ReadColmapFeatures on a COLMAP SQLite database.
#include "fuzz_input.h"
#include "scanplan/recon/colmap_database.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  scanplan::fuzz::QuietLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scanplan;
  const std::string_view text = fuzz::AsText(data, size);
  const auto path = fuzz::WriteInput("database.db", text);
  (void)ReadColmapDatabase(path);
  (void)ReadColmapFeatures(path, {1, 2});
  return 0;
}
