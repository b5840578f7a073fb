#include "scanplan/analysis/orient_normals.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "scanplan/geometry/fibonacci.h"
#include "scanplan/util/random.h"

namespace scanplan {
namespace {

using ::testing::HasSubstr;

// A closed sphere of radius 5 around (1, 2, 3), its normals radial but of
// random sign: what a principal axis gives.
std::vector<SurfaceTarget> SphereWithRandomSigns(int n) {
  Random random(7);
  std::vector<SurfaceTarget> targets;
  const Eigen::Vector3d centre(1, 2, 3);
  for (const Eigen::Vector3d& d : FibonacciSphere(n)) {
    const double sign = random.Uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0;
    targets.push_back({.position = centre + 5.0 * d, .normal = sign * d, .area_m2 = 0.1});
  }
  return targets;
}

TEST(OrientNormalsTest, AClosedSphereFacesOutwardEverywhere) {
  std::vector<SurfaceTarget> targets = SphereWithRandomSigns(800);
  int inward = 0;
  for (const SurfaceTarget& t : targets)
    inward += t.normal.dot(t.position - Eigen::Vector3d(1, 2, 3)) < 0;
  ASSERT_GT(inward, 300);  // about half start inward
  const StatusOr<OrientNormalsResult> result = OrientNormalsByPropagation(targets, 10);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->unoriented, 0);
  EXPECT_EQ(result->flipped, inward);
  for (const SurfaceTarget& t : targets) {
    EXPECT_GT(t.normal.dot(t.position - Eigen::Vector3d(1, 2, 3)), 0.0);
    EXPECT_NEAR(t.normal.norm(), 1.0, 1e-9);
  }
}

TEST(OrientNormalsTest, TooFewPointsAreLeftAndBadKIsNamed) {
  std::vector<SurfaceTarget> targets = SphereWithRandomSigns(5);
  const std::vector<SurfaceTarget> before = targets;
  const StatusOr<OrientNormalsResult> few = OrientNormalsByPropagation(targets, 10);
  ASSERT_TRUE(few.ok());
  EXPECT_EQ(few->unoriented, 5);
  for (size_t i = 0; i < targets.size(); ++i) EXPECT_EQ(targets[i].normal, before[i].normal);
  const StatusOr<OrientNormalsResult> bad = OrientNormalsByPropagation(targets, 1);
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), HasSubstr("k = 1"));
}

}  // namespace
}  // namespace scanplan
