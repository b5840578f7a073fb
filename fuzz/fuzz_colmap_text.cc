// libFuzzer harness: ReadColmapModelText on cameras.txt, images.txt, points3D.txt.
// Input: the three files separated by kPartSeparator.
#include "fuzz_input.h"
#include "scanplan/io/colmap_model.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  scanplan::fuzz::QuietLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scanplan;
  const std::string_view text = fuzz::AsText(data, size);
  const auto parts = fuzz::SplitParts(text, 3);
  static constexpr const char* kNames[] = {"cameras.txt", "images.txt", "points3D.txt"};
  std::filesystem::create_directories(fuzz::WorkDir() / "model_txt");
  for (size_t i = 0; i < 3; ++i) {
    fuzz::WriteInput(std::string("model_txt/") + kNames[i],
                     i < parts.size() ? parts[i] : std::string_view());
  }
  (void)ReadColmapModelText(fuzz::WorkDir() / "model_txt");
  return 0;
}
