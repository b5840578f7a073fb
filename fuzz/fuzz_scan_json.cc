// libFuzzer harness: ReadScanOptions on a work folder's scan.json (what a resume reads).
#include "fuzz_input.h"
#include "scanplan/pipeline/scan_options.h"

namespace scanplan::fuzz {

void FuzzOne(std::string_view text) {
  WriteInput("scan.json", text);
  (void)ReadScanOptions(WorkDir());
}

}  // namespace scanplan::fuzz
