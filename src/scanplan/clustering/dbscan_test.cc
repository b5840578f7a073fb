#include "scanplan/clustering/dbscan.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <vector>

#include "scanplan/util/random.h"

namespace scanplan {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

ClusterPoint At(double x, double y, double z,
                const Eigen::Vector3d& normal = Eigen::Vector3d::UnitZ(), double weight = 1.0) {
  return ClusterPoint{.position = Eigen::Vector3d(x, y, z), .normal = normal, .weight = weight};
}

// Five points within 0.5 m of (x, 0, 0) in the z = 0 plane: centre and the
// four points 0.5 m away along +-x and +-y. All pairwise distances <= 1 m.
void AddBlob(double x, std::vector<ClusterPoint>& points) {
  points.push_back(At(x, 0, 0));
  points.push_back(At(x + 0.5, 0, 0));
  points.push_back(At(x, 0.5, 0));
  points.push_back(At(x - 0.5, 0, 0));
  points.push_back(At(x, -0.5, 0));
}

std::vector<int> Range(int first, int last) {  // [first, last)
  std::vector<int> values(static_cast<size_t>(last - first));
  std::iota(values.begin(), values.end(), first);
  return values;
}

TEST(DbscanOptionsTest, DefaultsAreValid) { EXPECT_TRUE(DbscanOptions{}.Check().ok()); }

TEST(DbscanOptionsTest, EpsilonMustBePositiveAndFinite) {
  for (const double epsilon : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::infinity()}) {
    const Status status = DbscanOptions{.epsilon_m = epsilon}.Check();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << epsilon;
    EXPECT_THAT(status.message(), HasSubstr("DbscanOptions::epsilon_m = ")) << epsilon;
  }
}

TEST(DbscanOptionsTest, MinPointsMustBeAtLeastOne) {
  const Status status = DbscanOptions{.min_points = 0}.Check();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("DbscanOptions::min_points = 0 must be >= 1"));
  EXPECT_TRUE((DbscanOptions{.min_points = 1}.Check().ok()));
}

TEST(DbscanOptionsTest, MaxPointsMustBeZeroOrAtLeastMinPoints) {
  Status status = DbscanOptions{.min_points = 4, .max_points = 3}.Check();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("DbscanOptions::max_points = 3 must be 0 (unlimited)"));
  EXPECT_THAT(status.message(), HasSubstr("DbscanOptions::min_points = 4"));
  status = DbscanOptions{.max_points = -1}.Check();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("DbscanOptions::max_points = -1"));
  EXPECT_TRUE((DbscanOptions{.min_points = 4, .max_points = 0}.Check().ok()));
  EXPECT_TRUE((DbscanOptions{.min_points = 4, .max_points = 4}.Check().ok()));
}

TEST(DbscanOptionsTest, MaxAngleMustBeInZeroTo180) {
  for (const double angle : {0.0, -10.0, 180.5, std::numeric_limits<double>::quiet_NaN()}) {
    const Status status = DbscanOptions{.max_angle_deg = angle}.Check();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << angle;
    EXPECT_THAT(status.message(), HasSubstr("DbscanOptions::max_angle_deg = ")) << angle;
    EXPECT_THAT(status.message(), HasSubstr("(0, 180]")) << angle;
  }
  EXPECT_TRUE((DbscanOptions{.max_angle_deg = 180.0}.Check().ok()));
  EXPECT_TRUE((DbscanOptions{.max_angle_deg = 1e-3}.Check().ok()));
}

TEST(DbscanTest, BadOptionsAreReported) {
  const std::vector<ClusterPoint> points = {At(0, 0, 0)};
  const StatusOr<DbscanResult> result = Dbscan(points, {.epsilon_m = -2.0});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("DbscanOptions::epsilon_m = -2"));
}

TEST(DbscanTest, EmptyInputGivesEmptyResult) {
  const StatusOr<DbscanResult> result = Dbscan({});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->labels.empty());
  EXPECT_TRUE(result->clusters.empty());
  EXPECT_EQ(result->num_noise, 0);
}

TEST(DbscanTest, NonFinitePositionNamesThePoint) {
  std::vector<ClusterPoint> points = {At(0, 0, 0), At(1, 0, 0), At(2, 0, 0)};
  points[2].position.y() = std::numeric_limits<double>::quiet_NaN();
  const StatusOr<DbscanResult> result = Dbscan(points);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("points[2].position"));
  EXPECT_THAT(result.status().message(), HasSubstr("not finite"));
}

TEST(DbscanTest, NonFiniteNormalNamesThePoint) {
  std::vector<ClusterPoint> points = {At(0, 0, 0), At(1, 0, 0)};
  points[1].normal.x() = std::numeric_limits<double>::infinity();
  const StatusOr<DbscanResult> result = Dbscan(points);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("points[1].normal"));
  EXPECT_THAT(result.status().message(), HasSubstr("not finite"));
}

TEST(DbscanTest, ZeroNormalNamesThePoint) {
  const std::vector<ClusterPoint> points = {At(0, 0, 0), At(1, 0, 0, Eigen::Vector3d::Zero())};
  const StatusOr<DbscanResult> result = Dbscan(points);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("points[1].normal = (0, 0, 0) has zero length"));
}

TEST(DbscanTest, BadWeightNamesThePoint) {
  for (const double weight : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    const std::vector<ClusterPoint> points = {At(0, 0, 0, Eigen::Vector3d::UnitZ(), weight)};
    const StatusOr<DbscanResult> result = Dbscan(points);
    ASSERT_FALSE(result.ok()) << weight;
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("points[0].weight"));
    EXPECT_THAT(result.status().message(), HasSubstr("must be finite and > 0"));
  }
}

// Blob B (input 0-4) around x = 10, blob A (input 5-9) around x = 0, and an
// isolated point at x = 5 (input 10). Within a blob every point has the 5
// blob points within 1.5 m, so all are core; the isolated point has only
// itself. A's smallest point (-0.5, 0, 0) comes first in the canonical order,
// so A is cluster 0 although it comes second in the input.
TEST(DbscanTest, TwoBlobsAndAnIsolatedPoint) {
  std::vector<ClusterPoint> points;
  AddBlob(10.0, points);
  AddBlob(0.0, points);
  points.push_back(At(5, 0, 0));
  const StatusOr<DbscanResult> result =
      Dbscan(points, {.epsilon_m = 1.5, .min_points = 4, .max_points = 400, .max_angle_deg = 45});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->clusters.size(), 2u);
  EXPECT_THAT(result->labels, ElementsAre(1, 1, 1, 1, 1, 0, 0, 0, 0, 0, kNoiseLabel));
  EXPECT_EQ(result->num_noise, 1);

  const Cluster& a = result->clusters[0];
  EXPECT_THAT(a.members, ElementsAre(5, 6, 7, 8, 9));
  EXPECT_LT(a.centroid.norm(), 1e-12);
  EXPECT_TRUE(a.mean_normal.isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_DOUBLE_EQ(a.weight, 5.0);
  EXPECT_TRUE(a.bounds.min().isApprox(Eigen::Vector3d(-0.5, -0.5, 0)));
  EXPECT_TRUE(a.bounds.max().isApprox(Eigen::Vector3d(0.5, 0.5, 0)));

  const Cluster& b = result->clusters[1];
  EXPECT_THAT(b.members, ElementsAre(0, 1, 2, 3, 4));
  EXPECT_TRUE(b.centroid.isApprox(Eigen::Vector3d(10, 0, 0), 1e-12));
}

// epsilon 1: the blob at x = 0 is all core (the farthest pair, +-0.5 on one
// axis, is exactly 1 apart: the neighbourhood includes its boundary).
// (1.4, 0, 0) is 0.9 from (0.5, 0, 0) only: not core, but reachable, so a
// border point of the cluster. (-1.4, 0, 0) is as close to (-0.5, 0, 0), but
// its normal is 90 deg off the cluster's (+z), more than 45: noise. (3, 0, 0)
// is 1.6 from the border point and reaches nothing: noise.
TEST(DbscanTest, BorderPointJoinsWhenItsNormalAllows) {
  std::vector<ClusterPoint> points;
  AddBlob(0.0, points);
  points.push_back(At(1.4, 0, 0));                             // 5: border
  points.push_back(At(-1.4, 0, 0, Eigen::Vector3d(1, 0, 0)));  // 6: normal too far off
  points.push_back(At(3, 0, 0));                               // 7: noise
  const StatusOr<DbscanResult> result =
      Dbscan(points, {.epsilon_m = 1.0, .min_points = 4, .max_points = 0, .max_angle_deg = 45});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->clusters.size(), 1u);
  EXPECT_THAT(result->clusters[0].members, ElementsAre(0, 1, 2, 3, 4, 5));
  EXPECT_THAT(result->labels, ElementsAre(0, 0, 0, 0, 0, 0, kNoiseLabel, kNoiseLabel));
  EXPECT_EQ(result->num_noise, 2);
}

// Two points exactly epsilon apart are neighbours (|p - q| <= eps); a hair
// farther, they are not.
TEST(DbscanTest, NeighbourhoodIncludesItsBoundary) {
  const DbscanOptions options = {.epsilon_m = 0.5, .min_points = 2, .max_points = 0};
  StatusOr<DbscanResult> result = Dbscan(std::vector{At(0, 0, 0), At(0.5, 0, 0)}, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->clusters.size(), 1u);
  EXPECT_THAT(result->clusters[0].members, ElementsAre(0, 1));

  result = Dbscan(std::vector{At(0, 0, 0), At(0.5000001, 0, 0)}, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->clusters.empty());
  EXPECT_EQ(result->num_noise, 2);
}

// With MinPoints 1 every point is core: an isolated point is a cluster of one.
TEST(DbscanTest, MinPointsOneMakesEveryPointACluster) {
  const StatusOr<DbscanResult> result =
      Dbscan(std::vector{At(0, 0, 0), At(10, 0, 0)}, {.min_points = 1});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->clusters.size(), 2u);
  EXPECT_THAT(result->clusters[0].members, ElementsAre(0));
  EXPECT_THAT(result->clusters[1].members, ElementsAre(1));
  EXPECT_EQ(result->num_noise, 0);
}

// A wall 0.1 m thick: two 4 x 4 grids (0.3 m spacing) at z = 0 (normal -z)
// and z = 0.1 (normal +z). With epsilon 0.5 each side is connected and every
// point reaches the other side. MaxAngle 180 ignores normals: one cluster.
// MaxAngle 60: the first point in canonical order, (0, 0, 0), starts a
// cluster whose mean normal stays -z, so the +z side (180 deg off) is turned
// away; it forms the second cluster, starting at (0, 0, 0.1).
TEST(DbscanTest, ThinWallSplitsByNormal) {
  std::vector<ClusterPoint> points;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      points.push_back(At(0.3 * i, 0.3 * j, 0.0, Eigen::Vector3d(0, 0, -1)));
      points.push_back(At(0.3 * i, 0.3 * j, 0.1, Eigen::Vector3d(0, 0, 1)));
    }
  }
  std::vector<int> bottom;
  std::vector<int> top;
  for (int k = 0; k < 32; ++k) (k % 2 == 0 ? bottom : top).push_back(k);

  DbscanOptions options = {
      .epsilon_m = 0.5, .min_points = 4, .max_points = 0, .max_angle_deg = 180};
  StatusOr<DbscanResult> result = Dbscan(points, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->clusters.size(), 1u);
  EXPECT_EQ(result->clusters[0].members, Range(0, 32));
  // The opposite normals cancel; the z of the centroid is the mid-plane.
  EXPECT_NEAR(result->clusters[0].centroid.z(), 0.05, 1e-12);

  options.max_angle_deg = 60;
  result = Dbscan(points, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->clusters.size(), 2u);
  EXPECT_EQ(result->clusters[0].members, bottom);
  EXPECT_EQ(result->clusters[1].members, top);
  EXPECT_TRUE(result->clusters[0].mean_normal.isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_TRUE(result->clusters[1].mean_normal.isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_NEAR(result->clusters[0].centroid.x(), 0.45, 1e-12);
  EXPECT_NEAR(result->clusters[0].centroid.y(), 0.45, 1e-12);
  EXPECT_EQ(result->clusters[0].centroid.z(), 0.0);
  EXPECT_NEAR(result->clusters[1].centroid.z(), 0.1, 1e-12);
  EXPECT_EQ(result->num_noise, 0);
}

// 25 points 1 m apart on the x axis, epsilon 1.5: each point's neighbours
// are itself and the points next to it, so with MinPoints 2 all are core and
// plain DBSCAN gives one chain. MaxPoints 10: growth from x = 0 takes 0..9
// and stops; the next free point, 10, takes 10..19; 20..24 are left.
TEST(DbscanTest, MaxPointsCutsAChain) {
  std::vector<ClusterPoint> points;
  points.reserve(25);
  for (int i = 0; i < 25; ++i) points.push_back(At(i, 0, 0));
  DbscanOptions options = {.epsilon_m = 1.5, .min_points = 2, .max_points = 0};
  StatusOr<DbscanResult> result = Dbscan(points, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->clusters.size(), 1u);

  options.max_points = 10;
  result = Dbscan(points, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->clusters.size(), 3u);
  EXPECT_EQ(result->clusters[0].members, Range(0, 10));
  EXPECT_EQ(result->clusters[1].members, Range(10, 20));
  EXPECT_EQ(result->clusters[2].members, Range(20, 25));
  EXPECT_TRUE(result->clusters[0].centroid.isApprox(Eigen::Vector3d(4.5, 0, 0)));
  EXPECT_TRUE(result->clusters[2].centroid.isApprox(Eigen::Vector3d(22, 0, 0)));
  for (const Cluster& cluster : result->clusters) EXPECT_LE(cluster.members.size(), 10u);
  EXPECT_EQ(result->num_noise, 0);
}

// Centroid and mean normal are weighted: (0,0,0) with normal +z, weight 1,
// and (2,0,0) with normal +x, weight 3: centroid (0*1 + 2*3) / 4 = 1.5;
// normal sum (3, 0, 1), normalised (3, 0, 1) / sqrt(10). Normals need not be
// unit: (0, 0, 5) counts as +z.
TEST(DbscanTest, WeightedCentroidAndNormal) {
  const std::vector<ClusterPoint> points = {At(0, 0, 0, Eigen::Vector3d(0, 0, 5), 1.0),
                                            At(2, 0, 0, Eigen::Vector3d(1, 0, 0), 3.0)};
  const StatusOr<DbscanResult> result =
      Dbscan(points, {.epsilon_m = 3, .min_points = 1, .max_points = 0, .max_angle_deg = 180});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->clusters.size(), 1u);
  const Cluster& cluster = result->clusters[0];
  EXPECT_THAT(cluster.members, ElementsAre(0, 1));
  EXPECT_NEAR(cluster.centroid.x(), 1.5, 1e-15);
  EXPECT_EQ(cluster.centroid.y(), 0.0);
  EXPECT_EQ(cluster.centroid.z(), 0.0);
  EXPECT_TRUE(cluster.mean_normal.isApprox(Eigen::Vector3d(3, 0, 1) / std::sqrt(10.0), 1e-15));
  EXPECT_DOUBLE_EQ(cluster.weight, 4.0);
  EXPECT_EQ(cluster.bounds.min(), Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(cluster.bounds.max(), Eigen::Vector3d(2, 0, 0));
}

// The MaxAngle test uses the running mean. Chain along x, 1 m apart, eps 1.5,
// MinPoints 1, MaxAngle 50: normals tilt in the x-z plane by 0, 40, 80 deg.
// Point 1 (40 deg) joins the cluster of point 0 (mean 0 deg). The mean of
// 0 and 40 deg is 20 deg; point 2 (80 deg) is 60 deg off it: turned away,
// and becomes its own cluster. Against point 1 alone (40 deg off) it would
// have joined.
TEST(DbscanTest, MaxAngleComparesWithTheRunningMean) {
  auto tilted = [](double deg) {
    const double rad = deg * std::numbers::pi / 180.0;
    return Eigen::Vector3d(std::sin(rad), 0, std::cos(rad));
  };
  const std::vector<ClusterPoint> points = {At(0, 0, 0, tilted(0)), At(1, 0, 0, tilted(40)),
                                            At(2, 0, 0, tilted(80))};
  const StatusOr<DbscanResult> result =
      Dbscan(points, {.epsilon_m = 1.5, .min_points = 1, .max_points = 0, .max_angle_deg = 50});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->clusters.size(), 2u);
  EXPECT_THAT(result->clusters[0].members, ElementsAre(0, 1));
  EXPECT_THAT(result->clusters[1].members, ElementsAre(2));
  EXPECT_TRUE(result->clusters[0].mean_normal.isApprox(tilted(20), 1e-12));
}

// A scene where MaxPoints and MaxAngle both bite: blobs of jittered points
// with normals spread around a few directions, plus scattered noise.
std::vector<ClusterPoint> RandomScene(uint64_t seed) {
  Random random(seed);
  std::vector<ClusterPoint> points;
  for (int blob = 0; blob < 6; ++blob) {
    const Eigen::Vector3d center(random.Uniform(0, 30), random.Uniform(0, 30),
                                 random.Uniform(0, 10));
    const Eigen::Vector3d axis =
        Eigen::Vector3d(random.Normal(), random.Normal(), random.Normal()).normalized();
    for (int k = 0; k < 60; ++k) {
      const Eigen::Vector3d offset(random.Uniform(-1.5, 1.5), random.Uniform(-1.5, 1.5),
                                   random.Uniform(-0.3, 0.3));
      const Eigen::Vector3d normal =
          (axis + 0.6 * Eigen::Vector3d(random.Normal(), random.Normal(), random.Normal()))
              .normalized();
      points.push_back(
          {.position = center + offset, .normal = normal, .weight = random.Uniform(0.5, 2.0)});
    }
  }
  for (int k = 0; k < 40; ++k) {
    points.push_back(At(random.Uniform(0, 30), random.Uniform(0, 30), random.Uniform(0, 10),
                        Eigen::Vector3d(random.Normal(), random.Normal(), 1.0)));
  }
  return points;
}

TEST(DbscanTest, ResultDoesNotDependOnInputOrder) {
  const std::vector<ClusterPoint> points = RandomScene(7);
  const DbscanOptions options = {
      .epsilon_m = 0.8, .min_points = 4, .max_points = 25, .max_angle_deg = 40};
  const StatusOr<DbscanResult> reference = Dbscan(points, options);
  ASSERT_TRUE(reference.ok()) << reference.status().ToString();
  // The scene must exercise both extensions and noise for the test to mean
  // anything.
  ASSERT_GE(reference->clusters.size(), 6u);
  EXPECT_TRUE(std::any_of(reference->clusters.begin(), reference->clusters.end(),
                          [](const Cluster& c) { return c.members.size() == 25u; }));
  EXPECT_GT(reference->num_noise, 0);
  const StatusOr<DbscanResult> unlimited =
      Dbscan(points, {.epsilon_m = 0.8, .min_points = 4, .max_points = 0, .max_angle_deg = 180});
  ASSERT_TRUE(unlimited.ok());
  EXPECT_LT(unlimited->clusters.size(), reference->clusters.size());

  Random random(11);
  for (int trial = 0; trial < 5; ++trial) {
    // permuted[k] = points[from[k]].
    std::vector<int> from(points.size());
    std::iota(from.begin(), from.end(), 0);
    for (size_t k = from.size() - 1; k > 0; --k) {
      std::swap(from[k], from[random.UniformInt(k + 1)]);
    }
    std::vector<ClusterPoint> permuted;
    permuted.reserve(from.size());
    for (const int index : from) permuted.push_back(points[static_cast<size_t>(index)]);

    const StatusOr<DbscanResult> result = Dbscan(permuted, options);
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    ASSERT_EQ(result->clusters.size(), reference->clusters.size()) << "trial " << trial;
    EXPECT_EQ(result->num_noise, reference->num_noise);
    for (size_t c = 0; c < result->clusters.size(); ++c) {
      const Cluster& got = result->clusters[c];
      const Cluster& want = reference->clusters[c];
      std::vector<int> original;
      for (const int member : got.members) original.push_back(from[static_cast<size_t>(member)]);
      std::sort(original.begin(), original.end());
      EXPECT_EQ(original, want.members) << "trial " << trial << " cluster " << c;
      // Bit-identical: sums run in the canonical order.
      EXPECT_EQ(got.centroid, want.centroid) << "trial " << trial << " cluster " << c;
      EXPECT_EQ(got.mean_normal, want.mean_normal) << "trial " << trial << " cluster " << c;
      EXPECT_EQ(got.weight, want.weight);
    }
    for (size_t k = 0; k < permuted.size(); ++k) {
      EXPECT_EQ(result->labels[k], reference->labels[static_cast<size_t>(from[k])]);
    }
  }
}

// Exact duplicates are interchangeable: reversing the input swaps which copy
// is which, but the clusters, as sets of point values, stay the same.
TEST(DbscanTest, DuplicatesAreInterchangeable) {
  std::vector<ClusterPoint> points;
  for (int i = 0; i < 6; ++i) {
    points.push_back(At(i, 0, 0));
    points.push_back(At(i, 0, 0));
  }
  const DbscanOptions options = {
      .epsilon_m = 1.0, .min_points = 2, .max_points = 5, .max_angle_deg = 45};
  const StatusOr<DbscanResult> forward = Dbscan(points, options);
  std::vector<ClusterPoint> reversed(points.rbegin(), points.rend());
  const StatusOr<DbscanResult> backward = Dbscan(reversed, options);
  ASSERT_TRUE(forward.ok() && backward.ok());
  ASSERT_EQ(forward->clusters.size(), backward->clusters.size());
  auto xs = [](const std::vector<ClusterPoint>& input, const Cluster& cluster) {
    std::vector<double> values;
    for (const int member : cluster.members) {
      values.push_back(input[static_cast<size_t>(member)].position.x());
    }
    std::sort(values.begin(), values.end());
    return values;
  };
  // Canonical order: x = 0, 0, 1, 1, 2, ...; growth from the first 0 takes
  // both 0s, both 1s and one 2 (5 points), then the other 2, both 3s, both
  // 4s; then both 5s.
  ASSERT_EQ(forward->clusters.size(), 3u);
  EXPECT_THAT(xs(points, forward->clusters[0]), ElementsAre(0, 0, 1, 1, 2));
  EXPECT_THAT(xs(points, forward->clusters[1]), ElementsAre(2, 3, 3, 4, 4));
  EXPECT_THAT(xs(points, forward->clusters[2]), ElementsAre(5, 5));
  for (size_t c = 0; c < forward->clusters.size(); ++c) {
    EXPECT_EQ(xs(points, forward->clusters[c]), xs(reversed, backward->clusters[c]));
  }
}

}  // namespace
}  // namespace scanplan
