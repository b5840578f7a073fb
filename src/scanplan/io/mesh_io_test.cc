#include "scanplan/io/mesh_io.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "scanplan/io/image_io.h"
#include "scanplan/util/log.h"
#include "scanplan/util/timer.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class MeshIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           fmt::format("scanplan_mesh_io_{}_{}", info->name(), static_cast<int>(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Write(const std::string& name, const std::string& bytes) {
    const fs::path path = dir_ / name;
    fs::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }

  fs::path dir_;
};

// Appends the little-endian bytes of `value`.
template <typename T>
void Put(std::string& out, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  out.append(raw, sizeof(T));
}

// 2x2 RGB texture, top row red | green, bottom row blue | white.
Image Quadrants() {
  Image image(2, 2, 3);
  const uint8_t colors[4][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 255}};
  for (int i = 0; i < 4; ++i) {
    for (int c = 0; c < 3; ++c) image.at(i % 2, i / 2, c) = colors[i][c];
  }
  return image;
}

// The texel under `uv` in the OpenGL convention (row = (1 - v) * height).
Eigen::Vector3i Sample(const Image& image, const Eigen::Vector2f& uv) {
  const int x = std::clamp(static_cast<int>(uv.x() * image.width), 0, image.width - 1);
  const int y = std::clamp(static_cast<int>((1.0f - uv.y()) * image.height), 0, image.height - 1);
  return Eigen::Vector3i(image.at(x, y, 0), image.at(x, y, 1), image.at(x, y, 2));
}

const std::string kPlyHeaderXyz =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";

TEST(MeshReadOptionsTest, DefaultsAreValid) {
  EXPECT_TRUE(MeshReadOptions{}.Check().ok());
  EXPECT_TRUE(PlyWriteOptions{}.Check().ok());
}

TEST_F(MeshIoTest, OptionsCheckNamesTheField) {
  Status folder = MeshReadOptions{.texture_path = dir_}.Check();
  EXPECT_EQ(folder.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(folder.message(), HasSubstr("MeshReadOptions::texture_path = "));
  Status comment = PlyWriteOptions{.comments = {"ok", "two\nlines"}}.Check();
  EXPECT_EQ(comment.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(comment.message(), HasSubstr("PlyWriteOptions::comments[1]"));
}

TEST_F(MeshIoTest, AsciiPlyQuadIsTwoTrianglesWithAttributes) {
  const fs::path path = Write("quad.ply",
                              "ply\nformat ascii 1.0\ncomment a unit quad\n"
                              "element vertex 4\nproperty double x\nproperty double y\n"
                              "property double z\nproperty uchar red\nproperty uchar green\n"
                              "property uchar blue\nproperty float s\nproperty float t\n"
                              "element face 1\nproperty list uchar int vertex_indices\n"
                              "end_header\n"
                              "0 0 0 255 0 0 0 0\n1 0 0 0 255 0 1 0\n"
                              "1 1 0 0 0 255 1 1\n0 1 0.5 51 102 0 0 1\n4 0 1 2 3\n");
  StatusOr<TriangleMesh> mesh = ReadMesh(path);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  ASSERT_EQ(mesh->num_vertices(), 4u);
  ASSERT_EQ(mesh->num_triangles(), 2u);  // fan: (0 1 2), (0 2 3)
  EXPECT_EQ(mesh->triangles[0], Eigen::Vector3i(0, 1, 2));
  EXPECT_EQ(mesh->triangles[1], Eigen::Vector3i(0, 2, 3));
  EXPECT_EQ(mesh->positions[3], Eigen::Vector3d(0, 1, 0.5));
  ASSERT_TRUE(mesh->has_colors());
  EXPECT_TRUE(mesh->colors[3].isApprox(Eigen::Vector3f(0.2f, 0.4f, 0.0f)));
  ASSERT_TRUE(mesh->has_uvs());
  EXPECT_EQ(mesh->uvs[2], Eigen::Vector2f(1, 1));  // PLY uvs as stored
  EXPECT_FALSE(mesh->has_normals());
  EXPECT_DOUBLE_EQ(mesh->SurfaceArea(), 0.5 + 0.5 * std::sqrt(1.5));
}

// A binary cloud like the Brighton one, big-endian and with double x for a
// UTM-sized value that float cannot hold.
TEST_F(MeshIoTest, BinaryPlyPointCloudBothEndians) {
  for (bool big : {false, true}) {
    std::string bytes = fmt::format(
        "ply\nformat {} 1.0\nelement vertex 2\nproperty double x\nproperty float y\n"
        "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
        "end_header\n",
        big ? "binary_big_endian" : "binary_little_endian");
    auto put = [&](auto value) {
      std::string raw;
      Put(raw, value);
      if (big) std::reverse(raw.begin(), raw.end());
      bytes += raw;
    };
    put(576661.125);
    put(2.5f);
    put(-1.0f);
    bytes += std::string("\xff\x00\x33", 3);
    put(1.0);
    put(2.0f);
    put(3.0f);
    bytes += std::string("\x00\xff\x66", 3);
    const fs::path path = Write(big ? "big.ply" : "little.ply", bytes);
    StatusOr<PointCloud> cloud = ReadPointCloud(path);
    ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
    ASSERT_EQ(cloud->size(), 2u);
    EXPECT_EQ(cloud->positions[0], Eigen::Vector3d(576661.125, 2.5, -1.0));
    EXPECT_EQ(cloud->positions[1], Eigen::Vector3d(1, 2, 3));
    ASSERT_EQ(cloud->colors.size(), 2u);
    EXPECT_TRUE(cloud->colors[0].isApprox(Eigen::Vector3f(1.0f, 0.0f, 0.2f)));
    EXPECT_TRUE(cloud->colors[1].isApprox(Eigen::Vector3f(0.0f, 1.0f, 0.4f)));
  }
}

TriangleMesh Tetrahedron() {
  TriangleMesh mesh;
  mesh.positions = {{576661.123456789, 5188114.987654321, 160.25}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  mesh.normals = {{0, 0, -1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  mesh.colors = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.2f, 0.4f, 0.6f}};
  mesh.uvs = {{0, 0}, {1, 0}, {0, 1}, {0.25f, 0.75f}};
  return mesh;
}

TEST_F(MeshIoTest, WritePlyRoundTripIsExact) {
  const TriangleMesh mesh = Tetrahedron();
  for (bool binary : {true, false}) {
    const fs::path path = dir_ / (binary ? "b.ply" : "a.ply");
    ASSERT_TRUE(WritePly(mesh, path, {.binary = binary, .comments = {"CRS: EPSG:32615"}}).ok());
    std::ifstream in(path, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_THAT(text, HasSubstr("comment CRS: EPSG:32615\n"));
    EXPECT_THAT(text, HasSubstr("property double x\n"));
    EXPECT_THAT(text, HasSubstr("property list uchar int vertex_indices\n"));
    StatusOr<TriangleMesh> read = ReadMesh(path);
    ASSERT_TRUE(read.ok()) << read.status().ToString();
    EXPECT_EQ(read->positions, mesh.positions);  // doubles written: bit-exact
    EXPECT_EQ(read->triangles, mesh.triangles);
    EXPECT_EQ(read->normals, mesh.normals);
    EXPECT_EQ(read->uvs, mesh.uvs);
    ASSERT_EQ(read->colors.size(), 4u);
    EXPECT_TRUE(read->colors[3].isApprox(Eigen::Vector3f(51, 102, 153) / 255.0f));
  }
}

TEST_F(MeshIoTest, WritePlyPointCloudRoundTrip) {
  PointCloud cloud{.positions = {{1.5, -2.25, 3}, {1e7 + 0.001, 0, -0}},
                   .colors = {{0, 0, 0}, {1, 1, 1}}};
  for (bool binary : {true, false}) {
    const fs::path path = dir_ / (binary ? "b.ply" : "a.ply");
    ASSERT_TRUE(WritePly(cloud, path, {.binary = binary}).ok());
    StatusOr<std::variant<TriangleMesh, PointCloud>> read = ReadMeshOrPointCloud(path);
    ASSERT_TRUE(read.ok()) << read.status().ToString();
    ASSERT_TRUE(std::holds_alternative<PointCloud>(*read));
    const PointCloud& back = std::get<PointCloud>(*read);
    EXPECT_EQ(back.positions, cloud.positions);
    EXPECT_EQ(back.colors, cloud.colors);
    EXPECT_TRUE(back.normals.empty());
  }
}

TEST_F(MeshIoTest, WritePlyRejectsBadInput) {
  TriangleMesh mesh = Tetrahedron();
  mesh.positions[2].y() = std::numeric_limits<double>::quiet_NaN();
  Status nan = WritePly(mesh, dir_ / "nan.ply");
  EXPECT_EQ(nan.code(), StatusCode::kDataLoss);
  EXPECT_THAT(nan.message(), HasSubstr("nan.ply: vertex 2 has a non-finite coordinate"));
  Status folder = WritePly(Tetrahedron(), dir_ / "no" / "t.ply");
  EXPECT_EQ(folder.code(), StatusCode::kNotFound);
  EXPECT_THAT(folder.message(), HasSubstr("t.ply: folder"));
  Status comment = WritePly(Tetrahedron(), dir_ / "c.ply", {.comments = {"a\nb"}});
  EXPECT_EQ(comment.code(), StatusCode::kInvalidArgument);
}

TEST_F(MeshIoTest, ReadMeshOrPointCloudGivesMeshWhenItHasFaces) {
  const fs::path path = dir_ / "t.ply";
  ASSERT_TRUE(WritePly(Tetrahedron(), path).ok());
  StatusOr<std::variant<TriangleMesh, PointCloud>> read = ReadMeshOrPointCloud(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_TRUE(std::holds_alternative<TriangleMesh>(*read));
  EXPECT_EQ(std::get<TriangleMesh>(*read).num_triangles(), 4u);
  // And any mesh reads as the cloud of its vertices.
  StatusOr<PointCloud> cloud = ReadPointCloud(path);
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  EXPECT_EQ(cloud->positions, Tetrahedron().positions);
  EXPECT_EQ(cloud->normals, Tetrahedron().normals);
}

// OBJ + MTL in a sub-folder; map_Kd is relative to the MTL, as the MTL spec
// has it. A quad of two objects with different materials.
TEST_F(MeshIoTest, ObjWithMtlTextureAndTwoMaterials) {
  fs::create_directories(dir_ / "materials");
  ASSERT_TRUE(WriteImage(Quadrants(), dir_ / "materials" / "quads.png").ok());
  Write("materials/quad.mtl",
        "newmtl textured\nKd 1 1 1\nmap_Kd quads.png\n\nnewmtl plain\nKd 0.5 0.25 1\n");
  const fs::path path = Write("quad.obj",
                              "mtllib materials/quad.mtl\n"
                              "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n"
                              "vt 0.25 0.75\nvt 0.75 0.75\nvt 0.75 0.25\nvt 0.25 0.25\n"
                              "o left\nusemtl textured\nf 1/1 2/2 3/3 4/4\n"
                              "o right\nusemtl plain\nf 2 5 3\n");
  StatusOr<TriangleMesh> mesh = ReadMesh(path);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  EXPECT_EQ(mesh->num_triangles(), 3u);
  // Quad corners shared (JoinIdenticalVertices), the right triangle's own
  // vertices separate (they lack uvs, Assimp keeps meshes apart): 4 + 3.
  EXPECT_EQ(mesh->num_vertices(), 7u);
  ASSERT_EQ(mesh->textures.size(), 1u);
  EXPECT_EQ(mesh->textures[0].width, 2);
  ASSERT_TRUE(mesh->has_uvs());
  int textured = -1, plain = -1;
  for (size_t m = 0; m < mesh->materials.size(); ++m) {
    if (mesh->materials[m].name == "textured") textured = static_cast<int>(m);
    if (mesh->materials[m].name == "plain") plain = static_cast<int>(m);
  }
  ASSERT_GE(textured, 0);
  ASSERT_GE(plain, 0);
  EXPECT_EQ(mesh->materials[textured].texture, 0);
  EXPECT_EQ(mesh->materials[plain].texture, -1);
  EXPECT_TRUE(mesh->materials[plain].base_color.isApprox(Eigen::Vector3f(0.5f, 0.25f, 1.0f)));
  ASSERT_EQ(mesh->triangle_materials.size(), 3u);
  int plain_triangles = 0;
  for (size_t t = 0; t < 3; ++t) {
    if (mesh->triangle_materials[t] == plain) {
      ++plain_triangles;
      continue;
    }
    // OBJ vt are OpenGL style and pass through: corner (0,0,0) has vt
    // (0.25, 0.75) -> top-left texel, red; (1,1,0) -> bottom-right, white.
    for (int k = 0; k < 3; ++k) {
      const int v = mesh->triangles[t][k];
      const Eigen::Vector3i color = Sample(mesh->textures[0], mesh->uvs[v]);
      if (mesh->positions[v] == Eigen::Vector3d(0, 0, 0)) {
        EXPECT_EQ(color, Eigen::Vector3i(255, 0, 0));
      }
      if (mesh->positions[v] == Eigen::Vector3d(1, 1, 0)) {
        EXPECT_EQ(color, Eigen::Vector3i(255, 255, 255));
      }
    }
  }
  EXPECT_EQ(plain_triangles, 1);
}

TEST_F(MeshIoTest, MissingTextureIsNotFoundUnlessIgnored) {
  Write("m.mtl", "newmtl a\nmap_Kd gone.png\n");
  const fs::path path = Write("m.obj",
                              "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                              "usemtl a\nf 1/1 2/2 3/3\n");
  StatusOr<TriangleMesh> strict = ReadMesh(path);
  EXPECT_EQ(strict.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(strict.status().message(), HasSubstr("m.obj: texture of material 'a'"));
  EXPECT_THAT(strict.status().message(), HasSubstr("gone.png: no such file"));
  const LogSink previous = SetLogSink([](LogLevel, std::string_view) {});
  StatusOr<TriangleMesh> lenient = ReadMesh(path, {.ignore_missing_textures = true});
  SetLogSink(previous);
  ASSERT_TRUE(lenient.ok()) << lenient.status().ToString();
  EXPECT_TRUE(lenient->textures.empty());
  EXPECT_EQ(lenient->materials.at(lenient->triangle_materials.at(0)).texture, -1);
}

TEST_F(MeshIoTest, SkipTexturesReadsGeometryWithoutTheImages) {
  Write("m.mtl", "newmtl a\nKd 0.5 0.25 1\nmap_Kd gone.png\n");
  const fs::path path = Write("m.obj",
                              "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                              "usemtl a\nf 1/1 2/2 3/3\n");
  // The missing image is not even looked for.
  StatusOr<TriangleMesh> mesh = ReadMesh(path, {.skip_textures = true});
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  EXPECT_EQ(mesh->num_triangles(), 1u);
  EXPECT_TRUE(mesh->textures.empty());
  EXPECT_EQ(mesh->materials.at(mesh->triangle_materials.at(0)).texture, -1);
  const Status both = MeshReadOptions{.texture_path = "x.png", .skip_textures = true}.Check();
  EXPECT_EQ(both.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(both.message(), HasSubstr("skip_textures"));
}

// A GLB with one triangle, its texture embedded as PNG, under a node that
// translates by (10, 0, 0) and scales by `scale_x` in x, 2 in y and z.
// glTF texcoords (v = 0 at the top) pick the texel centres of the
// red, green and blue quadrants.
std::string TriangleGltfJson(float scale_x, const std::string& buffer_uri, size_t png_size,
                             const std::string& image) {
  const std::string buffer = buffer_uri.empty()
                                 ? fmt::format(R"({{"byteLength": {}}})", 68 + png_size)
                                 : fmt::format(R"({{"uri": "{}", "byteLength": 68}})", buffer_uri);
  return fmt::format(R"({{
  "asset": {{"version": "2.0"}},
  "scene": 0, "scenes": [{{"nodes": [0]}}],
  "nodes": [{{"mesh": 0, "translation": [10, 0, 0], "scale": [{}, 2, 2]}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1}},
                               "indices": 2, "material": 0}}]}}],
  "materials": [{{"name": "skin", "pbrMetallicRoughness": {{
      "baseColorFactor": [0.5, 0.25, 1.0, 1.0], "baseColorTexture": {{"index": 0}}}}}}],
  "textures": [{{"source": 0}}],
  "images": [{}],
  "buffers": [{}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 36}},
                  {{"buffer": 0, "byteOffset": 36, "byteLength": 24}},
                  {{"buffer": 0, "byteOffset": 60, "byteLength": 6}},
                  {{"buffer": 0, "byteOffset": 68, "byteLength": {}}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                  "min": [0, 0, 0], "max": [1, 1, 0]}},
                {{"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}},
                {{"bufferView": 2, "componentType": 5123, "count": 3, "type": "SCALAR"}}]
}})",
                     scale_x, image, buffer, std::max<size_t>(png_size, 1));
}

std::string TriangleBuffer() {
  std::string bin;
  for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) Put(bin, f);
  for (float f : {0.25f, 0.25f, 0.75f, 0.25f, 0.25f, 0.75f}) Put(bin, f);
  for (uint16_t i : {0, 1, 2}) Put(bin, i);
  bin.append(2, '\0');  // pad to 68
  return bin;
}

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string MakeGlb(float scale_x, const std::string& png) {
  std::string json =
      TriangleGltfJson(scale_x, "", png.size(), R"({"bufferView": 3, "mimeType": "image/png"})");
  while (json.size() % 4 != 0) json += ' ';
  std::string bin = TriangleBuffer() + png;
  while (bin.size() % 4 != 0) bin += '\0';
  std::string glb;
  Put(glb, uint32_t{0x46546C67});  // "glTF"
  Put(glb, uint32_t{2});
  Put(glb, static_cast<uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  Put(glb, static_cast<uint32_t>(json.size()));
  Put(glb, uint32_t{0x4E4F534A});  // "JSON"
  glb += json;
  Put(glb, static_cast<uint32_t>(bin.size()));
  Put(glb, uint32_t{0x004E4942});  // "BIN\0"
  glb += bin;
  return glb;
}

TEST_F(MeshIoTest, GlbEmbeddedTextureUvsAndNodeTransform) {
  ASSERT_TRUE(WriteImage(Quadrants(), dir_ / "q.png").ok());
  const fs::path path = Write("tri.glb", MakeGlb(2.0f, ReadAll(dir_ / "q.png")));
  StatusOr<TriangleMesh> mesh = ReadMesh(path);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  ASSERT_EQ(mesh->num_triangles(), 1u);
  ASSERT_EQ(mesh->num_vertices(), 3u);
  const Eigen::Vector3i& t = mesh->triangles[0];
  EXPECT_EQ(mesh->positions[t[0]], Eigen::Vector3d(10, 0, 0));
  EXPECT_EQ(mesh->positions[t[1]], Eigen::Vector3d(12, 0, 0));
  EXPECT_EQ(mesh->positions[t[2]], Eigen::Vector3d(10, 2, 0));
  // glTF (0.25, 0.25) is the top-left texel; in scanplan's OpenGL convention
  // that is v = 0.75.
  EXPECT_TRUE(mesh->uvs[t[0]].isApprox(Eigen::Vector2f(0.25f, 0.75f)));
  ASSERT_EQ(mesh->textures.size(), 1u);
  ASSERT_EQ(mesh->materials.size(), 1u);  // Assimp's unused default material dropped
  EXPECT_EQ(mesh->materials[0].name, "skin");
  EXPECT_EQ(mesh->materials[0].texture, 0);
  EXPECT_TRUE(mesh->materials[0].base_color.isApprox(Eigen::Vector3f(0.5f, 0.25f, 1.0f)));
  EXPECT_EQ(Sample(mesh->textures[0], mesh->uvs[t[0]]), Eigen::Vector3i(255, 0, 0));
  EXPECT_EQ(Sample(mesh->textures[0], mesh->uvs[t[1]]), Eigen::Vector3i(0, 255, 0));
  EXPECT_EQ(Sample(mesh->textures[0], mesh->uvs[t[2]]), Eigen::Vector3i(0, 0, 255));
  EXPECT_GT(mesh->TriangleCross(0).z(), 0.0);

  // flip_texture_v undoes the convention: for files that break it.
  StatusOr<TriangleMesh> flipped = ReadMesh(path, {.flip_texture_v = true});
  ASSERT_TRUE(flipped.ok());
  EXPECT_TRUE(flipped->uvs[flipped->triangles[0][0]].isApprox(Eigen::Vector2f(0.25f, 0.25f)));
}

TEST_F(MeshIoTest, MirroringNodeKeepsCounterClockwiseWinding) {
  ASSERT_TRUE(WriteImage(Quadrants(), dir_ / "q.png").ok());
  const fs::path path = Write("mirror.glb", MakeGlb(-1.0f, ReadAll(dir_ / "q.png")));
  StatusOr<TriangleMesh> mesh = ReadMesh(path);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  // Without the flip, x -> -x would turn the +z normal to -z.
  EXPECT_GT(mesh->TriangleCross(0).z(), 0.0);
}

TEST_F(MeshIoTest, GltfWithExternalBufferAndImage) {
  ASSERT_TRUE(WriteImage(Quadrants(), dir_ / "my tex.png").ok());
  Write("tri.bin", TriangleBuffer());
  const fs::path path =
      Write("tri.gltf", TriangleGltfJson(1.0f, "tri.bin", 0, R"({"uri": "my%20tex.png"})"));
  StatusOr<TriangleMesh> mesh = ReadMesh(path);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  ASSERT_EQ(mesh->textures.size(), 1u);
  const Eigen::Vector3i& t = mesh->triangles[0];
  EXPECT_EQ(Sample(mesh->textures[0], mesh->uvs[t[1]]), Eigen::Vector3i(0, 255, 0));
}

TEST_F(MeshIoTest, TexturePathOverridesAndNeedsUvs) {
  ASSERT_TRUE(WriteImage(Quadrants(), dir_ / "q.png").ok());
  const fs::path with_uvs = dir_ / "uv.ply";
  ASSERT_TRUE(WritePly(Tetrahedron(), with_uvs).ok());
  StatusOr<TriangleMesh> mesh = ReadMesh(with_uvs, {.texture_path = dir_ / "q.png"});
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  ASSERT_EQ(mesh->textures.size(), 1u);
  ASSERT_EQ(mesh->materials.size(), 1u);
  EXPECT_EQ(mesh->materials[0].texture, 0);
  EXPECT_TRUE(mesh->Validate().ok());
  // uv (0.25, 0.75) of vertex 3 is the top-left texel.
  EXPECT_EQ(Sample(mesh->textures[0], mesh->uvs[3]), Eigen::Vector3i(255, 0, 0));

  StatusOr<TriangleMesh> missing = ReadMesh(with_uvs, {.texture_path = dir_ / "none.png"});
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(missing.status().message(), HasSubstr("MeshReadOptions::texture_path"));

  TriangleMesh plain = Tetrahedron();
  plain.uvs.clear();
  ASSERT_TRUE(WritePly(plain, dir_ / "plain.ply").ok());
  StatusOr<TriangleMesh> no_uvs = ReadMesh(dir_ / "plain.ply", {.texture_path = dir_ / "q.png"});
  EXPECT_EQ(no_uvs.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(no_uvs.status().message(), HasSubstr("plain.ply: has no texture coordinates"));
}

TEST_F(MeshIoTest, PlyTextureFileComment) {
  ASSERT_TRUE(WriteImage(Quadrants(), dir_ / "q.png").ok());
  const fs::path path =
      Write("tex.ply",
            "ply\nformat ascii 1.0\ncomment TextureFile q.png\nelement vertex 3\n"
            "property float x\nproperty float y\nproperty float z\nproperty float texture_u\n"
            "property float texture_v\nelement face 1\n"
            "property list uchar int vertex_indices\nend_header\n"
            "0 0 0 0.25 0.75\n1 0 0 0.75 0.75\n0 1 0 0.25 0.25\n3 0 1 2\n");
  StatusOr<TriangleMesh> mesh = ReadMesh(path);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  ASSERT_EQ(mesh->textures.size(), 1u);
  EXPECT_EQ(Sample(mesh->textures[0], mesh->uvs[2]), Eigen::Vector3i(0, 0, 255));
}

// ---- bad input: every message names the file.

TEST_F(MeshIoTest, MissingFileIsNotFound) {
  for (const Status& status :
       {ReadMesh(dir_ / "gone.ply").status(), ReadPointCloud(dir_ / "gone.obj").status(),
        ReadMeshOrPointCloud(dir_ / "gone.glb").status()}) {
    EXPECT_EQ(status.code(), StatusCode::kNotFound);
    EXPECT_THAT(status.message(), HasSubstr("gone."));
    EXPECT_THAT(status.message(), HasSubstr("no such file"));
  }
}

TEST_F(MeshIoTest, FolderIsInvalidArgument) {
  fs::create_directory(dir_ / "dir.ply");
  StatusOr<TriangleMesh> mesh = ReadMesh(dir_ / "dir.ply");
  EXPECT_EQ(mesh.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(mesh.status().message(), HasSubstr("dir.ply: is a folder, expected a mesh file"));
}

TEST_F(MeshIoTest, UnknownExtensionIsInvalidArgument) {
  for (const char* name : {"mesh.xyz123", "noextension"}) {
    const fs::path path = Write(name, "v 0 0 0\n");
    StatusOr<TriangleMesh> mesh = ReadMesh(path);
    EXPECT_EQ(mesh.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(mesh.status().message(), HasSubstr(std::string(name) + ": unknown mesh format"));
  }
}

std::string BinaryQuadPly() {
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n"
      "property float y\nproperty float z\nelement face 2\n"
      "property list uchar int vertex_indices\nend_header\n";
  for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 1.f, 1.f, 0.f, 0.f, 1.f, 0.f}) Put(bytes, f);
  for (int face = 0; face < 2; ++face) {
    Put(bytes, uint8_t{3});
    for (int32_t i : {0, face + 1, face + 2}) Put(bytes, i);
  }
  return bytes;
}

TEST_F(MeshIoTest, TruncatedBinaryPlyIsDataLoss) {
  const std::string whole = BinaryQuadPly();
  ASSERT_TRUE(ReadMesh(Write("whole.ply", whole)).ok());
  const size_t header = whole.find("end_header\n") + 11;
  // Cut inside the vertices, inside the last face's indices; then in the header.
  for (size_t size : {header + 30, whole.size() - 5}) {
    const fs::path path = Write("cut.ply", whole.substr(0, size));
    StatusOr<TriangleMesh> mesh = ReadMesh(path);
    EXPECT_EQ(mesh.status().code(), StatusCode::kDataLoss) << size;
    EXPECT_THAT(mesh.status().message(), HasSubstr("cut.ply: "));
    EXPECT_THAT(mesh.status().message(), HasSubstr("truncated"));
  }
  EXPECT_THAT(ReadMesh(Write("cut.ply", whole.substr(0, header - 4))).status().message(),
              HasSubstr("cut.ply:9: the file ends inside the PLY header"));
}

TEST_F(MeshIoTest, MalformedAsciiPlyHeaderIsDataLoss) {
  struct Case {
    std::string text, expected;
  };
  const Case cases[] = {
      {"plx\n", "bad.ply:1: not a PLY file"},
      {"ply\nformat ascii 2.0\nend_header\n", "bad.ply:2: expected 'format"},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty floot y\n"
       "end_header\n",
       "bad.ply:5: unknown property type 'floot'"},
      {"ply\nformat ascii 1.0\nelement vertex -3\nend_header\n", "bad.ply:3: expected 'element"},
      {"ply\nformat ascii 1.0\nproperty float x\nend_header\n", "bad.ply:3: 'property' before"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n",
       "bad.ply:3: element vertex lacks property y"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n", "has no end_header"},
      {"ply\nelement vertex 0\nend_header\n", "no 'format' line"},
      {"ply\nformat ascii 1.0\nbogus\nend_header\n", "bad.ply:3: unknown header keyword"},
  };
  for (const Case& c : cases) {
    StatusOr<TriangleMesh> mesh = ReadMesh(Write("bad.ply", c.text));
    EXPECT_EQ(mesh.status().code(), StatusCode::kDataLoss) << c.text;
    EXPECT_THAT(mesh.status().message(), HasSubstr(c.expected)) << c.text;
  }
}

TEST_F(MeshIoTest, MalformedAsciiPlyBodyIsDataLoss) {
  struct Case {
    std::string body, expected;
  };
  // kPlyHeaderXyz ends on line 9: the body starts at line 10.
  const Case cases[] = {
      // Header says 3 vertices, a 4th vertex line "0 1 0" is read as a face of
      // 0 indices with 2 values left over.
      {"0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n", "bad.ply:13: face 0 has 3 values, expected 1"},
      {"0 0 0\n1 0 0\n1 1\n3 0 1 2\n", "bad.ply:12: vertex 2 has 2 values, expected more"},
      {"0 0 0\n1 0 0\n1 1 0\n", "ends after 0 of the 1 'face' elements"},
      {"0 0 0\n1 0 0\n1 1 0\n3 0 1 2\n3 0 1 2\n", "bad.ply:14: data after the last element"},
      {"0 0 0\n1 zero 0\n1 1 0\n3 0 1 2\n", "bad.ply:11: vertex 1: 'zero' is not a number"},
      {"0 0 0\n1 0 0\n1 1 0\n2 0 1\n", "face 0 has 2 vertex indices"},
      {"0 0 0\n1 0 0\n1 1 0\n3 0 1 7\n",
       "bad.ply: face 0 refers to vertex 7, but there are 3 vertices"},
      {"0 0 0\n1 0 0\n1 1 0\n3 0 -1 2\n", "face 0 refers to vertex -1"},
  };
  for (const Case& c : cases) {
    StatusOr<TriangleMesh> mesh = ReadMesh(Write("bad.ply", kPlyHeaderXyz + c.body));
    EXPECT_EQ(mesh.status().code(), StatusCode::kDataLoss) << c.body;
    EXPECT_THAT(mesh.status().message(), HasSubstr(c.expected)) << c.body;
  }
}

TEST_F(MeshIoTest, NonFiniteCoordinatesAreDataLoss) {
  const fs::path ascii = Write("nan.ply", kPlyHeaderXyz + "0 0 0\n1 nan 0\n1 1 inf\n3 0 1 2\n");
  StatusOr<TriangleMesh> mesh = ReadMesh(ascii);
  EXPECT_EQ(mesh.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(mesh.status().message(), HasSubstr("nan.ply: vertex 1 has a non-finite coordinate"));
  StatusOr<PointCloud> cloud = ReadPointCloud(ascii);
  EXPECT_EQ(cloud.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(cloud.status().message(), HasSubstr("nan.ply: point 1 has a non-finite"));

  std::string binary = BinaryQuadPly();
  const size_t z3 = binary.find("end_header\n") + 11 + 3 * 12 + 8;  // z of vertex 3
  const float inf = std::numeric_limits<float>::infinity();
  std::memcpy(binary.data() + z3, &inf, 4);
  StatusOr<TriangleMesh> binary_mesh = ReadMesh(Write("inf.ply", binary));
  EXPECT_EQ(binary_mesh.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(binary_mesh.status().message(), HasSubstr("inf.ply: vertex 3 has a non-finite"));

  const fs::path obj = Write("nan.obj", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n");
  StatusOr<TriangleMesh> obj_mesh = ReadMesh(obj);
  EXPECT_FALSE(obj_mesh.ok());
  EXPECT_THAT(obj_mesh.status().message(), HasSubstr("nan.obj"));
}

TEST_F(MeshIoTest, MalformedObjIsDataLoss) {
  const fs::path path = Write("bad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 9\n");
  StatusOr<TriangleMesh> mesh = ReadMesh(path);
  EXPECT_EQ(mesh.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(mesh.status().message(), HasSubstr("bad.obj: cannot read the mesh: "));
  EXPECT_THAT(mesh.status().message(), HasSubstr("out of range"));  // Assimp's own words
}

// Assimp 5.2 crashed (SIGSEGV) on an MTL statement before the first newmtl:
// refused before Assimp reads it, naming the MTL's line, also when the MTL is
// only found as <obj stem>.mtl and when its lines end in CRLF.
TEST_F(MeshIoTest, MtlStatementBeforeNewmtlIsDataLossNotACrash) {
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n";
  Write("named.obj", "mtllib lib one.mtl\n" + obj);
  Write("lib one.mtl", "# comment\r\n\r\nmap_Kd tex.png\r\nnewmtl a\r\n");
  StatusOr<TriangleMesh> named = ReadMesh(dir_ / "named.obj");
  EXPECT_EQ(named.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(named.status().message(),
              HasSubstr("lib one.mtl:3: 'map_Kd' comes before the first 'newmtl'"));
  EXPECT_EQ(ReadPointCloud(dir_ / "named.obj").status().code(), StatusCode::kDataLoss);

  Write("stem.obj", "mtllib missing.mtl\n" + obj);
  Write("stem.mtl", "Kd 1 0 0\nnewmtl a\n");
  EXPECT_THAT(ReadMesh(dir_ / "stem.obj").status().message(),
              HasSubstr("stem.mtl:1: 'Kd' comes before the first 'newmtl'"));

  // The same statements after newmtl are a valid material.
  Write("good.obj", "mtllib good.mtl\n" + obj);
  Write("good.mtl", "# ok\nnewmtl a\nKd 1 0 0\n");
  StatusOr<TriangleMesh> good = ReadMesh(dir_ / "good.obj");
  ASSERT_TRUE(good.ok()) << good.status().ToString();
  EXPECT_EQ(good->triangles.size(), 1u);
}

// fuzz_mesh_other: a malformed binary PLY named .gltf went through Assimp's
// content sniffing to its PLY importer, which crashed (SIGSEGV). A PLY by
// content is read by our reader whatever its name: a clean DATA_LOSS.
TEST_F(MeshIoTest, APlyUnderAnotherNameIsReadAsPly) {
  const std::string good = kPlyHeaderXyz + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  StatusOr<TriangleMesh> renamed = ReadMesh(Write("triangle.gltf", good));
  ASSERT_TRUE(renamed.ok()) << renamed.status().ToString();
  EXPECT_EQ(renamed->triangles.size(), 1u);
  std::string bad =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "end_header\n";
  bad += std::string(5, '\x7f');
  const Status truncated = ReadMesh(Write("bad.gltf", bad)).status();
  EXPECT_EQ(truncated.code(), StatusCode::kDataLoss);
  EXPECT_THAT(truncated.message(), HasSubstr("bad.gltf"));
}

// fuzz_mesh_other: an ASCII face index of 1e85 was cast to int64
// (undefined behaviour); now it is named. Indices that are whole numbers
// but no vertex's stay AddFace's to report.
TEST_F(MeshIoTest, AFaceIndexThatIsNoWholeNumberIsDataLoss) {
  for (const char* index : {"1e85", "1.5", "nan"}) {
    const std::string ply = kPlyHeaderXyz + "0 0 0\n1 0 0\n0 1 0\n3 0 1 " + index + "\n";
    const Status status = ReadMesh(Write("index.ply", ply)).status();
    EXPECT_EQ(status.code(), StatusCode::kDataLoss) << index;
    EXPECT_THAT(status.message(), HasSubstr(std::string("'") + index + "' is not a vertex index"));
  }
  const std::string far = kPlyHeaderXyz + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n";
  const Status status = ReadMesh(Write("far.ply", far)).status();
  EXPECT_EQ(status.code(), StatusCode::kDataLoss);
  EXPECT_THAT(status.message(), Not(HasSubstr("is not a vertex index")));
}

// fuzz_mesh_other: a ".gltf" that is no glTF but has "ply" in its first
// bytes ("plyindexarray", no PLY magic line) went from Assimp's glTF readers,
// which refused it, to its content sniffing and its PLY importer, which
// crashed (SIGSEGV). Content that no reader of the extension accepts is
// refused before Assimp guesses.
TEST_F(MeshIoTest, ContentThatIsNotItsExtensionsFormatIsRefused) {
  std::string not_gltf = "plyindexarray\nformat binary_little_endian 1.0\n";
  not_gltf += std::string(64, '\0');
  for (const char* name : {"stray.gltf", "stray.glb"}) {
    const Status status = ReadMesh(Write(name, not_gltf)).status();
    EXPECT_EQ(status.code(), StatusCode::kDataLoss) << name;
    EXPECT_THAT(status.message(),
                HasSubstr(std::string(name) + ": cannot read the mesh: the content is not glTF"));
  }
}

// fuzz_mesh_other: a GLB whose header or chunk claims gigabytes made Assimp
// allocate them (4.2 GB for a 247-byte file); checked against the file size
// first, whatever the file's name.
TEST_F(MeshIoTest, AGlbThatClaimsMoreBytesThanItHasIsDataLoss) {
  std::string glb("glTF", 4);
  Put<uint32_t>(glb, 2);
  Put<uint32_t>(glb, 40);          // total length: the truth
  Put<uint32_t>(glb, 0xFF020400);  // JSON chunk length: 4.3 GB
  Put<uint32_t>(glb, 0x4E4F534A);
  glb += "{\"asset\":{\"version\":\"2.0\"}}";
  for (const char* name : {"lying.glb", "lying.gltf"}) {
    const Status status = ReadMesh(Write(name, glb)).status();
    EXPECT_EQ(status.code(), StatusCode::kDataLoss) << name;
    EXPECT_THAT(status.message(), HasSubstr("GLB chunk 0 says 4278322176 bytes")) << name;
  }
  std::string long_header = glb;
  long_header.replace(8, 4, std::string("\x00\x00\x01\x00", 4));  // 65536 bytes
  EXPECT_THAT(ReadMesh(Write("long.glb", long_header)).status().message(),
              HasSubstr("the GLB header says 65536 bytes, but the file has"));
}

TEST_F(MeshIoTest, MalformedGltfIsDataLoss) {
  for (const char* name : {"broken.gltf", "broken.glb"}) {
    const fs::path path = Write(name, R"({"asset": {"version": "2.0"}, "meshes": [ {)");
    StatusOr<TriangleMesh> mesh = ReadMesh(path);
    EXPECT_EQ(mesh.status().code(), StatusCode::kDataLoss) << name;
    EXPECT_THAT(mesh.status().message(), HasSubstr(std::string(name) + ": cannot read the mesh"));
  }
  // A GLB cut in half: Assimp must fail cleanly.
  ASSERT_TRUE(WriteImage(Quadrants(), dir_ / "q.png").ok());
  const std::string glb = MakeGlb(1.0f, ReadAll(dir_ / "q.png"));
  StatusOr<TriangleMesh> cut = ReadMesh(Write("cut.glb", glb.substr(0, glb.size() / 2)));
  EXPECT_EQ(cut.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(cut.status().message(), HasSubstr("cut.glb"));
}

TEST_F(MeshIoTest, PointCloudOrEmptyIsNotAMesh) {
  const fs::path points =
      Write("points.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n");
  StatusOr<TriangleMesh> mesh = ReadMesh(points);
  EXPECT_EQ(mesh.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(mesh.status().message(),
              HasSubstr("points.ply: is a point cloud (3 points, no faces)"));
  StatusOr<PointCloud> cloud = ReadPointCloud(points);
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  EXPECT_EQ(cloud->size(), 3u);

  const fs::path empty =
      Write("empty.ply",
            "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
            "property float z\nelement face 0\nproperty list uchar int vertex_indices\n"
            "end_header\n");
  StatusOr<TriangleMesh> empty_mesh = ReadMesh(empty);
  EXPECT_EQ(empty_mesh.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(empty_mesh.status().message(), HasSubstr("empty.ply: is empty"));
  EXPECT_EQ(ReadPointCloud(empty).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ReadMeshOrPointCloud(empty).status().code(), StatusCode::kInvalidArgument);
}

TEST_F(MeshIoTest, AssimpLogGoesToScanplanLogAtDebugLevel) {
  std::vector<std::pair<LogLevel, std::string>> messages;
  const LogSink previous = SetLogSink([&](LogLevel level, std::string_view message) {
    messages.emplace_back(level, std::string(message));
  });
  const LogLevel previous_level = MinLogLevel();
  SetMinLogLevel(LogLevel::kDebug);
  const fs::path path = Write("bad.obj", "v 0 0 0\nf 1 2 3\n");
  EXPECT_FALSE(ReadMesh(path).ok());
  SetMinLogLevel(previous_level);
  SetLogSink(previous);
  bool any_assimp = false;
  for (const auto& [level, message] : messages) {
    if (message.rfind("assimp: ", 0) == 0) {
      any_assimp = true;
      EXPECT_EQ(level, LogLevel::kDebug) << message;
    }
  }
  EXPECT_TRUE(any_assimp);
}

// ---- real data

const fs::path kSharedData = SCANPLAN_SHARED_DATA_DIR;

TEST(MeshIoRealDataTest, HeadScanMapsLipsAndEyebrows) {
  const fs::path dir = kSharedData / "models/headscan";
  if (!fs::exists(dir / "LeePerrySmith.glb")) GTEST_FAIL() << "real data not found: " << dir;
  StatusOr<TriangleMesh> mesh = ReadMesh(
      dir / "LeePerrySmith.glb", {.texture_path = dir / "Map-COL.jpg", .flip_texture_v = true});
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  EXPECT_EQ(mesh->num_triangles(), 17684u);
  ASSERT_EQ(mesh->textures.size(), 1u);
  EXPECT_EQ(mesh->textures[0].width, 1024);
  EXPECT_EQ(mesh->textures[0].height, 1024);
  ASSERT_TRUE(mesh->has_uvs());
  EXPECT_TRUE(mesh->Validate().ok());
  const Eigen::AlignedBox3d box = mesh->BoundingBox();
  EXPECT_NEAR(box.sizes().x(), 8.55, 0.05);  // the README's "about 8.6 x 7.9 x 5.2"
  EXPECT_NEAR(box.sizes().y(), 7.95, 0.05);

  // The face looks along +z, y up (chin at y = -0.6, crown at 3). Mean
  // texel of the front-most vertices (z > 1.5) in boxes around the lips,
  // the right eyebrow and the forehead, found by sampling a grid.
  auto mean_color = [&](double x0, double x1, double y0, double y1) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (size_t v = 0; v < mesh->num_vertices(); ++v) {
      const Eigen::Vector3d& p = mesh->positions[v];
      if (p.x() < x0 || p.x() > x1 || p.y() < y0 || p.y() > y1 || p.z() < 1.5) continue;
      sum += Sample(mesh->textures[0], mesh->uvs[v]).cast<double>();
      ++count;
    }
    EXPECT_GT(count, 3);
    return Eigen::Vector3d(sum / std::max(count, 1));
  };
  const Eigen::Vector3d lips = mean_color(-0.3, 0.3, 0.3, 0.5);
  const Eigen::Vector3d eyebrow = mean_color(-1.0, -0.4, 1.9, 2.1);
  const Eigen::Vector3d forehead = mean_color(-0.3, 0.3, 2.3, 2.7);
  // Lips redder than skin (red - green ~75 vs ~48; without the flip both
  // ~43), the eyebrow darker than the forehead (~135 vs ~185 per channel;
  // without the flip both ~165).
  EXPECT_GT(lips.x() - lips.y(), forehead.x() - forehead.y() + 15.0)
      << lips.transpose() << " vs " << forehead.transpose();
  EXPECT_LT(eyebrow.sum(), forehead.sum() - 90.0)
      << eyebrow.transpose() << " vs " << forehead.transpose();

  // The same samples without the flip fail both checks: the flip is needed.
  StatusOr<TriangleMesh> upside_down =
      ReadMesh(dir / "LeePerrySmith.glb", {.texture_path = dir / "Map-COL.jpg"});
  ASSERT_TRUE(upside_down.ok());
  mesh = std::move(upside_down);
  const Eigen::Vector3d wrong_lips = mean_color(-0.3, 0.3, 0.3, 0.5);
  const Eigen::Vector3d wrong_forehead = mean_color(-0.3, 0.3, 2.3, 2.7);
  EXPECT_LT(wrong_lips.x() - wrong_lips.y(), wrong_forehead.x() - wrong_forehead.y() + 15.0);
}

TEST(MeshIoRealDataTest, BrightonPointCloudWithColours) {
  const fs::path path =
      kSharedData / "drone/brighton_beach/pointcloud/brighton_pointcloud_every4th.ply";
  if (!fs::exists(path)) GTEST_FAIL() << "real data not found: " << path;
  Timer timer;
  StatusOr<PointCloud> cloud = ReadPointCloud(path);
  const double seconds = timer.ElapsedSeconds();
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  RecordProperty("read_seconds", fmt::format("{:.4f}", seconds));
  EXPECT_EQ(cloud->size(), 235099u);
  ASSERT_EQ(cloud->colors.size(), 235099u);
  // First point, as the file stores it (float 53.16, 80.06, 162.96; rgb 26 32 40).
  EXPECT_NEAR(cloud->positions[0].x(), 53.16, 1e-5);
  EXPECT_NEAR(cloud->positions[0].y(), 80.06, 1e-5);
  EXPECT_NEAR(cloud->positions[0].z(), 162.96, 1e-5);
  EXPECT_TRUE(cloud->colors[0].isApprox(Eigen::Vector3f(26, 32, 40) / 255.0f));
  const Eigen::AlignedBox3d box = cloud->BoundingBox();
  EXPECT_GT(box.min().z(), 150.0);  // README: z about 156-169 m
  EXPECT_LT(box.max().z(), 180.0);
  StatusOr<std::variant<TriangleMesh, PointCloud>> either = ReadMeshOrPointCloud(path);
  ASSERT_TRUE(either.ok());
  EXPECT_TRUE(std::holds_alternative<PointCloud>(*either));
}

}  // namespace
}  // namespace scanplan
