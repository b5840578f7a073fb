#include "scanplan/analysis/targets.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "scanplan/geometry/fibonacci.h"

namespace scanplan {
namespace {

using ::testing::HasSubstr;

// Points (i, j, 0) for i, j in [0, n).
PointCloud PlaneGrid(int n) {
  PointCloud cloud;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) cloud.positions.emplace_back(i, j, 0.0);
  }
  return cloud;
}

TEST(TargetsFromDeficiencyTest, OneTargetPerDeficientTriangle) {
  // Three triangles of the plane z = 0 (normal +z), areas 0.5, 2, 4.5.
  DeficiencyResult result;
  result.mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0},
                           {0, 2, 0}, {3, 0, 0}, {0, 3, 0}};
  result.mesh.triangles = {{0, 1, 2}, {0, 3, 4}, {0, 5, 6}};
  result.classes = {SurfaceClass::kDeficient, SurfaceClass::kTextureless, SurfaceClass::kDeficient};
  const std::vector<SurfaceTarget> targets = TargetsFromDeficiency(result);
  ASSERT_EQ(targets.size(), 2u);
  EXPECT_EQ(targets[0].triangle, 0);
  EXPECT_TRUE(targets[0].position.isApprox(Eigen::Vector3d(1.0 / 3, 1.0 / 3, 0)));
  EXPECT_TRUE(targets[0].normal.isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_DOUBLE_EQ(targets[0].area_m2, 0.5);
  EXPECT_EQ(targets[1].triangle, 2);
  EXPECT_TRUE(targets[1].position.isApprox(Eigen::Vector3d(1, 1, 0)));
  EXPECT_DOUBLE_EQ(targets[1].area_m2, 4.5);

  result.classes = {SurfaceClass::kDetailed, SurfaceClass::kTextureless, SurfaceClass::kDetailed};
  EXPECT_TRUE(TargetsFromDeficiency(result).empty());
}

TEST(TargetsFromDeficiencyTest, FromFindDeficientSurface) {
  // A 10 m square in the plane x = 0 seen from -x (two triangles, clockwise
  // from +x), subdivided to 2.5 m: 2 x 4^3 targets, normal -x, 100 m^2.
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {0, 10, 0}, {0, 10, 10}, {0, 0, 10}};
  mesh.triangles = {{0, 2, 1}, {0, 3, 2}};
  const StatusOr<DeficiencyResult> result =
      FindDeficientSurface(mesh, {}, {.max_edge_length_m = 2.0, .max_subdivided_edge_m = 2.5});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  const std::vector<SurfaceTarget> targets = TargetsFromDeficiency(*result);
  ASSERT_EQ(targets.size(), 128u);
  double area = 0.0;
  for (size_t i = 0; i < targets.size(); ++i) {
    EXPECT_EQ(targets[i].triangle, static_cast<int>(i));
    EXPECT_TRUE(targets[i].normal.isApprox(-Eigen::Vector3d::UnitX()));
    EXPECT_EQ(targets[i].position.x(), 0.0);
    area += targets[i].area_m2;
  }
  EXPECT_NEAR(area, 100.0, 1e-9);
}

TEST(TargetsFromPointCloudTest, PlaneNormalsFaceTheHint) {
  const PointCloud cloud = PlaneGrid(11);
  for (const double hint_z : {10.0, -10.0}) {
    const StatusOr<std::vector<SurfaceTarget>> targets =
        TargetsFromPointCloud(cloud, 4, Eigen::Vector3d(5, 5, hint_z));
    ASSERT_TRUE(targets.ok()) << targets.status().ToString();
    ASSERT_EQ(targets->size(), cloud.size());
    for (size_t i = 0; i < cloud.size(); ++i) {
      const SurfaceTarget& target = (*targets)[i];
      EXPECT_EQ(target.position, cloud.positions[i]);
      EXPECT_EQ(target.triangle, -1);
      EXPECT_NEAR(target.normal.z(), hint_z > 0 ? 1.0 : -1.0, 1e-12) << "point " << i;
      EXPECT_NEAR(target.normal.norm(), 1.0, 1e-12);
    }
    // An interior point: its 4 nearest others are at 1 m, so r_k = 1 and
    // the area is pi / 4 (the true 1 m^2 per point, as the estimator gives
    // it on a square lattice).
    EXPECT_NEAR((*targets)[5 * 11 + 5].area_m2, std::numbers::pi / 4, 1e-12);
    // A corner: 4 nearest others at 1, 1, sqrt(2), 2 m -> r_k = 2.
    EXPECT_NEAR((*targets)[0].area_m2, std::numbers::pi, 1e-12);
  }
}

TEST(TargetsFromPointCloudTest, HintInTheTangentPlaneGivesPositiveZ) {
  const StatusOr<std::vector<SurfaceTarget>> targets =
      TargetsFromPointCloud(PlaneGrid(5), 4, Eigen::Vector3d(100, 0, 0));
  ASSERT_TRUE(targets.ok()) << targets.status().ToString();
  for (const SurfaceTarget& target : *targets) EXPECT_NEAR(target.normal.z(), 1.0, 1e-12);
}

TEST(TargetsFromPointCloudTest, SphereNormalsPointAtAHintAtTheCentre) {
  const Eigen::Vector3d center(1, 2, 3);
  PointCloud cloud;
  for (const Eigen::Vector3d& d : FibonacciSphere(2000)) cloud.positions.push_back(center + 5 * d);
  const StatusOr<std::vector<SurfaceTarget>> targets = TargetsFromPointCloud(cloud, 10, center);
  ASSERT_TRUE(targets.ok()) << targets.status().ToString();
  double area = 0.0;
  for (const SurfaceTarget& target : *targets) {
    const Eigen::Vector3d radial = (target.position - center).normalized();
    // Oriented towards the hint: inwards. The PCA plane of 11 points on a
    // sphere of radius 5 tilts by well under a degree.
    EXPECT_LT(target.normal.dot(radial), -0.999);
    area += target.area_m2;
  }
  // The per-point estimates add up to about the sphere's area, 100 pi
  // (measured: 1.15 x, the k-NN disc estimator's bias on a regular set).
  EXPECT_NEAR(area / (100 * std::numbers::pi), 1.0, 0.25);
}

TEST(TargetsFromPointCloudTest, GivenNormalsAreKept) {
  PointCloud cloud = PlaneGrid(4);
  cloud.normals.assign(cloud.size(), Eigen::Vector3f(0, 0, -2));  // not unit, facing down
  cloud.normals[3] = Eigen::Vector3f::Zero();                     // estimated instead
  const StatusOr<std::vector<SurfaceTarget>> targets =
      TargetsFromPointCloud(cloud, 3, Eigen::Vector3d(0, 0, 10));
  ASSERT_TRUE(targets.ok()) << targets.status().ToString();
  for (size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_NEAR((*targets)[i].normal.z(), i == 3 ? 1.0 : -1.0, 1e-12) << "point " << i;
  }
}

TEST(TargetsFromPointCloudTest, CoincidentPointsFaceTheHint) {
  PointCloud cloud;
  cloud.positions.assign(5, Eigen::Vector3d(1, 1, 1));
  const StatusOr<std::vector<SurfaceTarget>> targets =
      TargetsFromPointCloud(cloud, 4, Eigen::Vector3d(1, 4, 5));
  ASSERT_TRUE(targets.ok()) << targets.status().ToString();
  for (const SurfaceTarget& target : *targets) {
    EXPECT_TRUE(target.normal.isApprox(Eigen::Vector3d(0, 0.6, 0.8)));
    EXPECT_EQ(target.area_m2, 0.0);
  }
}

TEST(TargetsFromPointCloudTest, SameResultForAnyThreadCount) {
  PointCloud cloud;
  for (const Eigen::Vector3d& d : FibonacciSphere(3000)) cloud.positions.push_back(3 * d);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const StatusOr<std::vector<SurfaceTarget>> one =
      TargetsFromPointCloud(cloud, 8, Eigen::Vector3d(0, 0, 10));
  omp_set_num_threads(4);
  const StatusOr<std::vector<SurfaceTarget>> four =
      TargetsFromPointCloud(cloud, 8, Eigen::Vector3d(0, 0, 10));
  omp_set_num_threads(threads);
  ASSERT_TRUE(one.ok() && four.ok());
  ASSERT_EQ(one->size(), four->size());
  for (size_t i = 0; i < one->size(); ++i) {
    EXPECT_EQ((*one)[i].normal, (*four)[i].normal);
    EXPECT_EQ((*one)[i].area_m2, (*four)[i].area_m2);
  }
}

TEST(TargetsFromPointCloudTest, BadInputIsAnError) {
  const PointCloud cloud = PlaneGrid(3);  // 9 points
  StatusOr<std::vector<SurfaceTarget>> targets =
      TargetsFromPointCloud(cloud, 2, Eigen::Vector3d::Zero());
  EXPECT_EQ(targets.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(targets.status().message(), HasSubstr("k = 2 must be >= 3"));

  targets = TargetsFromPointCloud(cloud, 9, Eigen::Vector3d::Zero());
  EXPECT_EQ(targets.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(targets.status().message(),
              HasSubstr("the point cloud has 9 points: a surface's normals and areas are estimated "
                        "from each point's 9 nearest neighbours, so it needs at least 10"));

  targets = TargetsFromPointCloud(cloud, 3,
                                  Eigen::Vector3d(0, std::numeric_limits<double>::quiet_NaN(), 0));
  EXPECT_EQ(targets.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(targets.status().message(), HasSubstr("viewpoint_hint"));

  PointCloud bad = cloud;
  bad.positions[4].x() = std::numeric_limits<double>::infinity();
  targets = TargetsFromPointCloud(bad, 3, Eigen::Vector3d::Zero());
  EXPECT_EQ(targets.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(targets.status().message(), HasSubstr("TargetsFromPointCloud"));

  bad = cloud;
  bad.normals.resize(2);
  targets = TargetsFromPointCloud(bad, 3, Eigen::Vector3d::Zero());
  EXPECT_EQ(targets.status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace scanplan
