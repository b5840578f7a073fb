#pragma once

// The travelling salesman tour through the views (thesis section 2.4.4,
// "Travelling salesman problem"): on a metric cost matrix (the flight
// module's Floyd-Warshall completed graph, or a TSPLIB instance) find a
// closed tour from home (node 0) back home, or an open path that starts at
// home and ends anywhere.
//
// Methods:
//   kMstTwoApprox  the thesis's algorithm: Prim's minimum spanning tree from
//                  node 0, visited in preorder (Cormen et al., "Introduction
//                  to Algorithms", APPROX-TSP-TOUR). Closed: <= 2 x optimum
//                  on a metric matrix. Open: the preorder path without the
//                  return, <= 2 x MST <= 2 x the optimal open path.
//   kChristofides  Christofides (1976): the MST plus a minimum-weight perfect
//                  matching of its odd-degree vertices (Boost Graph's
//                  maximum_weighted_matching on transformed integer weights,
//                  Edmonds' blossom algorithm), an Euler tour of the union,
//                  shortcut to a Hamiltonian cycle. Closed: <= 1.5 x optimum
//                  on a metric matrix (up to the integer rounding of the
//                  matching weights, relative 1e-9). Open: the closed tour
//                  with the longer of node 0's two tour edges dropped (no
//                  approximation guarantee for open paths; Hoogeveen's 5/3
//                  variant is not implemented).
//   kLocalSearch   (default) greedy-edge start (Bentley 1992), then 2-opt and
//                  Or-opt (segments of 1-3 nodes, either orientation) over
//                  neighbour lists of the k nearest nodes with don't-look bits
//                  (Bentley 1992; Johnson & McGeoch 1997) and, where those
//                  find nothing, a depth-limited Lin-Kernighan move (Lin &
//                  Kernighan 1973, in Johnson & McGeoch's flip form: up to
//                  lin_kernighan_depth sequential 2-opt flips, breadth 3 and
//                  2 at the first two levels, 1 deeper, the best prefix
//                  kept), then iterated local search (Lourenco, Martin &
//                  Stuetzle 2003): a segment
//                  double-bridge kick (Martin, Otto & Felten 1991) on a short
//                  stretch of the tour, local search again from the kicked
//                  nodes, keep the result when it is no longer (equal
//                  tours are taken too, to walk plateaus), else go back.
//                  On random uniform 1,000-point instances 1 s of it ends
//                  about 0.9-1.1 % above the Held-Karp bound
//                  (lower_bound.h), so within about 1 % of the optimum.
//                  Open paths are solved as closed tours through an extra
//                  node that is free to reach from node 0 and costs a large
//                  constant from every other node, so it sits between node 0
//                  and the path's end.
//
// The cost matrix is dense, square, symmetric, finite, non-negative with a
// zero diagonal (entries in any unit: metres, seconds, TSPLIB integers). The
// methods' guarantees need the triangle inequality (the flight module's
// metric closure gives it); the solvers run on any such matrix.
//
// Determinism: the same matrix, options and seed give the same tour when
// the round limit (max_rounds) ends the search; when the time limit ends it,
// the number of rounds done depends on the machine's speed, and so may the
// tour. Tests and reproducible runs set max_rounds. Single-threaded.
// Thread-safe: pure functions of their inputs.

#include <Eigen/Core>
#include <cstdint>
#include <string_view>
#include <vector>

#include "scanplan/util/status.h"

namespace scanplan {

// Dense symmetric cost matrix: entry (i, j) is the cost of going from node i
// to node j (metres, seconds or TSPLIB units; one unit for the whole matrix).
using CostMatrix = Eigen::MatrixXd;

enum class TourMethod {
  kMstTwoApprox,  // thesis: preorder walk of Prim's MST (2-approximation)
  kChristofides,  // MST + minimum-weight perfect matching (1.5-approximation)
  kLocalSearch,   // greedy + 2-opt/Or-opt/Lin-Kernighan + iterated local search
};

// "mst", "christofides", "local".
std::string_view TourMethodName(TourMethod method);
// Inverse of TourMethodName; INVALID_ARGUMENT naming the text and the choices.
StatusOr<TourMethod> ParseTourMethod(std::string_view name);

struct TourOptions {
  // Which algorithm builds the tour (see the file comment).
  TourMethod method = TourMethod::kLocalSearch;
  // true: a closed tour from node 0 back to node 0 (its length includes the
  // return). false: an open path that starts at node 0 (home) and ends at
  // whichever node makes it shortest.
  bool closed = true;
  // kLocalSearch only: wall-clock limit of the iterated local search,
  // seconds, finite and >= 0; 0 = no time limit (then max_rounds must be
  // > 0). A cap: the construction and the first local search always run
  // to the end; max_rounds usually ends the search first below ~200 cities,
  // this limit above.
  double time_limit_s = 1.0;
  // kLocalSearch only: the number of kicks (rounds) of the iterated local
  // search, >= 0; 0 = no round limit (then time_limit_s must be > 0). A round
  // limit makes the result independent of the machine's speed: 50,000
  // rounds take about 0.3-0.9 s on 50-130 cities (one busy 2020s x86 core),
  // so there the rounds usually end the search; on 1,000 cities they take
  // more than 1 s, and the time limit ends it.
  int64_t max_rounds = 50000;
  // kLocalSearch only: the size of each node's neighbour list (its nearest
  // nodes by cost), which the moves search; >= 2. 5-10 is usual: more
  // finds slightly better local optima, more slowly.
  int neighbours = 10;
  // kLocalSearch only: the most flips (2-opt steps) of one Lin-Kernighan
  // move, tried where 2-opt and Or-opt find nothing; 0..50, 0 = no
  // Lin-Kernighan (2-opt and Or-opt only).
  int lin_kernighan_depth = 6;
  // kLocalSearch only: seed of the kicks' random numbers (util/random.h).
  uint64_t seed = 1;

  // INVALID_ARGUMENT naming the field, its value and the rule it breaks.
  Status Check() const;
};

struct TourResult {
  // The nodes in visiting order; order[0] == 0 (home) and every node appears
  // exactly once. A closed tour returns from order.back() to node 0.
  std::vector<int> order;
  // Length of the tour in the matrix's unit, with the return edge when
  // closed (TourLength(costs, order, closed)).
  double length = 0.0;
  // kLocalSearch: the kicks done by the iterated local search; 0 otherwise.
  int64_t rounds = 0;
  // Wall-clock seconds the solver took.
  double seconds = 0.0;
};

// INVALID_ARGUMENT when `costs` is not square, has a non-finite or negative
// entry, a non-zero diagonal entry or is not symmetric (|c(i,j) - c(j,i)| >
// 1e-9 x max(1, |c(i,j)|)); the message names the entry, e.g. "cost matrix
// entry (3, 5) = -1 is negative". An empty (0 x 0) matrix is valid.
Status CheckCostMatrix(const CostMatrix& costs);

// Sum of costs(order[i], order[i + 1]), plus costs(order.back(),
// order.front()) when `closed`. 0 for fewer than two nodes. Does not check
// the order (ids must be valid rows of `costs`).
double TourLength(const CostMatrix& costs, const std::vector<int>& order, bool closed);

// The tour (or open path from node 0) through every node of `costs` by
// options.method. n = 0 gives an empty order; n = 1, 2 and 3 are solved
// exactly by every method. Errors: INVALID_ARGUMENT from options.Check() or
// CheckCostMatrix(costs).
StatusOr<TourResult> SolveTour(const CostMatrix& costs, const TourOptions& options = {});

}  // namespace scanplan
