#include "scanplan/viewpoints/camera_cones.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <vector>

#include "scanplan/geometry/fibonacci.h"
#include "scanplan/geometry/primitives.h"
#include "scanplan/viewpoints/test_scene.h"

namespace scanplan {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

using viewpoints_test::Box;
using viewpoints_test::Build;
using viewpoints_test::kDegToRad;
using viewpoints_test::TestCamera;

// The centre of the box's +x face.
ViewTarget FrontTarget() {
  return ViewTarget{.look_at = Eigen::Vector3d(10, 5, 5), .normal = Eigen::Vector3d::UnitX()};
}

// The cap directions CameraCones uses for the default options (35 of a
// 300-point sphere within 40 degrees).
std::vector<Eigen::Vector3d> DefaultCap(const Eigen::Vector3d& axis) {
  return FibonacciCap(axis, 40.0 * kDegToRad, 35);
}

// A candidate in direction d from its look-at looks along -d: its gimbal
// pitch is asin(-d.z), beyond the default +30 degrees when d.z < -0.5.
bool TooSteep(const Eigen::Vector3d& d) { return d.z() < -0.5; }

int CountTooSteep(const std::vector<Eigen::Vector3d>& cap) {
  return static_cast<int>(std::count_if(cap.begin(), cap.end(), TooSteep));
}

// The cones of the counts below: a 300-point sphere, 35 points within the
// 40 degree practical angle (round(300 (1 - cos 40) / 2) = 35).
CameraConeOptions Sphere300(CameraConeOptions options = {}) {
  options.num_sphere_points = 300;
  return options;
}

TEST(CameraConeOptionsTest, DefaultsAreValid) { EXPECT_TRUE(CameraConeOptions{}.Check().ok()); }

TEST(CameraConeOptionsTest, CheckNamesTheBrokenRule) {
  struct Case {
    CameraConeOptions options;
    const char* substring;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const Case cases[] = {
      {{.practical_angle_deg = 0.0}, "practical_angle_deg = 0"},
      {{.practical_angle_deg = 90.0}, "practical_angle_deg = 90"},
      {{.practical_angle_deg = nan}, "practical_angle_deg = nan"},
      {{.num_sphere_points = 0}, "num_sphere_points = 0"},
      {{.num_sphere_points = 2'000'000}, "num_sphere_points = 2000000"},
      {{.target_gsd_m_per_px = 0.0}, "target_gsd_m_per_px = 0"},
      {{.target_gsd_m_per_px = inf}, "target_gsd_m_per_px = inf"},
      {{.clearance_m = -1.0}, "clearance_m = -1"},
      {{.clearance_m = nan}, "clearance_m = nan"},
      {{.min_height_m = nan}, "min_height_m = nan"},
      {{.min_height_m = inf}, "min_height_m = inf"},
      {{.min_gimbal_pitch_deg = -91.0}, "min_gimbal_pitch_deg = -91"},
      {{.min_gimbal_pitch_deg = 40.0}, "min_gimbal_pitch_deg = 40"},
      {{.max_gimbal_pitch_deg = 91.0}, "max_gimbal_pitch_deg = 91"},
      {{.line_of_sight_tolerance_m = -0.5}, "line_of_sight_tolerance_m = -0.5"},
  };
  for (const Case& c : cases) {
    const Status status = c.options.Check();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << c.substring;
    EXPECT_THAT(status.message(), HasSubstr("CameraConeOptions::"));
    EXPECT_THAT(status.message(), HasSubstr(c.substring));
  }
}

TEST(CameraConesTest, BoxFaceCandidatesFaceTheTarget) {
  const std::unique_ptr<RayCaster> mesh = Build(Box());
  const Camera camera = TestCamera();
  const std::vector<ViewTarget> targets = {FrontTarget()};
  CameraConeStats stats;
  const StatusOr<std::vector<CandidateView>> candidates =
      CameraCones(targets, camera, *mesh, Polygon2d{}, Sphere300(), &stats);
  ASSERT_TRUE(candidates.ok()) << candidates.status().ToString();

  // round(300 (1 - cos 40 deg) / 2) = round(35.09) = 35 cap points; the
  // nearest is 5.5426 m * cos 40 = 4.25 m in front of the face, so all keep
  // the 2 m clearance and see the face's centre; those more than 30 degrees
  // below it would have to look up too steeply.
  const int steep = CountTooSteep(DefaultCap(Eigen::Vector3d::UnitX()));
  EXPECT_GT(steep, 0);
  EXPECT_EQ(stats.candidates_tried, 35);
  EXPECT_EQ(stats.rejected_pitch, steep);
  ASSERT_EQ(static_cast<int>(candidates->size()), 35 - steep);
  EXPECT_EQ(stats.rejected_line_of_sight + stats.rejected_clearance + stats.rejected_roi +
                stats.rejected_height,
            0);
  EXPECT_THAT(stats.candidates_per_target, ElementsAre(35 - steep));
  EXPECT_TRUE(stats.targets_without_candidates.empty());

  const double distance = camera.DistanceForGsd(0.01);
  EXPECT_NEAR(distance, 320.0 / std::tan(30.0 * kDegToRad) * 0.01, 1e-12);
  for (const CandidateView& view : *candidates) {
    EXPECT_EQ(view.target, 0);
    EXPECT_EQ(view.look_at, targets[0].look_at);
    const Eigen::Vector3d offset = view.position - view.look_at;
    EXPECT_GT(view.position.x(), 10.0 + 4.2);  // on the +x side
    EXPECT_NEAR(offset.norm(), distance, 1e-9);
    const double angle_deg = std::acos(offset.normalized().x()) / kDegToRad;
    EXPECT_LE(angle_deg, 40.0 + 1e-9);
    // The pose looks at the look-at: it projects to the principal point.
    EXPECT_LT((CameraCenter(view.cam_from_world) - view.position).norm(), 1e-9);
    const Eigen::Vector3d look_at_in_cam = view.cam_from_world * view.look_at;
    EXPECT_NEAR(look_at_in_cam.z(), distance, 1e-9);
    const Eigen::Vector2d pixel = camera.ImgFromCam(look_at_in_cam);
    EXPECT_NEAR(pixel.x(), 320.0, 1e-6);
    EXPECT_NEAR(pixel.y(), 240.0, 1e-6);
    EXPECT_GE(mesh->ClosestPoint(view.position).distance, 2.0);
    EXPECT_GE(view.gimbal_pitch_deg, -90.0);
    EXPECT_LE(view.gimbal_pitch_deg, 30.0);
  }
}

TEST(CameraConesTest, WallBlocksPartOfTheCone) {
  // A wall x in [12, 12.2], y in [5.5, 12] stands between the face and the
  // candidates on its +y side. A direction d from the look-at (10, 5, 5)
  // passes through it iff it reaches y >= 5.5 by x = 12.2, i.e.
  // d.y / d.x >= 0.5 / 2.2 (it cannot pass above y = 12 or outside
  // z in [-10, 20] that close to the face). The wall stays 2.045 m from the
  // nearest candidate (x >= 14.245), so none fails the clearance.
  TriangleMesh scene = Box();
  scene.Append(MakeBox(Eigen::Vector3d(12, 5.5, -10), Eigen::Vector3d(12.2, 12, 20)));
  const std::unique_ptr<RayCaster> mesh = Build(scene);
  const std::vector<ViewTarget> targets = {FrontTarget()};
  CameraConeStats stats;
  const StatusOr<std::vector<CandidateView>> candidates =
      CameraCones(targets, TestCamera(), *mesh, Polygon2d{}, Sphere300(), &stats);
  ASSERT_TRUE(candidates.ok()) << candidates.status().ToString();

  const std::vector<Eigen::Vector3d> cap = DefaultCap(Eigen::Vector3d::UnitX());
  int blocked = 0;  // of those the pitch test lets through
  for (const Eigen::Vector3d& d : cap) {
    if (!TooSteep(d) && d.y() / d.x() >= 0.5 / 2.2) ++blocked;
  }
  EXPECT_GT(blocked, 5);
  EXPECT_EQ(stats.rejected_line_of_sight, blocked);
  EXPECT_EQ(stats.rejected_clearance, 0);
  EXPECT_EQ(static_cast<int>(candidates->size()), 35 - CountTooSteep(cap) - blocked);
  for (const CandidateView& view : *candidates) {
    const Eigen::Vector3d d = (view.position - view.look_at).normalized();
    EXPECT_LT(d.y() / d.x(), 0.5 / 2.2);
    EXPECT_TRUE(mesh->SegmentClear(view.position, view.look_at + 1e-3 * Eigen::Vector3d::UnitX()));
  }
}

TEST(CameraConesTest, RoiExcludesFarCandidates) {
  // At 2 cm/px the candidates lie 11.085 m out, x in [18.49, 21.09]; the ROI
  // ends at x = 20.
  const std::unique_ptr<RayCaster> mesh = Build(Box());
  const Camera camera = TestCamera();
  const std::vector<ViewTarget> targets = {FrontTarget()};
  const Polygon2d roi = Polygon2d::Rectangle(-50, -50, 20, 50);
  CameraConeStats stats;
  const StatusOr<std::vector<CandidateView>> candidates =
      CameraCones(targets, camera, *mesh, roi, Sphere300({.target_gsd_m_per_px = 0.02}), &stats);
  ASSERT_TRUE(candidates.ok()) << candidates.status().ToString();
  const double distance = camera.DistanceForGsd(0.02);
  int outside = 0;
  int steep_inside = 0;  // the ROI test comes first
  for (const Eigen::Vector3d& d : DefaultCap(Eigen::Vector3d::UnitX())) {
    if (10.0 + distance * d.x() >= 20.0) {
      ++outside;
    } else if (TooSteep(d)) {
      ++steep_inside;
    }
  }
  EXPECT_GT(outside, 10);
  EXPECT_LT(outside, 35);
  EXPECT_EQ(stats.rejected_roi, outside);
  EXPECT_EQ(stats.rejected_pitch, steep_inside);
  EXPECT_EQ(static_cast<int>(candidates->size()), 35 - outside - steep_inside);
  for (const CandidateView& view : *candidates) EXPECT_LT(view.position.x(), 20.0);
}

TEST(CameraConesTest, LookAtOutsideRoiGivesNoCandidates) {
  const std::unique_ptr<RayCaster> mesh = Build(Box());
  const std::vector<ViewTarget> targets = {FrontTarget()};
  CameraConeStats stats;
  const StatusOr<std::vector<CandidateView>> candidates = CameraCones(
      targets, TestCamera(), *mesh, Polygon2d::Rectangle(-50, -50, 9, 50), Sphere300(), &stats);
  ASSERT_TRUE(candidates.ok()) << candidates.status().ToString();
  EXPECT_TRUE(candidates->empty());
  EXPECT_EQ(stats.rejected_roi, 35);
  EXPECT_THAT(stats.targets_without_candidates, ElementsAre(0));
}

TEST(CameraConesTest, TargetUnderTheBoxIsReportedWithoutCandidates) {
  // Seen from below, every candidate would look up by at least 50 degrees,
  // beyond the gimbal's +30.
  const std::unique_ptr<RayCaster> mesh = Build(Box());
  const std::vector<ViewTarget> targets = {
      FrontTarget(),
      ViewTarget{.look_at = Eigen::Vector3d(5, 5, 0), .normal = -Eigen::Vector3d::UnitZ()}};
  CameraConeStats stats;
  const StatusOr<std::vector<CandidateView>> candidates =
      CameraCones(targets, TestCamera(), *mesh, Polygon2d{}, Sphere300(), &stats);
  ASSERT_TRUE(candidates.ok()) << candidates.status().ToString();
  const int steep = CountTooSteep(DefaultCap(Eigen::Vector3d::UnitX()));
  EXPECT_EQ(static_cast<int>(candidates->size()), 35 - steep);
  for (const CandidateView& view : *candidates) EXPECT_EQ(view.target, 0);
  EXPECT_EQ(stats.candidates_tried, 70);
  EXPECT_EQ(stats.rejected_pitch, steep + 35);
  EXPECT_THAT(stats.candidates_per_target, ElementsAre(35 - steep, 0));
  EXPECT_THAT(stats.targets_without_candidates, ElementsAre(1));
}

TEST(CameraConesTest, ClearanceHeightAndPitchLimits) {
  // In front of the face the closest point is on the face: distance =
  // 5.5426 m * d.x. A candidate below the look-at (d.z < 0) looks up
  // (pitch > 0) and lies below z = 5.
  const std::unique_ptr<RayCaster> mesh = Build(Box());
  const double distance = TestCamera().DistanceForGsd(0.01);
  const std::vector<Eigen::Vector3d> cap = DefaultCap(Eigen::Vector3d::UnitX());
  int near = 0;  // of those the pitch test lets through
  int below = 0;
  for (const Eigen::Vector3d& d : cap) {
    if (!TooSteep(d) && distance * d.x() < 5.0) ++near;
    if (d.z() < 0.0) ++below;
  }
  EXPECT_GT(near, 0);
  EXPECT_GT(below, 0);
  const std::vector<ViewTarget> targets = {FrontTarget()};

  CameraConeStats stats;
  ASSERT_TRUE(CameraCones(targets, TestCamera(), *mesh, Polygon2d{},
                          Sphere300({.clearance_m = 5.0}), &stats)
                  .ok());
  EXPECT_EQ(stats.rejected_clearance, near);

  ASSERT_TRUE(CameraCones(targets, TestCamera(), *mesh, Polygon2d{},
                          Sphere300({.min_height_m = 5.0}), &stats)
                  .ok());
  EXPECT_EQ(stats.rejected_height, below);

  const StatusOr<std::vector<CandidateView>> level = CameraCones(
      targets, TestCamera(), *mesh, Polygon2d{}, Sphere300({.max_gimbal_pitch_deg = 0.0}), &stats);
  ASSERT_TRUE(level.ok());
  EXPECT_EQ(stats.rejected_pitch, below);
  for (const CandidateView& view : *level) EXPECT_LE(view.gimbal_pitch_deg, 0.0);
}

TEST(CameraConesTest, SameResultForAnyThreadCount) {
  TriangleMesh scene = Box();
  scene.Append(MakeBox(Eigen::Vector3d(12, 5.5, -10), Eigen::Vector3d(12.2, 12, 20)));
  const std::unique_ptr<RayCaster> mesh = Build(scene);
  std::vector<ViewTarget> targets;
  targets.reserve(8);
  for (int i = 0; i < 8; ++i) {
    targets.push_back(ViewTarget{.look_at = Eigen::Vector3d(10, 1 + i, 2 + 0.5 * i),
                                 .normal = Eigen::Vector3d(1, 0.1 * i, 0.05 * i)});
  }
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const StatusOr<std::vector<CandidateView>> one =
      CameraCones(targets, TestCamera(), *mesh, Polygon2d{}, Sphere300());
  omp_set_num_threads(3);
  const StatusOr<std::vector<CandidateView>> three =
      CameraCones(targets, TestCamera(), *mesh, Polygon2d{}, Sphere300());
  omp_set_num_threads(threads);
  ASSERT_TRUE(one.ok() && three.ok());
  ASSERT_EQ(one->size(), three->size());
  for (size_t i = 0; i < one->size(); ++i) {
    EXPECT_EQ((*one)[i].position, (*three)[i].position);
    EXPECT_EQ((*one)[i].target, (*three)[i].target);
    EXPECT_EQ((*one)[i].yaw_deg, (*three)[i].yaw_deg);
  }
}

TEST(CameraConesTest, NoTargetsGiveNoCandidates) {
  const std::unique_ptr<RayCaster> mesh = Build(Box());
  CameraConeStats stats;
  const StatusOr<std::vector<CandidateView>> candidates =
      CameraCones({}, TestCamera(), *mesh, Polygon2d{}, Sphere300(), &stats);
  ASSERT_TRUE(candidates.ok());
  EXPECT_TRUE(candidates->empty());
  EXPECT_EQ(stats.candidates_tried, 0);
}

TEST(CameraConesTest, BadInputs) {
  const std::unique_ptr<RayCaster> mesh = Build(Box());
  const Camera camera = TestCamera();
  {
    const std::vector<ViewTarget> targets = {
        FrontTarget(), ViewTarget{.look_at = Eigen::Vector3d(1, 2, 3), .normal = {0, 0, 0}}};
    const auto result = CameraCones(targets, camera, *mesh, Polygon2d{}, Sphere300());
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("target 1: normal"));
  }
  {
    const std::vector<ViewTarget> targets = {
        ViewTarget{.look_at = Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, 0)}};
    const auto result = CameraCones(targets, camera, *mesh, Polygon2d{}, Sphere300());
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("target 0: look_at"));
  }
  const std::vector<ViewTarget> targets = {FrontTarget()};
  {
    const Polygon2d line{.vertices = {{0, 0}, {1, 1}}};
    const auto result = CameraCones(targets, camera, *mesh, line, Sphere300());
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("CameraCones: roi"));
  }
  {
    const auto result = CameraCones(targets, Camera{}, *mesh, Polygon2d{}, Sphere300());
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("CameraCones: camera"));
  }
  {
    const auto result =
        CameraCones(targets, camera, *mesh, Polygon2d{}, Sphere300({.practical_angle_deg = 95}));
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("practical_angle_deg = 95"));
  }
}

}  // namespace
}  // namespace scanplan
