// libFuzzer harness: ReadMesh and ReadPointCloud on an OBJ and the MTL it names (Assimp).
// Input: the OBJ, then kPartSeparator, then the MTL (written as m.mtl).
#include "fuzz_input.h"
#include "scanplan/io/mesh_io.h"

namespace scanplan::fuzz {

void FuzzOne(std::string_view text) {
  const auto parts = SplitParts(text, 2);
  WriteInput("m.mtl", parts.size() > 1 ? parts[1] : std::string_view());
  const auto path = WriteInput("m.obj", parts[0]);
  (void)ReadMesh(path);
  (void)ReadPointCloud(path);
}

}  // namespace scanplan::fuzz
