#include "scanplan/recon/ray_free_space.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace scanplan {
namespace {

using ::testing::HasSubstr;

// One camera at (0, 0, 10) (identity rotation: its centre is -translation)
// that triangulated the points of a 0.1 m grid on z = 0 over [-h, h]^2.
ColmapModel FanModel(double h) {
  ColmapModel model;
  EXPECT_TRUE(model.AddCamera(1, Camera::FromHorizontalFov(100, 100, 1.5)).ok());
  ColmapImage image{.image_id = 1,
                    .name = "a.png",
                    .camera_id = 1,
                    .cam_from_world = {.translation = Eigen::Vector3d(0, 0, -10)}};
  EXPECT_TRUE(model.AddImage(image).ok());
  uint64_t id = 1;
  const int n = static_cast<int>(std::lround(h / 0.1));
  for (int i = -n; i <= n; ++i) {
    for (int j = -n; j <= n; ++j) {
      ColmapPoint3d point{.point3d_id = id++, .xyz = Eigen::Vector3d(0.1 * i, 0.1 * j, 0)};
      point.track.push_back({.image_id = 1, .point2d_idx = 0});
      EXPECT_TRUE(model.AddPoint3d(point).ok());
    }
  }
  return model;
}

const Eigen::AlignedBox3d kBounds(Eigen::Vector3d(-6, -6, -1), Eigen::Vector3d(6, 6, 12));

TEST(RayFreeSpaceTest, DefaultsAreValid) { EXPECT_TRUE(RayFreeSpaceOptions{}.Check().ok()); }

TEST(RayFreeSpaceTest, OneRayMarksItsCellsAndErosionRemovesAThinLine) {
  // One point under the camera: the cells on x = y = 0 from z = 10 down to
  // the stop-short 0.5 m above the point.
  const ColmapModel model = FanModel(0.0);
  StatusOr<RayFreeSpace> line = RayFreeSpace::Build(model, kBounds, {.erosion_cells = 0});
  ASSERT_TRUE(line.ok()) << line.status().ToString();
  EXPECT_TRUE(line->IsKnownFree({0.1, 0.1, 5.0}));
  EXPECT_TRUE(line->IsKnownFree({0.1, 0.1, 0.6}));
  EXPECT_FALSE(line->IsKnownFree({0.1, 0.1, 0.4}));  // stopped short
  EXPECT_FALSE(line->IsKnownFree({0.6, 0.1, 5.0}));  // the next cell east
  // Cells 0.5 m: z from 0.5 to 10 is 19 or 20 cells along one column.
  EXPECT_GE(line->num_free_cells(), 19);
  EXPECT_LE(line->num_free_cells(), 21);
  StatusOr<RayFreeSpace> eroded = RayFreeSpace::Build(model, kBounds);
  ASSERT_TRUE(eroded.ok());
  EXPECT_EQ(eroded->num_free_cells(), 0);
}

TEST(RayFreeSpaceTest, AFanOfRaysIsFreeInsideAndNotBelowItsPoints) {
  const ColmapModel model = FanModel(4.0);
  StatusOr<RayFreeSpace> space = RayFreeSpace::Build(model, kBounds);
  ASSERT_TRUE(space.ok()) << space.status().ToString();
  EXPECT_TRUE(space->IsKnownFree({0.2, 0.2, 5.0}));
  EXPECT_TRUE(space->IsKnownFree({2.0, -2.0, 2.0}));   // inside the pyramid
  EXPECT_FALSE(space->IsKnownFree({0.2, 0.2, -0.5}));  // under the ground points
  EXPECT_FALSE(space->IsKnownFree({0.2, 0.2, 0.2}));   // stop short + erosion
  EXPECT_FALSE(space->IsKnownFree({5.5, 0.0, 1.0}));   // outside the pyramid
  EXPECT_FALSE(space->IsKnownFree({0.0, 0.0, 11.5}));  // above the camera
  EXPECT_FALSE(space->IsKnownFree({0.0, 0.0, 50.0}));  // outside the bounds
  EXPECT_FALSE(space->IsKnownFree({NAN, 0.0, 1.0}));
  EXPECT_NEAR(space->FreeVolumeM3(), space->num_free_cells() * 0.125, 1e-9);
  // The pyramid's volume is 8 x 8 x 10 / 3 = 213 m^3; erosion and the stop
  // short take some of it.
  EXPECT_GT(space->FreeVolumeM3(), 100.0);
  EXPECT_LT(space->FreeVolumeM3(), 214.0);
}

TEST(RayFreeSpaceTest, ClosingFillsTheGapsBetweenSparseRays) {
  // Points 1 m apart: near the ground the rays are ~1 m apart, two cells,
  // so without closing the erosion leaves almost nothing there; closing by
  // one cell bridges them.
  ColmapModel model;
  ASSERT_TRUE(model.AddCamera(1, Camera::FromHorizontalFov(100, 100, 1.5)).ok());
  ASSERT_TRUE(model
                  .AddImage({.image_id = 1,
                             .name = "a.png",
                             .camera_id = 1,
                             .cam_from_world = {.translation = Eigen::Vector3d(0, 0, -10)}})
                  .ok());
  uint64_t id = 1;
  for (int i = -4; i <= 4; ++i) {
    for (int j = -4; j <= 4; ++j) {
      ColmapPoint3d point{.point3d_id = id++, .xyz = Eigen::Vector3d(i, j, 0)};
      point.track.push_back({.image_id = 1, .point2d_idx = 0});
      ASSERT_TRUE(model.AddPoint3d(point).ok());
    }
  }
  StatusOr<RayFreeSpace> open = RayFreeSpace::Build(model, kBounds);
  StatusOr<RayFreeSpace> closed = RayFreeSpace::Build(model, kBounds, {.closing_cells = 1});
  ASSERT_TRUE(open.ok() && closed.ok());
  EXPECT_FALSE(open->IsKnownFree({1.6, 1.6, 2.0}));
  EXPECT_TRUE(closed->IsKnownFree({1.6, 1.6, 2.0}));
  EXPECT_GT(closed->num_free_cells(), 2 * open->num_free_cells());
  // Closing never reaches past the fan: nothing below the ground points.
  EXPECT_FALSE(closed->IsKnownFree({0.2, 0.2, -0.6}));
}

TEST(RayFreeSpaceTest, TriangulatedPointsAreOccupiedWithTheErosionMargin) {
  // A point of a thin obstacle (a merlon) at (0.25, 0.25, 5.25) in the
  // middle of the fan: rays pass all round it, yet its cell is not free,
  // nor are its 26 neighbours (erosion 1); two cells away is free again.
  ColmapModel model = FanModel(4.0);
  ColmapPoint3d merlon{.point3d_id = 999999, .xyz = Eigen::Vector3d(0.25, 0.25, 5.25)};
  merlon.track.push_back({.image_id = 1, .point2d_idx = 0});
  ASSERT_TRUE(model.AddPoint3d(merlon).ok());
  StatusOr<RayFreeSpace> space = RayFreeSpace::Build(model, kBounds);
  ASSERT_TRUE(space.ok());
  EXPECT_FALSE(space->IsKnownFree({0.25, 0.25, 5.25}));
  EXPECT_FALSE(space->IsKnownFree({0.75, 0.25, 5.25}));
  EXPECT_FALSE(space->IsKnownFree({0.75, 0.75, 4.75}));
  EXPECT_TRUE(space->IsKnownFree({1.25, 0.25, 5.25}));
  EXPECT_TRUE(space->IsKnownFree({0.25, 0.25, 6.25}));
  // Closing does not fill it back.
  StatusOr<RayFreeSpace> closed = RayFreeSpace::Build(model, kBounds, {.closing_cells = 2});
  ASSERT_TRUE(closed.ok());
  EXPECT_FALSE(closed->IsKnownFree({0.25, 0.25, 5.25}));
  EXPECT_FALSE(closed->IsKnownFree({0.75, 0.25, 5.25}));
}

TEST(RayFreeSpaceTest, FarPointsAreClippedToTheGrid) {
  // A point 1e7 m away (near-parallel rays): only the part of its ray inside
  // the grid is walked.
  ColmapModel model = FanModel(0.0);
  ColmapPoint3d far{.point3d_id = 5, .xyz = Eigen::Vector3d(0, 0, -1e7)};
  far.track.push_back({.image_id = 1, .point2d_idx = 0});
  ASSERT_TRUE(model.AddPoint3d(far).ok());
  StatusOr<RayFreeSpace> space = RayFreeSpace::Build(model, kBounds, {.erosion_cells = 0});
  ASSERT_TRUE(space.ok());
  EXPECT_TRUE(space->IsKnownFree({0.1, 0.1, -0.8}));  // below the ground point: the far ray
}

TEST(RayFreeSpaceTest, BadInputIsNamed) {
  const ColmapModel model = FanModel(0.0);
  EXPECT_THAT(RayFreeSpace::Build(model, kBounds, {.resolution_m = 0}).status().message(),
              HasSubstr("RayFreeSpaceOptions::resolution_m = 0"));
  EXPECT_THAT(RayFreeSpace::Build(model, kBounds, {.closing_cells = -1}).status().message(),
              HasSubstr("RayFreeSpaceOptions::closing_cells = -1"));
  EXPECT_THAT(RayFreeSpace::Build(model, kBounds, {.erosion_cells = 9}).status().message(),
              HasSubstr("RayFreeSpaceOptions::erosion_cells = 9"));
  EXPECT_THAT(RayFreeSpace::Build(model, Eigen::AlignedBox3d()).status().message(),
              HasSubstr("bounds are empty"));
  EXPECT_THAT(RayFreeSpace::Build(model, kBounds, {.max_cells = 10}).status().message(),
              HasSubstr("max_cells = 10"));
}

}  // namespace
}  // namespace scanplan
