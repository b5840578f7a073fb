#include "scanplan/analysis/deficiency.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "scanplan/geometry/drone_pose.h"
#include "scanplan/util/log.h"

namespace scanplan {
namespace {

using ::testing::HasSubstr;

// A planar grid o + i/nu * u + j/nv * v, i in [0, nu], j in [0, nv], two
// triangles per cell, counter-clockwise seen from u x v.
TriangleMesh Grid(const Eigen::Vector3d& o, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                  int nu, int nv) {
  TriangleMesh mesh;
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i <= nu; ++i) {
      mesh.positions.push_back(o + u * (static_cast<double>(i) / nu) +
                               v * (static_cast<double>(j) / nv));
    }
  }
  auto index = [nu](int i, int j) { return j * (nu + 1) + i; };
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      mesh.triangles.emplace_back(index(i, j), index(i + 1, j), index(i + 1, j + 1));
      mesh.triangles.emplace_back(index(i, j), index(i + 1, j + 1), index(i, j + 1));
    }
  }
  return mesh;
}

const Eigen::Vector3d kX = Eigen::Vector3d::UnitX();
const Eigen::Vector3d kY = Eigen::Vector3d::UnitY();
const Eigen::Vector3d kZ = Eigen::Vector3d::UnitZ();

// The cube [0, 10]^3, outward normals. The +x face is 2 triangles (edges
// 10 m and 14.1 m), input triangles 0 and 1; the other five faces are 1 m
// grids (edges 1 m and 1.41 m), 200 triangles each.
TriangleMesh CoarseFaceCube() {
  TriangleMesh mesh = Grid(Eigen::Vector3d(10, 0, 0), 10 * kY, 10 * kZ, 1, 1);  // +x
  mesh.Append(Grid(Eigen::Vector3d(0, 0, 0), 10 * kZ, 10 * kY, 10, 10));        // -x
  mesh.Append(Grid(Eigen::Vector3d(0, 10, 0), 10 * kZ, 10 * kX, 10, 10));       // +y
  mesh.Append(Grid(Eigen::Vector3d(0, 0, 0), 10 * kX, 10 * kZ, 10, 10));        // -y
  mesh.Append(Grid(Eigen::Vector3d(0, 0, 10), 10 * kX, 10 * kY, 10, 10));       // +z
  mesh.Append(Grid(Eigen::Vector3d(0, 0, 0), 10 * kY, 10 * kX, 10, 10));        // -z
  return mesh;
}

// A drone camera at `center` looking at `target` (roll 0), COLMAP axes.
Rigid3d LookAt(const Eigen::Vector3d& center, const Eigen::Vector3d& target) {
  const YawPitch angles = YawPitchFromDirection(target - center);
  return CamFromWorldFromYawPitch(center, angles.yaw_deg, angles.gimbal_pitch_deg);
}

// f = 2000 px, 4000 x 4000 px (90 degree field of view): GSD 0.005 m/px at
// 10 m, 0.01 m/px at 20 m.
Camera TestCamera() {
  StatusOr<Camera> camera =
      Camera::Create(CameraModelId::kPinhole, 4000, 4000, {2000.0, 2000.0, 2000.0, 2000.0});
  SCANPLAN_CHECK_OK(camera.status());
  return *camera;
}

// A camera at `center` looking at the centre of the +x face.
ObservingCamera FaceCamera(const Eigen::Vector3d& center) {
  return ObservingCamera{.camera = TestCamera(),
                         .cam_from_world = LookAt(center, Eigen::Vector3d(10, 5, 5))};
}

// Three cameras 10 m in front of the +x face, parallel to its normal.
std::vector<ObservingCamera> ThreeFrontCameras() {
  return {FaceCamera(Eigen::Vector3d(20, 3, 5)), FaceCamera(Eigen::Vector3d(20, 5, 5)),
          FaceCamera(Eigen::Vector3d(20, 7, 5))};
}

DeficiencyOptions TestOptions() {
  return DeficiencyOptions{.max_edge_length_m = 2.0, .max_subdivided_edge_m = 2.5};
}

double Longest(const TriangleMesh& mesh, size_t t) {
  const Eigen::Vector3i& tri = mesh.triangles[t];
  double longest = 0.0;
  for (int k = 0; k < 3; ++k) {
    longest = std::max(longest, (mesh.positions[tri[k]] - mesh.positions[tri[(k + 1) % 3]]).norm());
  }
  return longest;
}

// Good views of every triangle that comes from the coarse face; all equal in
// these scenes (checked), so returns that one value.
int CoarseFaceGoodViews(const DeficiencyResult& result, SurfaceClass expected_class) {
  int value = -1;
  for (size_t t = 0; t < result.classes.size(); ++t) {
    if (result.source_triangle[t] > 1) continue;
    EXPECT_EQ(result.classes[t], expected_class) << "triangle " << t;
    if (value < 0) value = result.good_views[t];
    EXPECT_EQ(result.good_views[t], value) << "triangle " << t;
  }
  return value;
}

TEST(DeficiencyOptionsTest, DefaultsAreValid) {
  const DeficiencyOptions options;
  EXPECT_TRUE(options.Check().ok()) << options.Check().ToString();
  EXPECT_DOUBLE_EQ(options.max_edge_length_m, 1.0);
}

TEST(DeficiencyOptionsTest, EachRuleIsChecked) {
  struct Case {
    DeficiencyOptions options;
    std::string message;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<Case> cases = {
      {{.max_edge_length_m = 0.0}, "DeficiencyOptions::max_edge_length_m = 0"},
      {{.max_edge_length_m = nan}, "DeficiencyOptions::max_edge_length_m = nan"},
      {{.max_subdivided_edge_m = -1.0}, "DeficiencyOptions::max_subdivided_edge_m = -1"},
      {{.max_subdivided_edge_m = inf}, "DeficiencyOptions::max_subdivided_edge_m = inf"},
      {{.target_gsd_m_per_px = 0.0}, "DeficiencyOptions::target_gsd_m_per_px = 0"},
      {{.max_incidence_deg = 0.0}, "DeficiencyOptions::max_incidence_deg = 0"},
      {{.max_incidence_deg = 90.0}, "DeficiencyOptions::max_incidence_deg = 90"},
      {{.max_incidence_deg = nan}, "DeficiencyOptions::max_incidence_deg = nan"},
      {{.min_good_views = 0}, "DeficiencyOptions::min_good_views = 0"},
      {{.covered_gsd_tolerance = 0.5}, "DeficiencyOptions::covered_gsd_tolerance = 0.5"},
      {{.covered_gsd_tolerance = inf}, "DeficiencyOptions::covered_gsd_tolerance = inf"},
      {{.min_triangulation_angle_deg = 91.0},
       "DeficiencyOptions::min_triangulation_angle_deg = 91"},
      {{.min_triangulation_angle_deg = nan},
       "DeficiencyOptions::min_triangulation_angle_deg = nan"},
  };
  for (const Case& c : cases) {
    const Status status = c.options.Check();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << c.message;
    EXPECT_THAT(status.message(), HasSubstr(c.message));
    // The entry point checks too.
    const StatusOr<DeficiencyResult> result = FindDeficientSurface(CoarseFaceCube(), {}, c.options);
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr(c.message));
  }
}

TEST(SurfaceClassTest, Names) {
  EXPECT_EQ(SurfaceClassName(SurfaceClass::kDetailed), "detailed");
  EXPECT_EQ(SurfaceClassName(SurfaceClass::kDeficient), "deficient");
  EXPECT_EQ(SurfaceClassName(SurfaceClass::kTextureless), "textureless");
}

TEST(FindDeficientSurfaceTest, FlagsExactlyTheCoarseFaceAndSubdividesIt) {
  const TriangleMesh cube = CoarseFaceCube();
  ASSERT_EQ(cube.num_triangles(), 1002u);
  const StatusOr<DeficiencyResult> result = FindDeficientSurface(cube, {}, TestOptions());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->mesh.Validate().ok()) << result->mesh.Validate().ToString();
  EXPECT_EQ(result->degenerate_ignored, 0);

  // Diagonal 14.14 m -> 7.07 -> 3.54 -> 1.77 m: 3 levels, 4^3 = 64 pieces
  // per coarse triangle; the fine faces are kept.
  ASSERT_EQ(result->mesh.num_triangles(), 128u + 1000u);
  ASSERT_EQ(result->classes.size(), result->mesh.num_triangles());
  ASSERT_EQ(result->source_triangle.size(), result->mesh.num_triangles());
  ASSERT_EQ(result->good_views.size(), result->mesh.num_triangles());
  // The subdivided square is a 9 x 9 lattice: 81 - 4 new vertices, the
  // diagonal's midpoints shared by both triangles.
  EXPECT_EQ(result->mesh.num_vertices(), cube.num_vertices() + 77);

  double coarse_area = 0.0;
  for (size_t t = 0; t < result->mesh.num_triangles(); ++t) {
    const int source = result->source_triangle[t];
    if (t < 128) {
      EXPECT_LE(source, 1);
      EXPECT_EQ(result->classes[t], SurfaceClass::kDeficient);
      EXPECT_LE(Longest(result->mesh, t), 2.5);
      coarse_area += result->mesh.TriangleArea(t);
      // Orientation kept: still the outward +x normal.
      EXPECT_GT(result->mesh.TriangleCross(t).x(), 0.0);
    } else {
      EXPECT_EQ(source, static_cast<int>(t) - 126);
      EXPECT_EQ(result->classes[t], SurfaceClass::kDetailed);
      EXPECT_EQ(result->mesh.triangles[t], cube.triangles[source]);
    }
    EXPECT_EQ(result->good_views[t], 0);
  }
  EXPECT_NEAR(coarse_area, 100.0, 1e-9);

  const auto& totals = result->totals;
  EXPECT_EQ(totals[0].triangles, 1000);
  EXPECT_NEAR(totals[0].area_m2, 500.0, 1e-9);
  EXPECT_EQ(totals[1].triangles, 128);
  EXPECT_NEAR(totals[1].area_m2, 100.0, 1e-9);
  EXPECT_EQ(totals[2].triangles, 0);
  EXPECT_EQ(totals[2].area_m2, 0.0);
}

TEST(FindDeficientSurfaceTest, NothingFlaggedIsNotAnError) {
  DeficiencyOptions options = TestOptions();
  options.max_edge_length_m = 20.0;
  const StatusOr<DeficiencyResult> result =
      FindDeficientSurface(CoarseFaceCube(), ThreeFrontCameras(), options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->mesh.num_triangles(), 1002u);
  EXPECT_EQ(result->totals[0].triangles, 1002);
  EXPECT_EQ(result->totals[1].triangles, 0);
  EXPECT_EQ(result->totals[2].triangles, 0);
}

TEST(FindDeficientSurfaceTest, ThreeGoodViewsMakeTextureless) {
  const StatusOr<DeficiencyResult> result =
      FindDeficientSurface(CoarseFaceCube(), ThreeFrontCameras(), TestOptions());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(CoarseFaceGoodViews(*result, SurfaceClass::kTextureless), 3);
  EXPECT_EQ(result->totals[1].triangles, 0);
  EXPECT_EQ(result->totals[2].triangles, 128);
  EXPECT_NEAR(result->totals[2].area_m2, 100.0, 1e-9);
  EXPECT_EQ(result->totals[0].triangles, 1000);
}

TEST(FindDeficientSurfaceTest, TwoGoodViewsStayDeficient) {
  std::vector<ObservingCamera> cameras = ThreeFrontCameras();
  cameras.pop_back();
  StatusOr<DeficiencyResult> result =
      FindDeficientSurface(CoarseFaceCube(), cameras, TestOptions());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(CoarseFaceGoodViews(*result, SurfaceClass::kDeficient), 2);
  EXPECT_EQ(result->totals[1].triangles, 128);

  // With min_good_views = 2 the same views suffice.
  DeficiencyOptions options = TestOptions();
  options.min_good_views = 2;
  result = FindDeficientSurface(CoarseFaceCube(), cameras, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(CoarseFaceGoodViews(*result, SurfaceClass::kTextureless), 2);
}

// A 1.6 m x 2.4 m wall at x = 19, 1 m in front of the camera at (20, 7, 5),
// meshed in 0.8 m cells (not flagged itself). It hides the whole face from
// that camera (its rays cross x = 19 within y in [6.3, 7.3], z in
// [4.5, 5.5]) and none of it from the others (y <= 5.5 there).
TriangleMesh Wall() { return Grid(Eigen::Vector3d(19, 6.2, 3.8), 1.6 * kY, 2.4 * kZ, 2, 3); }

TEST(FindDeficientSurfaceTest, OccludedCameraDoesNotCount) {
  TriangleMesh scene = CoarseFaceCube();
  scene.Append(Wall());
  // The wall in the analysed mesh; occluders built from it.
  StatusOr<DeficiencyResult> result =
      FindDeficientSurface(scene, ThreeFrontCameras(), TestOptions());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(CoarseFaceGoodViews(*result, SurfaceClass::kDeficient), 2);
  EXPECT_EQ(result->totals[0].triangles, 1000 + 12);  // the wall is detailed

  // The wall only in a separate occluder surface.
  StatusOr<std::unique_ptr<RayCaster>> occluders = RayCaster::Build(scene);
  ASSERT_TRUE(occluders.ok()) << occluders.status().ToString();
  result =
      FindDeficientSurface(CoarseFaceCube(), ThreeFrontCameras(), TestOptions(), occluders->get());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(CoarseFaceGoodViews(*result, SurfaceClass::kDeficient), 2);
}

TEST(FindDeficientSurfaceTest, GrazingCameraDoesNotCount) {
  // 10 m from the face centre at 80 degrees from its normal, in the xy
  // plane: every centroid is seen at 72-84 degrees, inside the image, at
  // <= 0.0077 m/px.
  const double angle = 80.0 * std::numbers::pi / 180.0;
  std::vector<ObservingCamera> cameras = ThreeFrontCameras();
  cameras.back() = FaceCamera(Eigen::Vector3d(10, 5, 5) +
                              10.0 * Eigen::Vector3d(std::cos(angle), std::sin(angle), 0));
  StatusOr<DeficiencyResult> result =
      FindDeficientSurface(CoarseFaceCube(), cameras, TestOptions());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(CoarseFaceGoodViews(*result, SurfaceClass::kDeficient), 2);

  // Incidence is the only thing that kept it out.
  DeficiencyOptions options = TestOptions();
  options.max_incidence_deg = 85.0;
  result = FindDeficientSurface(CoarseFaceCube(), cameras, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(CoarseFaceGoodViews(*result, SurfaceClass::kTextureless), 3);
}

TEST(FindDeficientSurfaceTest, FarCameraDoesNotCount) {
  // 30 m away: GSD >= 30 / 2000 = 0.015 m/px > 0.01.
  std::vector<ObservingCamera> cameras = ThreeFrontCameras();
  cameras.back() = FaceCamera(Eigen::Vector3d(40, 5, 5));
  StatusOr<DeficiencyResult> result =
      FindDeficientSurface(CoarseFaceCube(), cameras, TestOptions());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(CoarseFaceGoodViews(*result, SurfaceClass::kDeficient), 2);

  // At 0.02 m/px it is good enough (the farthest centroid is ~31 m away).
  DeficiencyOptions options = TestOptions();
  options.target_gsd_m_per_px = 0.02;
  result = FindDeficientSurface(CoarseFaceCube(), cameras, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(CoarseFaceGoodViews(*result, SurfaceClass::kTextureless), 3);
}

TEST(FindDeficientSurfaceTest, CameraBehindOrLookingAwayDoesNotCount) {
  std::vector<ObservingCamera> cameras = ThreeFrontCameras();
  // Inside the cube, looking at the face from behind: fails the incidence
  // test (back side).
  cameras.push_back(FaceCamera(Eigen::Vector3d(5, 5, 5)));
  // In front of the face but looking away from it: not in front of the camera.
  cameras.push_back(ObservingCamera{
      .camera = TestCamera(),
      .cam_from_world = LookAt(Eigen::Vector3d(20, 5, 5), Eigen::Vector3d(30, 5, 5))});
  const StatusOr<DeficiencyResult> result =
      FindDeficientSurface(CoarseFaceCube(), cameras, TestOptions());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(CoarseFaceGoodViews(*result, SurfaceClass::kTextureless), 3);
}

TEST(FindDeficientSurfaceTest, TargetAllFlagsEverything) {
  DeficiencyOptions options = TestOptions();
  options.target_all = true;
  const StatusOr<DeficiencyResult> result =
      FindDeficientSurface(CoarseFaceCube(), ThreeFrontCameras(), options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  // Fine faces: longest edge 1.41 <= 2.5, so kept as they are.
  ASSERT_EQ(result->mesh.num_triangles(), 1128u);
  for (SurfaceClass c : result->classes) EXPECT_EQ(c, SurfaceClass::kDeficient);
  EXPECT_EQ(result->totals[1].triangles, 1128);
  EXPECT_NEAR(result->totals[1].area_m2, 600.0, 1e-9);
  EXPECT_EQ(result->totals[0].triangles, 0);
  EXPECT_EQ(result->totals[2].triangles, 0);
  // Good views are still reported: 3 on the coarse face.
  EXPECT_EQ(CoarseFaceGoodViews(*result, SurfaceClass::kDeficient), 3);
}

TEST(FindDeficientSurfaceTest, DegenerateTrianglesAreSkippedAndLogged) {
  TriangleMesh mesh = CoarseFaceCube();
  const int nan_vertex = static_cast<int>(mesh.positions.size());
  mesh.positions.push_back(Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, 0));
  mesh.triangles.emplace_back(0, 0, 1);           // repeated vertex: zero area
  mesh.triangles.emplace_back(0, 1, nan_vertex);  // non-finite
  const int collinear = static_cast<int>(mesh.positions.size());
  mesh.positions.push_back(Eigen::Vector3d(30, 0, 0));
  mesh.positions.push_back(Eigen::Vector3d(40, 0, 0));
  mesh.positions.push_back(Eigen::Vector3d(50, 0, 0));
  mesh.triangles.emplace_back(collinear, collinear + 1, collinear + 2);  // collinear

  std::vector<std::string> warnings;
  const LogSink previous = SetLogSink([&warnings](LogLevel level, std::string_view message) {
    if (level == LogLevel::kWarning) warnings.emplace_back(message);
  });
  const StatusOr<DeficiencyResult> result =
      FindDeficientSurface(mesh, ThreeFrontCameras(), TestOptions());
  SetLogSink(previous);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->degenerate_ignored, 3);
  EXPECT_EQ(result->mesh.num_triangles(), 1128u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("ignored 3 degenerate"));
  EXPECT_THAT(warnings[0], HasSubstr("triangle 1002"));
  EXPECT_EQ(CoarseFaceGoodViews(*result, SurfaceClass::kTextureless), 3);
}

TEST(FindDeficientSurfaceTest, AttributesAreInterpolated) {
  TriangleMesh mesh = Grid(Eigen::Vector3d::Zero(), 4 * kX, 4 * kY, 1, 1);
  mesh.ComputeVertexNormals();
  mesh.uvs = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  mesh.colors.assign(4, Eigen::Vector3f(0.5f, 0.5f, 0.5f));
  mesh.triangle_materials = {0, 0};
  mesh.materials = {Material{.name = "m"}};
  const StatusOr<DeficiencyResult> result =
      FindDeficientSurface(mesh, {}, {.max_edge_length_m = 1.0, .max_subdivided_edge_m = 4.0});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  // Diagonal 5.66 m -> 2.83 m: one level, 8 triangles, 5 new vertices.
  ASSERT_EQ(result->mesh.num_triangles(), 8u);
  ASSERT_EQ(result->mesh.num_vertices(), 9u);
  EXPECT_TRUE(result->mesh.Validate().ok()) << result->mesh.Validate().ToString();
  for (size_t v = 4; v < 9; ++v) {
    const Eigen::Vector3d& p = result->mesh.positions[v];
    EXPECT_NEAR(result->mesh.uvs[v].x(), p.x() / 4, 1e-6);
    EXPECT_NEAR(result->mesh.uvs[v].y(), p.y() / 4, 1e-6);
    EXPECT_NEAR(result->mesh.normals[v].z(), 1.0f, 1e-6);
  }
}

// The multi-view test on a fine face (every edge <= 1.41 m, so the edge
// test keeps all of it): the 10 x 10 m plane x = 10 facing +x, 200
// triangles. TestCamera's GSD is 0.005 m/px at 10 m; the test's limit is
// 0.01 x 1.5 = 0.015 m/px, i.e. 30 m.
TriangleMesh FineFace() { return Grid(Eigen::Vector3d(10, 0, 0), 10 * kY, 10 * kZ, 10, 10); }

DeficiencyOptions CoveredOptions() {
  DeficiencyOptions options = TestOptions();
  options.require_covered = true;
  return options;
}

TEST(FindDeficientSurfaceTest, MultiViewTestFlagsWhatNoPairCovers) {
  // No photos: every triangle is a target, and only the multi-view test
  // made it one.
  StatusOr<DeficiencyResult> result = FindDeficientSurface(FineFace(), {}, CoveredOptions());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->totals[1].triangles, 200);
  EXPECT_EQ(result->uncovered.triangles, 200);
  EXPECT_NEAR(result->uncovered.area_m2, 100.0, 1e-9);

  // Two cameras 10 m out, 4 m apart: from any centroid their directions are
  // at least 17 degrees apart (at a corner: cos = 146 / (sqrt(134) x
  // sqrt(174)) = 0.956), so the face is covered and stays detailed.
  const std::vector<ObservingCamera> wide = {FaceCamera(Eigen::Vector3d(20, 3, 5)),
                                             FaceCamera(Eigen::Vector3d(20, 7, 5))};
  result = FindDeficientSurface(FineFace(), wide, CoveredOptions());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->totals[0].triangles, 200);
  EXPECT_EQ(result->uncovered.triangles, 0);
  for (const int views : result->good_views) EXPECT_EQ(views, 2);
  // Without the test nothing is flagged and nothing is tested.
  result = FindDeficientSurface(FineFace(), wide, TestOptions());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->totals[0].triangles, 200);
  for (const int views : result->good_views) EXPECT_EQ(views, 0);

  // 0.2 m apart, 10 m or more away: 0.2 / 10 rad = 1.15 degrees at most,
  // under 5; both views count, but no pair covers.
  const std::vector<ObservingCamera> narrow = {FaceCamera(Eigen::Vector3d(20, 5, 5)),
                                               FaceCamera(Eigen::Vector3d(20, 5.2, 5))};
  result = FindDeficientSurface(FineFace(), narrow, CoveredOptions());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->uncovered.triangles, 200);
  for (const int views : result->good_views) EXPECT_EQ(views, 2);
  // A 0.5 degree limit accepts them (0.2 / 14.2 rad = 0.8 degrees at the
  // far corners).
  DeficiencyOptions one_degree = CoveredOptions();
  one_degree.min_triangulation_angle_deg = 0.5;
  result = FindDeficientSurface(FineFace(), narrow, one_degree);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->uncovered.triangles, 0);
}

TEST(FindDeficientSurfaceTest, MultiViewTestRelaxesTheGsdByItsTolerance) {
  // The second camera is 30.4 to 33.9 m from the face: 0.0152-0.0170 m/px,
  // over 0.01 x 1.5 everywhere, inside 0.01 x 2. The line through the two
  // cameras meets the plane at (10, -3, 5), off the face, so their
  // directions are 9.9 degrees or more apart on it.
  const std::vector<ObservingCamera> cameras = {FaceCamera(Eigen::Vector3d(20, 3, 5)),
                                                FaceCamera(Eigen::Vector3d(40, 15, 5))};
  StatusOr<DeficiencyResult> result = FindDeficientSurface(FineFace(), cameras, CoveredOptions());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->uncovered.triangles, 200);
  for (const int views : result->good_views) EXPECT_EQ(views, 1);
  DeficiencyOptions relaxed = CoveredOptions();
  relaxed.covered_gsd_tolerance = 2.0;
  result = FindDeficientSurface(FineFace(), cameras, relaxed);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->uncovered.triangles, 0);
  for (const int views : result->good_views) EXPECT_EQ(views, 2);
}

TEST(FindDeficientSurfaceTest, MultiViewTestLeavesTheEdgeTestAlone) {
  // The coarse face is still textureless (three good views); the five fine
  // faces, which no camera sees from the front, are uncovered targets.
  StatusOr<DeficiencyResult> result =
      FindDeficientSurface(CoarseFaceCube(), ThreeFrontCameras(), CoveredOptions());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(CoarseFaceGoodViews(*result, SurfaceClass::kTextureless), 3);
  EXPECT_EQ(result->totals[2].triangles, 128);
  EXPECT_EQ(result->totals[1].triangles, 1000);
  EXPECT_EQ(result->totals[0].triangles, 0);
  EXPECT_EQ(result->uncovered.triangles, 1000);
  EXPECT_NEAR(result->uncovered.area_m2, 500.0, 1e-9);
  // target_all already targets everything: the test is not applied.
  DeficiencyOptions all = CoveredOptions();
  all.target_all = true;
  result = FindDeficientSurface(CoarseFaceCube(), ThreeFrontCameras(), all);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->totals[1].triangles, 1128);
  EXPECT_EQ(result->uncovered.triangles, 0);
}

TEST(FindDeficientSurfaceTest, SameResultForAnyThreadCount) {
  TriangleMesh scene = CoarseFaceCube();
  scene.Append(Wall());
  std::vector<ObservingCamera> cameras = ThreeFrontCameras();
  cameras.push_back(FaceCamera(Eigen::Vector3d(14, 2, 9)));  // sees part of the face only
  DeficiencyOptions options = TestOptions();
  options.max_subdivided_edge_m = 0.5;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const StatusOr<DeficiencyResult> one = FindDeficientSurface(scene, cameras, options);
  omp_set_num_threads(4);
  const StatusOr<DeficiencyResult> four = FindDeficientSurface(scene, cameras, options);
  omp_set_num_threads(threads);
  ASSERT_TRUE(one.ok() && four.ok());
  EXPECT_EQ(one->good_views, four->good_views);
  EXPECT_EQ(one->classes, four->classes);
  EXPECT_EQ(one->mesh.positions, four->mesh.positions);
  // And with the multi-view test.
  options.require_covered = true;
  omp_set_num_threads(1);
  const StatusOr<DeficiencyResult> one_covered = FindDeficientSurface(scene, cameras, options);
  omp_set_num_threads(4);
  const StatusOr<DeficiencyResult> four_covered = FindDeficientSurface(scene, cameras, options);
  omp_set_num_threads(threads);
  ASSERT_TRUE(one_covered.ok() && four_covered.ok());
  EXPECT_EQ(one_covered->good_views, four_covered->good_views);
  EXPECT_EQ(one_covered->classes, four_covered->classes);
  EXPECT_GT(one_covered->uncovered.triangles, 0);
  // The partial camera makes the good-view counts differ over the face.
  EXPECT_GT(one->totals[1].triangles, 0);
  EXPECT_GT(one->totals[2].triangles, 0);
}

TEST(FindDeficientSurfaceTest, NoTrianglesIsAnError) {
  TriangleMesh mesh;
  mesh.positions = {Eigen::Vector3d::Zero()};
  const StatusOr<DeficiencyResult> result = FindDeficientSurface(mesh, {});
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("has no triangles"));
}

TEST(FindDeficientSurfaceTest, IndexOutOfRangeIsAnError) {
  TriangleMesh mesh = CoarseFaceCube();
  mesh.triangles.emplace_back(0, 1, 100000);
  const StatusOr<DeficiencyResult> result = FindDeficientSurface(mesh, {});
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("triangle 1002 has vertex index 100000"));
}

TEST(FindDeficientSurfaceTest, BadCameraIsAnError) {
  std::vector<ObservingCamera> cameras = ThreeFrontCameras();
  cameras[1].camera.params.pop_back();
  StatusOr<DeficiencyResult> result = FindDeficientSurface(CoarseFaceCube(), cameras);
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("camera 1"));

  cameras = ThreeFrontCameras();
  cameras[2].cam_from_world.translation.x() = std::numeric_limits<double>::infinity();
  result = FindDeficientSurface(CoarseFaceCube(), cameras);
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("camera 2: cam_from_world is not a finite"));
}

TEST(FindDeficientSurfaceTest, RunawaySubdivisionIsAnError) {
  const StatusOr<DeficiencyResult> result = FindDeficientSurface(
      CoarseFaceCube(), {}, {.max_edge_length_m = 2.0, .max_subdivided_edge_m = 1e-4});
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("DeficiencyOptions::max_subdivided_edge_m"));
  EXPECT_THAT(result.status().message(), HasSubstr("raise it"));
}

}  // namespace
}  // namespace scanplan
