#include "scanplan/flight/metric_graph.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <queue>
#include <string>
#include <utility>

#include "scanplan/geometry/point_kd_tree.h"

namespace scanplan {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

std::string FormatPoint(const Eigen::Vector3d& p) {
  return fmt::format("({:.6g}, {:.6g}, {:.6g})", p.x(), p.y(), p.z());
}

// Sorted unique pairs (i < j): each node's k nearest other nodes plus every
// node tied with the k-th (within 1e-9 relative), so the set does not depend
// on how the tree breaks ties; then the distance limit.
std::vector<std::pair<int, int>> CandidatePairs(const std::vector<Eigen::Vector3d>& nodes,
                                                const MetricGraphOptions& options) {
  std::vector<std::pair<int, int>> pairs;
  const int n = static_cast<int>(nodes.size());
  if (n < 2) return pairs;
  const Vector3dCloud cloud{.points = &nodes};
  PointKdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kPointKdTreeLeafSize));
  const size_t k = std::min<size_t>(static_cast<size_t>(options.neighbours), nodes.size() - 1);
  std::vector<uint32_t> indices(k + 1);
  std::vector<double> squared_distances(k + 1);
  std::vector<std::pair<uint32_t, double>> within;
  const double max_squared = options.max_leg_distance_m * options.max_leg_distance_m;
  for (int i = 0; i < n; ++i) {
    const double* query = nodes[i].data();
    const size_t found = tree.knnSearch(query, k + 1, indices.data(), squared_distances.data());
    // The farthest of the k + 1 results is at least the k-th distance from
    // i excluding i itself (i is among them unless k + 1 nodes coincide with
    // it, where the k-th distance is 0 too).
    const double kth = squared_distances[found - 1];
    tree.radiusSearch(query, kth * (1.0 + 1e-9) + 1e-300, within, nanoflann::SearchParams());
    for (const auto& [index, squared_distance] : within) {
      const int j = static_cast<int>(index);
      if (j == i) continue;
      if (options.max_leg_distance_m > 0.0 && squared_distance > max_squared) continue;
      pairs.emplace_back(std::min(i, j), std::max(i, j));
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

// Checks a planned leg between nodes a < b and snaps its ends onto them.
Status ValidateLeg(int a, int b, const std::vector<Eigen::Vector3d>& nodes,
                   const MetricGraphOptions& options, GraphLeg* leg) {
  const std::string where =
      fmt::format("MetricGraph::Build: the leg from node {} to node {}", a, b);
  if (leg->points.empty()) {
    return InvalidArgumentError(where +
                                " has no points; hint: a leg lists its polyline from "
                                "node `from` to node `to`, both included");
  }
  for (size_t p = 0; p < leg->points.size(); ++p) {
    if (!leg->points[p].allFinite()) {
      return InvalidArgumentError(fmt::format("{} has a non-finite point {} at index {}", where,
                                              FormatPoint(leg->points[p]), p));
    }
  }
  const double front_off = (leg->points.front() - nodes[a]).norm();
  const double back_off = (leg->points.back() - nodes[b]).norm();
  if (front_off > options.endpoint_tolerance_m || back_off > options.endpoint_tolerance_m) {
    const bool front = front_off > options.endpoint_tolerance_m;
    return InvalidArgumentError(fmt::format(
        "{} {} at {}, {:.6g} m from node {} at {}; hint: a leg must start and end at its nodes "
        "(MetricGraphOptions::endpoint_tolerance_m = {})",
        where, front ? "starts" : "ends",
        FormatPoint(front ? leg->points.front() : leg->points.back()), front ? front_off : back_off,
        front ? a : b, FormatPoint(front ? nodes[a] : nodes[b]), options.endpoint_tolerance_m));
  }
  const double straight = (nodes[b] - nodes[a]).norm();
  const double slack = 2.0 * options.endpoint_tolerance_m + 1e-9 * std::max(1.0, straight);
  if (!std::isfinite(leg->length_m) || leg->length_m < 0.0 || leg->length_m < straight - slack) {
    return InvalidArgumentError(fmt::format(
        "{} has length_m = {}, which must be finite and at least the straight distance {:.6g} m; "
        "hint: length_m is the leg's length in metres",
        where, leg->length_m, straight));
  }
  leg->points.front() = nodes[a];
  leg->points.back() = nodes[b];
  return OkStatus();
}

}  // namespace

Status MetricGraphOptions::Check() const {
  if (neighbours < 1) {
    return InvalidArgumentError(fmt::format(
        "MetricGraphOptions::neighbours = {} must be >= 1 (legs are planned to that many nearest "
        "nodes)",
        neighbours));
  }
  if (!(max_leg_distance_m >= 0.0) || !std::isfinite(max_leg_distance_m)) {
    return InvalidArgumentError(fmt::format(
        "MetricGraphOptions::max_leg_distance_m = {} must be finite and >= 0 metres (0 = no limit)",
        max_leg_distance_m));
  }
  if (!(endpoint_tolerance_m >= 0.0) || !std::isfinite(endpoint_tolerance_m)) {
    return InvalidArgumentError(
        fmt::format("MetricGraphOptions::endpoint_tolerance_m = {} must be finite and >= 0 metres",
                    endpoint_tolerance_m));
  }
  return OkStatus();
}

StatusOr<MetricGraph> MetricGraph::Build(std::vector<Eigen::Vector3d> nodes_in_enu,
                                         const LegPlanner& planner,
                                         const MetricGraphOptions& options,
                                         const ProgressCallback& progress) {
  RETURN_IF_ERROR(options.Check());
  if (nodes_in_enu.empty()) {
    return InvalidArgumentError(
        "MetricGraph::Build: no nodes; hint: node 0 is home, the others are the views");
  }
  for (size_t i = 0; i < nodes_in_enu.size(); ++i) {
    if (!nodes_in_enu[i].allFinite()) {
      return InvalidArgumentError(fmt::format("MetricGraph::Build: node {} is not finite: {}", i,
                                              FormatPoint(nodes_in_enu[i])));
    }
  }
  if (!planner) {
    return InvalidArgumentError("MetricGraph::Build: the leg planner is empty");
  }
  if (nodes_in_enu.size() > static_cast<size_t>(std::numeric_limits<int>::max() / 2)) {
    return InvalidArgumentError(
        fmt::format("MetricGraph::Build: {} nodes are too many", nodes_in_enu.size()));
  }

  MetricGraph graph;
  graph.nodes_ = std::move(nodes_in_enu);
  const std::vector<Eigen::Vector3d>& nodes = graph.nodes_;
  const int n = static_cast<int>(nodes.size());

  // 1.-2. Plan the legs in parallel into slots indexed by pair; everything
  // after this loop reads the slots in pair order.
  const std::vector<std::pair<int, int>> pairs = CandidatePairs(nodes, options);
  const int num_pairs = static_cast<int>(pairs.size());
  std::vector<std::optional<GraphLeg>> planned(pairs.size());
  std::vector<std::string> thrown(pairs.size());
  ProgressTracker tracker(progress, "planning legs", pairs.size());
#pragma omp parallel for schedule(dynamic, 1) if (options.parallel)
  for (int p = 0; p < num_pairs; ++p) {
    if (tracker.cancelled()) continue;
    try {
      planned[p] = planner(pairs[p].first, pairs[p].second);
    } catch (const std::exception& e) {
      thrown[p] = e.what();
      if (thrown[p].empty()) thrown[p] = "(no message)";
    } catch (...) {
      thrown[p] = "(not a std::exception)";
    }
    tracker.Advance();
  }
  if (tracker.cancelled())
    return CancelledError("MetricGraph::Build: cancelled while planning legs");

  // Adjacency over the legs, for the component search.
  std::vector<std::vector<std::pair<int, int>>> adjacent(n);  // (other node, leg index)
  graph.stats_.legs_requested = num_pairs;
  for (int p = 0; p < num_pairs; ++p) {
    const auto [a, b] = pairs[p];
    if (!thrown[p].empty()) {
      return InternalError(fmt::format(
          "MetricGraph::Build: the leg planner threw for node {} to node {}: {}; hint: it must "
          "return std::nullopt, not throw, when there is no leg",
          a, b, thrown[p]));
    }
    if (!planned[p].has_value()) continue;
    GraphLeg& leg = *planned[p];
    RETURN_IF_ERROR(ValidateLeg(a, b, nodes, options, &leg));
    const int index = static_cast<int>(graph.legs_.size());
    graph.legs_.push_back(std::move(leg));
    adjacent[a].emplace_back(b, index);
    adjacent[b].emplace_back(a, index);
  }
  graph.stats_.legs_found = static_cast<int>(graph.legs_.size());

  // 3. Home's component, breadth-first; the rest is reported.
  std::vector<bool> reached(n, false);
  std::queue<int> queue;
  reached[0] = true;
  queue.push(0);
  while (!queue.empty()) {
    const int a = queue.front();
    queue.pop();
    for (const auto& [b, leg] : adjacent[a]) {
      if (!reached[b]) {
        reached[b] = true;
        queue.push(b);
      }
    }
  }
  graph.local_of_node_.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    if (reached[i]) {
      graph.local_of_node_[i] = static_cast<int>(graph.component_.size());
      graph.component_.push_back(i);
    } else {
      graph.disconnected_.push_back(i);
    }
  }

  // 4. Floyd-Warshall with next hops over the component. Edges are the legs
  // (at most one per pair: pairs are unique). The thesis's AddEdge is not
  // needed here (see metric_graph.h, ThesisAddEdge).
  const int m = static_cast<int>(graph.component_.size());
  Eigen::MatrixXd& d = graph.distances_;
  Eigen::MatrixXi& next = graph.next_;
  d.setConstant(m, m, kInfinity);
  next.setConstant(m, m, -1);
  graph.leg_of_.setConstant(m, m, -1);
  for (int a = 0; a < m; ++a) d(a, a) = 0.0;
  for (int a = 0; a < m; ++a) {
    for (const auto& [other, leg] : adjacent[graph.component_[a]]) {
      const int b = graph.local_of_node_[other];
      d(a, b) = graph.legs_[leg].length_m;
      next(a, b) = b;
      graph.leg_of_(a, b) = leg;
    }
  }
  // Column j of pass k reads only column k and d(k, j), which pass k does
  // not change (d(k, k) = 0), so columns are independent: parallel and
  // thread-count independent. The matrix stays exactly symmetric: the test
  // for (j, i) adds the same two numbers as the one for (i, j), and so next
  // hops make NodePath(j, i) the reverse of NodePath(i, j). Strict < keeps
  // the first route found on ties. Parallel only from 256 nodes: below, the
  // barrier after each pass costs more than the pass.
  for (int k = 0; k < m; ++k) {
#pragma omp parallel for schedule(static) if (m >= 256)
    for (int j = 0; j < m; ++j) {
      const double d_kj = d(k, j);
      if (d_kj == kInfinity) continue;
      for (int i = 0; i < m; ++i) {
        const double through_k = d(i, k) + d_kj;
        if (through_k < d(i, j)) {
          d(i, j) = through_k;
          next(i, j) = next(i, k);
        }
      }
    }
  }
  for (int a = 0; a < m; ++a) {
    for (int b = a + 1; b < m; ++b) {
      const int leg = graph.leg_of_(a, b);
      if (leg >= 0 && d(a, b) < graph.legs_[leg].length_m) ++graph.stats_.legs_shortcut;
    }
  }
  return graph;
}

bool MetricGraph::InComponent(int i) const {
  SCANPLAN_CHECK(i >= 0 && i < num_nodes()) << "node " << i << " of " << num_nodes();
  return local_of_node_[i] >= 0;
}

double MetricGraph::distance(int i, int j) const {
  if (!InComponent(i) || !InComponent(j)) return kInfinity;
  return distances_(local_of_node_[i], local_of_node_[j]);
}

std::vector<int> MetricGraph::NodePath(int i, int j) const {
  std::vector<int> path;
  if (!InComponent(i) || !InComponent(j)) return path;
  const int target = local_of_node_[j];
  int a = local_of_node_[i];
  path.push_back(i);
  while (a != target) {
    a = next_(a, target);
    SCANPLAN_CHECK(a >= 0 && static_cast<int>(path.size()) <= static_cast<int>(component_.size()))
        << "broken next-hop matrix from node " << i << " to node " << j;
    path.push_back(component_[a]);
  }
  return path;
}

void MetricGraph::AppendLeg(int a, int b, bool skip_first,
                            std::vector<Eigen::Vector3d>* out) const {
  const int leg = leg_of_(a, b);
  SCANPLAN_CHECK(leg >= 0) << "no leg between component nodes " << a << " and " << b;
  const std::vector<Eigen::Vector3d>& points = legs_[leg].points;
  const size_t start = skip_first ? 1 : 0;
  if (component_[a] < component_[b]) {
    out->insert(out->end(), points.begin() + static_cast<std::ptrdiff_t>(start), points.end());
  } else {
    out->insert(out->end(), points.rbegin() + static_cast<std::ptrdiff_t>(start), points.rend());
  }
}

std::vector<Eigen::Vector3d> MetricGraph::Path(int i, int j) const {
  std::vector<Eigen::Vector3d> polyline;
  const std::vector<int> hops = NodePath(i, j);
  if (hops.empty()) return polyline;
  if (hops.size() == 1) {
    polyline.push_back(nodes_[i]);
    return polyline;
  }
  for (size_t h = 0; h + 1 < hops.size(); ++h) {
    AppendLeg(local_of_node_[hops[h]], local_of_node_[hops[h + 1]], /*skip_first=*/h > 0,
              &polyline);
  }
  return polyline;
}

void ThesisAddEdge(int u, int v, double cost, Eigen::MatrixXd* g) {
  Eigen::MatrixXd& m = *g;
  const int n = static_cast<int>(m.rows());
  SCANPLAN_CHECK(m.cols() == n && u >= 0 && u < n && v >= 0 && v < n && u != v && cost >= 0.0)
      << "ThesisAddEdge(" << u << ", " << v << ", " << cost << ") on " << m.rows() << " x "
      << m.cols();
  // The best two-hop route u-k-v, if it beats the edge.
  double c = cost;
  for (int k = 0; k < n; ++k) c = std::min(c, m(u, k) + m(k, v));
  m(u, v) = m(v, u) = c;
  // Entries the new edge improves are re-added, recursively.
  for (int k = 0; k < n; ++k) {
    if (m(k, u) + c < m(k, v)) {
      const double shorter = m(k, u) + c;
      m(k, v) = m(v, k) = kInfinity;
      ThesisAddEdge(k, v, shorter, g);
    }
    if (c + m(v, k) < m(u, k)) {
      const double shorter = c + m(v, k);
      m(u, k) = m(k, u) = kInfinity;
      ThesisAddEdge(u, k, shorter, g);
    }
  }
}

}  // namespace scanplan
