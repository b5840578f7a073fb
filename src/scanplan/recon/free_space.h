#pragma once

// Known free space: the union of tetrahedra that the preview mesher
// (preview_mesher.h) labelled free, i.e. space that camera-to-point rays
// crossed (Labatut, Pons, Keriven 2009; Jancosek & Pajdla 2011). The flight
// zone planner asks whether a point is known free.
//
// Frame and units: those of the tetrahedra's vertices (scanplan's local ENU,
// metres). A point is known free when it lies inside or on the boundary of a
// tetrahedron of positive volume (barycentric coordinates >= -1e-9, computed
// in double from the stored vertices); points outside every tetrahedron
// (outside the convex hull of the sparse model, or in occupied or unseen
// space) are not.
//
// Query structure: a uniform grid over the bounding box whose cells list the
// tetrahedra whose bounding boxes overlap them; the resolution is chosen from
// the tetrahedron count and lowered until the lists hold at most
// 16 entries per tetrahedron (large tetrahedra near the cameras would
// otherwise fill many cells). No CGAL: the answers depend only on the stored
// vertices and tetrahedra, so a FreeSpace read back from its file gives the
// same answers bit for bit.
//
// Thread safety: immutable after construction; every const method may be
// called from many threads at once (no mutable state, no random walks).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "scanplan/util/status.h"

namespace scanplan {

class FreeSpace {
 public:
  // An empty free space: nothing is known free, volume 0, empty bounding box.
  FreeSpace() = default;

  // The free space made of `tetrahedra` (4 indices into `vertices` each).
  // Tetrahedra are stored with positive orientation (two indices swapped
  // where det(b - a, c - a, d - a) < 0); ones of zero volume are kept (they
  // count for num_tetrahedra) but never contain a point. Vertices no
  // tetrahedron uses are kept as given. Errors (INVALID_ARGUMENT): a
  // non-finite vertex ("vertex 3 ..."), an index outside [0, vertices)
  // ("tetrahedron 7 ..."). O(n) memory and time for n tetrahedra.
  static StatusOr<FreeSpace> FromTetrahedra(std::vector<Eigen::Vector3d> vertices,
                                            std::vector<std::array<int, 4>> tetrahedra);

  // True when `point_in_world` lies in a free tetrahedron (see above).
  // Non-finite points are not free. O(tetrahedra listed in its grid cell).
  bool IsKnownFree(const Eigen::Vector3d& point_in_world) const;
  // IsKnownFree for each point (1 = free, 0 = not), in order; runs on OpenMP
  // threads; the same answers as the single queries.
  std::vector<uint8_t> IsKnownFreeBatch(std::span<const Eigen::Vector3d> points) const;

  // Sum of the tetrahedra's volumes, m^3 (they do not overlap).
  double FreeVolumeM3() const { return volume_m3_; }
  int num_tetrahedra() const { return static_cast<int>(tetrahedra_.size()); }
  bool empty() const { return tetrahedra_.empty(); }
  // Bounds of the vertices of the tetrahedra; empty box when there are none.
  const Eigen::AlignedBox3d& bounding_box() const { return bounding_box_; }

  const std::vector<Eigen::Vector3d>& vertices() const { return vertices_; }
  // Positively oriented (see FromTetrahedra).
  const std::vector<std::array<int, 4>>& tetrahedra() const { return tetrahedra_; }

 private:
  bool InTetrahedron(int tetrahedron, const Eigen::Vector3d& point) const;
  void BuildGrid();

  std::vector<Eigen::Vector3d> vertices_;
  std::vector<std::array<int, 4>> tetrahedra_;
  double volume_m3_ = 0.0;
  Eigen::AlignedBox3d bounding_box_;  // default: empty
  // Grid: cell (i, j, k) is [origin + (i, j, k) * cell_size, + cell_size).
  Eigen::Vector3d grid_origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d grid_inverse_cell_size_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i grid_size_ = Eigen::Vector3i::Zero();
  std::vector<uint32_t> cell_begin_;  // per cell + 1: offsets into cell_tetrahedra_
  std::vector<uint32_t> cell_tetrahedra_;
};

// Writes `free_space` atomically (io/file_util.h WriteAtomicallyWith) as a
// binary little-endian PLY:
//
//   ply
//   format binary_little_endian 1.0
//   comment scanplan known free space: free tetrahedra of the preview mesh
//   element vertex N
//   property double x
//   property double y
//   property double z
//   element tetrahedron M
//   property list uchar int vertex_indices
//   end_header
//   N x (3 x float64), then M x (uint8 4, 4 x int32)
//
// with the stored (positively oriented) tetrahedra. Errors:
// FAILED_PRECONDITION when the folder or file cannot be written.
Status WriteFreeSpace(const FreeSpace& free_space, const std::filesystem::path& path);

// Reads a file WriteFreeSpace wrote (comment lines may appear anywhere in the
// header; "\r\n" line ends are accepted). Errors, each naming the file:
// NOT_FOUND / INVALID_ARGUMENT (a folder) / FAILED_PRECONDITION as
// io/file_util.h ReadFileBytes; DATA_LOSS for a header other than the one
// above (naming the header line and what was expected), a body shorter or
// longer than the header says, a list count other than 4, an index out of
// range or a non-finite coordinate (naming the element).
StatusOr<FreeSpace> ReadFreeSpace(const std::filesystem::path& path);

}  // namespace scanplan
