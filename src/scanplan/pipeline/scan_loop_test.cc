#include "scanplan/pipeline/scan_loop.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>

#include "scanplan/geometry/primitives.h"
#include "scanplan/io/mesh_io.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

ScanOptions BoxScan(const fs::path& scene) {
  ScanOptions options;
  options.scene = scene;
  options.roi = Polygon2d::Rectangle(-10, -10, 20, 20);
  options.home = Eigen::Vector3d(-8, -8, 0);
  options.camera = Camera::FromHorizontalFov(64, 48, 1.0);
  options.survey.altitude_m = 30.0;
  return options;
}

class ScanLoopTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("scanplan_scan_loop_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ASSERT_TRUE(
        WritePly(MakeBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 10, 10)), dir_ / "box.ply")
            .ok());
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(ScanLoopTest, DefaultsNeedAScene) {
  const Status status = ScanOptions{}.Check();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("ScanOptions::scene"));
}

TEST_F(ScanLoopTest, BadOptionsAreNamed) {
  ScanOptions options = BoxScan(dir_ / "box.ply");
  EXPECT_TRUE(options.Check().ok()) << options.Check().ToString();
  options.clearance_m = 0;
  EXPECT_THAT(options.Check().message(), HasSubstr("ScanOptions::clearance_m = 0"));
  options = BoxScan(dir_ / "box.ply");
  options.method = "fast";
  EXPECT_THAT(options.Check().message(), HasSubstr("ScanOptions::method = \"fast\""));
  options = BoxScan(dir_ / "box.ply");
  options.max_iterations = -1;
  EXPECT_THAT(options.Check().message(), HasSubstr("ScanOptions::max_iterations = -1"));
  options = BoxScan(dir_ / "box.ply");
  options.uncovered_targets = true;
  options.method = "thesis";  // the thesis ignores it: large triangles only
  EXPECT_TRUE(options.Check().ok()) << options.Check().ToString();
  options = BoxScan(dir_ / "box.ply");
  options.point_margin_m = 0;
  EXPECT_TRUE(options.Check().ok()) << options.Check().ToString();
  options.point_margin_m = -0.5;
  EXPECT_THAT(options.Check().message(), HasSubstr("ScanOptions::point_margin_m = -0.5"));
  options = BoxScan(dir_ / "box.ply");
  options.edge_extension_m = std::numeric_limits<double>::infinity();
  EXPECT_THAT(options.Check().message(), HasSubstr("ScanOptions::edge_extension_m = inf"));
  options = BoxScan(dir_ / "box.ply");
  options.practical_angle_deg = 90;
  EXPECT_THAT(options.Check().message(), HasSubstr("ScanOptions::practical_angle_deg = 90"));
  options = BoxScan(dir_ / "box.ply");
  options.wide_angle_deg = 0;
  EXPECT_THAT(options.Check().message(), HasSubstr("ScanOptions::wide_angle_deg = 0"));
}

TEST_F(ScanLoopTest, TheWideConeIsOffForTheThesisAndWhenNotWider) {
  ScanOptions options = BoxScan(dir_ / "box.ply");
  EXPECT_DOUBLE_EQ(options.EffectiveWideAngleDeg(), 55.0);
  options.wide_angle_deg = 30.0;
  EXPECT_DOUBLE_EQ(options.EffectiveWideAngleDeg(), 40.0);  // the practical angle
  options.wide_angle_deg = 55.0;
  options.method = "thesis";
  EXPECT_DOUBLE_EQ(options.EffectiveWideAngleDeg(), 40.0);
}

TEST_F(ScanLoopTest, MissingSceneIsNamedAndNothingIsWritten) {
  const StatusOr<ScanResult> result = RunScan(BoxScan(dir_ / "none.ply"), dir_ / "work");
  EXPECT_EQ(result.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(result.status().message(), HasSubstr("none.ply"));
  EXPECT_FALSE(fs::exists(dir_ / "work"));
}

TEST_F(ScanLoopTest, RefusesAWorkFolderStartedWithOtherOptions) {
  // A folder whose scan.json records another target GSD: refused before
  // anything in it changes.
  const fs::path work = dir_ / "work";
  fs::create_directories(work);
  std::ofstream(work / "scan.json") << R"({"format": "scanplan-scan", "version": 1})";
  const StatusOr<ScanResult> result = RunScan(BoxScan(dir_ / "box.ply"), work);
  EXPECT_EQ(result.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(result.status().message(), HasSubstr("refusing to mix two scans"));
  EXPECT_FALSE(fs::exists(work / "iter_00"));
}

TEST_F(ScanLoopTest, AnRoiWithoutTheSceneIsRefusedBeforeAnythingIsWritten) {
  ScanOptions options = BoxScan(dir_ / "box.ply");
  options.roi = Polygon2d::Rectangle(500, 500, 600, 600);
  options.home = Eigen::Vector3d(550, 550, 0);
  const StatusOr<ScanResult> result = RunScan(options, dir_ / "work");
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("ROI does not contain the scene"));
  EXPECT_THAT(result.status().message(), HasSubstr("x [0.0, 10.0]"));
  EXPECT_FALSE(fs::exists(dir_ / "work"));
}

TEST_F(ScanLoopTest, AHomeUnderOrInsideGeometryIsRefused) {
  // Home on the box's bottom face, inside it: the climb meets its top at
  // z = 10, 9.95 m above the ray's start 5 cm over home.
  ScanOptions options = BoxScan(dir_ / "box.ply");
  options.home = Eigen::Vector3d(5, 5, 0);
  StatusOr<ScanResult> result = RunScan(options, dir_ / "work");
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("home (5.00, 5.00, 0.00) is under or inside"));
  EXPECT_THAT(result.status().message(), HasSubstr("10.00 m above it"));
  EXPECT_FALSE(fs::exists(dir_ / "work"));
}

TEST(ScanTruthInRoiTest, KeepsTheTrianglesWhoseCentroidIsInside) {
  // A 10 m cube and an ROI up to x = 5: the x = 0 face (2 triangles), the
  // x = 10 face (none), and of each other face the triangle whose centroid
  // is at x = 10/3 (not 20/3): 6 triangles of 50 m^2, 300 m^2.
  const TriangleMesh box = MakeBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 10, 10));
  const TriangleMesh part = ScanTruthInRoi(box, Polygon2d::Rectangle(-1, -1, 5, 11));
  EXPECT_EQ(part.triangles.size(), 6u);
  EXPECT_NEAR(part.SurfaceArea(), 300.0, 1e-9);
  EXPECT_EQ(part.positions.size(), box.positions.size());
  EXPECT_TRUE(part.Validate().ok());
  EXPECT_EQ(ScanTruthInRoi(box, Polygon2d::Rectangle(20, 20, 30, 30)).triangles.size(), 0u);
  EXPECT_EQ(ScanTruthInRoi(box, Polygon2d::Rectangle(-1, -1, 11, 11)).triangles.size(),
            box.triangles.size());
}

// A point seen in `views` photos (its track; the images need not exist here).
ColmapPoint3d PointSeenBy(uint64_t id, const Eigen::Vector3d& xyz, int views) {
  ColmapPoint3d point{.point3d_id = id, .xyz = xyz};
  for (int k = 0; k < views; ++k) point.track.push_back({.image_id = static_cast<uint32_t>(k + 1)});
  return point;
}

TEST(ScanPlanningObstaclesTest, FlightsKeepTheClearanceFromTheMeshAndMoreFromThePoints) {
  // The preview: the 10 m cube. The model: a point seen 3 times 5 m above
  // its top, at (5, 5, 15), which the cube's triangles do not hold; one
  // seen twice; one in the take-off column over (30, 5, 0).
  const TriangleMesh preview = MakeBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 10, 10));
  ColmapModel model;
  ASSERT_TRUE(model.AddPoint3d(PointSeenBy(7, Eigen::Vector3d(5, 5, 15), 3)).ok());
  ASSERT_TRUE(model.AddPoint3d(PointSeenBy(8, Eigen::Vector3d(5, 5, 25), 2)).ok());
  ASSERT_TRUE(model.AddPoint3d(PointSeenBy(9, Eigen::Vector3d(31, 5, 8), 5)).ok());
  const TriangleMesh without = ScanPlanningObstacles(preview, model, {.point_margin_m = 0.0});
  EXPECT_EQ(without.triangles, preview.triangles);
  EXPECT_EQ(without.positions, preview.positions);
  // Points 7 and 9: the two-view point is left out.
  const TriangleMesh with = ScanPlanningObstacles(preview, model, {.point_margin_m = 0.5});
  ASSERT_TRUE(with.Validate().ok());
  EXPECT_EQ(with.num_triangles(), preview.num_triangles() + 2 * 8);
  EXPECT_EQ(ScanPlanningObstacles(preview, model, {.point_margin_m = 0.5, .min_track_length = 2})
                .num_triangles(),
            preview.num_triangles() + 3 * 8);
  // The column over (30, 5, 0), 1.5 m wide: point 9 (1 m off it) is left
  // out; with a 0.9 m column it stays.
  const PlanningObstacleOptions column{
      .point_margin_m = 0.5, .clear_column = Eigen::Vector3d(30, 5, 0), .column_radius_m = 1.5};
  EXPECT_EQ(ScanPlanningObstacles(preview, model, column).num_triangles(),
            preview.num_triangles() + 8);
  PlanningObstacleOptions narrow = column;
  narrow.column_radius_m = 0.9;
  EXPECT_EQ(ScanPlanningObstacles(preview, model, narrow).num_triangles(),
            preview.num_triangles() + 2 * 8);
  // A horizontal segment 2.3 m from point 7 (and 7.3 m from the cube)
  // keeps r = 2 from the mesh alone, not from the point grown by 0.5; one
  // 2.5 m + 0.5 sqrt 3 (the octahedron's vertex) away keeps it from both.
  const StatusOr<std::unique_ptr<RayCaster>> bare = RayCaster::Build(without);
  const StatusOr<std::unique_ptr<RayCaster>> grown = RayCaster::Build(with);
  ASSERT_TRUE(bare.ok() && grown.ok());
  const Eigen::Vector3d a(-5, 5, 17.3);
  const Eigen::Vector3d b(15, 5, 17.3);
  EXPECT_TRUE((*bare)->SegmentKeepsClearance(a, b, 2.0));
  EXPECT_FALSE((*grown)->SegmentKeepsClearance(a, b, 2.0));
  const Eigen::Vector3d up(0, 0, 2.0 + 0.5 * std::sqrt(3.0) - 2.3 + 1e-6);
  EXPECT_TRUE((*grown)->SegmentKeepsClearance(a + up, b + up, 2.0));
  // The cube still counts: 1.9 m above its top is too close.
  EXPECT_FALSE((*grown)->SegmentKeepsClearance({-5, 2, 11.9}, {15, 2, 11.9}, 2.0));
}

TEST(ScanPlanningObstaclesTest, TheMarginGoesOnPastTheEdgesAndOverTheTopsOfThePoints) {
  // A wall of points in the plane x = 0, 4 m by 4 m, 0.25 m apart, each seen
  // 3 times; the preview (a box far off) lacks it. Its 64 border points are
  // edges and its top row's 17 are tops (analysis/point_edges.h).
  const TriangleMesh preview = MakeBox(Eigen::Vector3d(20, 20, 0), Eigen::Vector3d(21, 21, 1));
  ColmapModel model;
  uint64_t id = 1;
  for (int j = 0; j <= 16; ++j) {
    for (int i = 0; i <= 16; ++i) {
      ASSERT_TRUE(
          model.AddPoint3d(PointSeenBy(id++, Eigen::Vector3d(0, 0.25 * i, 0.25 * j), 3)).ok());
    }
  }
  const TriangleMesh bare = ScanPlanningObstacles(
      preview, model, {.point_margin_m = 0.5, .edge_extension_m = 0.0, .rise_m = 0.0});
  const TriangleMesh past = ScanPlanningObstacles(
      preview, model, {.point_margin_m = 0.5, .edge_extension_m = 1.5, .rise_m = 0.0});
  const TriangleMesh over = ScanPlanningObstacles(
      preview, model, {.point_margin_m = 0.5, .edge_extension_m = 0.0, .rise_m = 1.5});
  const TriangleMesh both = ScanPlanningObstacles(preview, model, {.point_margin_m = 0.5});
  EXPECT_EQ(bare.num_triangles(), preview.num_triangles() + 289 * 8);
  // 1.5 m past each edge point, one octahedron every 0.5 m: 3 each.
  EXPECT_EQ(past.num_triangles(), preview.num_triangles() + (289 + 64 * 3) * 8);
  // A 1 cm margin: 8 octahedra per edge point, not 150.
  EXPECT_EQ(ScanPlanningObstacles(preview, model, {.point_margin_m = 0.01, .rise_m = 0.0})
                .num_triangles(),
            preview.num_triangles() + (289 + 64 * 8) * 8);
  // A risen octahedron has 16 triangles.
  EXPECT_EQ(over.num_triangles(), preview.num_triangles() + 272 * 8 + 17 * 16);
  EXPECT_EQ(both.num_triangles(), preview.num_triangles() + (272 + 64 * 3) * 8 + 17 * 16);
  std::vector<std::unique_ptr<RayCaster>> casters;
  for (const TriangleMesh* mesh : {&bare, &past, &over, &both}) {
    StatusOr<std::unique_ptr<RayCaster>> caster = RayCaster::Build(*mesh);
    ASSERT_TRUE(caster.ok()) << caster.status().ToString();
    casters.push_back(std::move(*caster));
  }
  // 3 m over the top row: 2.13 m from its octahedra (their top vertices
  // 0.87 m up), 0.63 m from the ones 1.5 m further up, either way.
  const Eigen::Vector3d a(0, 1, 7), b(0, 3, 7);
  EXPECT_TRUE(casters[0]->SegmentKeepsClearance(a, b, 2.0));
  for (int k = 1; k < 4; ++k) EXPECT_FALSE(casters[k]->SegmentKeepsClearance(a, b, 2.0)) << k;
  // Beside the wall's middle nothing changes: 2.9 m from the points, 2.03 m
  // from their octahedra.
  const Eigen::Vector3d c(2.9, 0.5, 2), d(2.9, 3.5, 2);
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(casters[k]->SegmentKeepsClearance(c, d, 2.0)) << k;
    EXPECT_FALSE(casters[k]->SegmentKeepsClearance(c, d, 2.1)) << k;
  }
}

}  // namespace
}  // namespace scanplan
