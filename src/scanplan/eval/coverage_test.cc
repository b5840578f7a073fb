#include "scanplan/eval/coverage.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "scanplan/geometry/drone_pose.h"
#include "scanplan/geometry/primitives.h"

namespace scanplan {
namespace {

using ::testing::HasSubstr;

constexpr double kDegToRad = std::numbers::pi / 180.0;

// 640 x 480, 60 degrees across: f = 320 / tan(30 deg) = 554.26 px, so a GSD
// of 1 cm is reached at 5.5426 m; the image is 6.4 m x 4.8 m there.
Camera TestCamera() { return Camera::FromHorizontalFov(640, 480, 60.0 * kDegToRad); }

// The unit cube centred at the origin: 6 faces of 1 m^2, 12 triangles.
TriangleMesh Cube() {
  return MakeBox(Eigen::Vector3d(-0.5, -0.5, -0.5), Eigen::Vector3d(0.5, 0.5, 0.5));
}

// A camera at the target-GSD distance from the centre of the cube's +x face
// (1 cm GSD), in the horizontal plane at `azimuth_deg` from the face normal,
// looking at the face centre.
CoverageView ViewOfPlusX(double azimuth_deg) {
  const Camera camera = TestCamera();
  const double distance = camera.DistanceForGsd(0.01);
  const Eigen::Vector3d face_centre(0.5, 0.0, 0.0);
  const Eigen::Vector3d position =
      face_centre + distance * Eigen::Vector3d(std::cos(azimuth_deg * kDegToRad),
                                               std::sin(azimuth_deg * kDegToRad), 0.0);
  const YawPitch yaw_pitch = YawPitchFromDirection(face_centre - position);
  return CoverageView{.camera = camera,
                      .cam_from_world = CamFromWorldFromYawPitch(position, yaw_pitch.yaw_deg,
                                                                 yaw_pitch.gimbal_pitch_deg)};
}

// 100 samples per m^2: 50 per triangle of the cube, 600 in all.
CoverageOptions TestOptions() {
  return CoverageOptions{.target_gsd_m_per_px = 0.01, .sampling = {.density_per_m2 = 100.0}};
}

// Samples of the cube (its 12 triangles come first in every scene) whose
// normal is `normal`, by label.
struct FaceCounts {
  int total = 0, uncoverable = 0, unseen = 0, seen = 0, covered = 0, single_view = 0;
};
FaceCounts CountFace(const CoverageResult& result, const Eigen::Vector3d& normal) {
  FaceCounts counts;
  for (size_t i = 0; i < result.samples.size(); ++i) {
    if (result.samples[i].triangle >= 12 || result.samples[i].normal.dot(normal) < 0.999) continue;
    ++counts.total;
    counts.single_view += result.single_view[i];
    switch (result.labels[i]) {
      case CoverageLabel::kUncoverable:
        ++counts.uncoverable;
        break;
      case CoverageLabel::kUnseen:
        ++counts.unseen;
        break;
      case CoverageLabel::kSeen:
        ++counts.seen;
        break;
      case CoverageLabel::kCovered:
        ++counts.covered;
        break;
    }
  }
  return counts;
}

CoverageResult Compute(const TriangleMesh& mesh, const std::vector<CoverageView>& views,
                       const CoverageOptions& options = TestOptions()) {
  StatusOr<CoverageResult> result = ComputeCoverage(mesh, views, options);
  EXPECT_TRUE(result.ok()) << result.status().ToString();
  return result.ok() ? std::move(result).value() : CoverageResult{};
}

TEST(CoverageOptionsTest, DefaultsAreValid) { EXPECT_TRUE(CoverageOptions{}.Check().ok()); }

TEST(CoverageOptionsTest, CheckNamesTheField) {
  struct Case {
    CoverageOptions options;
    std::string message;
  };
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<Case> cases = {
      {{.target_gsd_m_per_px = 0}, "target_gsd_m_per_px = 0"},
      {{.target_gsd_m_per_px = inf}, "target_gsd_m_per_px = inf"},
      {{.gsd_tolerance = 0.5}, "gsd_tolerance = 0.5"},
      {{.max_incidence_deg = 0}, "max_incidence_deg = 0"},
      {{.max_incidence_deg = 91}, "max_incidence_deg = 91"},
      {{.min_triangulation_angle_deg = -1}, "min_triangulation_angle_deg = -1"},
      {{.min_triangulation_angle_deg = 95}, "min_triangulation_angle_deg = 95"},
      {{.sampling = {.count = -1}}, "CoverageOptions::sampling: "},
      {{.clearance_m = -1}, "clearance_m = -1"},
      {{.min_height_m = std::nan("")}, "min_height_m = nan"},
      {{.min_height_m = inf}, "min_height_m = inf"},
      {{.num_coverable_directions = 0}, "num_coverable_directions = 0"},
      {{.num_coverable_directions = 10001}, "num_coverable_directions = 10001"},
      {{.coverable_distance_m = -2}, "coverable_distance_m = -2"},
  };
  for (const Case& c : cases) {
    const Status status = c.options.Check();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << c.message;
    EXPECT_THAT(status.message(), HasSubstr("CoverageOptions::"));
    EXPECT_THAT(status.message(), HasSubstr(c.message));
  }
}

// Two cameras 10 degrees apart facing the +x face at the GSD distance: that
// face is covered, the faces they cannot see are unseen, the bottom face is
// uncoverable (no camera may go below the lowest point of the mesh), so the
// headline is 1 face of the 5 coverable ones.
TEST(CoverageTest, TwoViewsTenDegreesApartCoverOneFace) {
  const CoverageResult result = Compute(Cube(), {ViewOfPlusX(-5.0), ViewOfPlusX(5.0)});
  ASSERT_EQ(result.num_samples, 600);
  EXPECT_NEAR(result.total_area_m2, 6.0, 1e-12);
  EXPECT_NEAR(result.sample_area_m2, 0.01, 1e-12);
  const FaceCounts plus_x = CountFace(result, Eigen::Vector3d::UnitX());
  EXPECT_EQ(plus_x.total, 100);
  EXPECT_EQ(plus_x.covered, 100);
  EXPECT_EQ(plus_x.single_view, 100);
  const FaceCounts minus_x = CountFace(result, -Eigen::Vector3d::UnitX());
  EXPECT_EQ(minus_x.unseen, 100);
  // Behind the cube but inside both frusta and ranges: the single-view
  // figure (no occlusion test) counts every face.
  EXPECT_EQ(minus_x.single_view, 100);
  EXPECT_EQ(result.num_single_view, 600);
  EXPECT_DOUBLE_EQ(result.single_view_of_coverable, 1.0);
  const FaceCounts bottom = CountFace(result, -Eigen::Vector3d::UnitZ());
  EXPECT_EQ(bottom.uncoverable, 100);
  EXPECT_EQ(CountFace(result, Eigen::Vector3d::UnitZ()).unseen, 100);
  EXPECT_EQ(result.num_coverable, 500);
  EXPECT_EQ(result.num_covered, 100);
  EXPECT_EQ(result.num_seen, 100);
  EXPECT_NEAR(result.coverable_area_m2, 5.0, 1e-9);
  EXPECT_NEAR(result.covered_area_m2, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(result.covered_of_coverable, 0.2);
  EXPECT_DOUBLE_EQ(result.covered_of_total, 100.0 / 600.0);
  EXPECT_DOUBLE_EQ(result.seen_of_coverable, 0.2);
  EXPECT_NEAR(result.coverable_distance_m, TestCamera().DistanceForGsd(0.01), 1e-12);
  for (size_t i = 0; i < result.samples.size(); ++i) {
    EXPECT_EQ(result.views_seeing[i], result.labels[i] == CoverageLabel::kCovered ? 2 : 0);
  }
}

TEST(CoverageTest, ByMaterialSplitsTheCountsOfTheSamePhotos) {
  // The cube's triangles by face -z, +z, -y, +y, -x, +x (MakeBox): the
  // bottom "ground", the +x face "front", the other four unnamed (material 2).
  TriangleMesh cube = Cube();
  cube.materials = {{.name = "ground"}, {.name = "front"}, {}};
  cube.triangle_materials = {0, 0, 2, 2, 2, 2, 2, 2, 2, 2, 1, 1};
  const CoverageResult result = Compute(cube, {ViewOfPlusX(-5.0), ViewOfPlusX(5.0)});
  const std::vector<MaterialCoverage> rows = CoverageByMaterial(result, cube);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].material, "ground");  // on the ground plane of the cube: uncoverable
  EXPECT_EQ(rows[0].num_samples, 100);
  EXPECT_EQ(rows[0].num_coverable, 0);
  EXPECT_EQ(rows[0].covered_of_coverable, 0.0);
  EXPECT_EQ(rows[1].material, "front");  // the two views cover it all
  EXPECT_EQ(rows[1].num_samples, 100);
  EXPECT_EQ(rows[1].num_covered, 100);
  EXPECT_NEAR(rows[1].covered_area_m2, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(rows[1].covered_of_coverable, 1.0);
  EXPECT_EQ(rows[2].material, "material 2");  // coverable, unseen
  EXPECT_EQ(rows[2].num_samples, 400);
  EXPECT_EQ(rows[2].num_coverable, 400);
  EXPECT_NEAR(rows[2].coverable_area_m2, 4.0, 1e-9);
  EXPECT_EQ(rows[2].num_covered, 0);
  // The sums are the whole result's.
  EXPECT_EQ(rows[0].num_coverable + rows[1].num_coverable + rows[2].num_coverable,
            result.num_coverable);
  // Without materials, one row for everything.
  const std::vector<MaterialCoverage> plain = CoverageByMaterial(result, Cube());
  ASSERT_EQ(plain.size(), 1u);
  EXPECT_EQ(plain[0].material, "material 0");
  EXPECT_EQ(plain[0].num_samples, 600);
  EXPECT_DOUBLE_EQ(plain[0].covered_of_coverable, result.covered_of_coverable);
}

TEST(CoverageTest, OneViewSeesButDoesNotCover) {
  const CoverageResult result = Compute(Cube(), {ViewOfPlusX(0.0)});
  const FaceCounts plus_x = CountFace(result, Eigen::Vector3d::UnitX());
  EXPECT_EQ(plus_x.seen, 100);
  EXPECT_EQ(result.num_covered, 0);
  EXPECT_DOUBLE_EQ(result.covered_of_coverable, 0.0);
  EXPECT_DOUBLE_EQ(result.seen_of_coverable, 0.2);
  EXPECT_EQ(result.num_single_view, 600);
}

// Two photos from one spot have no triangulation angle.
TEST(CoverageTest, TwoViewsFromTheSameSpotDoNotCover) {
  const CoverageResult result = Compute(Cube(), {ViewOfPlusX(0.0), ViewOfPlusX(0.0)});
  const FaceCounts plus_x = CountFace(result, Eigen::Vector3d::UnitX());
  EXPECT_EQ(plus_x.seen, 100);
  EXPECT_EQ(result.num_covered, 0);
  // 3 degrees apart is below the 5 degree default too; allowed at 2.
  EXPECT_EQ(Compute(Cube(), {ViewOfPlusX(-1.5), ViewOfPlusX(1.5)}).num_covered, 0);
  CoverageOptions lenient = TestOptions();
  lenient.min_triangulation_angle_deg = 2.0;
  EXPECT_EQ(Compute(Cube(), {ViewOfPlusX(-1.5), ViewOfPlusX(1.5)}, lenient).num_covered, 100);
}

// A wall between the cameras and the cube hides the face: unseen, though
// still inside both frusta and GSD ranges (the single-view figure counts it).
TEST(CoverageTest, OccluderHidesTheFace) {
  TriangleMesh scene = Cube();
  scene.Append(MakeBox(Eigen::Vector3d(2.5, -1.5, -1.5), Eigen::Vector3d(2.7, 1.5, 1.5)));
  const CoverageResult result = Compute(scene, {ViewOfPlusX(-5.0), ViewOfPlusX(5.0)});
  const FaceCounts plus_x = CountFace(result, Eigen::Vector3d::UnitX());
  EXPECT_EQ(plus_x.covered, 0);
  EXPECT_EQ(plus_x.seen, 0);
  EXPECT_EQ(plus_x.unseen, 100);  // a camera going round the wall could see it
  EXPECT_EQ(plus_x.single_view, 100);
}

// The part of a scene measured with the whole scene's ray caster: only the
// cube is sampled (600 samples, 6 m^2), yet the wall outside it still hides
// its +x face, as in OccluderHidesTheFace.
TEST(CoverageTest, APartOfTheSceneIsOccludedByTheWhole) {
  TriangleMesh scene = Cube();
  scene.Append(MakeBox(Eigen::Vector3d(2.5, -1.5, -1.5), Eigen::Vector3d(2.7, 1.5, 1.5)));
  StatusOr<std::unique_ptr<RayCaster>> caster = RayCaster::Build(scene);
  ASSERT_TRUE(caster.ok());
  const std::vector<CoverageView> views = {ViewOfPlusX(-5.0), ViewOfPlusX(5.0)};
  StatusOr<CoverageResult> part = ComputeCoverage(Cube(), **caster, views, TestOptions());
  ASSERT_TRUE(part.ok()) << part.status().ToString();
  EXPECT_EQ(part->num_samples, 600);
  EXPECT_NEAR(part->total_area_m2, 6.0, 1e-9);
  EXPECT_EQ(CountFace(*part, Eigen::Vector3d::UnitX()).seen, 0);
  // Without the wall the same face is covered.
  const CoverageResult alone = Compute(Cube(), views);
  EXPECT_EQ(CountFace(alone, Eigen::Vector3d::UnitX()).covered, 100);
}

// Cameras twice as far as the target-GSD distance: the GSD there is 2 cm,
// beyond 1 cm x 1.5; a tolerance of 2.5 accepts it.
TEST(CoverageTest, GsdTooCoarse) {
  CoverageOptions options = TestOptions();
  options.target_gsd_m_per_px = 0.005;
  const CoverageResult result = Compute(Cube(), {ViewOfPlusX(-5.0), ViewOfPlusX(5.0)}, options);
  EXPECT_EQ(result.num_covered, 0);
  EXPECT_EQ(result.num_single_view, 0);
  options.gsd_tolerance = 2.5;
  EXPECT_EQ(Compute(Cube(), {ViewOfPlusX(-5.0), ViewOfPlusX(5.0)}, options).num_covered, 100);
}

// Seen at 60 degrees to the normal but not beyond.
TEST(CoverageTest, IncidenceLimit) {
  // Cameras at 55 and 65 degrees from the +x normal.
  const CoverageResult result = Compute(Cube(), {ViewOfPlusX(55.0), ViewOfPlusX(65.0)});
  const FaceCounts plus_x = CountFace(result, Eigen::Vector3d::UnitX());
  EXPECT_EQ(plus_x.covered, 0);
  EXPECT_EQ(plus_x.seen, 100);  // by the 55 degree camera only
}

// A cube resting on a ground plate: its bottom face and the plate under it
// are uncoverable; the plate around it is coverable.
TEST(CoverageTest, BottomOnTheGroundIsUncoverable) {
  TriangleMesh scene = Cube();
  scene.Append(MakeBox(Eigen::Vector3d(-10, -10, -1.5), Eigen::Vector3d(10, 10, -0.5)));
  CoverageOptions options = TestOptions();
  options.sampling.density_per_m2 = 4.0;
  const CoverageResult result = Compute(scene, {ViewOfPlusX(-5.0), ViewOfPlusX(5.0)}, options);
  for (size_t i = 0; i < result.samples.size(); ++i) {
    const SurfaceSample& s = result.samples[i];
    const bool cube_bottom = s.triangle < 12 && s.normal.z() < -0.999;
    const bool under_cube = s.triangle >= 12 && s.normal.z() > 0.999 &&
                            std::abs(s.position.x()) < 0.5 && std::abs(s.position.y()) < 0.5;
    const bool plate_bottom = s.triangle >= 12 && s.normal.z() < -0.999;
    const bool plate_top_far = s.triangle >= 12 && s.normal.z() > 0.999 &&
                               s.position.head<2>().norm() > 4.0 &&
                               s.position.head<2>().cwiseAbs().maxCoeff() < 9.0;
    if (cube_bottom || under_cube || plate_bottom) {
      EXPECT_EQ(result.labels[i], CoverageLabel::kUncoverable) << s.position.transpose();
    }
    if (plate_top_far) {
      EXPECT_NE(result.labels[i], CoverageLabel::kUncoverable) << s.position.transpose();
    }
  }
}

// Candidates must keep the clearance and the height.
TEST(CoverageTest, ClearanceAndMinHeight) {
  CoverageOptions options = TestOptions();
  // Candidates lie 5.54 m from their sample: with a floor at 100 m none is
  // allowed, and only the face the view sees counts as coverable.
  options.min_height_m = 100.0;
  const CoverageResult high = Compute(Cube(), {ViewOfPlusX(0.0)}, options);
  EXPECT_EQ(high.num_coverable, 100);  // only the face the view proves
  EXPECT_EQ(high.num_coverable_only_by_views, 100);
  options.min_height_m = -std::numeric_limits<double>::infinity();
  options.clearance_m = 10.0;  // more than the 5.54 m candidate distance: none is clear
  const CoverageResult far = Compute(Cube(), {ViewOfPlusX(0.0)}, options);
  EXPECT_EQ(far.num_coverable, 100);
}

// Candidates must pass the caller's test: here only x <= 0. The cube's
// faces facing -x, +-y, +z keep candidates there (cap directions within 60
// degrees of their normal, at 5.54 m), the +x face has none (its cap points
// all have x >= 0.5 + 5.54 cos 60 > 0), and a view proves the face it sees.
TEST(CoverageTest, AllowedPositionLimitsTheCandidates) {
  const CoverageResult open = Compute(Cube(), {ViewOfPlusX(0.0)});
  // Bottom: below the lowest vertex; the other five faces are coverable.
  EXPECT_EQ(open.num_coverable, 500);
  const PointPredicate west_only = [](const Eigen::Vector3d& p) { return p.x() <= 0.0; };
  const TriangleMesh cube = Cube();
  const std::unique_ptr<RayCaster> caster = RayCaster::Build(cube).value();
  const std::vector<CoverageView> near_view = {ViewOfPlusX(0.0)};
  StatusOr<CoverageResult> west =
      ComputeCoverage(cube, *caster, near_view, TestOptions(), west_only);
  ASSERT_TRUE(west.ok()) << west.status().ToString();
  EXPECT_EQ(CountFace(*west, Eigen::Vector3d::UnitX()).uncoverable, 0);  // the view proves it
  EXPECT_EQ(west->num_coverable_only_by_views, 100);
  EXPECT_EQ(CountFace(*west, -Eigen::Vector3d::UnitX()).unseen, 100);
  EXPECT_EQ(west->num_coverable, 500);
  // With a view 1 km away (it sees nothing at 1 cm), the +x face is
  // uncoverable.
  const std::vector<CoverageView> far_view = {
      {.camera = TestCamera(),
       .cam_from_world = CamFromWorldFromYawPitch(Eigen::Vector3d(1000, 0, 0), 270.0, 0.0)}};
  west = ComputeCoverage(cube, *caster, far_view, TestOptions(), west_only);
  ASSERT_TRUE(west.ok()) << west.status().ToString();
  EXPECT_EQ(west->num_seen, 0);
  EXPECT_EQ(CountFace(*west, Eigen::Vector3d::UnitX()).uncoverable, 100);
  EXPECT_EQ(west->num_coverable, 400);
}

TEST(CoverageTest, SameResultForAnyThreadCount) {
  TriangleMesh scene = Cube();
  scene.Append(MakeBox(Eigen::Vector3d(2.5, -0.3, -0.5), Eigen::Vector3d(2.7, 0.3, 0.5)));
  const std::vector<CoverageView> views = {ViewOfPlusX(-20), ViewOfPlusX(-5), ViewOfPlusX(3),
                                           ViewOfPlusX(30)};
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const CoverageResult one = Compute(scene, views);
  omp_set_num_threads(3);
  const CoverageResult three = Compute(scene, views);
  omp_set_num_threads(threads);
  EXPECT_EQ(one.labels, three.labels);
  EXPECT_EQ(one.views_seeing, three.views_seeing);
  EXPECT_EQ(one.single_view, three.single_view);
  EXPECT_EQ(one.covered_of_coverable, three.covered_of_coverable);
  EXPECT_GT(one.num_covered, 0);
  EXPECT_LT(one.num_covered, one.num_coverable);
}

TEST(CoverageTest, BadInput) {
  const std::vector<CoverageView> views = {ViewOfPlusX(0.0)};
  {
    const auto result = ComputeCoverage(Cube(), {}, TestOptions());
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("no views"));
  }
  {
    TriangleMesh flat;
    flat.positions = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(2, 0, 0)};
    flat.triangles = {Eigen::Vector3i(0, 1, 2)};
    StatusOr<std::unique_ptr<RayCaster>> caster = RayCaster::Build(Cube());
    ASSERT_TRUE(caster.ok());
    const auto result = ComputeCoverage(flat, **caster, views, TestOptions());
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("no surface to sample"));
  }
  {
    std::vector<CoverageView> bad = {ViewOfPlusX(0.0), ViewOfPlusX(1.0)};
    bad[1].camera.params[0] = 0.0;
    const auto result = ComputeCoverage(Cube(), bad, TestOptions());
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("view 1:"));
  }
  {
    std::vector<CoverageView> bad = views;
    bad[0].cam_from_world.translation.x() = std::nan("");
    const auto result = ComputeCoverage(Cube(), bad, TestOptions());
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("view 0: the pose"));
  }
  {
    std::vector<CoverageView> bad = views;
    bad[0].cam_from_world.rotation.coeffs().setZero();
    const auto result = ComputeCoverage(Cube(), bad, TestOptions());
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("quaternion is zero"));
  }
  {
    CoverageOptions options = TestOptions();
    options.gsd_tolerance = 0.0;
    const auto result = ComputeCoverage(Cube(), views, options);
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("CoverageOptions::gsd_tolerance = 0"));
  }
}

TEST(CoverageTest, ViewsFromAColmapModel) {
  ColmapModel model;
  ASSERT_TRUE(model.AddCamera(7, TestCamera()).ok());
  const CoverageView view = ViewOfPlusX(5.0);
  ASSERT_TRUE(model
                  .AddImage(ColmapImage{.image_id = 3,
                                        .name = "a.png",
                                        .camera_id = 7,
                                        .cam_from_world = view.cam_from_world})
                  .ok());
  StatusOr<std::vector<CoverageView>> views = CoverageViewsFromModel(model);
  ASSERT_TRUE(views.ok());
  ASSERT_EQ(views->size(), 1u);
  EXPECT_EQ((*views)[0].camera.params, TestCamera().params);
  EXPECT_TRUE(
      (CameraCenter((*views)[0].cam_from_world) - CameraCenter(view.cam_from_world)).norm() <
      1e-12);
  ASSERT_TRUE(model.AddImage(ColmapImage{.image_id = 4, .name = "b.png", .camera_id = 9}).ok());
  const auto missing = CoverageViewsFromModel(model);
  EXPECT_EQ(missing.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(missing.status().message(), HasSubstr("image 4 (b.png): camera 9"));
}

TEST(CoverageTest, ViewsFromAMission) {
  // Two flights: a capture, a transit, a capture; then one capture. Three
  // views, in order, at the waypoints' poses (yaw 90 = east, pitch -30).
  Mission mission;
  auto capture = [](double x, double yaw) {
    return Waypoint{.position_in_enu = Eigen::Vector3d(x, 0, 10),
                    .yaw_deg = yaw,
                    .gimbal_pitch_deg = -30,
                    .capture = true};
  };
  mission.flights.push_back(
      {.waypoints = {capture(1, 90),
                     Waypoint{.position_in_enu = Eigen::Vector3d(2, 0, 10), .capture = false},
                     capture(3, 180)}});
  mission.flights.push_back({.waypoints = {capture(5, 270)}});
  const std::vector<CoverageView> views = CoverageViewsFromMission(mission, TestCamera()).value();
  ASSERT_EQ(views.size(), 3u);
  const double xs[] = {1, 3, 5};
  const double yaws[] = {90, 180, 270};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(views[i].camera.params, TestCamera().params);
    const Rigid3d expected =
        CamFromWorldFromYawPitch(Eigen::Vector3d(xs[i], 0, 10), yaws[i], -30.0);
    EXPECT_LT((CameraCenter(views[i].cam_from_world) - Eigen::Vector3d(xs[i], 0, 10)).norm(),
              1e-12);
    EXPECT_TRUE(views[i].cam_from_world.rotation.isApprox(expected.rotation, 1e-12));
  }
  EXPECT_TRUE(CoverageViewsFromMission(Mission{}, TestCamera()).value().empty());
  Camera bad = TestCamera();
  bad.width = 0;
  EXPECT_EQ(CoverageViewsFromMission(mission, bad).status().code(), StatusCode::kInvalidArgument);
}

TEST(CoverageTest, LabelNames) {
  EXPECT_STREQ(CoverageLabelName(CoverageLabel::kUncoverable), "uncoverable");
  EXPECT_STREQ(CoverageLabelName(CoverageLabel::kUnseen), "unseen");
  EXPECT_STREQ(CoverageLabelName(CoverageLabel::kSeen), "seen");
  EXPECT_STREQ(CoverageLabelName(CoverageLabel::kCovered), "covered");
}

}  // namespace
}  // namespace scanplan
