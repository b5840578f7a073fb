#include "scanplan/clustering/dbscan.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>

#include "scanplan/geometry/point_kd_tree.h"

namespace scanplan {
namespace {

// Internal label of a point no cluster has taken (yet).
constexpr int32_t kFree = -1;

// nanoflann keeps a point when dist^2 < radius; the thesis's neighbourhood is
// dist <= eps, so the bound is the next double above eps^2.
double SearchBound(double epsilon_m) {
  return std::nextafter(epsilon_m * epsilon_m, std::numeric_limits<double>::infinity());
}

// Result set that only counts neighbours and stops the search once `enough`
// are found: deciding "core or not" needs no more. Method names are
// nanoflann's result-set interface.
class CountingResultSet {
 public:
  using DistanceType = double;
  using IndexType = uint32_t;

  CountingResultSet(double bound, int enough) : bound_(bound), enough_(enough) {}

  // NOLINTNEXTLINE(readability-identifier-naming): nanoflann's name
  bool addPoint(double dist, uint32_t /*index*/) {
    if (dist < bound_ && ++count_ >= enough_) return false;  // stop searching
    return true;
  }
  // NOLINTNEXTLINE(readability-identifier-naming): nanoflann's name
  double worstDist() const { return bound_; }
  // NOLINTNEXTLINE(readability-identifier-naming): nanoflann's name
  bool full() const { return true; }
  int neighbour_count() const { return count_; }

 private:
  double bound_;
  int enough_;
  int count_ = 0;
};

// Result set that collects the neighbours no cluster has taken yet; the
// others cannot join, so they are not worth storing or sorting.
class FreeNeighbourResultSet {
 public:
  using DistanceType = double;
  using IndexType = uint32_t;

  FreeNeighbourResultSet(double bound, const std::vector<int32_t>& labels,
                         std::vector<uint32_t>& out)
      : bound_(bound), labels_(labels), out_(out) {}

  // NOLINTNEXTLINE(readability-identifier-naming): nanoflann's name
  bool addPoint(double dist, uint32_t index) {
    if (dist < bound_ && labels_[index] == kFree) out_.push_back(index);
    return true;
  }
  // NOLINTNEXTLINE(readability-identifier-naming): nanoflann's name
  double worstDist() const { return bound_; }
  // NOLINTNEXTLINE(readability-identifier-naming): nanoflann's name
  bool full() const { return true; }

 private:
  double bound_;
  const std::vector<int32_t>& labels_;
  std::vector<uint32_t>& out_;
};

std::string FormatVector(const Eigen::Vector3d& v) {
  return fmt::format("({}, {}, {})", v.x(), v.y(), v.z());
}

Status CheckPoint(const ClusterPoint& point, size_t index) {
  if (!point.position.allFinite()) {
    return InvalidArgumentError(fmt::format(
        "Dbscan: points[{}].position = {} is not finite; hint: drop points without a position",
        index, FormatVector(point.position)));
  }
  if (!point.normal.allFinite()) {
    return InvalidArgumentError(fmt::format(
        "Dbscan: points[{}].normal = {} is not finite; hint: drop points without a normal", index,
        FormatVector(point.normal)));
  }
  if (!(point.normal.squaredNorm() > 0.0)) {
    return InvalidArgumentError(
        fmt::format("Dbscan: points[{}].normal = {} has zero length; hint: give each point its "
                    "surface normal (drop degenerate triangles)",
                    index, FormatVector(point.normal)));
  }
  if (!std::isfinite(point.weight) || !(point.weight > 0.0)) {
    return InvalidArgumentError(fmt::format(
        "Dbscan: points[{}].weight = {} must be finite and > 0; hint: use 1 or the area the "
        "point stands for",
        index, point.weight));
  }
  return OkStatus();
}

// Strict weak order on the full tuple (position, normal, weight); exact
// duplicates compare equal (the caller orders them by input index).
bool CanonicalLess(const ClusterPoint& a, const ClusterPoint& b) {
  for (int i = 0; i < 3; ++i) {
    if (a.position[i] != b.position[i]) return a.position[i] < b.position[i];
  }
  for (int i = 0; i < 3; ++i) {
    if (a.normal[i] != b.normal[i]) return a.normal[i] < b.normal[i];
  }
  return a.weight < b.weight;
}

}  // namespace

Status DbscanOptions::Check() const {
  if (!std::isfinite(epsilon_m) || !(epsilon_m > 0.0)) {
    return InvalidArgumentError(fmt::format(
        "DbscanOptions::epsilon_m = {} must be finite and > 0 (the neighbourhood radius in metres)",
        epsilon_m));
  }
  if (min_points < 1) {
    return InvalidArgumentError(fmt::format(
        "DbscanOptions::min_points = {} must be >= 1 (neighbours of a core point, itself included)",
        min_points));
  }
  if (max_points != 0 && max_points < min_points) {
    return InvalidArgumentError(
        fmt::format("DbscanOptions::max_points = {} must be 0 (unlimited) or >= "
                    "DbscanOptions::min_points = {}",
                    max_points, min_points));
  }
  if (!std::isfinite(max_angle_deg) || !(max_angle_deg > 0.0) || max_angle_deg > 180.0) {
    return InvalidArgumentError(fmt::format(
        "DbscanOptions::max_angle_deg = {} must be in (0, 180] degrees (180 = no normal limit)",
        max_angle_deg));
  }
  return OkStatus();
}

StatusOr<DbscanResult> Dbscan(std::span<const ClusterPoint> points, const DbscanOptions& options) {
  RETURN_IF_ERROR(options.Check());
  if (points.size() > static_cast<size_t>(std::numeric_limits<int>::max())) {
    return InvalidArgumentError(
        fmt::format("Dbscan: {} points exceed the limit of {}; hint: cluster in tiles",
                    points.size(), std::numeric_limits<int>::max()));
  }
  for (size_t i = 0; i < points.size(); ++i) RETURN_IF_ERROR(CheckPoint(points[i], i));

  DbscanResult result;
  const size_t n = points.size();
  if (n == 0) return result;

  // 1. Canonical order: order[rank] = input index. Everything below works in
  //    ranks, so nothing depends on the input order.
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    if (CanonicalLess(points[a], points[b])) return true;
    if (CanonicalLess(points[b], points[a])) return false;
    return a < b;  // exact duplicates: input order
  });
  std::vector<Eigen::Vector3d> positions(n);
  std::vector<Eigen::Vector3d> normals(n);  // unit
  std::vector<double> weights(n);
  for (size_t rank = 0; rank < n; ++rank) {
    const ClusterPoint& point = points[order[rank]];
    positions[rank] = point.position;
    normals[rank] = point.normal.normalized();
    weights[rank] = point.weight;
  }

  // 2. KD-tree over the ranked positions.
  // The tree is over the positions in canonical (rank) order, so its
  // indices are ranks.
  const Vector3dCloud cloud{.points = &positions};
  PointKdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kPointKdTreeLeafSize));
  tree.buildIndex();
  const double bound = SearchBound(options.epsilon_m);
  const nanoflann::SearchParams unsorted(32, 0.0f, false);

  // 3. Core points: |N_eps(p)| >= MinPoints, p included.
  std::vector<uint8_t> is_core(n, 1);
  if (options.min_points > 1) {
    for (size_t rank = 0; rank < n; ++rank) {
      CountingResultSet counter(bound, options.min_points);
      tree.findNeighbors(counter, positions[rank].data(), unsorted);
      is_core[rank] = counter.neighbour_count() >= options.min_points ? 1 : 0;
    }
  }

  // 4. Grow clusters from the free core points in rank order. `members`
  //    doubles as the breadth-first queue of each cluster: a cluster's members
  //    are members[begin[c], begin[c + 1]), in the order they joined.
  const bool limit_angle = options.max_angle_deg < 180.0;
  const double cos_max_angle = std::cos(options.max_angle_deg * std::numbers::pi / 180.0);
  const size_t max_points = options.max_points > 0 ? static_cast<size_t>(options.max_points) : n;
  std::vector<int32_t> labels(n, kFree);
  std::vector<uint32_t> members;
  members.reserve(n);
  std::vector<size_t> begin;
  std::vector<uint32_t> free_neighbours;
  for (uint32_t seed = 0; seed < n; ++seed) {
    if (labels[seed] != kFree || !is_core[seed]) continue;
    const auto cluster = static_cast<int32_t>(begin.size());
    const size_t first = members.size();
    begin.push_back(first);
    labels[seed] = cluster;
    members.push_back(seed);
    // Running weighted sum of unit normals; its direction is the mean normal.
    Eigen::Vector3d normal_sum = weights[seed] * normals[seed];
    for (size_t head = first; head < members.size() && members.size() - first < max_points;
         ++head) {
      const uint32_t member = members[head];
      if (!is_core[member]) continue;  // border points do not grow the cluster
      free_neighbours.clear();
      FreeNeighbourResultSet collector(bound, labels, free_neighbours);
      tree.findNeighbors(collector, positions[member].data(), unsorted);
      std::sort(free_neighbours.begin(), free_neighbours.end());
      for (const uint32_t candidate : free_neighbours) {
        if (members.size() - first >= max_points) break;
        const Eigen::Vector3d& normal = normals[candidate];
        // angle(normal, mean) <= MaxAngle  <=>  normal . sum >= cos(MaxAngle) |sum|.
        if (limit_angle && normal.dot(normal_sum) < cos_max_angle * normal_sum.norm()) continue;
        labels[candidate] = cluster;
        members.push_back(candidate);
        normal_sum += weights[candidate] * normal;
      }
    }
  }
  const size_t num_clusters = begin.size();
  begin.push_back(members.size());

  // 5. Number clusters by their smallest member rank. Seeds increase with the
  //    cluster index, but a cluster may take a smaller-ranked non-core point
  //    (or one an earlier cluster's MaxAngle turned away), so sort.
  for (size_t c = 0; c < num_clusters; ++c) {
    std::sort(members.begin() + static_cast<std::ptrdiff_t>(begin[c]),
              members.begin() + static_cast<std::ptrdiff_t>(begin[c + 1]));
  }
  std::vector<uint32_t> cluster_order(num_clusters);
  std::iota(cluster_order.begin(), cluster_order.end(), 0u);
  std::sort(cluster_order.begin(), cluster_order.end(),
            [&](uint32_t a, uint32_t b) { return members[begin[a]] < members[begin[b]]; });
  std::vector<int> final_index(num_clusters);
  for (size_t i = 0; i < num_clusters; ++i) final_index[cluster_order[i]] = static_cast<int>(i);

  // 6. Summaries, summed in rank order so they are bit-identical for any
  //    input order; labels and member lists in input numbering.
  result.labels.assign(n, kNoiseLabel);
  result.clusters.resize(num_clusters);
  for (size_t c = 0; c < num_clusters; ++c) {
    Cluster& out = result.clusters[static_cast<size_t>(final_index[c])];
    Eigen::Vector3d position_sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
    out.members.reserve(begin[c + 1] - begin[c]);
    for (size_t k = begin[c]; k < begin[c + 1]; ++k) {
      const uint32_t rank = members[k];
      position_sum += weights[rank] * positions[rank];
      normal_sum += weights[rank] * normals[rank];
      out.weight += weights[rank];
      out.bounds.extend(positions[rank]);
      out.members.push_back(static_cast<int>(order[rank]));
      result.labels[order[rank]] = final_index[c];
    }
    std::sort(out.members.begin(), out.members.end());
    out.centroid = position_sum / out.weight;
    const double length = normal_sum.norm();
    out.mean_normal = length > 0.0 ? Eigen::Vector3d(normal_sum / length)
                                   : Eigen::Vector3d(Eigen::Vector3d::Zero());
  }
  result.num_noise =
      static_cast<int>(std::count(result.labels.begin(), result.labels.end(), kNoiseLabel));
  return result;
}

}  // namespace scanplan
