#pragma once

// Known free space from lines of sight: every camera saw each of its
// triangulated points through empty air, so the segment from the camera
// centre to the point (less a stop-short distance at the point's end) is
// free. The union of those segments, rasterised on a voxel grid and eroded,
// is where the flight planner may fly below the survey's altitude.
//
// Why not the preview mesher's free tetrahedra (free_space.h): a tetrahedron
// is labelled free when some ray crosses it, but a large one (vertices on
// the ground either side of a thin wall and on its top) also holds the
// wall's unobserved body. On the castle the planner then flew through walls
// the preview mesh lacked (220 segments closer than 1 m to the ground truth,
// some inside it). A voxel is marked only where a ray itself passed; the
// voxels holding triangulated points are never free; and erosion keeps only
// cells whose 26 neighbours (erosion_cells deep) are free too. So a free
// cell keeps about erosion_cells * resolution_m from every triangulated
// point and from every region no ray passed (a wall's shadow). Not a
// guarantee: a textureless obstacle that rays passed beside, with no points
// of its own, can share a free cell. The simulator checks every flight
// against the ground truth.
//
//   camera *
//           \ \ \        rays to the points it triangulated
//            \ \ \       cells they cross (less stop_short_m at the end): free
//   ----------*-*-*----  surface
//
// Frames and units: the model's world frame (local ENU metres). Thread
// safety: immutable after Build; IsKnownFree may be called from many threads.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "scanplan/io/colmap_model.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct RayFreeSpaceOptions {
  // Cell edge, metres, > 0.
  double resolution_m = 0.5;
  // Each ray stops this far short of its point, metres, >= 0 (the point's
  // own surface is not free).
  double stop_short_m = 0.5;
  // Closing (dilation then erosion by the 26-neighbourhood, this many
  // times each) fills gaps between neighbouring rays, [0, 8]. A gap wider
  // than 2 closing_cells + 1 cells (a wall's shadow) stays unknown. Off by
  // default. Measured on the castle's first views (scanplan scan, 0.5 m
  // cells; views flown of 1,545, closest approach to the ground truth):
  //   closing 0, erosion 1:   893 views, 1.20 m, no violation (the default)
  //   closing 0, erosion 2:   415 views, 1.99 m
  //   closing 1, erosion 1: 1,302 views, 0.30 m, 11 segments under 1 m
  //   closing 1, erosion 2: 1,241 views, 0.30 m,  9 segments under 1 m
  //   closing 2, erosion 2: 1,269 views, 0.27 m, 25 segments under 1 m
  // Closing bridges the shadow of parts of the walls that have no
  // triangulated points of their own (and that the preview mesh lacks).
  // Later, with views chosen only where the zone reaches, the castle's
  // iteration 2 (lines of sight of 1,477 photos): erosion 1 gave a view
  // 0.85 m from a wall with no points; erosion 2 (the scan loop's default
  // since) 778 of 784 views flown, closest approach 1.18 m.
  int closing_cells = 0;
  // Erosion by the 26-neighbourhood afterwards, this many times, [0, 8]:
  // the margin from anything that blocked the rays.
  int erosion_cells = 1;
  // The most cells (1 byte each), >= 1.
  int64_t max_cells = 400'000'000;

  // OK, or INVALID_ARGUMENT naming "RayFreeSpaceOptions::field = value".
  Status Check() const;
};

class RayFreeSpace {
 public:
  // Rasterises the segments camera centre -> point of every track element
  // of `model` inside `bounds` (parts outside are clipped), walked cell by
  // cell: a cell is passed where a segment runs at least resolution / 4
  // inside it. Errors (INVALID_ARGUMENT): options.Check(); an empty or
  // non-finite `bounds`; more cells than options.max_cells. Runs on all
  // OpenMP threads; deterministic (the same cells for any thread count).
  static StatusOr<RayFreeSpace> Build(const ColmapModel& model, const Eigen::AlignedBox3d& bounds,
                                      const RayFreeSpaceOptions& options = {});

  // True when `point` lies in a free cell; false outside the bounds or for
  // a non-finite point.
  bool IsKnownFree(const Eigen::Vector3d& point) const;

  int64_t num_cells() const { return static_cast<int64_t>(cells_.size()); }
  int64_t num_free_cells() const { return num_free_; }
  // Free volume, m^3.
  double FreeVolumeM3() const;

 private:
  RayFreeSpace() = default;
  std::vector<uint8_t> Morph(const std::vector<uint8_t>& cells, bool dilate) const;
  int64_t Index(int x, int y, int z) const {
    return (static_cast<int64_t>(z) * size_.y() + y) * size_.x() + x;
  }

  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i size_ = Eigen::Vector3i::Zero();
  double resolution_m_ = 1.0;
  std::vector<uint8_t> cells_;  // 1 = free
  int64_t num_free_ = 0;
};

}  // namespace scanplan
