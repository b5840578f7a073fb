// The views the global selection chooses, checked with the evaluation's own
// code (eval/coverage.h), not the selection's: on a closed box and on a wall
// with a doorway, every sample the evaluation calls coverable is covered by
// two chosen views. And the same inputs give the same views file, byte for
// byte.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "scanplan/eval/coverage.h"
#include "scanplan/flight/flight_zone.h"
#include "scanplan/geometry/drone_pose.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/geometry/primitives.h"
#include "scanplan/viewpoints/plan_views.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;

// 640 x 480, 60 degrees across: the 1 cm GSD at 5.54 m.
Camera TestCamera() { return Camera::FromHorizontalFov(640, 480, 60.0 * 3.14159265358979 / 180.0); }

// The square [-half, half]^2 at z = 0 in tiles of `tile` metres, facing up.
TriangleMesh Ground(double half, double tile) {
  TriangleMesh mesh;
  const int n = static_cast<int>(std::lround(2.0 * half / tile));
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i)
      mesh.positions.emplace_back(-half + i * tile, -half + j * tile, 0.0);
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      mesh.triangles.emplace_back(a, a + 1, a + n + 2);
      mesh.triangles.emplace_back(a, a + n + 2, a + n + 1);
    }
  }
  return mesh;
}

std::vector<CoverageView> ViewsOf(const ViewPlan& plan) {
  std::vector<CoverageView> views;
  for (const PlannedView& v : plan.views) {
    views.push_back(
        {.camera = plan.camera,
         .cam_from_world = CamFromWorldFromYawPitch(v.position, v.yaw_deg, v.gimbal_pitch_deg)});
  }
  return views;
}

// Plans full coverage of `mesh` (in `roi` when given), every sample scored
// and every view that adds anything taken, and measures it the evaluation's
// way with the planner's clearance (the part in the ROI, occluded by all).
CoverageResult PlanAndMeasure(const TriangleMesh& mesh, const Polygon2d& roi = {},
                              ViewPlan* plan_out = nullptr) {
  const PlanViewsOptions options{
      .target_gsd_m_per_px = 0.01,
      .target_all = true,
      .roi = roi,
      // Views may lie outside the ROI (the outer faces near its edge are
      // seen from there), as the scan's flight region allows.
      .view_region =
          roi.vertices.empty()
              ? Polygon2d{}
              : FlightRegionAround(
                    roi, Eigen::Vector3d(roi.vertices[0].x(), roi.vertices[0].y(), 0.0), 10.0),
      .selection = {.min_gain_footprint_fraction = 0.0, .max_samples_per_target = 0}};
  StatusOr<PlanViewsResult> planned = PlanViews(mesh, {}, TestCamera(), options);
  EXPECT_TRUE(planned.ok()) << planned.status().ToString();
  if (!planned.ok()) return {};
  EXPECT_FALSE(planned->plan.views.empty());
  StatusOr<std::unique_ptr<RayCaster>> caster = RayCaster::Build(mesh);
  EXPECT_TRUE(caster.ok());
  if (!caster.ok()) return {};
  const TriangleMesh part = roi.vertices.empty() ? mesh : CropByCentroid(mesh, roi);
  StatusOr<CoverageResult> coverage =
      ComputeCoverage(part, **caster, ViewsOf(planned->plan),
                      CoverageOptions{.target_gsd_m_per_px = 0.01,
                                      .sampling = {.density_per_m2 = 4.0},
                                      .clearance_m = options.cones.clearance_m});
  EXPECT_TRUE(coverage.ok()) << coverage.status().ToString();
  if (plan_out != nullptr) *plan_out = planned->plan;
  return coverage.ok() ? *coverage : CoverageResult{};
}

TEST(ViewCoverageTest, ClosedBoxEveryCoverableSampleIsCovered) {
  // The 10 m box on nothing: its bottom face is uncoverable (no camera
  // goes below the mesh's lowest point), the sides and top are.
  const TriangleMesh box = MakeBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 10, 10));
  const CoverageResult coverage = PlanAndMeasure(box);
  ASSERT_GT(coverage.num_samples, 0);
  // Five of the six faces are coverable.
  EXPECT_NEAR(static_cast<double>(coverage.num_coverable) / coverage.num_samples, 5.0 / 6.0, 0.01);
  EXPECT_EQ(coverage.num_covered, coverage.num_coverable);
}

TEST(ViewCoverageTest, WallWithADoorwayEveryCoverableSampleIsCovered) {
  // A 20 m wall, 0.3 m thick and 6 m tall, on a 40 m ground, with a 3 m
  // wide, 4 m tall doorway in the middle: the doorway's jambs and lintel
  // face sideways and down, seen only at a slant through the opening. The
  // ROI leaves out the ground's outer rim (as a scan's does); the ground is
  // 2 m tiles, so cropping its triangles by centroid cuts it at the ROI.
  TriangleMesh scene = Ground(20.0, 2.0);
  scene.Append(MakeBox(Eigen::Vector3d(-10, -0.15, 0), Eigen::Vector3d(-1.5, 0.15, 6)));
  scene.Append(MakeBox(Eigen::Vector3d(1.5, -0.15, 0), Eigen::Vector3d(10, 0.15, 6)));
  scene.Append(MakeBox(Eigen::Vector3d(-1.5, -0.15, 4), Eigen::Vector3d(1.5, 0.15, 6)));
  const CoverageResult coverage = PlanAndMeasure(scene, Polygon2d::Rectangle(-14, -14, 14, 14));
  ASSERT_GT(coverage.num_coverable, 0);
  EXPECT_EQ(coverage.num_covered, coverage.num_coverable)
      << coverage.num_coverable - coverage.num_covered << " coverable samples not covered";
}

TEST(ViewCoverageTest, SameInputsGiveTheSameViewsFileByteForByte) {
  const TriangleMesh box = MakeBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 10, 10));
  const fs::path dir =
      fs::temp_directory_path() / ("scanplan_view_coverage_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string files[2];
  for (int run = 0; run < 2; ++run) {
    ViewPlan plan;
    PlanAndMeasure(box, {}, &plan);
    const fs::path path = dir / ("views" + std::to_string(run) + ".json");
    ASSERT_TRUE(WriteViewPlan(plan, path).ok());
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    files[run] = text.str();
  }
  fs::remove_all(dir);
  EXPECT_FALSE(files[0].empty());
  EXPECT_EQ(files[0], files[1]);
}

}  // namespace
}  // namespace scanplan
