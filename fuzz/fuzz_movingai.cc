// libFuzzer harness: ReadMovingAiMap and ReadMovingAiScenario on .3dmap and .3dscen files.
// Input: one byte choosing the reader, then the file.
#include "fuzz_input.h"
#include "scanplan/flight/movingai.h"

namespace scanplan::fuzz {

void FuzzOne(std::string_view text) {
  if (text.empty()) return;
  if (text[0] % 2 == 0) {
    (void)ReadMovingAiMap(WriteInput("m.3dmap", text.substr(1)));
  } else {
    (void)ReadMovingAiScenario(WriteInput("m.3dscen", text.substr(1)));
  }
}

}  // namespace scanplan::fuzz
