#include "scanplan/recon/ray_free_space.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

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
  const auto cell_of = [&](const Eigen::Vector3d& p) -> int64_t {
    const Eigen::Vector3d c = (p - space.origin_) / options.resolution_m;
    if (!(c.minCoeff() >= 0.0) || (c.array() >= cells.array()).any()) return -1;
    const Eigen::Vector3i cell = c.array().floor().cast<int>();
    return space.Index(cell.x(), cell.y(), cell.z());
  };

  // Every line of sight, walked cell by cell (Amanatides & Woo 1987): a cell
  // is passed when the segment runs at least a quarter cell inside it (a
  // ray that only clips a corner says little of the cell). In parallel over
  // points; cells are only ever set to 1 (relaxed atomic stores), so the
  // result does not depend on the thread count.
  std::vector<const ColmapPoint3d*> points;
  points.reserve(model.points3d.size());
  for (const auto& [point_id, point] : model.points3d) points.push_back(&point);
  const double min_inside = options.resolution_m / 4.0;
  const int64_t num_points = static_cast<int64_t>(points.size());
#pragma omp parallel for schedule(dynamic, 256)
  for (int64_t i = 0; i < num_points; ++i) {
    const ColmapPoint3d& point = *points[static_cast<size_t>(i)];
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
      // The cell at t0 and, per axis, the parameter of the next boundary.
      const Eigen::Vector3d start = (from + direction * t0 - space.origin_) / options.resolution_m;
      Eigen::Vector3i cell;
      Eigen::Vector3i step;
      Eigen::Vector3d next_t, delta_t;
      for (int axis = 0; axis < 3; ++axis) {
        cell[axis] =
            std::clamp(static_cast<int>(std::floor(start[axis])), 0, space.size_[axis] - 1);
        if (direction[axis] > 1e-12) {
          step[axis] = 1;
          delta_t[axis] = options.resolution_m / direction[axis];
          next_t[axis] =
              (space.origin_[axis] + (cell[axis] + 1) * options.resolution_m - from[axis]) /
              direction[axis];
        } else if (direction[axis] < -1e-12) {
          step[axis] = -1;
          delta_t[axis] = -options.resolution_m / direction[axis];
          next_t[axis] = (space.origin_[axis] + cell[axis] * options.resolution_m - from[axis]) /
                         direction[axis];
        } else {
          step[axis] = 0;
          delta_t[axis] = std::numeric_limits<double>::infinity();
          next_t[axis] = std::numeric_limits<double>::infinity();
        }
      }
      double t = t0;
      while (t < t1) {
        int axis = 0;
        if (next_t[1] < next_t[axis]) axis = 1;
        if (next_t[2] < next_t[axis]) axis = 2;
        const double leave = std::min(next_t[axis], t1);
        if (leave - t >= min_inside) {
          std::atomic_ref<uint8_t>(passed[space.Index(cell.x(), cell.y(), cell.z())])
              .store(1, std::memory_order_relaxed);
        }
        t = leave;
        cell[axis] += step[axis];
        next_t[axis] += delta_t[axis];
        if (cell[axis] < 0 || cell[axis] >= space.size_[axis]) break;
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
  // Dilation: a cell is set when any of its 26 neighbours (or itself) is;
  // erosion: kept only when all of them are (neighbours outside the grid do
  // not count). The 3 x 3 x 3 box is separable: three 1-D passes (max or min
  // of a cell and its two neighbours along x, then y, then z) give the same
  // cells as the 27-cell test, in a third of the reads.
  std::vector<uint8_t> in = cells;
  std::vector<uint8_t> out(cells.size(), 0);
  const int64_t strides[3] = {1, size_.x(), static_cast<int64_t>(size_.x()) * size_.y()};
  for (int axis = 0; axis < 3; ++axis) {
    const int64_t stride = strides[axis];
    const int n = size_[axis];
#pragma omp parallel for schedule(static)
    for (int z = 0; z < size_.z(); ++z) {
      for (int y = 0; y < size_.y(); ++y) {
        for (int x = 0; x < size_.x(); ++x) {
          const int along = axis == 0 ? x : (axis == 1 ? y : z);
          const int64_t index = Index(x, y, z);
          uint8_t value = in[index];
          if (along > 0) {
            value =
                dilate ? std::max(value, in[index - stride]) : std::min(value, in[index - stride]);
          }
          if (along + 1 < n) {
            value =
                dilate ? std::max(value, in[index + stride]) : std::min(value, in[index + stride]);
          }
          out[index] = value;
        }
      }
    }
    std::swap(in, out);
  }
  return in;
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
