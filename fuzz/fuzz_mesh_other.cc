// libFuzzer harness: ReadMeshOrPointCloud on PLY (our reader), STL, glTF and GLB (Assimp).
// Input: one byte choosing the format, then the file.
#include "fuzz_input.h"
#include "scanplan/io/mesh_io.h"

namespace scanplan::fuzz {

void FuzzOne(std::string_view text) {
  if (text.empty()) return;
  static constexpr const char* kNames[] = {"m.ply", "m.stl", "m.gltf", "m.glb"};
  const auto path = WriteInput(kNames[static_cast<uint8_t>(text[0]) % 4], text.substr(1));
  (void)ReadMeshOrPointCloud(path);
}

}  // namespace scanplan::fuzz
