// libFuzzer harness: ReadViewPlan on views.json.
#include "fuzz_input.h"
#include "scanplan/viewpoints/view_plan.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  scanplan::fuzz::QuietLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scanplan;
  const std::string_view text = fuzz::AsText(data, size);
  (void)ReadViewPlan(fuzz::WriteInput("views.json", text));
  return 0;
}
