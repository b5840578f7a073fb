#pragma once

// The metric graph over home and the reachable views (thesis section 2.4.3,
// Feldsam 2019, "Triangle inequality"): legs (collision-free paths found by a
// caller-supplied planner, e.g. A* in the flight zone) are planned only
// between nearby nodes, compressed into weighted edges, and completed by
// Floyd-Warshall with path recovery into a complete graph whose distances
// satisfy the triangle inequality, as a metric TSP approximation needs
// (section 2.4.4). Only the connected component of home is kept; the nodes
// outside it are reported, never silently dropped.
//
//   nodes (ENU)     legs (planner)        compressed          complete (FW)
//   0 . 1 . 2       0~~1~~2               0--1--2             d(0,2) = d(0,1)+d(1,2)
//       .  \           \    \                \  |             path(0,2) = leg01+leg12
//       3   4           3    4                3 4
//
// On the thesis's recursive AddEdge (its Algorithm 3), see ThesisAddEdge
// below: it and Floyd-Warshall each compute the same metric closure, so
// running both is redundant; Build inserts each leg as a plain edge and lets
// Floyd-Warshall (which also keeps the routes) do the rest.
//
// Frames and units: local ENU metres, z up. Node 0 is home.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <vector>

#include "scanplan/util/progress.h"
#include "scanplan/util/status.h"

namespace scanplan {

// One collision-free leg between two nodes, as a planner returns it.
struct GraphLeg {
  // Polyline from node `from` to node `to`, both ends included, in ENU
  // metres. Its ends must lie within MetricGraphOptions::endpoint_tolerance_m
  // of the two node positions (Build then snaps them exactly onto the nodes).
  std::vector<Eigen::Vector3d> points;
  // Cost of the leg in metres (normally the polyline's length); finite and
  // at least the straight distance between the nodes.
  double length_m = 0.0;
};

// Plans the leg from node `from` to node `to` (indices into the node list,
// from < to always), or returns std::nullopt when there is no safe leg. Legs
// are taken as symmetric: the leg from `to` to `from` is the same polyline
// reversed. Called from many threads at once when MetricGraphOptions::parallel
// is true, so it must be thread-safe; it should not throw (an exception is
// caught and returned as an INTERNAL Status).
using LegPlanner = std::function<std::optional<GraphLeg>(int from, int to)>;

struct MetricGraphOptions {
  // Legs are planned from each node to its `neighbours` nearest other nodes
  // (straight distance; every node tied with the k-th nearest is included
  // too, so the choice does not depend on the KD-tree), and the pair set is
  // symmetrised. >= 1. The thesis plans only between nearby cameras "in
  // favour of speed"; Floyd-Warshall completes the graph.
  int neighbours = 10;
  // Straight distance in metres above which no leg is planned even between
  // neighbours; 0 = no limit. >= 0.
  double max_leg_distance_m = 0.0;
  // Plans the legs in parallel with OpenMP (the planner must be
  // thread-safe). The result does not depend on it or on the thread count.
  bool parallel = true;
  // How far, in metres, a leg's first and last points may lie from its
  // nodes. >= 0.
  double endpoint_tolerance_m = 1e-6;

  // INVALID_ARGUMENT naming `MetricGraphOptions::field = value` when a field
  // is out of range.
  Status Check() const;
};

// Counts from Build, for reports.
struct MetricGraphStats {
  // Node pairs for which a leg was requested from the planner.
  int legs_requested = 0;
  // Of those, the pairs for which the planner found a leg.
  int legs_found = 0;
  // Pairs of the component whose Floyd-Warshall distance is shorter than a
  // planned direct leg (the planner's leg was not the shortest route, e.g.
  // a heuristic A*): the cases the thesis's AddEdge was written for.
  int legs_shortcut = 0;
};

// An immutable metric graph. Thread safety: all methods are const and safe
// to call from many threads at once.
class MetricGraph {
 public:
  // Builds the graph over `nodes_in_enu` (node 0 = home, the others usually
  // the reachable views) with legs from `planner`:
  //  1. candidate pairs: each node's `neighbours` nearest nodes (nanoflann
  //     KD-tree), within max_leg_distance_m, as sorted unique pairs (i < j);
  //  2. the legs of all pairs are planned (in parallel when asked) into a
  //     vector indexed by pair, then inserted in pair order, so the graph
  //     does not depend on the thread count;
  //  3. home's connected component over the legs (breadth-first);
  //  4. Floyd-Warshall with a next-hop matrix over that component.
  // `progress` gets stage "planning legs" (one unit per pair) and may cancel.
  // Cost: O(n k) planner calls, O(m^3) time and O(m^2) memory for m
  // component nodes.
  // Errors: INVALID_ARGUMENT for bad options, no nodes, a non-finite node, an
  // empty planner, or a malformed leg (empty, non-finite, ends off its nodes,
  // length below the straight distance), naming the pair; INTERNAL when the
  // planner throws; CANCELLED when `progress` asks to stop.
  static StatusOr<MetricGraph> Build(std::vector<Eigen::Vector3d> nodes_in_enu,
                                     const LegPlanner& planner,
                                     const MetricGraphOptions& options = {},
                                     const ProgressCallback& progress = {});

  // Number of nodes given to Build (in and out of the component).
  int num_nodes() const { return static_cast<int>(nodes_.size()); }
  // The node positions given to Build, ENU metres.
  // NOLINTNEXTLINE(readability-identifier-naming): accessor
  const std::vector<Eigen::Vector3d>& nodes() const { return nodes_; }

  // Nodes connected to home (node 0) by legs, ascending; starts with 0.
  // NOLINTNEXTLINE(readability-identifier-naming): accessor
  const std::vector<int>& component() const { return component_; }
  // Nodes not connected to home, ascending: they cannot be flown to.
  // NOLINTNEXTLINE(readability-identifier-naming): accessor
  const std::vector<int>& disconnected() const { return disconnected_; }
  // Whether node `i` is in home's component. `i` must be in [0, num_nodes()).
  bool InComponent(int i) const;

  // Shortest flight distance in metres between nodes i and j over the legs;
  // 0 when i == j; +infinity when either is outside home's component.
  // Satisfies d(i,k) <= d(i,j) + d(j,k) and d(i,j) == d(j,i) exactly.
  // Indices out of [0, num_nodes()) are a bug (CHECK).
  // NOLINTNEXTLINE(readability-identifier-naming): accessor
  double distance(int i, int j) const;

  // Nodes visited from i to j (both included) along the shortest route; {i}
  // when i == j; empty when either is outside home's component. NodePath(j,
  // i) is NodePath(i, j) reversed.
  std::vector<int> NodePath(int i, int j) const;

  // The world polyline from node i to node j: the legs along NodePath(i, j)
  // concatenated, each joint once; {node i} when i == j; empty when either
  // is outside home's component. Its length is distance(i, j) when the
  // planner's length_m are polyline lengths.
  std::vector<Eigen::Vector3d> Path(int i, int j) const;

  // Dense distances between the component's nodes, in component() order
  // (row/column 0 = home), metres: symmetric, zero diagonal, finite, metric.
  // The input of the tour solver.
  const Eigen::MatrixXd& component_distances() const { return distances_; }

  // NOLINTNEXTLINE(readability-identifier-naming): accessor
  const MetricGraphStats& stats() const { return stats_; }

 private:
  MetricGraph() = default;

  // Appends leg `a`-`b` (component indices, adjacent) oriented from a to b,
  // without its first point when `skip_first`.
  void AppendLeg(int a, int b, bool skip_first, std::vector<Eigen::Vector3d>* out) const;

  std::vector<Eigen::Vector3d> nodes_;
  std::vector<int> component_;
  std::vector<int> disconnected_;
  // Node index -> index in component_, or -1.
  std::vector<int> local_of_node_;
  // m x m Floyd-Warshall distances over component_.
  Eigen::MatrixXd distances_;
  // m x m next hop: next_(a, b) = the component index after a on the
  // shortest route from a to b (b when they share a leg); -1 for a == b.
  Eigen::MatrixXi next_;
  // m x m index into legs_ of the direct leg between a and b, or -1.
  Eigen::MatrixXi leg_of_;
  // Planned legs, oriented from the lower node index to the higher, ends
  // snapped onto the nodes.
  std::vector<GraphLeg> legs_;
  MetricGraphStats stats_;
};

// The thesis's Algorithm 3, "Recursive AddEdge function holding triangle
// inequality", reproduced for comparison (Build does not use it).
//
// `g` is a symmetric n x n adjacency matrix: 0 on the diagonal, +infinity
// where there is no edge. AddEdge(u, v, c) first lowers c to the best two-hop
// route u-k-v, writes g(u,v) = g(v,u) = c, then for every k whose route
// through the new edge (k-u-v or u-v-k) beats g(k,v) or g(u,k), recursively
// re-adds that entry with the shorter cost. So it writes entries for pairs
// that have no leg too: it is an incremental all-pairs shortest-path update,
// and after all edges g is the shortest-path closure (tested: Floyd-Warshall
// after it changes nothing, and it equals Floyd-Warshall over the plain
// edges).
//
// Why Build does not use it:
//  * The thesis runs both, AddEdge and then Floyd-Warshall "to find the
//    missing edges"; either alone gives the same metric, so one is wasted.
//    Floyd-Warshall's distances satisfy the triangle inequality by
//    themselves: a route i-j plus a route j-k is a route i-k, so the
//    shortest i-k is no longer. Plain edges + Floyd-Warshall is the simpler
//    of the two.
//  * AddEdge loses the routes: an entry it writes is no longer a leg, so the
//    polyline behind it is unknown unless a route is stored with every
//    entry, which is what Floyd-Warshall's next-hop matrix does anyway.
//  * Its cost: O(n) per call and a recursion whose depth and count are not
//    bounded by n (each call lowers one entry strictly), against Floyd-
//    Warshall's O(n^3) once.
//  * As printed, its first loop compares g(u,k) + g(k,v) with the original
//    `cost`, not with the running c, so it keeps the LAST improving k, not
//    the best; this implementation uses the running minimum.
//
// `u`, `v` in [0, n), u != v; `cost` >= 0. Not thread-safe on one `g`.
void ThesisAddEdge(int u, int v, double cost, Eigen::MatrixXd* g);

}  // namespace scanplan
