#include "scanplan/io/obj_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "scanplan/io/mesh_io.h"
#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class ObjWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("scanplan_obj_writer_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::string Read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// A tetrahedron (material "stone", textured) and a separate square (material
// "plain", textureless), all coordinates and UVs exact in float so that
// Assimp's float storage returns them unchanged.
TriangleMesh TwoMaterialMesh() {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0},     {1.5, 0, 0},   {0, 2.25, 0},  {0, 0, -3.125},
                    {10, 10, 0.5}, {11, 10, 0.5}, {11, 11, 0.5}, {10, 11, 0.5}};
  mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  mesh.uvs = {{0, 0}, {0.5, 0}, {0, 0.75}, {0.25, 0.25}, {0, 0}, {1, 0}, {1, 1}, {0, 1}};
  mesh.triangle_materials = {0, 0, 0, 0, 1, 1};
  Image texture(4, 2, 3);
  for (size_t i = 0; i < texture.pixels.size(); ++i)
    texture.pixels[i] = static_cast<uint8_t>(i * 9);
  mesh.textures = {texture};
  mesh.materials = {
      Material{.name = "stone", .texture = 0},
      Material{.name = "plain", .base_color = {0.5f, 0.25f, 1.0f}, .textureless = true}};
  mesh.ComputeVertexNormals();
  return mesh;
}

TEST(ObjWriteOptionsTest, DefaultsAreValidAndBadOnesNamed) {
  EXPECT_TRUE(ObjWriteOptions{}.Check().ok());
  EXPECT_THAT(ObjWriteOptions{.texture_extension = ".tif"}.Check().message(),
              HasSubstr("texture_extension = '.tif'"));
  EXPECT_THAT(ObjWriteOptions{.jpeg_quality = 0}.Check().message(), HasSubstr("jpeg_quality = 0"));
  EXPECT_THAT(ObjWriteOptions{.comments = {"a\nb"}}.Check().message(), HasSubstr("comments[0]"));
}

TEST_F(ObjWriterTest, RoundTripThroughReadMesh) {
  const TriangleMesh mesh = TwoMaterialMesh();
  const fs::path obj = dir_ / "sub" / "model.obj";  // the folder is created
  ASSERT_TRUE(WriteObj(mesh, obj, {.texture_extension = ".png"}).ok());
  EXPECT_TRUE(fs::exists(dir_ / "sub" / "model.mtl"));
  EXPECT_TRUE(fs::exists(dir_ / "sub" / "model_stone.png"));
  const std::string mtl = Read(dir_ / "sub" / "model.mtl");
  EXPECT_THAT(mtl, HasSubstr("# scanplan textureless\nnewmtl plain"));
  EXPECT_THAT(mtl, HasSubstr("map_Kd model_stone.png"));

  const StatusOr<TriangleMesh> back = ReadMesh(obj);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->num_triangles(), mesh.num_triangles());
  ASSERT_TRUE(back->has_uvs());
  ASSERT_TRUE(back->has_normals());
  // Triangles come back in file order (grouped by material = input order
  // here), each with its corners in order.
  for (size_t t = 0; t < mesh.num_triangles(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.triangles[t][k], b = back->triangles[t][k];
      EXPECT_LE((back->positions[b] - mesh.positions[a]).norm(),
                1e-9 * std::max(1.0, mesh.positions[a].norm()))
          << t << " " << k;
      EXPECT_EQ(back->uvs[b], mesh.uvs[a]) << t << " " << k;
      EXPECT_LE((back->normals[b] - mesh.normals[a]).norm(), 1e-6);
    }
    const Material& m = back->materials[back->triangle_materials[t]];
    EXPECT_EQ(m.name, mesh.materials[mesh.triangle_materials[t]].name);
  }
  std::map<std::string, Material> by_name;
  for (const Material& m : back->materials) by_name[m.name] = m;
  ASSERT_EQ(by_name.count("stone"), 1u);
  ASSERT_GE(by_name["stone"].texture, 0);
  EXPECT_EQ(back->textures[by_name["stone"].texture].pixels, mesh.textures[0].pixels);
  EXPECT_EQ(by_name["plain"].texture, -1);
  EXPECT_FLOAT_EQ(by_name["plain"].base_color.y(), 0.25f);
}

TEST_F(ObjWriterTest, DoublesAreWrittenExactly) {
  TriangleMesh mesh;
  mesh.positions = {{0.1, 1.0 / 3.0, 123456.789012345678}, {-1e-17, 2.0, 0}, {0, 0, 5e300}};
  mesh.triangles = {{0, 1, 2}};
  const fs::path obj = dir_ / "exact.obj";
  ASSERT_TRUE(WriteObj(mesh, obj).ok());
  std::istringstream in(Read(obj));
  std::string line;
  size_t v = 0;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream fields(line.substr(2));
    for (int k = 0; k < 3; ++k) {
      std::string word;
      fields >> word;
      EXPECT_EQ(std::strtod(word.c_str(), nullptr), mesh.positions[v][k]) << line;
    }
    ++v;
  }
  EXPECT_EQ(v, 3u);
  EXPECT_THAT(Read(obj), HasSubstr("usemtl default\nf 1 2 3\n"));
}

TEST_F(ObjWriterTest, SameMeshSameBytes) {
  const TriangleMesh mesh = TwoMaterialMesh();
  ASSERT_TRUE(WriteObj(mesh, dir_ / "a" / "m.obj").ok());
  ASSERT_TRUE(WriteObj(mesh, dir_ / "b" / "m.obj").ok());
  for (const char* file : {"m.obj", "m.mtl", "m_stone.jpg"}) {
    EXPECT_EQ(Read(dir_ / "a" / file), Read(dir_ / "b" / file)) << file;
  }
  // Nothing temporary is left behind.
  size_t files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir_ / "a")) ++files;
  EXPECT_EQ(files, 3u);
}

TEST_F(ObjWriterTest, BadInputs) {
  TriangleMesh mesh = TwoMaterialMesh();
  EXPECT_THAT(WriteObj(mesh, dir_ / "m.ply").message(), HasSubstr("must end in .obj"));
  std::ofstream(dir_ / "file") << "x";
  const Status blocked = WriteObj(mesh, dir_ / "file" / "m.obj");
  EXPECT_EQ(blocked.code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(blocked.message(), HasSubstr("m.obj"));
  mesh.materials[1].name = "two words";
  EXPECT_THAT(WriteObj(mesh, dir_ / "m.obj").message(), HasSubstr("'two words'"));
  mesh = TwoMaterialMesh();
  mesh.triangles[0] = {0, 1, 99};
  EXPECT_EQ(WriteObj(mesh, dir_ / "m.obj").code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(fs::exists(dir_ / "m.obj"));
}

// A failed `scene` left some of its textures: the OBJ's files are all
// written or none (here the OBJ itself cannot be: a folder has its name).
TEST_F(ObjWriterTest, AFailureLeavesNoneOfItsFiles) {
  fs::create_directories(dir_ / "out" / "m.obj" / "taken");
  EXPECT_EQ(WriteObj(TwoMaterialMesh(), dir_ / "out" / "m.obj").code(),
            StatusCode::kFailedPrecondition);
  std::vector<std::string> left;
  for (const auto& entry : fs::directory_iterator(dir_ / "out")) {
    left.push_back(entry.path().filename().string());
  }
  EXPECT_EQ(left, std::vector<std::string>{"m.obj"}) << "only the folder that was there";
}

}  // namespace
}  // namespace scanplan
