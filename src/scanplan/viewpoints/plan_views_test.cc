#include "scanplan/viewpoints/plan_views.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "scanplan/viewpoints/test_scene.h"

namespace scanplan {
namespace {

using ::scanplan::viewpoints_test::Box;
using ::scanplan::viewpoints_test::TestCamera;
using ::testing::HasSubstr;

TEST(PlanViewsOptionsTest, DefaultsAreValid) { EXPECT_TRUE(PlanViewsOptions{}.Check().ok()); }

TEST(PlanViewsOptionsTest, BadFieldsAreNamed) {
  const Status gsd = PlanViewsOptions{.target_gsd_m_per_px = 0}.Check();
  EXPECT_EQ(gsd.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(gsd.message(), HasSubstr("PlanViewsOptions::target_gsd_m_per_px = 0"));
  const Status dbscan = PlanViewsOptions{.dbscan = {.epsilon_m = -1}}.Check();
  EXPECT_THAT(dbscan.message(), HasSubstr("DbscanOptions::epsilon_m = -1"));
  for (const double angle : {0.0, 90.0, std::nan("")}) {
    EXPECT_THAT(PlanViewsOptions{.wide_angle_deg = angle}.Check().message(),
                HasSubstr("PlanViewsOptions::wide_angle_deg = "));
  }
}

TEST(PlanViewsTest, TheBoxInFullCoverageGetsViewsOfItsSidesAndTop) {
  // Full coverage of the 10 m box (12 triangles of 50 m^2, split to 1.2 m
  // edges): views for the four sides and the top, none for the bottom
  // (facing the ground, no cone candidate can look up at it), all at the
  // 1 cm GSD distance (5.54 m) from their look-at or 1.2 times it (the
  // default distance_factors).
  const PlanViewsResult result =
      PlanViews(Box(), {}, TestCamera(),
                PlanViewsOptions{.target_gsd_m_per_px = 0.01, .target_all = true})
          .value();
  EXPECT_NEAR(result.totals[static_cast<int>(SurfaceClass::kDeficient)].area_m2, 600.0, 1e-6);
  ASSERT_FALSE(result.plan.views.empty());
  bool sees_top = false;
  for (const PlannedView& view : result.plan.views) {
    const double ratio = (view.position - view.look_at).norm() / TestCamera().DistanceForGsd(0.01);
    EXPECT_TRUE(std::abs(ratio - 1.0) < 1e-9 || std::abs(ratio - 1.2) < 1e-9) << ratio;
    EXPECT_GT(view.look_at.z(), 1e-6) << "nothing looks at the bottom face";
    sees_top = sees_top || view.look_at.z() > 10.0 - 1e-6;
  }
  EXPECT_TRUE(sees_top);
  EXPECT_EQ(result.inspection.positions.size(),
            static_cast<size_t>(result.num_targets) + result.plan.views.size());
}

TEST(PlanViewsTest, OnlyFlyableCandidatesAreChosen) {
  // The drone may not go east of x = 5 (the box spans 0..10). The east
  // face (x = 10) can be seen only from x > 10, so it gets no view; the
  // west face (x = 0) is still photographed, and every view is flyable.
  // (The wide cone and the merge of near repeats are off: they would add
  // or drop candidates unevenly, and the counts below would not add up.)
  const PlanViewsOptions options{
      .target_gsd_m_per_px = 0.01, .target_all = true, .wide_angle_deg = 40.0, .merge_cell_m = 0.0};
  const PlanViewsResult all = PlanViews(Box(), {}, TestCamera(), options).value();
  const PointPredicate west = [](const Eigen::Vector3d& p) { return p.x() <= 5.0; };
  const PlanViewsResult flyable = PlanViews(Box(), {}, TestCamera(), options, west).value();
  EXPECT_EQ(all.rejected_not_flyable, 0);
  EXPECT_GT(flyable.rejected_not_flyable, 0);
  EXPECT_EQ(flyable.num_candidates + flyable.rejected_not_flyable, all.num_candidates);
  EXPECT_EQ(flyable.plan.report["rejected"]["not_flyable"], flyable.rejected_not_flyable);
  bool all_sees_east = false;
  bool sees_west = false;
  for (const PlannedView& view : all.plan.views) {
    all_sees_east = all_sees_east || view.look_at.x() > 10.0 - 1e-6;
  }
  ASSERT_FALSE(flyable.plan.views.empty());
  for (const PlannedView& view : flyable.plan.views) {
    EXPECT_LE(view.position.x(), 5.0);
    EXPECT_LT(view.look_at.x(), 10.0 - 1e-6) << "the east face is seen from x > 10 only";
    sees_west = sees_west || view.look_at.x() < 1e-6;
  }
  EXPECT_TRUE(all_sees_east);
  EXPECT_TRUE(sees_west);
  EXPECT_LT(flyable.selection.covered_area_m2, all.selection.covered_area_m2);
}

TEST(PlanViewsTest, TheViewRegionLetsViewsLeaveTheRoi) {
  // The ROI ends 2 m from the box's sides: a side seen from inside it is
  // seen at 69 degrees or more from its normal (2 m across at 5.54 m),
  // beyond the cones' practical angle, so only the top gets views. A view
  // region 10 m out lets the sides be seen from outside the ROI; targets
  // are still only those inside the ROI (all of the box).
  PlanViewsOptions options{
      .target_gsd_m_per_px = 0.01, .target_all = true, .roi = Polygon2d::Rectangle(-2, -2, 12, 12)};
  const PlanViewsResult roi_only = PlanViews(Box(), {}, TestCamera(), options).value();
  options.view_region = Polygon2d::Rectangle(-10, -10, 20, 20);
  const PlanViewsResult region = PlanViews(Box(), {}, TestCamera(), options).value();
  EXPECT_EQ(region.num_targets, roi_only.num_targets);
  EXPECT_DOUBLE_EQ(region.outside_roi_area_m2, 0.0);
  auto sides_seen = [](const PlanViewsResult& result, const Polygon2d& polygon) {
    int sides = 0;
    for (const PlannedView& view : result.plan.views) {
      EXPECT_TRUE(Contains(polygon, view.position.head<2>())) << view.position.transpose();
      if (view.look_at.z() < 10.0 - 1e-6) ++sides;
    }
    return sides;
  };
  ASSERT_FALSE(roi_only.plan.views.empty());
  EXPECT_EQ(sides_seen(roi_only, Polygon2d::Rectangle(-2, -2, 12, 12)), 0);
  EXPECT_GT(sides_seen(region, options.view_region), 0);
  EXPECT_LT(region.plan.report["rejected"]["roi"].get<int>(),
            roi_only.plan.report["rejected"]["roi"].get<int>());
  EXPECT_GT(region.selection.covered_area_m2, roi_only.selection.covered_area_m2);
}

TEST(PlanViewsTest, AStageGsdSetApartFromTheTargetIsRefusedNotOverwritten) {
  PlanViewsOptions options{.target_gsd_m_per_px = 0.01, .target_all = true};
  options.cones.target_gsd_m_per_px = 0.05;
  const StatusOr<PlanViewsResult> result = PlanViews(Box(), {}, TestCamera(), options);
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(),
              ::testing::HasSubstr("cones.target_gsd_m_per_px = 0.05 would be overwritten"));
  // Equal to the target, it is what Resolved sets anyway.
  options.cones.target_gsd_m_per_px = 0.01;
  EXPECT_TRUE(options.Check().ok()) << options.Check().ToString();
}

TEST(PlanViewsTest, TargetsWithoutTwoFlyableViewsTakeTheWideCone) {
  // The drone may fly only south of y = -3 (the box spans 0..10). A
  // cluster of the east face (normal +x) at y = 1 has its 40 degree cone
  // (radius 5.54 sin 40 = 3.56 m at the 1 cm distance) down to y = -2.56:
  // nothing flyable; its 55 degree cone reaches y = -3.54. With the wide
  // cone such clusters get views between 40 and 55 degrees off their
  // normal, and more of the box is covered.
  const PointPredicate south = [](const Eigen::Vector3d& p) { return p.y() <= -3.0; };
  // Clusters of at most 25 samples (about 1.5 m across), so some lie near y = 1.
  PlanViewsOptions options{
      .target_gsd_m_per_px = 0.01, .target_all = true, .dbscan = {.max_points = 25}};
  ASSERT_DOUBLE_EQ(options.wide_angle_deg, 55.0);
  ASSERT_DOUBLE_EQ(options.cones.practical_angle_deg, 40.0);
  const PlanViewsResult wide = PlanViews(Box(), {}, TestCamera(), options, south).value();
  options.wide_angle_deg = 40.0;  // off
  const PlanViewsResult narrow = PlanViews(Box(), {}, TestCamera(), options, south).value();
  EXPECT_EQ(narrow.widened_targets, 0);
  EXPECT_GT(wide.widened_targets, 0);
  EXPECT_EQ(wide.plan.report["widened_targets"], wide.widened_targets);
  EXPECT_GT(wide.num_candidates, narrow.num_candidates);
  EXPECT_GT(wide.selection.covered_area_m2, narrow.selection.covered_area_m2);

  // The angle of each view from its cluster's normal: within 40 degrees
  // without the wide cone, within 55 with it, and some past 40.
  auto largest_angle_deg = [](const PlanViewsResult& result) {
    double largest = 0.0;
    for (const PlannedView& view : result.plan.views) {
      EXPECT_LE(view.position.y(), -3.0) << "every view is flyable";
      const auto& n = result.plan.report["clusters"][view.cluster]["normal"];
      const Eigen::Vector3d normal =
          Eigen::Vector3d(n[0].get<double>(), n[1].get<double>(), n[2].get<double>()).normalized();
      const Eigen::Vector3d out = (view.position - view.look_at).normalized();
      largest = std::max(
          largest, std::acos(std::clamp(out.dot(normal), -1.0, 1.0)) * 180.0 / std::numbers::pi);
    }
    return largest;
  };
  ASSERT_FALSE(narrow.plan.views.empty());
  ASSERT_FALSE(wide.plan.views.empty());
  EXPECT_LE(largest_angle_deg(narrow), 40.0 + 1e-6);
  const double wide_largest = largest_angle_deg(wide);
  EXPECT_GT(wide_largest, 40.0 + 1e-6);
  EXPECT_LE(wide_largest, 55.0 + 1e-6);
}

TEST(PlanViewsTest, PointCloudNeedsFullCoverage) {
  PointCloud cloud;
  cloud.positions = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)};
  const StatusOr<PlanViewsResult> result = PlanViews(cloud, {}, TestCamera(), PlanViewsOptions{});
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("needs a mesh"));
}

TEST(PlanViewsTest, AGsdFinerThanTheClearanceAllowsIsNamed) {
  // 1 mm/px is 0.55 m from the surface (0.67 m at the farther ring), inside
  // the 2 m clearance: no candidate could exist.
  const StatusOr<PlanViewsResult> result = PlanViews(
      Box(), {}, TestCamera(), PlanViewsOptions{.target_gsd_m_per_px = 0.001, .target_all = true});
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("closer than the clearance"));
  EXPECT_THAT(result.status().message(), HasSubstr("finest GSD that keeps the clearance"));
}

}  // namespace
}  // namespace scanplan
