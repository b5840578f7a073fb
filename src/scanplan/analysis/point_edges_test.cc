#include "scanplan/analysis/point_edges.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace scanplan {
namespace {

using ::testing::HasSubstr;

// Points o + i s u + j s v, i, j in [0, n], row by row (j outer).
std::vector<Eigen::Vector3d> Grid(const Eigen::Vector3d& o, const Eigen::Vector3d& u,
                                  const Eigen::Vector3d& v, double s, int n) {
  std::vector<Eigen::Vector3d> points;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) points.push_back(o + i * s * u + j * s * v);
  }
  return points;
}

TEST(PointEdgesTest, TheBorderOfAnEvenGridPointsOutwardAndItsInsideIsNoEdge) {
  // 17 x 17 points 0.25 m apart on z = 0. On a border row the 12 nearest
  // neighbours lie on one side: their centroid is 11/12 of a spacing inland,
  // 0.53 times their mean distance (1.73 spacings). One row in, one of the
  // 12 is missing and the centroid moves at most 4/12 spacing: 0.23.
  const int n = 16;
  const std::vector<Eigen::Vector3d> points =
      Grid(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 0.25, n);
  const StatusOr<PointEdges> found = FindPointEdges(points);
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  EXPECT_TRUE(found->tops.empty());  // flat
  const std::vector<PointEdge>& edges = found->edges;
  EXPECT_EQ(edges.size(), 4u * n);  // the 64 border points, corners once
  for (const PointEdge& edge : edges) {
    const Eigen::Vector3d& p = points[edge.index];
    const bool east = p.x() == 4.0, west = p.x() == 0.0;
    const bool north = p.y() == 4.0, south = p.y() == 0.0;
    ASSERT_TRUE(east || west || north || south) << p.transpose();
    EXPECT_NEAR(edge.outward.norm(), 1.0, 1e-12);
    EXPECT_NEAR(edge.outward.z(), 0.0, 1e-9);  // in the plane
    const Eigen::Vector3d expected = Eigen::Vector3d((east ? 1.0 : 0.0) - (west ? 1.0 : 0.0),
                                                     (north ? 1.0 : 0.0) - (south ? 1.0 : 0.0), 0.0)
                                         .normalized();
    // Straight edges point straight out, corners about diagonally; the
    // points beside a corner lean towards it (22 degrees: 0.93).
    const bool corner = (east || west) && (north || south);
    const bool beside_corner = (std::min(p.x(), 4.0 - p.x()) == 0.25 && (north || south)) ||
                               (std::min(p.y(), 4.0 - p.y()) == 0.25 && (east || west));
    EXPECT_GT(edge.outward.dot(expected), corner          ? 0.95
                                          : beside_corner ? 0.92
                                                          : 0.999)
        << p.transpose() << " -> " << edge.outward.transpose();
  }
}

TEST(PointEdgesTest, AWallsTopRowGoesOnUpward) {
  // A wall in the plane x = 2, 4 m high: the surface past its top row goes
  // on up, past its ends sideways.
  const std::vector<Eigen::Vector3d> points =
      Grid(Eigen::Vector3d(2, 0, 0), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), 0.25, 16);
  const StatusOr<PointEdges> found = FindPointEdges(points);
  ASSERT_TRUE(found.ok());
  // The tops: the top row, whose neighbours all lie at or below it.
  ASSERT_EQ(found->tops.size(), 17u);
  for (const size_t i : found->tops) EXPECT_EQ(points[i].z(), 4.0);
  int top = 0;
  for (const PointEdge& edge : found->edges) {
    const Eigen::Vector3d& p = points[edge.index];
    EXPECT_NEAR(edge.outward.x(), 0.0, 1e-9);
    if (p.z() == 4.0 && p.y() > 0.25 && p.y() < 3.75) {
      ++top;
      EXPECT_GT(edge.outward.z(), 0.999);
    }
  }
  EXPECT_EQ(top, 13);  // the top row but its ends and the points beside them
}

TEST(PointEdgesTest, IsolatedPointsAndFarNeighboursAreNotJudged) {
  // Seven points 3 m apart: none has a neighbour within 2 m.
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 7; ++i) points.emplace_back(3.0 * i, 0, 0);
  const StatusOr<PointEdges> spread = FindPointEdges(points);
  ASSERT_TRUE(spread.ok());
  EXPECT_TRUE(spread->edges.empty());
  EXPECT_TRUE(spread->tops.empty());
  // With neighbours counted to 20 m, the row's ends are edges pointing out
  // along it (its tangent plane holds the line).
  const StatusOr<PointEdges> far =
      FindPointEdges(points, {.neighbours = 6, .max_neighbour_distance_m = 20.0});
  ASSERT_TRUE(far.ok());
  ASSERT_GE(far->edges.size(), 2u);
  EXPECT_EQ(far->edges.front().index, 0u);
  EXPECT_LT(far->edges.front().outward.x(), -0.999);
  EXPECT_EQ(far->edges.back().index, 6u);
  EXPECT_GT(far->edges.back().outward.x(), 0.999);
  EXPECT_TRUE(far->tops.empty());
  EXPECT_TRUE(FindPointEdges(std::vector<Eigen::Vector3d>{}).ok());
}

TEST(PointEdgesTest, BadInputIsNamed) {
  const std::vector<Eigen::Vector3d> points = {
      {0, 0, 0}, {1, 0, 0}, {0, std::numeric_limits<double>::quiet_NaN(), 0}};
  const StatusOr<PointEdges> nan = FindPointEdges(points);
  ASSERT_FALSE(nan.ok());
  EXPECT_THAT(nan.status().message(), HasSubstr("point 2 is not finite"));
  EXPECT_THAT(FindPointEdges({}, {.neighbours = 2}).status().message(),
              HasSubstr("PointEdgeOptions::neighbours = 2"));
  EXPECT_THAT(FindPointEdges({}, {.min_neighbours = 13}).status().message(),
              HasSubstr("PointEdgeOptions::min_neighbours = 13"));
  EXPECT_THAT(FindPointEdges({}, {.max_neighbour_distance_m = 0.0}).status().message(),
              HasSubstr("PointEdgeOptions::max_neighbour_distance_m = 0"));
  EXPECT_THAT(FindPointEdges({}, {.min_shift = 1.0}).status().message(),
              HasSubstr("PointEdgeOptions::min_shift = 1"));
}

}  // namespace
}  // namespace scanplan
