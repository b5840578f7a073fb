#include "scanplan/eval/recon_metrics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "scanplan/geometry/primitives.h"
#include "scanplan/geometry/sampling.h"

namespace scanplan {
namespace {

using ::testing::HasSubstr;

// A sphere of radius 1 (a convex polyhedron: 32 x 64 bands).
TriangleMesh Sphere() {
  return MakeLatLongSphere(Eigen::Vector3d::Zero(), 32, 64, [](double, double) { return 1.0; });
}

// The square [0, width] x [0, 1] at height z, normal +z.
TriangleMesh Plate(double width, double z) {
  TriangleMesh mesh;
  mesh.positions = {Eigen::Vector3d(0, 0, z), Eigen::Vector3d(width, 0, z),
                    Eigen::Vector3d(width, 1, z), Eigen::Vector3d(0, 1, z)};
  mesh.triangles = {Eigen::Vector3i(0, 1, 2), Eigen::Vector3i(0, 2, 3)};
  return mesh;
}

// Area samples of `mesh` (density per m^2, seed 7) moved `offset` along
// their triangle's normal.
std::vector<Eigen::Vector3d> OffsetSamples(const TriangleMesh& mesh, double density,
                                           double offset) {
  std::vector<Eigen::Vector3d> points;
  for (const SurfaceSample& s : SampleSurface(mesh, {.density_per_m2 = density, .seed = 7})) {
    points.push_back(s.position + offset * s.normal);
  }
  return points;
}

TEST(ReconMetricsOptionsTest, DefaultsAreValid) { EXPECT_TRUE(ReconMetricsOptions{}.Check().ok()); }

TEST(ReconMetricsOptionsTest, CheckNamesTheField) {
  // Thresholds and the message naming them (built in the loop: GCC 12 warns
  // about aggregates holding vectors in an initializer list).
  const std::vector<std::pair<std::vector<double>, std::string>> cases = {
      {{}, "thresholds_m is empty"},
      {{0.1, 0.0}, "thresholds_m[1] = 0 must be > 0"},
      {{std::numeric_limits<double>::infinity()}, "thresholds_m[0] = inf"},
      {{0.1, 0.05}, "thresholds_m[1] = 0.05 must be greater"},
      {{0.1, 0.1}, "thresholds_m[1] = 0.1 must be greater"},
  };
  for (const auto& [thresholds, message] : cases) {
    ReconMetricsOptions options;
    options.thresholds_m = thresholds;
    const Status status = options.Check();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << message;
    EXPECT_THAT(status.message(), HasSubstr("ReconMetricsOptions::" + message));
  }
  ReconMetricsOptions options;
  options.sampling.density_per_m2 = -1;
  EXPECT_EQ(options.Check().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(options.Check().message(), HasSubstr("ReconMetricsOptions::sampling: "));
}

// Points on the sphere's faces pushed 3 cm outwards: each is exactly 3 cm
// from the convex surface (the face it was pushed from is the nearest), so
// accuracy is 0.03 everywhere; no truth sample is within 2 cm of any point,
// and with 2,000 points per m^2 (about 2.2 cm apart) every one is within
// 10 cm.
TEST(ReconMetricsTest, SphereAgainstItselfPushedOut) {
  const TriangleMesh sphere = Sphere();
  const std::vector<Eigen::Vector3d> points = OffsetSamples(sphere, 2000.0, 0.03);
  StatusOr<ReconMetrics> metrics = EvaluatePoints(sphere, points, {.thresholds_m = {0.02, 0.1}});
  ASSERT_TRUE(metrics.ok()) << metrics.status().ToString();
  EXPECT_EQ(metrics->num_reconstruction_points, static_cast<int64_t>(points.size()));
  EXPECT_EQ(metrics->accuracy_m.count, points.size());
  EXPECT_NEAR(metrics->accuracy_m.mean, 0.03, 1e-6);
  EXPECT_NEAR(metrics->accuracy_m.median, 0.03, 1e-6);
  EXPECT_NEAR(metrics->accuracy_m.p90, 0.03, 1e-6);
  EXPECT_NEAR(metrics->accuracy_m.stddev, 0.0, 1e-6);
  ASSERT_EQ(metrics->completeness.size(), 2u);
  EXPECT_EQ(metrics->completeness[0], 0.0);
  EXPECT_EQ(metrics->completeness[1], 1.0);
  EXPECT_EQ(metrics->precision[0], 0.0);
  EXPECT_EQ(metrics->precision[1], 1.0);
  EXPECT_EQ(metrics->f_score[0], 0.0);
  EXPECT_EQ(metrics->f_score[1], 1.0);
  EXPECT_GE(metrics->completeness_distance_m.min, 0.03 - 1e-9);
  EXPECT_NEAR(metrics->truth_area_m2, sphere.SurfaceArea(), 1e-12);
  EXPECT_EQ(metrics->num_truth_samples, SurfaceSampleCount(sphere, ReconMetricsOptions{}.sampling));
}

// Only the northern half reconstructed: the southern truth samples are
// farther than t from it except a band of height t below the equator, whose
// area is 2 pi t of the sphere's 4 pi: completeness ~ 0.5 + t / 2.
TEST(ReconMetricsTest, HalfMissingReconstruction) {
  const TriangleMesh sphere = Sphere();
  std::vector<Eigen::Vector3d> north;
  for (const Eigen::Vector3d& p : OffsetSamples(sphere, 4000.0, 0.0)) {
    if (p.z() > 0.0) north.push_back(p);
  }
  StatusOr<ReconMetrics> metrics = EvaluatePoints(sphere, north, {.thresholds_m = {0.05, 0.2}});
  ASSERT_TRUE(metrics.ok()) << metrics.status().ToString();
  EXPECT_NEAR(metrics->completeness[0], 0.5 + 0.05 / 2, 0.01);
  EXPECT_NEAR(metrics->completeness[1], 0.5 + 0.2 / 2, 0.01);
  EXPECT_EQ(metrics->precision[0], 1.0);  // every point lies on the truth
  EXPECT_LT(metrics->accuracy_m.max, 1e-6);
}

// A plate 2 cm above the truth plate: every distance is exactly 0.02 both
// ways; a reconstruction of half the plate is half complete (plus the strip
// within t of its edge).
TEST(ReconMetricsTest, MeshShiftedAndHalfMissing) {
  const TriangleMesh truth = Plate(2.0, 0.0);
  StatusOr<ReconMetrics> shifted =
      EvaluateMesh(truth, Plate(2.0, 0.02), {.thresholds_m = {0.01, 0.05}});
  ASSERT_TRUE(shifted.ok()) << shifted.status().ToString();
  EXPECT_NEAR(shifted->accuracy_m.mean, 0.02, 1e-6);
  EXPECT_NEAR(shifted->accuracy_m.max, 0.02, 1e-6);
  EXPECT_NEAR(shifted->completeness_distance_m.min, 0.02, 1e-6);
  EXPECT_NEAR(shifted->completeness_distance_m.max, 0.02, 1e-6);
  EXPECT_EQ(shifted->completeness, (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(shifted->precision, (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(shifted->num_truth_samples, 200);  // 100 per m^2 of 2 m^2

  StatusOr<ReconMetrics> half = EvaluateMesh(truth, Plate(1.0, 0.0), {.thresholds_m = {0.1}});
  ASSERT_TRUE(half.ok()) << half.status().ToString();
  EXPECT_NEAR(half->completeness[0], (1.0 + 0.1) / 2.0, 0.02);
  EXPECT_EQ(half->precision[0], 1.0);
  EXPECT_NEAR(half->f_score[0], 2 * 0.55 / 1.55, 0.02);
  EXPECT_EQ(half->num_reconstruction_points, 100);
}

TEST(ReconMetricsTest, ModelPointPositions) {
  ColmapModel model;
  ASSERT_TRUE(model.AddPoint3d({.point3d_id = 5, .xyz = Eigen::Vector3d(1, 2, 3)}).ok());
  ASSERT_TRUE(model.AddPoint3d({.point3d_id = 2, .xyz = Eigen::Vector3d(4, 5, 6)}).ok());
  EXPECT_EQ(ModelPointPositions(model),
            (std::vector<Eigen::Vector3d>{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(4, 5, 6)}));
}

TEST(ReconMetricsTest, BadInput) {
  const TriangleMesh truth = Plate(1.0, 0.0);
  const std::vector<Eigen::Vector3d> points = {Eigen::Vector3d(0.5, 0.5, 0.0)};
  {
    const auto result = EvaluatePoints(truth, {}, {});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("reconstruction has no points"));
  }
  {
    const std::vector<Eigen::Vector3d> bad = {Eigen::Vector3d(0, 0, 0),
                                              Eigen::Vector3d(std::nan(""), 0, 0)};
    const auto result = EvaluatePoints(truth, bad, {});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("point 1 is not finite"));
  }
  {
    const auto result = EvaluatePoints(TriangleMesh{}, points, {});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("ground-truth mesh has no surface"));
  }
  {
    const auto result = EvaluateMesh(truth, TriangleMesh{}, {});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("reconstructed mesh has no surface"));
  }
  {
    TriangleMesh broken = truth;
    broken.triangles.push_back(Eigen::Vector3i(0, 1, 9));
    const auto result = EvaluateMesh(truth, broken, {});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("reconstructed mesh: "));
  }
  {
    const auto result = EvaluatePoints(truth, points, {.thresholds_m = {}});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("thresholds_m is empty"));
  }
}

}  // namespace
}  // namespace scanplan
