#include "scanplan/analysis/simplify.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "scanplan/geometry/mesh_stats.h"
#include "scanplan/geometry/primitives.h"

namespace scanplan {
namespace {

using ::testing::HasSubstr;

double SignedVolume(const TriangleMesh& mesh) {
  double volume = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    volume += mesh.positions[t[0]].dot(mesh.positions[t[1]].cross(mesh.positions[t[2]])) / 6.0;
  }
  return volume;
}

TEST(SimplifyOptionsTest, DefaultsAreValid) { EXPECT_TRUE(SimplifyOptions{}.Check().ok()); }

TEST(SimplifyOptionsTest, TooFewTrianglesIsNamed) {
  const Status status = SimplifyOptions{.max_triangles = 3}.Check();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("SimplifyOptions::max_triangles = 3"));
}

TEST(SimplifyMeshTest, FineSphereBecomesACoarseClosedSphere) {
  // 2 x 64 x 63 = 8064 triangles on a unit sphere, volume 4/3 pi = 4.19.
  const TriangleMesh sphere =
      MakeLatLongSphere(Eigen::Vector3d::Zero(), 64, 64, [](double, double) { return 1.0; });
  ASSERT_EQ(sphere.num_triangles(), 8064u);
  const StatusOr<TriangleMesh> coarse = SimplifyMesh(sphere, {.max_triangles = 500});
  ASSERT_TRUE(coarse.ok()) << coarse.status().ToString();
  EXPECT_LE(coarse->num_triangles(), 500u);
  EXPECT_GE(coarse->num_triangles(), 400u);
  // Still closed (every directed edge has its twin) and oriented outwards,
  // with about the same volume; vertices stay near the unit sphere.
  const EdgeBalance balance = ComputeEdgeBalance(*coarse);
  EXPECT_TRUE(balance.closed());
  EXPECT_EQ(balance.repeated, 0);
  EXPECT_NEAR(SignedVolume(*coarse), 4.0 / 3.0 * std::numbers::pi, 0.1);
  for (const Eigen::Vector3d& p : coarse->positions) EXPECT_NEAR(p.norm(), 1.0, 0.05);
  // The same input gives the same mesh.
  const StatusOr<TriangleMesh> again = SimplifyMesh(sphere, {.max_triangles = 500});
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->positions, coarse->positions);
  EXPECT_EQ(again->triangles, coarse->triangles);
}

TEST(SimplifyMeshTest, InsideOutInputStaysInsideOut) {
  TriangleMesh box = MakeBox(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1));
  for (Eigen::Vector3i& t : box.triangles) std::swap(t[1], t[2]);
  const StatusOr<TriangleMesh> same = SimplifyMesh(box, {.max_triangles = 100});
  ASSERT_TRUE(same.ok()) << same.status().ToString();
  EXPECT_EQ(same->num_triangles(), 12u);
  EXPECT_NEAR(SignedVolume(*same), -8.0, 1e-9);
}

TEST(SimplifyMeshTest, EmptyMeshIsAnError) {
  const StatusOr<TriangleMesh> result = SimplifyMesh(TriangleMesh{}, {});
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("no triangles"));
}

}  // namespace
}  // namespace scanplan
