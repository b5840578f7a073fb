// libFuzzer harness: ReadMesh and ReadPointCloud on an OBJ and the MTL it names (Assimp).
// Input: the OBJ, then kPartSeparator, then the MTL (written as m.mtl).
#include "fuzz_input.h"
#include "scanplan/io/mesh_io.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  scanplan::fuzz::QuietLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scanplan;
  const std::string_view text = fuzz::AsText(data, size);
  const auto parts = fuzz::SplitParts(text, 2);
  fuzz::WriteInput("m.mtl", parts.size() > 1 ? parts[1] : std::string_view());
  const auto path = fuzz::WriteInput("m.obj", parts[0]);
  (void)ReadMesh(path);
  (void)ReadPointCloud(path);
  return 0;
}
