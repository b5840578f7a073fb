#include "scanplan/recon/ray_free_space.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "scanplan/geometry/transform.h"

namespace scanplan {

Status RayFreeSpaceOptions::Check() const {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    return InvalidArgumentError(
        fmt::format("RayFreeSpaceOptions::resolution_m = {} must be > 0 (metres)", resolution_m));
  }
  if (!(stop_short_m >= 0.0) || !std::isfinite(stop_short_m)) {
    return InvalidArgumentError(
        fmt::format("RayFreeSpaceOptions::stop_short_m = {} must be >= 0 (metres)", stop_short_m));
  }
  if (closing_cells < 0 || closing_cells > 8) {
    return InvalidArgumentError(
        fmt::format("RayFreeSpaceOptions::closing_cells = {} must be in [0, 8]", closing_cells));
  }
  if (erosion_cells < 0 || erosion_cells > 8) {
    return InvalidArgumentError(
        fmt::format("RayFreeSpaceOptions::erosion_cells = {} must be in [0, 8]", erosion_cells));
  }
  if (max_cells < 1) {
    return InvalidArgumentError(
        fmt::format("RayFreeSpaceOptions::max_cells = {} must be >= 1", max_cells));
  }
  return OkStatus();
}

StatusOr<RayFreeSpace> RayFreeSpace::Build(const ColmapModel& model,
                                           const Eigen::AlignedBox3d& bounds,
                                           const RayFreeSpaceOptions& options) {
  RETURN_IF_ERROR(options.Check());
  if (bounds.isEmpty() || !bounds.min().allFinite() || !bounds.max().allFinite()) {
    return InvalidArgumentError("RayFreeSpace::Build: the bounds are empty or not finite");
  }
  RayFreeSpace space;
  space.origin_ = bounds.min();
  space.resolution_m_ = options.resolution_m;
  const Eigen::Vector3d extent = bounds.sizes() / options.resolution_m;
  // (cells.maxCoeff() is checked below before any cast to int.)
  const Eigen::Vector3d cells = extent.array().ceil().max(1.0);
  if (cells.prod() > static_cast<double>(options.max_cells)) {
    return InvalidArgumentError(
        fmt::format("RayFreeSpace::Build: {:.0f} x {:.0f} x {:.0f} cells of {:g} m exceed "
                    "RayFreeSpaceOptions::max_cells = {}",
                    cells.x(), cells.y(), cells.z(), options.resolution_m, options.max_cells));
  }
  if (cells.maxCoeff() > 2e9) {
    return InvalidArgumentError(fmt::format(
        "RayFreeSpace::Build: {:.0f} cells along one axis are too many; raise resolution_m",
        cells.maxCoeff()));
  }
  space.size_ = cells.cast<int>();
  std::vector<uint8_t> passed(static_cast<size_t>(cells.prod()), 0);
  const Eigen::AlignedBox3d box(space.origin_,
                                space.origin_ + space.size_.cast<double>() * options.resolution_m);
  auto cell_of = [&](const Eigen::Vector3d& p) -> int64_t {
    const Eigen::Vector3d c = (p - space.origin_) / options.resolution_m;
    if (!(c.minCoeff() >= 0.0) || (c.array() >= cells.array()).any()) return -1;
    const Eigen::Vector3i cell = c.array().floor().cast<int>();
    return space.Index(cell.x(), cell.y(), cell.z());
  };

  const double step = options.resolution_m / 4.0;
  for (const auto& [point_id, point] : model.points3d) {
    for (const ColmapTrackElement& element : point.track) {
      const ColmapImage* image = model.FindImage(element.image_id);
      if (image == nullptr) continue;
      const Eigen::Vector3d from = CameraCenter(image->cam_from_world);
      const Eigen::Vector3d along = point.xyz - from;
      const double length = along.norm() - options.stop_short_m;
      if (!(length > 0.0) || !std::isfinite(length)) continue;
      const Eigen::Vector3d direction = along / along.norm();
      // The part of the segment inside the grid (slabs), so a point
      // triangulated far away costs no more than the grid's diagonal.
      double t0 = 0.0, t1 = length;
      for (int axis = 0; axis < 3 && t0 <= t1; ++axis) {
        if (std::abs(direction[axis]) < 1e-12) {
          if (from[axis] < box.min()[axis] || from[axis] > box.max()[axis]) t1 = -1.0;
          continue;
        }
        double a = (box.min()[axis] - from[axis]) / direction[axis];
        double b = (box.max()[axis] - from[axis]) / direction[axis];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
      }
      if (!(t0 <= t1)) continue;
      const int64_t steps = static_cast<int64_t>(std::ceil((t1 - t0) / step));
      for (int64_t k = 0; k <= steps; ++k) {
        const double t = std::min(t1, t0 + static_cast<double>(k) * step);
        const int64_t index = cell_of(from + direction * t);
        if (index >= 0) passed[index] = 1;
      }
    }
  }
  // Closing (dilate, then erode, closing_cells times each) fills the gaps
  // between neighbouring rays.
  for (int round = 0; round < options.closing_cells; ++round) passed = space.Morph(passed, true);
  for (int round = 0; round < options.closing_cells; ++round) passed = space.Morph(passed, false);
  // The cells holding triangulated points are occupied, whatever the rays
  // and the closing said: a thin wall or a merlon that rays passed beside is
  // not free where its own points are. Then the margin's erosion keeps
  // erosion_cells from them and from everything no ray passed.
  for (const auto& [point_id, point] : model.points3d) {
    const int64_t index = cell_of(point.xyz);
    if (index >= 0) passed[index] = 0;
  }
  for (int round = 0; round < options.erosion_cells; ++round) passed = space.Morph(passed, false);
  space.num_free_ = std::count(passed.begin(), passed.end(), uint8_t{1});
  space.cells_ = std::move(passed);
  return space;
}

std::vector<uint8_t> RayFreeSpace::Morph(const std::vector<uint8_t>& cells, bool dilate) const {
  // Dilation: a cell is set when any of its 26 neighbours is; erosion: kept
  // only when all of them are (neighbours outside the grid do not count).
  std::vector<uint8_t> out(cells.size(), 0);
  for (int z = 0; z < size_.z(); ++z) {
    for (int y = 0; y < size_.y(); ++y) {
      for (int x = 0; x < size_.x(); ++x) {
        const bool self = cells[Index(x, y, z)] != 0;
        if (dilate ? self : !self) {
          out[Index(x, y, z)] = self ? 1 : 0;
          continue;
        }
        // dilate && !self: set if any neighbour is; erode && self: keep if all are.
        bool result = !dilate;
        for (int dz = -1; dz <= 1; ++dz) {
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
              const int nx = x + dx, ny = y + dy, nz = z + dz;
              if (nx < 0 || ny < 0 || nz < 0 || nx >= size_.x() || ny >= size_.y() ||
                  nz >= size_.z()) {
                continue;
              }
              const bool neighbour = cells[Index(nx, ny, nz)] != 0;
              if (dilate && neighbour) result = true;
              if (!dilate && !neighbour) result = false;
            }
          }
        }
        out[Index(x, y, z)] = result ? 1 : 0;
      }
    }
  }
  return out;
}

bool RayFreeSpace::IsKnownFree(const Eigen::Vector3d& point) const {
  if (!point.allFinite()) return false;
  const Eigen::Vector3d c = (point - origin_) / resolution_m_;
  if (!(c.minCoeff() >= 0.0) || (c.array() >= size_.cast<double>().array()).any()) return false;
  const Eigen::Vector3i cell = c.array().floor().cast<int>();
  return cells_[Index(cell.x(), cell.y(), cell.z())] != 0;
}

double RayFreeSpace::FreeVolumeM3() const {
  return static_cast<double>(num_free_) * resolution_m_ * resolution_m_ * resolution_m_;
}

}  // namespace scanplan
