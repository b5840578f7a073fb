// libFuzzer harness: ParseTsplib and ParseTsplibTour on .tsp and .tour text.
#include "fuzz_input.h"
#include "scanplan/tour/tsplib.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  scanplan::fuzz::QuietLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scanplan;
  const std::string_view text = fuzz::AsText(data, size);
  (void)ParseTsplib(text, "fuzz.tsp");
  (void)ParseTsplibTour(text, "fuzz.tour");
  return 0;
}
