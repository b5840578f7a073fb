// libFuzzer harness: ReadColmapModelText on cameras.txt, images.txt, points3D.txt.
// Input: the three files separated by kPartSeparator.
#include "fuzz_input.h"
#include "scanplan/io/colmap_model.h"

namespace scanplan::fuzz {

void FuzzOne(std::string_view text) {
  (void)ReadColmapModelText(
      WriteParts(text, "model_txt", {"cameras.txt", "images.txt", "points3D.txt"}));
}

}  // namespace scanplan::fuzz
