#include "scanplan/flight/path_search.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace scanplan {
namespace {

using ::testing::HasSubstr;

const double kSqrt2 = std::sqrt(2.0);
const double kSqrt3 = std::sqrt(3.0);

VoxelGrid Grid(int w, int h, int d, double resolution = 1.0) {
  StatusOr<VoxelGrid> grid = VoxelGrid::Create({w, h, d}, Eigen::Vector3d::Zero(), resolution);
  SCANPLAN_CHECK_OK(grid.status());
  return *std::move(grid);
}

// Consecutive cells are allowed moves.
void ExpectGridMoves(const VoxelGrid& grid, const GridPath& path) {
  for (size_t i = 1; i < path.cells.size(); ++i) {
    const Eigen::Vector3i d = path.cells[i] - path.cells[i - 1];
    ASSERT_LE(d.cwiseAbs().maxCoeff(), 1);
    const int k = (d.x() + 1) + 3 * (d.y() + 1) + 9 * (d.z() + 1);
    EXPECT_TRUE(grid.MoveAllowed(path.cells[i - 1], k)) << i;
  }
}

TEST(PathSearchTest, OptionsDefaultsAreValid) { EXPECT_TRUE(PathSearchOptions{}.Check().ok()); }

TEST(PathSearchTest, OptionsRejectNegativeLimit) {
  const Status status = PathSearchOptions{.max_expansions = -1}.Check();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("PathSearchOptions::max_expansions = -1"));
}

TEST(PathSearchTest, OctileDistance) {
  EXPECT_DOUBLE_EQ(OctileDistanceCells({0, 0, 0}, {3, 2, 1}), kSqrt3 + kSqrt2 + 1);
  EXPECT_DOUBLE_EQ(OctileDistanceCells({5, 0, 0}, {0, 0, 0}), 5);
}

TEST(PathSearchTest, EmptyGridCostIsOctile) {
  const VoxelGrid grid = Grid(10, 10, 10, 0.5);
  PathSearcher searcher(grid);
  const GridPath path = searcher.AStar({0, 0, 0}, {7, 4, 2});
  ASSERT_TRUE(path.found());
  // 2 corner steps, 2 edge steps, 3 face steps, at 0.5 m.
  EXPECT_NEAR(path.cost, 0.5 * (2 * kSqrt3 + 2 * kSqrt2 + 3), 1e-12);
  EXPECT_EQ(path.cells.front(), Eigen::Vector3i(0, 0, 0));
  EXPECT_EQ(path.cells.back(), Eigen::Vector3i(7, 4, 2));
  EXPECT_EQ(path.cells.size(), 8u);
  ExpectGridMoves(grid, path);
  // The octile heuristic is exact here: only the path's cells are expanded.
  EXPECT_EQ(path.expanded, 8);
  // Lazy Theta*: a straight line.
  const GridPath theta = searcher.LazyThetaStar({0, 0, 0}, {7, 4, 2});
  ASSERT_TRUE(theta.found());
  EXPECT_NEAR(theta.cost, 0.5 * std::sqrt(49 + 16 + 4), 1e-12);
  EXPECT_EQ(theta.cells.size(), 2u);
}

TEST(PathSearchTest, StartEqualsGoal) {
  const VoxelGrid grid = Grid(3, 3, 3);
  PathSearcher searcher(grid);
  for (SearchMethod method : {SearchMethod::kAStar, SearchMethod::kLazyThetaStar}) {
    const GridPath path = searcher.Search(method, {1, 1, 1}, {1, 1, 1});
    ASSERT_TRUE(path.found());
    EXPECT_EQ(path.cost, 0.0);
    EXPECT_EQ(path.cells.size(), 1u);
  }
}

// A wall x = 5 over the whole y-z extent except a hole at y = 8, z = 0..9:
//   the path must go through (5, 8, z).
VoxelGrid WallWithGap() {
  VoxelGrid grid = Grid(11, 10, 3);
  for (int y = 0; y < 10; ++y) {
    for (int z = 0; z < 3; ++z) {
      if (y != 8) grid.set_label(Eigen::Vector3i(5, y, z), VoxelGrid::kBlocked);
    }
  }
  return grid;
}

TEST(PathSearchTest, WallWithGap) {
  const VoxelGrid grid = WallWithGap();
  PathSearcher searcher(grid);
  const GridPath path = searcher.AStar({0, 0, 1}, {10, 0, 1});
  ASSERT_TRUE(path.found());
  ExpectGridMoves(grid, path);
  // The gap cell (5, 8) can only be entered straight from (4, 8) (a
  // diagonal would cut the blocked (5, 7)), so: (0, 0) -> (4, 4) diagonally,
  // up to (4, 8), across to (6, 8), and the mirror image down to (10, 0):
  // 4 sqrt2 + 4 + 2 + 4 + 4 sqrt2 = 10 + 8 sqrt2.
  EXPECT_NEAR(path.cost, 10 + 8 * kSqrt2, 1e-9);
  bool through_gap = false;
  for (const auto& c : path.cells) through_gap |= c == Eigen::Vector3i(5, 8, 1);
  EXPECT_TRUE(through_gap);
  const GridPath theta = searcher.LazyThetaStar({0, 0, 1}, {10, 0, 1});
  ASSERT_TRUE(theta.found());
  EXPECT_LE(theta.cost, path.cost + 1e-9);
  // Any-angle: at least two straight legs through the gap; shortest possible
  // is via the gap's corners, at least 2 * |(4.5, 7.5)| (the gap's near edge).
  EXPECT_GE(theta.cost, 2 * std::hypot(4.0, 7.0) - 1e-9);
  for (size_t i = 1; i < theta.cells.size(); ++i) {
    EXPECT_TRUE(grid.LineOfSightCells(theta.cells[i - 1], theta.cells[i]));
  }
  const std::vector<Eigen::Vector3i> pulled = StringPull(grid, path.cells);
  EXPECT_LE(PathLength(grid, pulled), path.cost + 1e-9);
  EXPECT_EQ(pulled.front(), path.cells.front());
  EXPECT_EQ(pulled.back(), path.cells.back());
  for (size_t i = 1; i < pulled.size(); ++i) {
    EXPECT_TRUE(grid.LineOfSightCells(pulled[i - 1], pulled[i]));
  }
}

TEST(PathSearchTest, UnreachableAndBlockedEndpoints) {
  VoxelGrid grid = WallWithGap();
  for (int z = 0; z < 3; ++z) grid.set_label(Eigen::Vector3i(5, 8, z), VoxelGrid::kBlocked);
  PathSearcher searcher(grid);
  for (SearchMethod method : {SearchMethod::kAStar, SearchMethod::kLazyThetaStar}) {
    const GridPath path = searcher.Search(method, {0, 0, 1}, {10, 0, 1});
    EXPECT_EQ(path.outcome, SearchOutcome::kUnreachable);
    EXPECT_TRUE(path.cells.empty());
    EXPECT_TRUE(std::isinf(path.cost));
    // The whole left part was searched: 5 x 10 x 3 cells.
    EXPECT_EQ(path.expanded, 150);
    EXPECT_EQ(searcher.Search(method, {5, 0, 0}, {0, 0, 0}).outcome, SearchOutcome::kStartBlocked);
    EXPECT_EQ(searcher.Search(method, {0, 0, 0}, {5, 0, 0}).outcome, SearchOutcome::kGoalBlocked);
    EXPECT_EQ(searcher.Search(method, {-1, 0, 0}, {0, 0, 0}).outcome, SearchOutcome::kStartBlocked);
  }
}

TEST(PathSearchTest, ExpansionLimit) {
  const VoxelGrid grid = WallWithGap();
  PathSearcher searcher(grid);
  const GridPath path = searcher.AStar({0, 0, 1}, {10, 0, 1}, {.max_expansions = 3});
  EXPECT_EQ(path.outcome, SearchOutcome::kExpansionLimit);
  EXPECT_EQ(path.expanded, 3);
}

TEST(PathSearchTest, CornerCuttingForbidden) {
  // 2D-like: (0,0) -> (1,1) with (1,0) blocked costs 2 (around), not sqrt 2.
  VoxelGrid grid = Grid(2, 2, 1);
  grid.set_label(Eigen::Vector3i(1, 0, 0), VoxelGrid::kBlocked);
  PathSearcher searcher(grid);
  const GridPath path = searcher.AStar({0, 0, 0}, {1, 1, 0});
  ASSERT_TRUE(path.found());
  EXPECT_DOUBLE_EQ(path.cost, 2.0);
  const GridPath theta = searcher.LazyThetaStar({0, 0, 0}, {1, 1, 0});
  ASSERT_TRUE(theta.found());
  EXPECT_DOUBLE_EQ(theta.cost, 2.0);
}

TEST(PathSearchTest, SegmentPredicateIsHonoured) {
  // Forbid every segment whose midpoint has y < 3 (world): the direct line
  // along y = 0.5 is refused, so the paths climb to y >= 3 first.
  const VoxelGrid grid = Grid(10, 6, 1);
  const SegmentPredicate above = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::min(a.y(), b.y()) > 2.0 || (a.x() == b.x() && a.z() == b.z());
  };
  PathSearcher searcher(grid);
  const PathSearchOptions options{.segment_predicate = above, .check_moves = true};
  const GridPath path = searcher.AStar({0, 0, 0}, {9, 0, 0}, options);
  ASSERT_TRUE(path.found());
  // Straight up 2 (to y = 2, centre 2.5), 9 across, down 2.
  EXPECT_DOUBLE_EQ(path.cost, 13.0);
  const GridPath theta = searcher.LazyThetaStar({0, 0, 0}, {9, 0, 0}, options);
  ASSERT_TRUE(theta.found());
  for (size_t i = 1; i < theta.cells.size(); ++i) {
    EXPECT_TRUE(above(grid.Centre(theta.cells[i - 1]), grid.Centre(theta.cells[i])));
  }
  const std::vector<Eigen::Vector3i> pulled = StringPull(grid, path.cells, above);
  for (size_t i = 1; i < pulled.size(); ++i) {
    EXPECT_TRUE(above(grid.Centre(pulled[i - 1]), grid.Centre(pulled[i])));
  }
  EXPECT_DOUBLE_EQ(PathLength(grid, pulled), 13.0);
}

TEST(PathSearchTest, RepeatedQueriesGiveTheSameAnswer) {
  const VoxelGrid grid = WallWithGap();
  PathSearcher searcher(grid);
  const GridPath first = searcher.AStar({0, 0, 1}, {10, 0, 1});
  for (int i = 0; i < 5; ++i) searcher.LazyThetaStar({0, 9, 0}, {10, 9, 2});
  const GridPath again = searcher.AStar({0, 0, 1}, {10, 0, 1});
  EXPECT_EQ(first.cells, again.cells);
  EXPECT_EQ(first.cost, again.cost);
  EXPECT_EQ(first.expanded, again.expanded);
}

}  // namespace
}  // namespace scanplan
