#include "scanplan/geometry/mesh_stats.h"

#include <gtest/gtest.h>

#include <cmath>

#include "scanplan/geometry/primitives.h"

namespace scanplan {
namespace {

TEST(ComputeStatisticsTest, KnownValues) {
  const ValueStatistics s = ComputeStatistics({4, 1, 3, 2, 10, 5, 6, 7, 8, 9});
  EXPECT_EQ(s.count, 10u);
  EXPECT_EQ(s.min, 1);
  EXPECT_EQ(s.max, 10);
  EXPECT_DOUBLE_EQ(s.mean, 5.5);
  EXPECT_DOUBLE_EQ(s.median, 5.5);
  EXPECT_EQ(s.p90, 9);  // 9 of 10 values are <= 9
  EXPECT_DOUBLE_EQ(s.stddev, std::sqrt(8.25));
}

TEST(ComputeStatisticsTest, EmptyAndSingle) {
  EXPECT_EQ(ComputeStatistics({}).count, 0u);
  const ValueStatistics s = ComputeStatistics({2.5});
  EXPECT_EQ(s.median, 2.5);
  EXPECT_EQ(s.p90, 2.5);
  EXPECT_EQ(s.stddev, 0.0);
}

TEST(UniqueEdgeLengthsTest, SquareOfTwoTrianglesHasFiveEdges) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  std::vector<double> lengths = UniqueEdgeLengths(mesh);
  std::sort(lengths.begin(), lengths.end());
  ASSERT_EQ(lengths.size(), 5u);  // 4 sides, the shared diagonal once
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(lengths[i], 2.0);
  EXPECT_DOUBLE_EQ(lengths[4], std::sqrt(8.0));
}

}  // namespace
TEST(EdgeBalanceTest, ClosedBoxHasEveryEdgeOnceEachWay) {
  const EdgeBalance balance = ComputeEdgeBalance(MakeBox({0, 0, 0}, {1, 1, 1}));
  EXPECT_TRUE(balance.closed_manifold());
  EXPECT_EQ(balance.directed_edges, 36);  // 12 triangles * 3
  EXPECT_EQ(balance.first_from, -1);
}

TEST(EdgeBalanceTest, MissingTriangleLeavesThreeOpenEdges) {
  TriangleMesh box = MakeBox({0, 0, 0}, {1, 1, 1});
  box.triangles.pop_back();
  const EdgeBalance balance = ComputeEdgeBalance(box);
  EXPECT_FALSE(balance.closed());
  EXPECT_EQ(balance.unbalanced, 3);  // the hole's three edges, each one way only
  EXPECT_EQ(balance.first_back, 0);
}

TEST(EdgeBalanceTest, TwoCoincidentBoxesAreClosedButNotManifold) {
  TriangleMesh two = MakeBox({0, 0, 0}, {1, 1, 1});
  two.Append(MakeBox({0, 0, 0}, {1, 1, 1}));  // separate vertices, same positions: welded
  const EdgeBalance balance = ComputeEdgeBalance(two);
  EXPECT_TRUE(balance.closed());
  EXPECT_FALSE(balance.closed_manifold());
  EXPECT_EQ(balance.repeated, 36);
}

}  // namespace scanplan
