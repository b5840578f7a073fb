// libFuzzer harness: ReadExif (Exiv2) and ReadImageSize on an image file.
#include "fuzz_input.h"
#include "scanplan/io/exif.h"
#include "scanplan/io/image_io.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  scanplan::fuzz::QuietLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scanplan;
  const std::string_view text = fuzz::AsText(data, size);
  const auto path = fuzz::WriteInput("photo.jpg", text);
  (void)ReadExif(path);
  (void)ReadImageSize(path);
  return 0;
}
