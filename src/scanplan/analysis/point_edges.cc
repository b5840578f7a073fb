#include "scanplan/analysis/point_edges.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "scanplan/geometry/point_kd_tree.h"

namespace scanplan {

Status PointEdgeOptions::Check() const {
  if (neighbours < 3) {
    return InvalidArgumentError(
        fmt::format("PointEdgeOptions::neighbours = {} must be >= 3", neighbours));
  }
  if (!(max_neighbour_distance_m > 0.0) || !std::isfinite(max_neighbour_distance_m)) {
    return InvalidArgumentError(
        fmt::format("PointEdgeOptions::max_neighbour_distance_m = {} must be finite and > 0",
                    max_neighbour_distance_m));
  }
  if (min_neighbours < 3 || min_neighbours > neighbours) {
    return InvalidArgumentError(
        fmt::format("PointEdgeOptions::min_neighbours = {} must be in [3, neighbours = {}]",
                    min_neighbours, neighbours));
  }
  if (!(min_shift > 0.0 && min_shift < 1.0)) {
    return InvalidArgumentError(
        fmt::format("PointEdgeOptions::min_shift = {} must be in (0, 1)", min_shift));
  }
  return OkStatus();
}

StatusOr<PointEdges> FindPointEdges(std::span<const Eigen::Vector3d> points,
                                    const PointEdgeOptions& options) {
  RETURN_IF_ERROR(options.Check());
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      return InvalidArgumentError(fmt::format("FindPointEdges: point {} is not finite", i));
    }
  }
  PointEdges result;
  if (points.size() < static_cast<size_t>(options.min_neighbours) + 1) return result;
  const std::vector<Eigen::Vector3d> copy(points.begin(), points.end());
  const Vector3dCloud cloud{&copy};
  PointKdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kPointKdTreeLeafSize));
  tree.buildIndex();
  // The point itself comes back first (distance 0).
  const size_t k = static_cast<size_t>(options.neighbours) + 1;
  std::vector<uint32_t> found(k);
  std::vector<double> squared(k);
  const double max_squared = options.max_neighbour_distance_m * options.max_neighbour_distance_m;
  for (size_t i = 0; i < copy.size(); ++i) {
    const Eigen::Vector3d& p = copy[i];
    const size_t n = tree.knnSearch(p.data(), k, found.data(), squared.data());
    // The neighbours within reach, the point itself left out.
    std::vector<Eigen::Vector3d> near;
    double distance_sum = 0.0;
    for (size_t j = 0; j < n; ++j) {
      if (found[j] == i || squared[j] > max_squared) continue;
      near.push_back(copy[found[j]]);
      distance_sum += std::sqrt(squared[j]);
    }
    const int count = static_cast<int>(near.size());
    if (count < options.min_neighbours || distance_sum <= 0.0) continue;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& q : near) centroid += q;
    centroid /= count;
    const double mean_distance = distance_sum / count;
    if (p.z() - centroid.z() >= options.min_shift * mean_distance) result.tops.push_back(i);
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d& q : near) covariance += (q - centroid) * (q - centroid).transpose();
    // Eigenvalues ascending: the first eigenvector is the normal.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    const Eigen::Vector3d normal = solver.eigenvectors().col(0);
    Eigen::Vector3d shift = p - centroid;
    shift -= shift.dot(normal) * normal;
    if (shift.norm() < options.min_shift * mean_distance) continue;
    result.edges.push_back({.index = i, .outward = shift.normalized()});
  }
  return result;
}

}  // namespace scanplan
