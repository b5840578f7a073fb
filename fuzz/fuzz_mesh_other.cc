// libFuzzer harness: ReadMeshOrPointCloud on PLY (our reader), STL, glTF and GLB (Assimp).
// Input: one byte choosing the format, then the file.
#include "fuzz_input.h"
#include "scanplan/io/mesh_io.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  scanplan::fuzz::QuietLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scanplan;
  const std::string_view text = fuzz::AsText(data, size);
  if (text.empty()) return 0;
  static constexpr const char* kNames[] = {"m.ply", "m.stl", "m.gltf", "m.glb"};
  const auto path = fuzz::WriteInput(kNames[static_cast<uint8_t>(text[0]) % 4], text.substr(1));
  (void)ReadMeshOrPointCloud(path);
  return 0;
}
