#include "scanplan/geometry/polygon.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "scanplan/geometry/primitives.h"

namespace scanplan {
namespace {

using ::testing::HasSubstr;

// An L: the 4 x 4 square minus its top-right 2 x 2 quarter (area 12).
//
//   (0,4)+---+(2,4)
//        |   |
//        |   +-----+(4,2)
//        |         |
//   (0,0)+---------+(4,0)
Polygon2d LShape() {
  return Polygon2d{.vertices = {{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, 4}, {0, 4}}};
}

TEST(PolygonTest, AreaOrientationAndCentroid) {
  const Polygon2d square = Polygon2d::Rectangle(0, 0, 2, 3);
  EXPECT_DOUBLE_EQ(SignedArea(square), 6.0);
  EXPECT_EQ(PolygonOrientation(square), Orientation::kCounterClockwise);
  EXPECT_TRUE(Centroid(square).isApprox(Eigen::Vector2d(1.0, 1.5)));

  Polygon2d clockwise = square;
  std::reverse(clockwise.vertices.begin(), clockwise.vertices.end());
  EXPECT_DOUBLE_EQ(SignedArea(clockwise), -6.0);
  EXPECT_EQ(PolygonOrientation(clockwise), Orientation::kClockwise);
  EXPECT_TRUE(Centroid(clockwise).isApprox(Eigen::Vector2d(1.0, 1.5)));

  // L: 4x2 bottom (centroid (2, 1)) + 2x2 top-left (centroid (1, 3)):
  // (8 * (2, 1) + 4 * (1, 3)) / 12 = (5/3, 5/3).
  EXPECT_DOUBLE_EQ(SignedArea(LShape()), 12.0);
  EXPECT_TRUE(Centroid(LShape()).isApprox(Eigen::Vector2d(5.0 / 3.0, 5.0 / 3.0)));

  EXPECT_EQ(SignedArea(Polygon2d{.vertices = {{0, 0}, {1, 1}}}), 0.0);
  EXPECT_EQ(PolygonOrientation(Polygon2d{.vertices = {{0, 0}, {1, 1}, {2, 2}}}),
            Orientation::kDegenerate);
  EXPECT_TRUE(Centroid(Polygon2d{}).isZero());
  // Far from the origin the shoelace sum stays exact for this square.
  EXPECT_DOUBLE_EQ(SignedArea(Polygon2d::Rectangle(1e6, 1e6, 1e6 + 2, 1e6 + 3)), 6.0);
}

TEST(PolygonTest, DistanceToPolygon) {
  // The 10 x 4 rectangle: 0 inside; 3 m beyond the right edge; 5 m from the
  // corner (10, 4) along a 3-4-5 diagonal.
  const Polygon2d rect = Polygon2d::Rectangle(0, 0, 10, 4);
  EXPECT_EQ(DistanceToPolygon(rect, Eigen::Vector2d(5, 2)), 0.0);
  EXPECT_NEAR(DistanceToPolygon(rect, Eigen::Vector2d(13, 2)), 3.0, 1e-12);
  EXPECT_NEAR(DistanceToPolygon(rect, Eigen::Vector2d(13, 8)), 5.0, 1e-12);
  EXPECT_NEAR(DistanceToPolygon(rect, Eigen::Vector2d(5, -1.5)), 1.5, 1e-12);
  EXPECT_TRUE(std::isinf(DistanceToPolygon(Polygon2d{}, Eigen::Vector2d(0, 0))));
}

TEST(PolygonTest, BoundingBoxAndContains) {
  const Eigen::AlignedBox2d box = BoundingBox(LShape());
  EXPECT_EQ(box.min(), Eigen::Vector2d(0, 0));
  EXPECT_EQ(box.max(), Eigen::Vector2d(4, 4));
  EXPECT_TRUE(BoundingBox(Polygon2d{}).isEmpty());

  EXPECT_TRUE(Contains(LShape(), {1, 1}));
  EXPECT_TRUE(Contains(LShape(), {1, 3}));
  EXPECT_TRUE(Contains(LShape(), {3, 1}));
  EXPECT_FALSE(Contains(LShape(), {3, 3}));  // the missing quarter
  EXPECT_FALSE(Contains(LShape(), {5, 1}));
  EXPECT_FALSE(Contains(LShape(), {-1, 1}));
  EXPECT_FALSE(Contains(Polygon2d{.vertices = {{0, 0}, {1, 0}}}, {0.5, 0}));
}

TEST(PolygonTest, SelfIntersection) {
  EXPECT_TRUE(IsSimple(LShape()));
  EXPECT_TRUE(IsSimple(Polygon2d::Rectangle(0, 0, 1, 1)));
  // Bow-tie: edges 0 (0,0)->(2,2) and 2 (2,0)->(0,2) cross at (1, 1).
  const Polygon2d bow_tie{.vertices = {{0, 0}, {2, 2}, {2, 0}, {0, 2}}};
  const auto crossing = FindSelfIntersection(bow_tie);
  ASSERT_TRUE(crossing.has_value());
  EXPECT_EQ(crossing->first, 0);
  EXPECT_EQ(crossing->second, 2);
  EXPECT_DOUBLE_EQ(SignedArea(bow_tie), 0.0);  // the two lobes cancel
  // Vertex 3 (2, 0) touches the non-adjacent edge 0 (0,0)->(4,0).
  const Polygon2d touching{.vertices = {{0, 0}, {4, 0}, {4, 4}, {2, 0}, {0, 4}}};
  EXPECT_FALSE(IsSimple(touching));
  // A spike: edge 1 goes out and edge 2 comes straight back.
  const Polygon2d spike{.vertices = {{0, 0}, {2, 0}, {3, 0}, {2, 0.0}, {2, 2}}};
  EXPECT_FALSE(IsSimple(spike));
  // Collinear vertices on a straight edge are fine.
  EXPECT_TRUE(IsSimple(Polygon2d{.vertices = {{0, 0}, {1, 0}, {2, 0}, {2, 2}}}));
}

TEST(PolygonTest, ValidateRoiAcceptsGoodPolygons) {
  EXPECT_TRUE(ValidateRoi(LShape()).ok());
  Polygon2d clockwise = LShape();
  std::reverse(clockwise.vertices.begin(), clockwise.vertices.end());
  EXPECT_TRUE(ValidateRoi(clockwise).ok());
  EXPECT_TRUE(ValidateRoi(Polygon2d{.vertices = {{0, 0}, {1, 0}, {0, 1}}}).ok());
}

TEST(PolygonTest, ValidateRoiRejectsBadPolygons) {
  struct Case {
    Polygon2d roi;
    std::string message;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Case> cases = {
      {Polygon2d{}, "ROI has 0 vertices; a polygon needs at least 3"},
      {Polygon2d{.vertices = {{0, 0}, {1, 0}}}, "ROI has 2 vertices"},
      {Polygon2d{.vertices = {{0, 0}, {1, 0}, {nan, 1}}}, "ROI vertex 2 (nan, 1) is not finite"},
      {Polygon2d{.vertices = {{0, 0}, {1, 0}, {1, 0}, {0, 1}}},
       "ROI vertices 1 and 2 are the same point (1, 0)"},
      {Polygon2d{.vertices = {{0, 0}, {1, 0}, {0, 1}, {0, 0}}},
       "do not repeat the first vertex at the end"},
      // Vertex 1 (2, 0): the edge from (0, 0) goes out and comes back to (1, 0).
      {Polygon2d{.vertices = {{0, 0}, {2, 0}, {1, 0}, {1, 1}}},
       "ROI vertex 1 (2, 0) is a degenerate spike"},
      {Polygon2d{.vertices = {{0, 0}, {1, 1}, {2, 2}}},
       "ROI has zero area (all vertices on one line)"},
      {Polygon2d{.vertices = {{0, 0}, {1, 1}, {3, 3}, {2, 2}}}, "ROI has zero area"},
      {Polygon2d{.vertices = {{0, 0}, {2, 2}, {2, 0}, {0, 2}}},
       "ROI edges 0 (vertex 0 -> 1) and 2 (vertex 2 -> 3) intersect"},
  };
  for (const Case& c : cases) {
    const Status status = ValidateRoi(c.roi);
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << c.message;
    EXPECT_THAT(status.message(), HasSubstr(c.message));
  }
}

TEST(PolygonTest, ConvexHull) {
  const Polygon2d hull = ConvexHull(LShape());
  // The L's hull drops the reflex vertex (2, 2): (0,0) (4,0) (4,2) (2,4) (0,4).
  ASSERT_EQ(hull.size(), 5u);
  EXPECT_EQ(hull.vertices[0], Eigen::Vector2d(0, 0));
  EXPECT_EQ(hull.vertices[1], Eigen::Vector2d(4, 0));
  EXPECT_EQ(hull.vertices[2], Eigen::Vector2d(4, 2));
  EXPECT_EQ(hull.vertices[3], Eigen::Vector2d(2, 4));
  EXPECT_EQ(hull.vertices[4], Eigen::Vector2d(0, 4));
  EXPECT_DOUBLE_EQ(SignedArea(hull), 14.0);
  // Collinear points on an edge are dropped.
  EXPECT_EQ(ConvexHull(Polygon2d{.vertices = {{0, 0}, {1, 0}, {2, 0}, {2, 2}}}).size(), 3u);
  EXPECT_EQ(ConvexHull(Polygon2d{.vertices = {{1, 1}, {1, 1}}}).size(), 1u);
}

TEST(PolygonTest, ClipLineConvex) {
  const Polygon2d square = Polygon2d::Rectangle(0, 0, 4, 4);
  // y = 1 along +x: inside for x in [0, 4].
  auto intervals = ClipLine(square, {0, 1}, {1, 0});
  ASSERT_EQ(intervals.size(), 1u);
  EXPECT_DOUBLE_EQ(intervals[0].t_begin, 0.0);
  EXPECT_DOUBLE_EQ(intervals[0].t_end, 4.0);
  // A non-unit direction scales t; the origin shifts it.
  intervals = ClipLine(square, {10, 1}, {-2, 0});
  ASSERT_EQ(intervals.size(), 1u);
  EXPECT_DOUBLE_EQ(intervals[0].t_begin, 3.0);
  EXPECT_DOUBLE_EQ(intervals[0].t_end, 5.0);
  // Diagonal through two corners: t in [0, 1] for direction (4, 4).
  intervals = ClipLine(square, {0, 0}, {4, 4});
  ASSERT_EQ(intervals.size(), 1u);
  EXPECT_NEAR(intervals[0].t_begin, 0.0, 1e-12);
  EXPECT_NEAR(intervals[0].t_end, 1.0, 1e-12);
  // Outside.
  EXPECT_TRUE(ClipLine(square, {0, 5}, {1, 0}).empty());
  // Along the bottom edge: the polygon is to the left of +x, so the edge
  // counts; along -x it is to the right, so it does not.
  intervals = ClipLine(square, {0, 0}, {1, 0});
  ASSERT_EQ(intervals.size(), 1u);
  EXPECT_DOUBLE_EQ(intervals[0].t_begin, 0.0);
  EXPECT_DOUBLE_EQ(intervals[0].t_end, 4.0);
  EXPECT_TRUE(ClipLine(square, {0, 0}, {-1, 0}).empty());
  EXPECT_TRUE(ClipLine(Polygon2d{.vertices = {{0, 0}, {1, 0}}}, {0, 0}, {1, 0}).empty());
}

TEST(PolygonTest, ClipLineConcaveGivesPieces) {
  // y = 3 crosses only the left arm: x in [0, 2].
  auto intervals = ClipLine(LShape(), {0, 3}, {1, 0});
  ASSERT_EQ(intervals.size(), 1u);
  EXPECT_DOUBLE_EQ(intervals[0].t_end, 2.0);
  // A U: x = 1 and x = 3 arms above y = 1; y = 2 meets both arms.
  //   +-+ +-+
  //   | | | |
  //   | +-+ |
  //   +-----+
  const Polygon2d u_shape{
      .vertices = {{0, 0}, {4, 0}, {4, 4}, {3, 4}, {3, 1}, {1, 1}, {1, 4}, {0, 4}}};
  ASSERT_TRUE(ValidateRoi(u_shape).ok());
  intervals = ClipLine(u_shape, {-1, 2}, {1, 0});
  ASSERT_EQ(intervals.size(), 2u);
  EXPECT_DOUBLE_EQ(intervals[0].t_begin, 1.0);
  EXPECT_DOUBLE_EQ(intervals[0].t_end, 2.0);
  EXPECT_DOUBLE_EQ(intervals[1].t_begin, 4.0);
  EXPECT_DOUBLE_EQ(intervals[1].t_end, 5.0);
  // Through the reflex vertices' line y = 1 from the inside side: the line
  // nudged up meets both arms; nudged down (direction -x) the full width.
  EXPECT_EQ(ClipLine(u_shape, {-1, 1}, {1, 0}).size(), 2u);
  intervals = ClipLine(u_shape, {5, 1}, {-1, 0});
  ASSERT_EQ(intervals.size(), 1u);
  EXPECT_DOUBLE_EQ(intervals[0].t_begin, 1.0);
  EXPECT_DOUBLE_EQ(intervals[0].t_end, 5.0);
}

TEST(PolygonTest, MergeIntervals) {
  const auto merged = MergeIntervals({{.t_begin = 5, .t_end = 6},
                                      {.t_begin = 0, .t_end = 2},
                                      {.t_begin = 1, .t_end = 3},
                                      {.t_begin = 3, .t_end = 4}});
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_EQ(merged[0].t_begin, 0);
  EXPECT_EQ(merged[0].t_end, 4);
  EXPECT_EQ(merged[1].t_begin, 5);
  EXPECT_EQ(MergeIntervals({{.t_begin = 0, .t_end = 1}, {.t_begin = 2, .t_end = 3}}, 1.0).size(),
            1u);
  EXPECT_TRUE(MergeIntervals({}).empty());
}

TEST(CropByCentroidTest, KeepsTheTrianglesWhoseCentroidIsInside) {
  // A 10 m cube and an ROI up to x = 5: the x = 0 face (2 triangles), the
  // x = 10 face (none), and of each other face the triangle whose centroid
  // is at x = 10/3 (not 20/3): 6 triangles of 50 m^2, 300 m^2.
  const TriangleMesh box = MakeBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 10, 10));
  const TriangleMesh part = CropByCentroid(box, Polygon2d::Rectangle(-1, -1, 5, 11));
  EXPECT_EQ(part.triangles.size(), 6u);
  EXPECT_NEAR(part.SurfaceArea(), 300.0, 1e-9);
  EXPECT_EQ(part.positions.size(), box.positions.size());
  EXPECT_TRUE(part.Validate().ok());
  EXPECT_EQ(CropByCentroid(box, Polygon2d::Rectangle(20, 20, 30, 30)).triangles.size(), 0u);
  EXPECT_EQ(CropByCentroid(box, Polygon2d::Rectangle(-1, -1, 11, 11)).triangles.size(),
            box.triangles.size());
}

}  // namespace
}  // namespace scanplan
