// libFuzzer harness: ParseTsplib and ParseTsplibTour on .tsp and .tour text.
#include "fuzz_input.h"
#include "scanplan/tour/tsplib.h"

namespace scanplan::fuzz {

void FuzzOne(std::string_view text) {
  (void)ParseTsplib(text, "fuzz.tsp");
  (void)ParseTsplibTour(text, "fuzz.tour");
}

}  // namespace scanplan::fuzz
