// libFuzzer harness: ReadColmapModelBinary on cameras.bin, images.bin, points3D.bin.
// Input: the three files separated by kPartSeparator.
#include "fuzz_input.h"
#include "scanplan/io/colmap_model.h"

namespace scanplan::fuzz {

void FuzzOne(std::string_view text) {
  (void)ReadColmapModelBinary(
      WriteParts(text, "model_bin", {"cameras.bin", "images.bin", "points3D.bin"}));
}

}  // namespace scanplan::fuzz
