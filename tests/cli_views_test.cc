// `scanplan views` end to end (issue 5): a 10 m box whose faces are finely
// meshed except the +x face (two 10 m triangles, "too little detail"): the
// chosen views look at that face from its side, at the GSD distance, and
// keep the clearance. A box meshed finely everywhere needs no views.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "scanplan/analysis/simplify.h"
#include "scanplan/geometry/mesh.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/mesh_io.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::ReadWholeFile;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

// The box [0, 10]^3, outward-facing, each face an n x n grid of squares
// (two triangles each); the +x face gets `coarse_n`.
TriangleMesh GridBox(int n, int coarse_n) {
  TriangleMesh mesh;
  // Face: origin o, edge vectors a and b with a x b pointing outwards.
  auto face = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                  int cells) {
    const int base = static_cast<int>(mesh.positions.size());
    for (int j = 0; j <= cells; ++j) {
      for (int i = 0; i <= cells; ++i) {
        mesh.positions.push_back(o + a * (static_cast<double>(i) / cells) +
                                 b * (static_cast<double>(j) / cells));
      }
    }
    for (int j = 0; j < cells; ++j) {
      for (int i = 0; i < cells; ++i) {
        const int v = base + j * (cells + 1) + i;
        mesh.triangles.emplace_back(v, v + 1, v + cells + 2);
        mesh.triangles.emplace_back(v, v + cells + 2, v + cells + 1);
      }
    }
  };
  const Eigen::Vector3d x(10, 0, 0), y(0, 10, 0), z(0, 0, 10), o(0, 0, 0);
  face(x, y, z, coarse_n);  // +x: y x z = +x
  face(o, z, y, n);         // -x
  face(y, z, x, n);         // +y: z x x = +y
  face(o, x, z, n);         // -y
  face(z, x, y, n);         // +z
  face(o, y, x, n);         // -z
  return mesh;
}

class CliViewsTest : public ::scanplan::testing::CliTest {
 protected:
  std::string Views(const TriangleMesh& mesh, const std::string& extra = "",
                    const std::string& gsd = "0.01") {
    const fs::path path = dir_ / "box.ply";
    EXPECT_TRUE(WritePly(mesh, path).ok());
    return "views --mesh " + path.string() +
           " --camera PINHOLE,640,480,500,500,320,240 --gsd=" + gsd + " --clearance 2 --out " +
           (dir_ / "views.json").string() + " " + extra;
  }
};

TEST_F(CliViewsTest, ViewsLookAtTheCoarseFaceFromItsSide) {
  const CliResult result = RunCli(Views(GridBox(20, 1)));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("views chosen"));
  const auto json = nlohmann::json::parse(ReadWholeFile(dir_ / "views.json"));
  EXPECT_EQ(json["format"], "scanplan-views");
  // Only the +x face (100 m^2) is deficient; 0.5 m triangles elsewhere pass.
  EXPECT_NEAR(json["surface"]["deficient"]["area_m2"].get<double>(), 100.0, 1e-6);
  EXPECT_NEAR(json["surface"]["detailed"]["area_m2"].get<double>(), 500.0, 1e-6);
  // 640 px * 1 cm = 6.4 m footprint: distance 500 * 0.01 = 5 m.
  EXPECT_NEAR(json["distance_m"].get<double>(), 5.0, 1e-9);
  ASSERT_GE(json["views"].size(), 2u);
  for (const auto& view : json["views"]) {
    const Eigen::Vector3d p(view["position"][0], view["position"][1], view["position"][2]);
    const Eigen::Vector3d look(view["look_at"][0], view["look_at"][1], view["look_at"][2]);
    EXPECT_NEAR(look.x(), 10.0, 1e-6) << "looks at the +x face";
    // Within the 40-degree cone of +x at 5 m or 6 m (1.2 times, the
    // farther ring): x >= 10 + 5 cos 40.
    EXPECT_GE(p.x(), 10.0 + 5.0 * std::cos(40.0 * M_PI / 180.0) - 1e-6);
    const double range = (p - look).norm();
    EXPECT_TRUE(std::abs(range - 5.0) < 1e-6 || std::abs(range - 6.0) < 1e-6) << range;
  }
  EXPECT_TRUE(fs::exists(dir_ / "views.ply"));
}

TEST_F(CliViewsTest, FineMeshNeedsNoViews) {
  const CliResult result = RunCli(Views(GridBox(20, 20)));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("no surface needs new photos"));
  const auto json = nlohmann::json::parse(ReadWholeFile(dir_ / "views.json"));
  EXPECT_TRUE(json["views"].empty());
}

TEST_F(CliViewsTest, BadInputIsNamed) {
  const CliResult gsd = RunCli(Views(GridBox(2, 1), "", "-1"));
  EXPECT_EQ(gsd.exit_code, 1);
  EXPECT_THAT(gsd.err, HasSubstr("--gsd"));
  const CliResult epsilon = RunCli(Views(GridBox(2, 1), "--epsilon 0"));
  EXPECT_EQ(epsilon.exit_code, 1);
  EXPECT_THAT(epsilon.err, HasSubstr("--epsilon = 0"));
  const CliResult no_camera =
      RunCli("views --mesh x.ply --gsd 0.01 --out " + (dir_ / "v.json").string());
  EXPECT_EQ(no_camera.exit_code, 1);
  EXPECT_THAT(no_camera.err, HasSubstr("--camera is needed"));
}

// The real head scan (about 8.6 x 7.9 x 5.2 units, glTF y up), taken as a
// monument bust in metres, turned z up and stood on z = 0, then coarsened
// from 17,684 to at most 1,500 triangles as a sparse preview mesh would be:
// the large triangles are flagged and the views look at the head from
// outside it.
TEST_F(CliViewsTest, WithHomeEveryViewIsOnePlanFlies) {
  // The coarse box in full coverage with a take-off point: views only where
  // plan's flight zone (the ROI and home grown by 2 clearances + 5 m) reaches,
  // and plan over that region then flies all of them.
  const CliResult views =
      RunCli(Views(GridBox(20, 1), "--target all --roi rect:-5,-5,15,15 --home -8,-8,1"));
  ASSERT_EQ(views.exit_code, 0) << views.err;
  const CliResult plan = RunCli(
      "plan --mesh " + (dir_ / "box.ply").string() + " --views " + (dir_ / "views.json").string() +
      " --roi rect:-17,-17,24,24 --home -8,-8,1 --out " + (dir_ / "mission.json").string());
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  const auto json = nlohmann::json::parse(ReadWholeFile(dir_ / "views.json"));
  const size_t n = json["views"].size();
  ASSERT_GT(n, 4u);
  EXPECT_THAT(plan.out, HasSubstr(fmt::format("{} views, {} flown (0 outside the zone", n, n)));
  // A view expected coverage and the targets no candidate sees are stated.
  EXPECT_GT(json["selection"]["covered_area_m2"].get<double>(), 0.0);
  EXPECT_TRUE(json["unseen_targets"].is_array());
  // The bottom face (z = 0, facing down) is seen by no candidate.
  double unseen = 0.0;
  for (const auto& t : json["unseen_targets"]) unseen += t["area_m2"].get<double>();
  EXPECT_GT(unseen, 50.0);
}

TEST_F(CliViewsTest, OptionsThatCannotWorkAreNamed) {
  // 500 px focal length: 0.002 m/px is 1.2 m away (1.2 m at the farther
  // ring), closer than the 2 m clearance; the finest is 2 / 500 / 1.2.
  const CliResult fine = RunCli(Views(GridBox(20, 1), "", "0.002"));
  EXPECT_EQ(fine.exit_code, 1);
  EXPECT_THAT(fine.err, HasSubstr("--gsd 0.002 puts the views 1.20 m from the surface"));
  EXPECT_THAT(fine.err, HasSubstr("finest GSD that keeps the clearance is 0.003333 m/px"));
  // --home without a region to build the flight zone over.
  const CliResult no_region = RunCli(Views(GridBox(20, 1), "--home -8,-8,1"));
  EXPECT_EQ(no_region.exit_code, 1);
  EXPECT_THAT(no_region.err, HasSubstr("--home needs --roi or --flight-roi"));
}

TEST_F(CliViewsTest, DistanceFactorsPlaceTheCandidateRings) {
  // One ring at 1.4 times the 5 m GSD distance: every view is 7 m from its
  // look-at. A ring past --gsd-tolerance would see its look-at coarser than
  // the evaluation accepts, and is refused naming the value.
  const CliResult far = RunCli(Views(GridBox(20, 1), "--distance-factors 1.4"));
  ASSERT_EQ(far.exit_code, 0) << far.err;
  const auto json = nlohmann::json::parse(ReadWholeFile(dir_ / "views.json"));
  ASSERT_FALSE(json["views"].empty());
  for (const auto& view : json["views"]) {
    const Eigen::Vector3d p(view["position"][0], view["position"][1], view["position"][2]);
    const Eigen::Vector3d look(view["look_at"][0], view["look_at"][1], view["look_at"][2]);
    EXPECT_NEAR((p - look).norm(), 7.0, 1e-6);
  }
  const CliResult too_far =
      RunCli(Views(GridBox(20, 1), "--distance-factors 1,1.6 --gsd-tolerance 1.5"));
  EXPECT_EQ(too_far.exit_code, 1);
  EXPECT_THAT(too_far.err, HasSubstr("--distance-factors holds 1.6"));
}

TEST_F(CliViewsTest, CoarsenedHeadScan) {
  const fs::path glb = fs::path(SCANPLAN_SHARED_DATA_DIR) / "models/headscan/LeePerrySmith.glb";
  if (!fs::exists(glb)) GTEST_FAIL() << "no head scan at " << glb;
  StatusOr<TriangleMesh> head = ReadMesh(glb, {.skip_textures = true});
  ASSERT_TRUE(head.ok()) << head.status().ToString();
  double min_z = 1e300;
  for (Eigen::Vector3d& p : head->positions) {
    p = Eigen::Vector3d(p.x(), -p.z(), p.y());  // y up -> z up
    min_z = std::min(min_z, p.z());
  }
  for (Eigen::Vector3d& p : head->positions) p.z() -= min_z;
  StatusOr<TriangleMesh> coarse = SimplifyMesh(*head, {.max_triangles = 1500});
  ASSERT_TRUE(coarse.ok()) << coarse.status().ToString();
  const fs::path path = dir_ / "head.ply";
  ASSERT_TRUE(WritePly(*coarse, path).ok());
  const Eigen::AlignedBox3d box = coarse->BoundingBox();
  StatusOr<std::unique_ptr<RayCaster>> caster = RayCaster::Build(*coarse);
  ASSERT_TRUE(caster.ok()) << caster.status().ToString();

  const CliResult result =
      RunCli("views --mesh " + path.string() +
             " --camera sim640 --gsd 0.005 --max-edge 0.4 --clearance 1 --min-points 3 --out " +
             (dir_ / "views.json").string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto json = nlohmann::json::parse(ReadWholeFile(dir_ / "views.json"));
  EXPECT_GT(json["surface"]["deficient"]["area_m2"].get<double>(), 10.0);
  ASSERT_GE(json["views"].size(), 4u);
  const double distance = json["distance_m"].get<double>();
  for (const auto& view : json["views"]) {
    const Eigen::Vector3d p(view["position"][0], view["position"][1], view["position"][2]);
    const Eigen::Vector3d look(view["look_at"][0], view["look_at"][1], view["look_at"][2]);
    EXPECT_LT(box.exteriorDistance(look), 1e-6) << "looks at the head";
    EXPECT_GE((*caster)->ClosestPoint(p).distance, 1.0 - 1e-6) << "keeps the 1 m clearance";
    const double range = (p - look).norm();
    EXPECT_TRUE(std::abs(range - distance) < 1e-6 || std::abs(range - 1.2 * distance) < 1e-6)
        << range;
  }
}

}  // namespace
}  // namespace scanplan
