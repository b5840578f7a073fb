#pragma once

// A lower bound on the optimal closed tour of a cost matrix, so a tour's
// quality can be measured without a known optimum (thesis section 2.4.4's
// TSP: the gap of a tour to the optimum is at most its gap to this bound).
//
// The Held-Karp 1-tree bound (Held & Karp, "The traveling-salesman problem
// and minimum spanning trees", Operations Research 18, 1970, and part II,
// Mathematical Programming 1, 1971): a 1-tree is a spanning tree of nodes
// 1..n-1 plus the two cheapest edges from node 0. Every tour is a 1-tree, so
// for any node penalties pi the minimum 1-tree under the costs
// c(i, j) + pi_i + pi_j, less 2 sum(pi), is a lower bound on every tour:
//   W(pi) = L(T_pi) - 2 sum_i pi_i <= optimal tour.
// W is maximised by subgradient ascent, pi += t_k (0.6 (d_k - 2) +
// 0.4 (d_{k-1} - 2)) with d the 1-tree's node degrees, and the step size of
// Volgenant & Jonker ("A branch and bound algorithm for the symmetric
// traveling salesman problem based on the 1-tree relaxation", EJOR 9, 1982):
//   t_k = t_1 ((k-1)(2M-5) / (2(M-1)) - (k-2) + (k-1)(k-2) / (2(M-1)(M-2)))
// for iterations k = 1..M, which falls from t_1 to 0 along a parabola, with
// t_1 = initial_step_fraction x W(0) / n. The result is the largest W seen.
// When a 1-tree has every degree 2 it is a tour and the bound is the
// optimum; the ascent stops there.
//
// On random uniform points the Held-Karp bound lies about 0.7-0.8 % below
// the optimum (Johnson, McGeoch & Rothberg 1996); on TSPLIB instances
// typically under 1 %.
//
// Cost: O(n^2) per iteration (Prim's algorithm on the dense matrix), so
// 1,000 iterations on 1,000 nodes take about half a second.
// Single-threaded, deterministic (ties broken by the lowest node id).
// Thread-safe: a pure function of its inputs.

#include <vector>

#include "scanplan/tour/tsp.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct HeldKarpBoundOptions {
  // Subgradient iterations M (each one minimum 1-tree), >= 1. The step size
  // schedule spans exactly these iterations; more iterations give a bound
  // closer to the true Held-Karp bound, linearly more slowly.
  int max_iterations = 1000;
  // t_1 = initial_step_fraction x W(0) / n, the first step size relative to
  // the mean cost of a 1-tree edge; finite and > 0. 0.1 reaches the
  // converged bound of every shipped TSPLIB instance within 0.01 % in 1,000
  // iterations; 0.01 needs about 3 times as many.
  double initial_step_fraction = 0.1;

  // INVALID_ARGUMENT naming the field, its value and the rule it breaks.
  Status Check() const;
};

struct HeldKarpBound {
  // The lower bound on the optimal closed tour, in the matrix's unit: the
  // largest W(pi) seen. For integer costs the optimum is >= ceil(bound).
  // 0 for n <= 1; exactly the tour length for n = 2 and n = 3.
  double bound = 0.0;
  // The 1-trees computed (<= max_iterations).
  int iterations = 0;
  // true when a minimum 1-tree was a tour: then `bound` is the optimum.
  bool tour_found = false;
  // The node penalties pi (matrix units) at which `bound` was reached; n
  // entries (empty for n <= 2).
  std::vector<double> penalties;
};

// The Held-Karp 1-tree bound on the optimal closed tour through every node
// of `costs` (see the file comment). It bounds open paths too when applied
// to the matrix extended by one node at cost 0 from every node. Errors:
// INVALID_ARGUMENT from options.Check() or CheckCostMatrix(costs). The
// bound is valid on any such matrix; it is tight (within a few percent of
// the optimum) on metric ones.
StatusOr<HeldKarpBound> HeldKarpLowerBound(const CostMatrix& costs,
                                           const HeldKarpBoundOptions& options = {});

}  // namespace scanplan
