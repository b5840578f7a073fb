// libFuzzer harness: ReadMission on mission.json.
#include "fuzz_input.h"
#include "scanplan/io/mission.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  scanplan::fuzz::QuietLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scanplan;
  const std::string_view text = fuzz::AsText(data, size);
  (void)ReadMission(fuzz::WriteInput("mission.json", text));
  return 0;
}
