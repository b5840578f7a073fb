// `scanplan render`, run as a user runs it: the built binary, its exit code,
// what it prints and the files it writes.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_runner.h"
#include "scanplan/geometry/drone_pose.h"
#include "scanplan/geometry/primitives.h"
#include "scanplan/geometry/transform.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/image_io.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/sim/render_set.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

const fs::path kSharedData = SCANPLAN_SHARED_DATA_DIR;

class CliRenderTest : public ::scanplan::testing::CliTest {
 protected:
  // A cube of side 2 centred at the origin as PLY.
  fs::path WriteCube() {
    const fs::path path = dir_ / "cube.ply";
    SCANPLAN_CHECK_OK(WritePly(MakeBox({-1, -1, -1}, {1, 1, 1}), path));
    return path;
  }

  // A TXT COLMAP model in dir_/<folder> with one 40 x 30 pinhole camera and
  // one image per (name, pose).
  fs::path WriteModel(const std::vector<std::pair<std::string, Rigid3d>>& images,
                      const std::string& folder = "model") {
    const fs::path model = dir_ / folder;
    Write(folder + "/cameras.txt", "1 PINHOLE 40 30 30 30 20 15\n");
    std::string lines;
    for (size_t k = 0; k < images.size(); ++k) {
      const Rigid3d& pose = images[k].second;
      lines += fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} 1 {}\n\n",
                           k + 1, pose.rotation.w(), pose.rotation.x(), pose.rotation.y(),
                           pose.rotation.z(), pose.translation.x(), pose.translation.y(),
                           pose.translation.z(), images[k].first);
    }
    Write(folder + "/images.txt", lines);
    Write(folder + "/points3D.txt", "");
    return model;
  }
};

TEST_F(CliRenderTest, RendersEveryImageOfTheModel) {
  const fs::path model = WriteModel({{"south.jpg", CamFromWorldFromYawPitch({0, -5, 0}, 0, 0)},
                                     {"east.jpg", CamFromWorldFromYawPitch({5, 0, 1}, 270, -10)}});
  const fs::path out = dir_ / "out";
  const CliResult result = RunCli(fmt::format("render --scene {} --cameras {} --out {}",
                                              WriteCube().string(), model.string(), out.string()));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("rendered 2 images"));
  for (const char* name : {"south.jpg", "east.jpg"}) {
    StatusOr<Image> image = ReadImage(out / "images" / name);
    ASSERT_TRUE(image.ok()) << image.status().ToString();
    EXPECT_EQ(image->width, 40);
    EXPECT_EQ(image->height, 30);
  }
  StatusOr<ColmapModel> written = ReadColmapModel(out / "sparse");
  ASSERT_TRUE(written.ok()) << written.status().ToString();
  EXPECT_EQ(written->images.size(), 2u);
  EXPECT_EQ(written->cameras.size(), 1u);
  EXPECT_FALSE(fs::exists(out / "depth"));
}

TEST_F(CliRenderTest, PngDepthAndOptions) {
  const fs::path model = WriteModel({{"south.jpg", CamFromWorldFromYawPitch({0, -5, 0}, 0, 0)}});
  const fs::path out = dir_ / "out";
  const CliResult result = RunCli(fmt::format(
      "render --scene {} --cameras {} --out {} --format png --samples 1 --no-shadows --depth",
      WriteCube().string(), model.string(), out.string()));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_TRUE(fs::exists(out / "images" / "south.png"));
  StatusOr<ColmapDepthMap> depth = ReadColmapDepthMap(out / "depth" / "south.png.bin");
  ASSERT_TRUE(depth.ok()) << depth.status().ToString();
  // The image centre (pixel corner 20, 15) lies between four pixels that
  // all see the cube's south face, 4 m away.
  EXPECT_NEAR(depth->depth_m[15 * 40 + 20], 4.0f, 1e-5f);
}

TEST_F(CliRenderTest, BadInputNamesTheProblem) {
  const fs::path cube = WriteCube();
  const fs::path good = WriteModel({{"south.jpg", CamFromWorldFromYawPitch({0, -5, 0}, 0, 0)}});
  const fs::path out = dir_ / "out";

  CliResult missing_scene =
      RunCli(fmt::format("render --scene {} --cameras {} --out {}", (dir_ / "nope.obj").string(),
                         good.string(), out.string()));
  EXPECT_EQ(missing_scene.exit_code, 1);
  EXPECT_THAT(missing_scene.err, HasSubstr("nope.obj"));

  fs::create_directories(dir_ / "empty");
  CliResult bad_model = RunCli(fmt::format("render --scene {} --cameras {} --out {}", cube.string(),
                                           (dir_ / "empty").string(), out.string()));
  EXPECT_EQ(bad_model.exit_code, 1);
  EXPECT_THAT(bad_model.err, HasSubstr("empty"));

  const fs::path inside =
      WriteModel({{"ok.jpg", CamFromWorldFromYawPitch({0, -5, 0}, 0, 0)},
                  {"inside.jpg", CamFromWorldFromYawPitch({0.1, 0.2, 0.3}, 0, 0)}},
                 "inside");
  CliResult in_geometry = RunCli(fmt::format("render --scene {} --cameras {} --out {}",
                                             cube.string(), inside.string(), out.string()));
  EXPECT_EQ(in_geometry.exit_code, 1);
  EXPECT_THAT(in_geometry.err, HasSubstr("'inside.jpg'"));
  EXPECT_THAT(in_geometry.err, HasSubstr("camera centre (0.1, 0.2, 0.3) is inside a closed solid"));
  EXPECT_FALSE(fs::exists(out / "images" / "ok.jpg"));  // checked before rendering

  const fs::path far =
      WriteModel({{"far.jpg", CamFromWorldFromYawPitch({0, -500, 0}, 0, 0)}}, "far");
  CliResult too_far = RunCli(fmt::format("render --scene {} --cameras {} --out {}", cube.string(),
                                         far.string(), out.string()));
  EXPECT_EQ(too_far.exit_code, 1);
  EXPECT_THAT(too_far.err, HasSubstr("'far.jpg'"));
  EXPECT_THAT(too_far.err, HasSubstr("max_distance_diagonals"));

  CliResult close = RunCli(fmt::format("render --scene {} --cameras {} --out {} --min-clearance 5",
                                       cube.string(), good.string(), out.string()));
  EXPECT_EQ(close.exit_code, 1);
  EXPECT_THAT(close.err, HasSubstr("closer than --min-clearance = 5"));

  EXPECT_EQ(RunCli(fmt::format("render --scene {} --cameras {} --out {} --samples 0", cube.string(),
                               good.string(), out.string()))
                .exit_code,
            2);
  EXPECT_EQ(RunCli(fmt::format("render --scene {} --cameras {} --out {} --format bmp",
                               cube.string(), good.string(), out.string()))
                .exit_code,
            2);
  EXPECT_EQ(RunCli("render --scene x").exit_code, 2);  // --cameras and --out are required
}

// The head scan's separate, flipped colour map passes through --texture and
// --flip-texture-v (model units: the face looks along +z, y up).
TEST_F(CliRenderTest, HeadScanWithSeparateTexture) {
  const fs::path dir = kSharedData / "models/headscan";
  if (!fs::exists(dir / "LeePerrySmith.glb")) GTEST_FAIL() << "real data not found: " << dir;
  // Camera 16 units in front of the face, looking along -z, image up = +y:
  // rows of cam_from_world are x = (1, 0, 0), y = (0, -1, 0), z = (0, 0, -1).
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Eigen::Quaterniond q(r);
  const Rigid3d pose{.rotation = q, .translation = -(q * Eigen::Vector3d(0, 1.2, 16))};
  const fs::path model = WriteModel({{"face.png", pose}});
  const fs::path out = dir_ / "out";
  const CliResult result = RunCli(fmt::format(
      "render --scene {} --cameras {} --out {} --format png --texture {} --flip-texture-v",
      (dir / "LeePerrySmith.glb").string(), model.string(), out.string(),
      (dir / "Map-COL.jpg").string()));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  StatusOr<Image> image = ReadImage(out / "images" / "face.png");
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  // The face fills the image centre: skin (red > blue), not sky (blue > red).
  EXPECT_GT(image->at(20, 15, 0), image->at(20, 15, 2));
}

}  // namespace
}  // namespace scanplan
