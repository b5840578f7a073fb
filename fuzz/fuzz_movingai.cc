// libFuzzer harness: ReadMovingAiMap and ReadMovingAiScenario on .3dmap and .3dscen files.
// Input: one byte choosing the reader, then the file.
#include "fuzz_input.h"
#include "scanplan/flight/movingai.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  scanplan::fuzz::QuietLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scanplan;
  const std::string_view text = fuzz::AsText(data, size);
  if (text.empty()) return 0;
  if (text[0] % 2 == 0) {
    (void)ReadMovingAiMap(fuzz::WriteInput("m.3dmap", text.substr(1)));
  } else {
    (void)ReadMovingAiScenario(fuzz::WriteInput("m.3dscen", text.substr(1)));
  }
  return 0;
}
