// `scanplan info` and the dispatcher, run as a user runs them: the built
// binary, its exit code and what it prints.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.h"
#include "scanplan/geometry/image.h"
#include "scanplan/io/image_io.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

const fs::path kSharedData = SCANPLAN_SHARED_DATA_DIR;

class CliInfoTest : public ::scanplan::testing::CliTest {
 protected:
  // A cube of side 2 centred at the origin as OBJ: 8 vertices, 12 triangles.
  fs::path WriteCube() {
    std::string obj;
    for (int i = 0; i < 8; ++i) {
      obj += "v " + std::to_string(i & 1 ? 1 : -1) + " " + std::to_string(i & 2 ? 1 : -1) + " " +
             std::to_string(i & 4 ? 1 : -1) + "\n";
    }
    obj +=
        "f 1 3 4\nf 1 4 2\nf 5 6 8\nf 5 8 7\nf 1 2 6\nf 1 6 5\n"
        "f 3 7 8\nf 3 8 4\nf 1 5 7\nf 1 7 3\nf 2 4 8\nf 2 8 6\n";
    return Write("cube.obj", obj);
  }
};

nlohmann::json Json(const CliResult& result) {
  EXPECT_EQ(result.exit_code, 0) << result.err;
  return nlohmann::json::parse(result.out);
}

TEST_F(CliInfoTest, HelpVersionAndUsageErrors) {
  const CliResult help = RunCli("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("info"));
  const CliResult version = RunCli("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_THAT(version.out, HasSubstr("scanplan " SCANPLAN_VERSION_FOR_TESTS));
  EXPECT_EQ(RunCli("").exit_code, 2);
  EXPECT_EQ(RunCli("no-such-command").exit_code, 2);
  EXPECT_EQ(RunCli("info").exit_code, 2);  // PATH is required
  EXPECT_EQ(RunCli("info x --expect banana").exit_code, 2);
}

TEST_F(CliInfoTest, CubeMeshNumbers) {
  const nlohmann::json info = Json(RunCli("info --json " + WriteCube().string()));
  EXPECT_EQ(info["kind"], "mesh");
  EXPECT_EQ(info["vertices"], 8);
  EXPECT_EQ(info["triangles"], 12);
  EXPECT_NEAR(info["surface_area"].get<double>(), 24.0, 1e-9);
  EXPECT_EQ(info["bounding_box"]["min"], nlohmann::json::array({-1.0, -1.0, -1.0}));
  EXPECT_EQ(info["bounding_box"]["size"], nlohmann::json::array({2.0, 2.0, 2.0}));
  // 12 sides of length 2 and 6 face diagonals of length 2 sqrt 2.
  const nlohmann::json& edges = info["edge_length"];
  EXPECT_EQ(edges["count"], 18);
  EXPECT_NEAR(edges["min"].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(edges["max"].get<double>(), 2.0 * std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(edges["mean"].get<double>(), (12 * 2.0 + 6 * 2.0 * std::sqrt(2.0)) / 18, 1e-9);
  EXPECT_NEAR(edges["median"].get<double>(), 2.0, 1e-9);
}

TEST_F(CliInfoTest, TextOutputIsReadable) {
  const CliResult result = RunCli("info " + WriteCube().string());
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("triangles: 12"));
  EXPECT_THAT(result.out, HasSubstr("edge_length:\n  count: 18"));
}

TEST_F(CliInfoTest, MissingPath) {
  const CliResult result = RunCli("info " + (dir_ / "nothing.ply").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("nothing.ply: no such file or folder"));
}

TEST_F(CliInfoTest, FolderThatHoldsNothingKnown) {
  Write("notes/readme.txt", "hello");
  const CliResult result = RunCli("info " + (dir_ / "notes").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("folder has no photos"));
}

TEST_F(CliInfoTest, FolderWhereAMeshFileIsExpected) {
  fs::create_directories(dir_ / "mesh.ply");
  const CliResult result = RunCli("info --expect mesh " + (dir_ / "mesh.ply").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("mesh.ply: is a folder, but a mesh file is expected"));
}

TEST_F(CliInfoTest, TruncatedBinaryPly) {
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\nproperty list uchar int "
      "vertex_indices\nend_header\n";
  const CliResult result =
      RunCli("info " + Write("cut.ply", header + std::string(10, '\0')).string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("cut.ply"));
}

TEST_F(CliInfoTest, MalformedObj) {
  const CliResult result =
      RunCli("info " + Write("bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 9\n").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("bad.obj"));
}

TEST_F(CliInfoTest, MalformedGltf) {
  const CliResult result = RunCli(
      "info " + Write("bad.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("bad.gltf"));
}

TEST_F(CliInfoTest, EmptyMesh) {
  const CliResult result =
      RunCli("info " + Write("empty.ply",
                             "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                             "property float y\nproperty float z\nend_header\n")
                           .string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("empty.ply"));
}

TEST_F(CliInfoTest, NonFiniteCoordinates) {
  const CliResult result =
      RunCli("info " + Write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("nan.obj"));
  EXPECT_THAT(result.err, HasSubstr("non-finite"));
}

TEST_F(CliInfoTest, PointCloudWhereAMeshIsRequired) {
  const fs::path cloud =
      Write("cloud.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n");
  const nlohmann::json info = Json(RunCli("info --json " + cloud.string()));
  EXPECT_EQ(info["kind"], "point_cloud");
  EXPECT_EQ(info["points"], 3);
  const CliResult result = RunCli("info --expect mesh " + cloud.string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("holds a point_cloud, but --expect mesh"));
}

TEST_F(CliInfoTest, PhotosWithoutExif) {
  const Image image(8, 6, 3, 128);
  fs::create_directories(dir_ / "photos");
  ASSERT_TRUE(WriteImage(image, dir_ / "photos" / "a.png").ok());
  const CliResult result = RunCli("info " + (dir_ / "photos").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("a.png"));
  EXPECT_THAT(result.err, HasSubstr("no EXIF"));
}

TEST_F(CliInfoTest, ColmapTextWithABadLine) {
  Write("model/cameras.txt", "1 PINHOLE 640 480 500 500 320\n");  // one parameter short
  Write("model/images.txt", "");
  Write("model/points3D.txt", "");
  const CliResult result = RunCli("info " + (dir_ / "model").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("cameras.txt:1"));
}

TEST_F(CliInfoTest, ColmapBinaryTruncated) {
  fs::create_directories(dir_ / "model");
  // Claims one camera, then stops.
  Write("model/cameras.bin", std::string("\x01\0\0\0\0\0\0\0\x01\0", 10));
  Write("model/images.bin", std::string(8, '\0'));
  Write("model/points3D.bin", std::string(8, '\0'));
  const CliResult result = RunCli("info " + (dir_ / "model").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("cameras.bin"));
}

// ---- real data (../shared/data)

#define REQUIRE_SHARED(path) \
  if (!fs::exists(path))     \
  GTEST_FAIL() << "real data not found: " << (path).string() << " (see ../shared/data/README.md)"

TEST_F(CliInfoTest, HeadScanGlb) {
  const fs::path glb = kSharedData / "models/headscan/LeePerrySmith.glb";
  REQUIRE_SHARED(glb);
  const nlohmann::json info = Json(RunCli("info --json " + glb.string()));
  EXPECT_EQ(info["kind"], "mesh");
  EXPECT_EQ(info["triangles"], 17684);
  EXPECT_TRUE(info["uvs"].get<bool>());
}

TEST_F(CliInfoTest, BrightonPointCloud) {
  const fs::path ply =
      kSharedData / "drone/brighton_beach/pointcloud/brighton_pointcloud_every4th.ply";
  REQUIRE_SHARED(ply);
  const nlohmann::json info = Json(RunCli("info --json --expect point_cloud " + ply.string()));
  EXPECT_EQ(info["points"], 235099);
  EXPECT_TRUE(info["colors"].get<bool>());
  // z is the height as stored, about 156-169 m (data README).
  EXPECT_GT(info["bounding_box"]["min"][2].get<double>(), 150.0);
  EXPECT_LT(info["bounding_box"]["max"][2].get<double>(), 175.0);
}

TEST_F(CliInfoTest, BrightonPhotos) {
  const fs::path photos = kSharedData / "drone/brighton_beach/images";
  REQUIRE_SHARED(photos);
  const nlohmann::json info = Json(RunCli("info --json --expect photos " + photos.string()));
  EXPECT_EQ(info["photos"], 18);
  EXPECT_EQ(info["image_sizes"], nlohmann::json::array({"4000x2250"}));
  EXPECT_EQ(info["gps"]["photos_with_gps"], 18);
  EXPECT_NEAR(info["focal_length_mm"][0].get<double>(), 3.61, 0.01);
  // A park flight: tens to a few hundred metres across, not kilometres.
  EXPECT_GT(info["gps"]["span_east_m"].get<double>() + info["gps"]["span_north_m"].get<double>(),
            20.0);
  EXPECT_LT(info["gps"]["span_east_m"].get<double>(), 1000.0);
}

}  // namespace
}  // namespace scanplan
