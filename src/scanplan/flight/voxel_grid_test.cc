#include "scanplan/flight/voxel_grid.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

namespace scanplan {
namespace {

using ::testing::HasSubstr;

VoxelGrid Grid(int w, int h, int d) {
  StatusOr<VoxelGrid> grid = VoxelGrid::Create({w, h, d}, Eigen::Vector3d::Zero(), 1.0);
  SCANPLAN_CHECK_OK(grid.status());
  return *std::move(grid);
}

TEST(VoxelGridTest, IndexCellCentreRoundTrip) {
  StatusOr<VoxelGrid> grid = VoxelGrid::Create({4, 3, 2}, Eigen::Vector3d(10, 20, 30), 0.5);
  ASSERT_TRUE(grid.ok());
  EXPECT_EQ(grid->num_cells(), 24);
  const Eigen::Vector3i cell(3, 1, 1);
  EXPECT_EQ(grid->Index(cell), 3 + 4 * (1 + 3 * 1));
  EXPECT_EQ(grid->Cell(grid->Index(cell)), cell);
  EXPECT_TRUE(grid->Centre(cell).isApprox(Eigen::Vector3d(11.75, 20.75, 30.75)));
  EXPECT_EQ(grid->CellContaining(Eigen::Vector3d(11.75, 20.75, 30.75)), cell);
  EXPECT_EQ(grid->CellContaining(Eigen::Vector3d(9.9, 20, 30)), Eigen::Vector3i(-1, 0, 0));
  EXPECT_FALSE(grid->InBounds(Eigen::Vector3i(4, 0, 0)));
  EXPECT_EQ(grid->CellContaining(Eigen::Vector3d(NAN, 0, 0)).x(), -1000000000);
}

TEST(VoxelGridTest, CreateRejectsBadArguments) {
  StatusOr<VoxelGrid> zero = VoxelGrid::Create({0, 1, 1}, Eigen::Vector3d::Zero(), 1.0);
  EXPECT_EQ(zero.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(zero.status().message(), HasSubstr("dims = 0x1x1"));
  StatusOr<VoxelGrid> huge = VoxelGrid::Create({2000, 2000, 2000}, Eigen::Vector3d::Zero(), 1.0);
  EXPECT_EQ(huge.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(huge.status().message(), HasSubstr("2^31"));
  StatusOr<VoxelGrid> res = VoxelGrid::Create({1, 1, 1}, Eigen::Vector3d::Zero(), 0.0);
  EXPECT_EQ(res.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(res.status().message(), HasSubstr("resolution = 0"));
  StatusOr<VoxelGrid> origin = VoxelGrid::Create({1, 1, 1}, Eigen::Vector3d(NAN, 0, 0), 1.0);
  EXPECT_EQ(origin.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(origin.status().message(), HasSubstr("origin"));
}

TEST(VoxelGridTest, MoveTables) {
  int faces = 0, edges = 0, corners = 0;
  for (int k = 0; k < 27; ++k) {
    if (k == VoxelGrid::kNoMove) {
      EXPECT_EQ(VoxelGrid::RequiredMask(k), 0u);
      continue;
    }
    const int n = VoxelGrid::Move(k).cwiseAbs().sum();
    // 1, 3 or 7 cells needed: 2^n - 1.
    EXPECT_EQ(std::popcount(VoxelGrid::RequiredMask(k)), (1 << n) - 1);
    EXPECT_DOUBLE_EQ(VoxelGrid::MoveLengthCells(k), std::sqrt(n));
    faces += n == 1;
    edges += n == 2;
    corners += n == 3;
  }
  EXPECT_EQ(faces, 6);
  EXPECT_EQ(edges, 12);
  EXPECT_EQ(corners, 8);
}

TEST(VoxelGridTest, NoCornerCutting) {
  VoxelGrid grid = Grid(3, 3, 3);
  const Eigen::Vector3i p(1, 1, 1);
  const int corner = 26;                 // (+1, +1, +1)
  const int edge = (2) + 3 * 2 + 9 * 1;  // (+1, +1, 0)
  EXPECT_TRUE(grid.MoveAllowed(p, corner));
  EXPECT_TRUE(grid.MoveAllowed(p, edge));
  grid.set_label(Eigen::Vector3i(2, 1, 1), VoxelGrid::kBlocked);  // p + x
  EXPECT_FALSE(grid.MoveAllowed(p, corner));
  EXPECT_FALSE(grid.MoveAllowed(p, edge));
  grid.set_label(Eigen::Vector3i(2, 1, 1), VoxelGrid::kFree);
  grid.set_label(Eigen::Vector3i(1, 2, 2), VoxelGrid::kBlocked);  // p + y + z
  EXPECT_FALSE(grid.MoveAllowed(p, corner));
  EXPECT_TRUE(grid.MoveAllowed(p, edge));
  // Leaving the grid is never allowed.
  EXPECT_FALSE(grid.MoveAllowed(Eigen::Vector3i(2, 2, 2), corner));
}

TEST(VoxelGridTest, LineOfSightAgreesWithMovesForSingleSteps) {
  // Every 3x3x3 block pattern around the centre would be 2^26; instead all
  // single-blocked and all pairs of blocked cells.
  for (int b1 = 0; b1 < 27; ++b1) {
    for (int b2 = b1; b2 < 27; ++b2) {
      if (b1 == VoxelGrid::kNoMove || b2 == VoxelGrid::kNoMove) continue;
      VoxelGrid grid = Grid(3, 3, 3);
      const Eigen::Vector3i p(1, 1, 1);
      grid.set_label(p + VoxelGrid::Move(b1), VoxelGrid::kBlocked);
      grid.set_label(p + VoxelGrid::Move(b2), VoxelGrid::kBlocked);
      for (int k = 0; k < 27; ++k) {
        if (k == VoxelGrid::kNoMove) continue;
        EXPECT_EQ(grid.LineOfSightCells(p, p + VoxelGrid::Move(k)), grid.MoveAllowed(p, k))
            << b1 << " " << b2 << " " << k;
      }
    }
  }
}

std::set<std::tuple<int, int, int>> Visited(const VoxelGrid& grid, const Eigen::Vector3d& a,
                                            const Eigen::Vector3d& b) {
  std::set<std::tuple<int, int, int>> cells;
  grid.TraverseSegment(a, b, [&](const Eigen::Vector3i& c) {
    cells.insert({c.x(), c.y(), c.z()});
    return true;
  });
  return cells;
}

TEST(VoxelGridTest, TraversalVisitsGrazedCells) {
  const VoxelGrid grid = Grid(8, 8, 8);
  // Along x through cell centres: exactly the cells 0..3 of row (0, 0).
  EXPECT_EQ(Visited(grid, {0.5, 0.5, 0.5}, {3.5, 0.5, 0.5}).size(), 4u);
  // A knight's move (2, 1, 0) from centre to centre: crosses x = 1 at t = 1/4,
  // y = 1 at t = 1/2 and x = 2 at t = 3/4, so 4 cells, no edge touched.
  EXPECT_EQ(Visited(grid, {0.5, 0.5, 0.5}, {2.5, 1.5, 0.5}),
            (std::set<std::tuple<int, int, int>>{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 1, 0}}));
  // (2, 2, 0): through the edges at (1, 1) and (2, 2), touching the cells
  // (0,0) (1,0) (0,1) (1,1) (2,1) (1,2) (2,2).
  EXPECT_EQ(Visited(grid, {0.5, 0.5, 0.5}, {2.5, 2.5, 0.5}).size(), 7u);
  // A segment lying in the plane y = 2 (a boundary) touches both rows.
  EXPECT_EQ(Visited(grid, {0.5, 2.0, 0.5}, {1.5, 2.0, 0.5}),
            (std::set<std::tuple<int, int, int>>{{0, 1, 0}, {0, 2, 0}, {1, 1, 0}, {1, 2, 0}}));
  // A point on a corner touches the 8 cells around it.
  EXPECT_EQ(Visited(grid, {2, 2, 2}, {2, 2, 2}).size(), 8u);
  // Ending exactly on a face: the cell beyond is touched too.
  EXPECT_EQ(Visited(grid, {0.5, 0.5, 0.5}, {2.0, 0.5, 0.5}).size(), 3u);
  // Non-finite: nothing, false.
  EXPECT_FALSE(
      grid.TraverseSegment({NAN, 0, 0}, {1, 1, 1}, [](const Eigen::Vector3i&) { return true; }));
}

TEST(VoxelGridTest, TraversalIsSymmetric) {
  const VoxelGrid grid = Grid(16, 16, 16);
  const std::vector<Eigen::Vector3d> points = {
      {0.5, 0.5, 0.5}, {7.5, 3.5, 1.5}, {3.25, 9.75, 4.1}, {12.5, 12.5, 12.5}, {6.0, 2.0, 8.0}};
  for (const auto& a : points) {
    for (const auto& b : points) EXPECT_EQ(Visited(grid, a, b), Visited(grid, b, a));
  }
}

TEST(VoxelGridTest, LineOfSightBlockedByGrazedCell) {
  VoxelGrid grid = Grid(4, 4, 1);
  // (0,0) -> (2,2) passes through the corner shared by (0,1), (1,0), (1,1).
  EXPECT_TRUE(grid.LineOfSightCells({0, 0, 0}, {2, 2, 0}));
  grid.set_label(Eigen::Vector3i(1, 0, 0), VoxelGrid::kBlocked);
  EXPECT_FALSE(grid.LineOfSightCells({0, 0, 0}, {2, 2, 0}));
  // (0,0) -> (2,1) crosses x = 1 at y = 0.75, inside (1,0).
  EXPECT_FALSE(grid.LineOfSightCells({0, 0, 0}, {2, 1, 0}));
  // (0,0) -> (0,3) along the column x = 0 is unaffected.
  EXPECT_TRUE(grid.LineOfSightCells({0, 0, 0}, {0, 3, 0}));
  // Leaving the grid blocks.
  EXPECT_FALSE(grid.LineOfSight({0.5, 0.5, 0.5}, {0.5, 0.5, 1.5}));
}

}  // namespace
}  // namespace scanplan
