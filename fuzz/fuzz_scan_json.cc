// libFuzzer harness: ReadScanOptions on a work folder's scan.json (what a resume reads).
#include "fuzz_input.h"
#include "scanplan/pipeline/scan_options.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  scanplan::fuzz::QuietLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scanplan;
  const std::string_view text = fuzz::AsText(data, size);
  fuzz::WriteInput("scan.json", text);
  (void)ReadScanOptions(fuzz::WorkDir());
  return 0;
}
