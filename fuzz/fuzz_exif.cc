// libFuzzer harness: ReadExif (Exiv2) and ReadImageSize on an image file.
#include "fuzz_input.h"
#include "scanplan/io/exif.h"
#include "scanplan/io/image_io.h"

namespace scanplan::fuzz {

void FuzzOne(std::string_view text) {
  const auto path = WriteInput("photo.jpg", text);
  (void)ReadExif(path);
  (void)ReadImageSize(path);
}

}  // namespace scanplan::fuzz
