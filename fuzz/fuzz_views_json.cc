// libFuzzer harness: ReadViewPlan on views.json.
#include "fuzz_input.h"
#include "scanplan/viewpoints/view_plan.h"

namespace scanplan::fuzz {

void FuzzOne(std::string_view text) { (void)ReadViewPlan(WriteInput("views.json", text)); }

}  // namespace scanplan::fuzz
