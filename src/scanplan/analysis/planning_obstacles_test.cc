#include "scanplan/analysis/planning_obstacles.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "scanplan/geometry/primitives.h"
#include "scanplan/geometry/raycaster.h"

namespace scanplan {
namespace {

TEST(PlanningObstaclesTest, FlightsKeepTheClearanceFromTheMeshAndMoreFromThePoints) {
  // The preview: the 10 m cube. The points: one 5 m above its top, at
  // (5, 5, 15), which the cube's triangles do not hold; one in the take-off
  // column over (30, 5, 0).
  const TriangleMesh preview = MakeBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 10, 10));
  const std::vector<Eigen::Vector3d> model = {{5, 5, 15}, {31, 5, 8}};
  const TriangleMesh without = PlanningObstacles(preview, model, {.point_margin_m = 0.0});
  EXPECT_EQ(without.triangles, preview.triangles);
  EXPECT_EQ(without.positions, preview.positions);
  // An octahedron (8 triangles) for each point.
  const TriangleMesh with = PlanningObstacles(preview, model, {.point_margin_m = 0.5});
  ASSERT_TRUE(with.Validate().ok());
  EXPECT_EQ(with.num_triangles(), preview.num_triangles() + 2 * 8);
  // The column over (30, 5, 0), 1.5 m wide: the second point (1 m off it) is left
  // out; with a 0.9 m column it stays.
  const PlanningObstacleOptions column{
      .point_margin_m = 0.5, .clear_column = Eigen::Vector3d(30, 5, 0), .column_radius_m = 1.5};
  EXPECT_EQ(PlanningObstacles(preview, model, column).num_triangles(), preview.num_triangles() + 8);
  PlanningObstacleOptions narrow = column;
  narrow.column_radius_m = 0.9;
  EXPECT_EQ(PlanningObstacles(preview, model, narrow).num_triangles(),
            preview.num_triangles() + 2 * 8);
  // A horizontal segment 2.3 m from point 7 (and 7.3 m from the cube)
  // keeps r = 2 from the mesh alone, not from the point grown by 0.5; one
  // 2.5 m + 0.5 sqrt 3 (the octahedron's vertex) away keeps it from both.
  const StatusOr<std::unique_ptr<RayCaster>> bare = RayCaster::Build(without);
  const StatusOr<std::unique_ptr<RayCaster>> grown = RayCaster::Build(with);
  ASSERT_TRUE(bare.ok() && grown.ok());
  const Eigen::Vector3d a(-5, 5, 17.3);
  const Eigen::Vector3d b(15, 5, 17.3);
  EXPECT_TRUE((*bare)->SegmentKeepsClearance(a, b, 2.0));
  EXPECT_FALSE((*grown)->SegmentKeepsClearance(a, b, 2.0));
  const Eigen::Vector3d up(0, 0, 2.0 + 0.5 * std::sqrt(3.0) - 2.3 + 1e-6);
  EXPECT_TRUE((*grown)->SegmentKeepsClearance(a + up, b + up, 2.0));
  // The cube still counts: 1.9 m above its top is too close.
  EXPECT_FALSE((*grown)->SegmentKeepsClearance({-5, 2, 11.9}, {15, 2, 11.9}, 2.0));
}

TEST(PlanningObstaclesTest, TheMarginGoesOnPastTheEdgesAndOverTheTopsOfThePoints) {
  // A wall of points in the plane x = 0, 4 m by 4 m, 0.25 m apart;
  // the preview (a box far off) lacks it. Its 64 border points are edges
  // and its top row's 17 are tops (analysis/point_edges.h).
  const TriangleMesh preview = MakeBox(Eigen::Vector3d(20, 20, 0), Eigen::Vector3d(21, 21, 1));
  std::vector<Eigen::Vector3d> model;
  for (int j = 0; j <= 16; ++j) {
    for (int i = 0; i <= 16; ++i) model.emplace_back(0, 0.25 * i, 0.25 * j);
  }
  const TriangleMesh bare = PlanningObstacles(
      preview, model, {.point_margin_m = 0.5, .edge_extension_m = 0.0, .rise_m = 0.0});
  const TriangleMesh past = PlanningObstacles(
      preview, model, {.point_margin_m = 0.5, .edge_extension_m = 1.5, .rise_m = 0.0});
  const TriangleMesh over = PlanningObstacles(
      preview, model, {.point_margin_m = 0.5, .edge_extension_m = 0.0, .rise_m = 1.5});
  const TriangleMesh both = PlanningObstacles(preview, model, {.point_margin_m = 0.5});
  EXPECT_EQ(bare.num_triangles(), preview.num_triangles() + 289 * 8);
  // 1.5 m past each edge point, one octahedron every 0.5 m: 3 each.
  EXPECT_EQ(past.num_triangles(), preview.num_triangles() + (289 + 64 * 3) * 8);
  // A 1 cm margin: 8 octahedra per edge point, not 150.
  EXPECT_EQ(
      PlanningObstacles(preview, model, {.point_margin_m = 0.01, .rise_m = 0.0}).num_triangles(),
      preview.num_triangles() + (289 + 64 * 8) * 8);
  // A risen octahedron has 16 triangles.
  EXPECT_EQ(over.num_triangles(), preview.num_triangles() + 272 * 8 + 17 * 16);
  EXPECT_EQ(both.num_triangles(), preview.num_triangles() + (272 + 64 * 3) * 8 + 17 * 16);
  std::vector<std::unique_ptr<RayCaster>> casters;
  for (const TriangleMesh* mesh : {&bare, &past, &over, &both}) {
    StatusOr<std::unique_ptr<RayCaster>> caster = RayCaster::Build(*mesh);
    ASSERT_TRUE(caster.ok()) << caster.status().ToString();
    casters.push_back(std::move(*caster));
  }
  // 3 m over the top row: 2.13 m from its octahedra (their top vertices
  // 0.87 m up), 0.63 m from the ones 1.5 m further up, either way.
  const Eigen::Vector3d a(0, 1, 7), b(0, 3, 7);
  EXPECT_TRUE(casters[0]->SegmentKeepsClearance(a, b, 2.0));
  for (int k = 1; k < 4; ++k) EXPECT_FALSE(casters[k]->SegmentKeepsClearance(a, b, 2.0)) << k;
  // Beside the wall's middle nothing changes: 2.9 m from the points, 2.03 m
  // from their octahedra.
  const Eigen::Vector3d c(2.9, 0.5, 2), d(2.9, 3.5, 2);
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(casters[k]->SegmentKeepsClearance(c, d, 2.0)) << k;
    EXPECT_FALSE(casters[k]->SegmentKeepsClearance(c, d, 2.1)) << k;
  }
}

}  // namespace
}  // namespace scanplan
