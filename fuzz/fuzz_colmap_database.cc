// libFuzzer harness: ReadColmapDatabase and ReadColmapFeatures on a COLMAP SQLite database.
#include "fuzz_input.h"
#include "scanplan/recon/colmap_database.h"

namespace scanplan::fuzz {

void FuzzOne(std::string_view text) {
  const auto path = WriteInput("database.db", text);
  (void)ReadColmapDatabase(path);
  (void)ReadColmapFeatures(path, {1, 2});
}

}  // namespace scanplan::fuzz
