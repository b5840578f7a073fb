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
  options.max_iterations = -1;
  EXPECT_THAT(options.Check().message(), HasSubstr("ScanOptions::max_iterations = -1"));
  options = BoxScan(dir_ / "box.ply");
  options.uncovered_targets = true;
  options.method = ScanMethod::kThesis;  // the thesis ignores it: large triangles only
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
  options.method = ScanMethod::kThesis;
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
  ScanOptions other = BoxScan(dir_ / "box.ply");
  other.target_gsd_m_per_px = 0.01;
  std::ofstream(work / "scan.json") << ScanOptionsToJson(other).dump(2);
  const StatusOr<ScanResult> result = RunScan(BoxScan(dir_ / "box.ply"), work);
  EXPECT_EQ(result.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(result.status().message(), HasSubstr("refusing to mix two scans"));
  EXPECT_THAT(result.status().message(), HasSubstr("target_gsd_m_per_px = 0.01, not 0.02"));
  EXPECT_FALSE(fs::exists(work / "iter_00"));
  // A folder from an older version is named as such.
  std::ofstream(work / "scan.json") << R"({"format": "scanplan-scan", "version": 1})";
  const StatusOr<ScanResult> old = RunScan(BoxScan(dir_ / "box.ply"), work);
  EXPECT_THAT(old.status().message(), HasSubstr("version 1 is not this scanplan's scan.json"));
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

}  // namespace
}  // namespace scanplan
