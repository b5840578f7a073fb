#pragma once
// A KD-tree over 3D points: nanoflann's static index over a vector of
// Eigen::Vector3d, for nearest-neighbour and radius queries (pair selection,
// normal estimation, DBSCAN, distances to reference clouds).
//
// The tree refers to the vector; it must outlive the tree and not change.
// Queries (knnSearch, radiusSearch, findNeighbors) are const and safe from
// many threads at once. nanoflann's radius is SQUARED and a point is found
// when its squared distance is < that radius.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <nanoflann.hpp>
#include <vector>

namespace scanplan {

// nanoflann's dataset interface (its method names) over the points.
struct Vector3dCloud {
  const std::vector<Eigen::Vector3d>* points = nullptr;

  // NOLINTNEXTLINE(readability-identifier-naming): nanoflann's name
  size_t kdtree_get_point_count() const { return points->size(); }
  // NOLINTNEXTLINE(readability-identifier-naming): nanoflann's name
  double kdtree_get_pt(size_t index, size_t dim) const {
    return (*points)[index][static_cast<Eigen::Index>(dim)];
  }
  // No precomputed bounding box: nanoflann computes it.
  template <typename Box>
  // NOLINTNEXTLINE(readability-identifier-naming): nanoflann's name
  bool kdtree_get_bbox(Box& /*box*/) const {
    return false;
  }
};

using PointKdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Vector3dCloud>,
                                        Vector3dCloud, 3, uint32_t>;

// Leaf size 10: nanoflann's usual choice for 3D queries.
inline constexpr size_t kPointKdTreeLeafSize = 10;

}  // namespace scanplan
