#include "scanplan/analysis/targets.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "scanplan/geometry/point_kd_tree.h"
#include "scanplan/util/check.h"

namespace scanplan {
namespace {

// Flips `normal` to face `hint` from `position`; in the tangent plane, the
// first non-zero of z, y, x becomes positive (a fixed, documented choice).
Eigen::Vector3d OrientTowards(Eigen::Vector3d normal, const Eigen::Vector3d& position,
                              const Eigen::Vector3d& hint) {
  const double side = normal.dot(hint - position);
  if (side < 0.0) return -normal;
  if (side > 0.0) return normal;
  for (int axis = 2; axis >= 0; --axis) {
    if (normal[axis] != 0.0) return normal[axis] < 0.0 ? Eigen::Vector3d(-normal) : normal;
  }
  return normal;
}

}  // namespace

std::vector<SurfaceTarget> TargetsFromDeficiency(const DeficiencyResult& result) {
  const TriangleMesh& mesh = result.mesh;
  SCANPLAN_CHECK(result.classes.size() == mesh.triangles.size())
      << result.classes.size() << " classes for " << mesh.triangles.size() << " triangles";
  std::vector<SurfaceTarget> targets;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (result.classes[t] != SurfaceClass::kDeficient) continue;
    const Eigen::Vector3d cross = mesh.TriangleCross(t);
    const double norm = cross.norm();
    if (!(norm > 0.0)) continue;
    const Eigen::Vector3i& tri = mesh.triangles[t];
    targets.push_back(SurfaceTarget{
        .position =
            (mesh.positions[tri[0]] + mesh.positions[tri[1]] + mesh.positions[tri[2]]) / 3.0,
        .normal = cross / norm,
        .area_m2 = 0.5 * norm,
        .triangle = static_cast<int>(t)});
  }
  return targets;
}

StatusOr<std::vector<SurfaceTarget>> TargetsFromPointCloud(const PointCloud& cloud, int k,
                                                           const Eigen::Vector3d& viewpoint_hint) {
  if (k < 3) {
    return InvalidArgumentError(fmt::format(
        "TargetsFromPointCloud: k = {} must be >= 3 (a plane needs 3 points); hint: 10-20 suits "
        "photogrammetry clouds",
        k));
  }
  if (cloud.size() < static_cast<size_t>(k) + 1) {
    return InvalidArgumentError(fmt::format(
        "the point cloud has {} points: a surface's normals and areas are estimated from each "
        "point's {} nearest neighbours, so it needs at least {}; use a denser cloud",
        cloud.size(), k, k + 1));
  }
  if (!viewpoint_hint.allFinite()) {
    return InvalidArgumentError(
        fmt::format("TargetsFromPointCloud: viewpoint_hint = ({}, {}, {}) is not finite",
                    viewpoint_hint.x(), viewpoint_hint.y(), viewpoint_hint.z()));
  }
  RETURN_IF_ERROR(cloud.Validate().WithContext("TargetsFromPointCloud"));

  const Vector3dCloud adaptor{.points = &cloud.positions};
  PointKdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(kPointKdTreeLeafSize));

  const auto n = static_cast<int64_t>(cloud.size());
  const size_t neighbours = static_cast<size_t>(k) + 1;  // the point itself and k others
  std::vector<SurfaceTarget> targets(cloud.size());
  // Each point writes only its own target: independent of the thread count.
#pragma omp parallel
  {
    std::vector<uint32_t> indices(neighbours);
    std::vector<double> squared_distances(neighbours);
#pragma omp for schedule(dynamic, 256)
    for (int64_t i = 0; i < n; ++i) {
      const Eigen::Vector3d& p = cloud.positions[i];
      const size_t found =
          tree.knnSearch(p.data(), neighbours, indices.data(), squared_distances.data());
      SCANPLAN_CHECK(found == neighbours) << found << " of " << neighbours << " neighbours";
      // The (k+1)-th smallest distance, self included, is the k-th to
      // another point (a duplicate of p at distance 0 counts as one).
      const double r_k_squared = squared_distances[neighbours - 1];

      Eigen::Vector3d normal = Eigen::Vector3d::Zero();
      if (cloud.normals.size() == cloud.size()) {
        const Eigen::Vector3d given = cloud.normals[i].cast<double>();
        if (given.allFinite() && given.norm() > 1e-12) normal = given.normalized();
      }
      if (normal.isZero()) {
        if (r_k_squared > 0.0) {
          Eigen::Vector3d mean = Eigen::Vector3d::Zero();
          for (size_t j = 0; j < neighbours; ++j) mean += cloud.positions[indices[j]];
          mean /= static_cast<double>(neighbours);
          Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
          for (size_t j = 0; j < neighbours; ++j) {
            const Eigen::Vector3d d = cloud.positions[indices[j]] - mean;
            covariance += d * d.transpose();
          }
          // Eigenvalues ascending: column 0 is the direction of least variance.
          const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
          normal = OrientTowards(solver.eigenvectors().col(0).normalized(), p, viewpoint_hint);
        } else {
          const Eigen::Vector3d to_hint = viewpoint_hint - p;
          normal = to_hint.norm() > 0.0 ? Eigen::Vector3d(to_hint.normalized())
                                        : Eigen::Vector3d::UnitZ();
        }
      }
      targets[i] = SurfaceTarget{.position = p,
                                 .normal = normal,
                                 .area_m2 = std::numbers::pi * r_k_squared / k,
                                 .triangle = -1};
    }
  }
  return targets;
}

}  // namespace scanplan
