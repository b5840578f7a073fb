// libFuzzer harness: the CLI's value parsers: ROI (inline, a text file, GeoJSON),
// camera, vector, range, origin. Input: one byte choosing the parser, then the text.
#include "cli_parse.h"
#include "fuzz_input.h"

namespace scanplan::fuzz {

void FuzzOne(std::string_view text) {
  if (text.empty()) return;
  const std::string_view value = text.substr(1);
  switch (static_cast<uint8_t>(text[0]) % 6) {
    case 0:
      (void)cli::ParseRoi(value, "--roi");
      break;
    case 1:
      (void)cli::ParseRoi("@" + WriteInput("roi.txt", value).string(), "--roi");
      break;
    case 2:
      (void)cli::ParseCamera(value, "--camera");
      break;
    case 3:
      (void)cli::ParseVector3(value, "--home");
      break;
    case 4:
      (void)cli::ParseRange(value, "--gimbal-pitch");
      break;
    default:
      (void)cli::ParseOriginAmsl(value, "--origin");
      break;
  }
}

}  // namespace scanplan::fuzz
