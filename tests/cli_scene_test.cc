// `scanplan scene`, run as a user runs it: the built binary, its exit code,
// the files it writes, and `scanplan info` reading them back.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.h"
#include "scanplan/sim/scenes.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::ReadWholeFile;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

class CliSceneTest : public ::scanplan::testing::CliTest {
 protected:
};

// Coarse textures keep the runs short.
const std::string kQuick = " --texel 0.1 --ground-texel 0.2";

TEST_F(CliSceneTest, UsageErrors) {
  EXPECT_EQ(RunCli("scene --kind palace --out " + (dir_ / "x.obj").string()).exit_code, 2);
  EXPECT_EQ(RunCli("scene --kind block").exit_code, 2);  // --out is required
  EXPECT_EQ(RunCli("scene --kind block --jpeg-quality 0 --out x.obj").exit_code, 2);
}

TEST_F(CliSceneTest, BadInput) {
  const CliResult extension = RunCli("scene --kind block --out " + (dir_ / "x.ply").string());
  EXPECT_EQ(extension.exit_code, 1);
  EXPECT_THAT(extension.err, HasSubstr("must name an .obj file"));
  std::ofstream(dir_ / "file") << "x";
  const CliResult unwritable =
      RunCli("scene --kind block" + kQuick + " --out " + (dir_ / "file" / "x.obj").string());
  EXPECT_EQ(unwritable.exit_code, 1);
  EXPECT_THAT(unwritable.err, HasSubstr("x.obj"));
  const CliResult part = RunCli("scene --kind block" + kQuick + " --textureless tower_ne --out " +
                                (dir_ / "x.obj").string());
  EXPECT_EQ(part.exit_code, 1);
  EXPECT_THAT(part.err, HasSubstr("'tower_ne' does not exist; parts are: ground, house_a"));
  const CliResult texel = RunCli("scene --kind block --texel 0 --out " + (dir_ / "x.obj").string());
  EXPECT_EQ(texel.exit_code, 1);
  EXPECT_THAT(texel.err, HasSubstr("--texel = 0"));
}

TEST_F(CliSceneTest, BlockReadsBackWithInfo) {
  const fs::path obj = dir_ / "block.obj";
  const CliResult result = RunCli("scene --kind block --seed 3 --textureless house_b" + kQuick +
                                  " --out " + obj.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("scene block (seed 3)"));
  const StatusOr<SceneInfo> sidecar = ReadSceneInfo(obj.string() + ".scene.json");
  ASSERT_TRUE(sidecar.ok()) << sidecar.status().ToString();
  EXPECT_EQ(sidecar->kind, SceneKind::kBlock);
  EXPECT_EQ(sidecar->seed, 3u);
  EXPECT_EQ(sidecar->textureless_materials, std::vector<std::string>{"plain_house_b"});
  EXPECT_EQ(sidecar->roi_polygon_xy.size(), 4u);

  const CliResult info = RunCli("info --json --expect mesh " + obj.string());
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const nlohmann::json json = nlohmann::json::parse(info.out);
  EXPECT_EQ(json["triangles"].get<size_t>(), sidecar->triangles);
  EXPECT_LT(sidecar->triangles, 5000u);
  EXPECT_TRUE(json["uvs"].get<bool>());
  EXPECT_TRUE(json["normals"].get<bool>());
  EXPECT_GE(json["textures"].size(), 3u);  // stone, plaster, roof, grass pages
  EXPECT_NEAR(json["bounding_box"]["size"][0].get<double>(), 40.0, 1e-4);
  EXPECT_LE(json["edge_length"]["max"].get<double>(), 2.5 + 1e-4);

  // The same seed again gives the same bytes.
  const fs::path again = dir_ / "again" / "block.obj";
  ASSERT_EQ(RunCli("scene --kind block --seed 3 --textureless house_b" + kQuick + " --out " +
                   again.string())
                .exit_code,
            0);
  for (const auto& entry : fs::directory_iterator(dir_)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(ReadWholeFile(entry.path()), ReadWholeFile(again.parent_path() / name)) << name;
  }
}

}  // namespace
}  // namespace scanplan
