#include "scanplan/flight/voxel_grid.h"

#include <fmt/format.h>

#include <limits>

namespace scanplan {
namespace {

// RequiredMask and MoveLengthCells for the 27 block indices, computed once.
struct MoveTables {
  std::array<uint32_t, 27> required{};
  std::array<double, 27> length{};
  MoveTables() {
    for (int k = 0; k < 27; ++k) {
      if (k == VoxelGrid::kNoMove) continue;
      const Eigen::Vector3i d = VoxelGrid::Move(k);
      // Every p + (a dx, b dy, c dz), a, b, c in {0, 1}, except p itself.
      for (int m = 1; m < 8; ++m) {
        const Eigen::Vector3i sub((m & 1) ? d.x() : 0, (m & 2) ? d.y() : 0, (m & 4) ? d.z() : 0);
        if (sub.isZero()) continue;
        required[k] |= 1u << ((sub.x() + 1) + 3 * (sub.y() + 1) + 9 * (sub.z() + 1));
      }
      length[k] = std::sqrt(static_cast<double>(d.cwiseAbs().sum()));
    }
  }
};

const MoveTables& Tables() {
  static const MoveTables tables;
  return tables;
}

}  // namespace

StatusOr<VoxelGrid> VoxelGrid::Create(const Eigen::Vector3i& dims, const Eigen::Vector3d& origin,
                                      double resolution, uint8_t fill) {
  if ((dims.array() < 1).any()) {
    return InvalidArgumentError(
        fmt::format("VoxelGrid: dims = {}x{}x{} must all be >= 1", dims.x(), dims.y(), dims.z()));
  }
  const int64_t cells = int64_t{dims.x()} * dims.y() * dims.z();
  if (cells > std::numeric_limits<int32_t>::max()) {
    return InvalidArgumentError(
        fmt::format("VoxelGrid: {}x{}x{} = {} cells is more than 2^31 - 1; use a coarser "
                    "resolution or a smaller region",
                    dims.x(), dims.y(), dims.z(), cells));
  }
  if (!(std::isfinite(resolution) && resolution > 0)) {
    return InvalidArgumentError(
        fmt::format("VoxelGrid: resolution = {} must be finite and > 0", resolution));
  }
  if (!origin.allFinite()) {
    return InvalidArgumentError("VoxelGrid: origin must be finite");
  }
  VoxelGrid grid;
  grid.dims_ = dims;
  grid.origin_ = origin;
  grid.resolution_ = resolution;
  grid.labels_.assign(static_cast<size_t>(cells), fill);
  return grid;
}

Eigen::Vector3i VoxelGrid::CellContaining(const Eigen::Vector3d& point) const {
  const Eigen::Vector3d g = ToGrid(point);
  Eigen::Vector3i cell;
  for (int a = 0; a < 3; ++a) {
    // Clamp before the cast: out-of-range doubles are UB to convert.
    const double f = std::isfinite(g[a]) ? std::floor(g[a]) : -1e9;
    cell[a] = static_cast<int>(std::clamp(f, -1e9, 1e9));
  }
  return cell;
}

uint32_t VoxelGrid::RequiredMask(int k) { return Tables().required[static_cast<size_t>(k)]; }

double VoxelGrid::MoveLengthCells(int k) { return Tables().length[static_cast<size_t>(k)]; }

uint32_t VoxelGrid::FreeNeighbourMask(const Eigen::Vector3i& cell) const {
  uint32_t mask = 0;
  const bool interior = cell.x() > 0 && cell.y() > 0 && cell.z() > 0 && cell.x() + 1 < dims_.x() &&
                        cell.y() + 1 < dims_.y() && cell.z() + 1 < dims_.z();
  if (interior) {
    // No bounds checks: walk the 3x3x3 block by linear offsets.
    const int64_t sx = 1;
    const int64_t sy = dims_.x();
    const int64_t sz = int64_t{dims_.x()} * dims_.y();
    const uint8_t* centre = labels_.data() + Index(cell);
    int j = 0;
    for (int64_t dz = -sz; dz <= sz; dz += sz) {
      for (int64_t dy = -sy; dy <= sy; dy += sy) {
        for (int64_t dx = -sx; dx <= sx; dx += sx, ++j) {
          if (centre[dx + dy + dz] == kFree) mask |= 1u << j;
        }
      }
    }
    return mask;
  }
  for (int j = 0; j < 27; ++j) {
    if (IsFree(cell + Move(j))) mask |= 1u << j;
  }
  return mask;
}

}  // namespace scanplan
