// `scanplan scan --scene` on a user's mesh (issue 24): the real head scan
// (../shared/data/models/headscan, a glTF, +Y up, its colour map a separate
// JPEG) scaled to a 10 m statue. The command turns it z up, adds a textured
// ground below it (it has none), takes the ROI and home from its bounds,
// and the loop covers at least 90 % of it without any flight closer than
// the simulator's 1 m. Slow (COLMAP per iteration, about 3 minutes on 2
// cores); CTest label "slow".

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.h"
#include "scanplan/io/mesh_io.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::ReadWholeFile;
using ::scanplan::testing::RunCli;

TEST(ScanLoopHeadscanTest, AUsersGltfStatueIsScannedToNinetyPercent) {
  const fs::path data = fs::path(SCANPLAN_SHARED_DATA_DIR) / "models" / "headscan";
  ASSERT_TRUE(fs::exists(data / "LeePerrySmith.glb"))
      << "real data absent: " << data << " (see ../shared/data/README.md)";
  const fs::path work =
      fs::temp_directory_path() / ("scanplan_headscan_" + std::to_string(::getpid()));
  fs::remove_all(work);
  // The head is 7.945 units tall (its y extent): 1.2587 m per unit makes it
  // 10 m. A survey at 22 m sees its top at about 2 cm/px.
  const CliResult run =
      RunCli("scan --scene " + (data / "LeePerrySmith.glb").string() +
             " --scale 1.2587 --scene-texture " + (data / "Map-COL.jpg").string() +
             " --flip-texture-v --altitude 22 --no-baseline --out " + work.string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::printf("%s", run.out.c_str());
  const nlohmann::json report = nlohmann::json::parse(ReadWholeFile(work / "report.json"));
  const nlohmann::json& last = report["per_iteration"].back();
  EXPECT_GE(last["coverage"]["covered_of_coverable"].get<double>(), 0.90);
  for (const nlohmann::json& it : report["per_iteration"]) {
    // A violation would have failed the run; the figure is the closest pass.
    EXPECT_GE(it["flight"]["min_clearance_m"].get<double>(), 1.0) << it["iteration"];
  }
  // Stood up: the scene written into the work folder is 10 m tall above
  // its ground.
  const StatusOr<TriangleMesh> scene =
      ReadMesh(work / "scene" / "LeePerrySmith.obj", MeshReadOptions{.skip_textures = true});
  ASSERT_TRUE(scene.ok()) << scene.status().ToString();
  const Eigen::AlignedBox3d box = scene->BoundingBox();
  // z from the ground box's bottom (0.505 m under the head) to the crown.
  EXPECT_NEAR(box.max().z() - box.min().z(), 10.0 + 0.505, 0.02);
  EXPECT_GT(box.sizes().x(), 40.0) << "the ground reaches past the head";
  fs::remove_all(work);
}

}  // namespace
}  // namespace scanplan
