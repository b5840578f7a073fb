// libFuzzer harness: ReadMission on mission.json.
#include "fuzz_input.h"
#include "scanplan/io/mission.h"

namespace scanplan::fuzz {

void FuzzOne(std::string_view text) { (void)ReadMission(WriteInput("mission.json", text)); }

}  // namespace scanplan::fuzz
