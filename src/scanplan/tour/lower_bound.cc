#include "scanplan/tour/lower_bound.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace scanplan {
namespace {

// A minimum 1-tree under c(i, j) + pi_i + pi_j: Prim's tree over nodes
// 1..n-1 (from node 1, ties to the lowest id) plus node 0's two cheapest
// edges. Writes the node degrees; returns the tree's modified length.
double MinimumOneTree(const CostMatrix& costs, const std::vector<double>& pi,
                      std::vector<int>& degree) {
  const int n = static_cast<int>(costs.rows());
  std::fill(degree.begin(), degree.end(), 0);
  std::vector<double> key(n, std::numeric_limits<double>::infinity());
  std::vector<int> parent(n, -1);
  std::vector<char> in_tree(n, 0);
  // Nodes 1..n-1 not yet in the tree, kept compact for the O(n^2) scan.
  std::vector<int> outside(n - 1);
  std::iota(outside.begin(), outside.end(), 1);
  double length = 0.0;
  int u = 1;
  outside.erase(outside.begin());
  in_tree[1] = 1;
  while (!outside.empty()) {
    const double pi_u = pi[u];
    const double* column = costs.data() + static_cast<Eigen::Index>(u) * n;  // column u
    size_t best = 0;
    for (size_t i = 0; i < outside.size(); ++i) {
      const int v = outside[i];
      const double c = column[v] + pi_u + pi[v];
      if (c < key[v]) {
        key[v] = c;
        parent[v] = u;
      }
      const int b = outside[best];
      if (key[v] < key[b] || (key[v] == key[b] && v < b)) best = i;
    }
    u = outside[best];
    outside[best] = outside.back();
    outside.pop_back();
    in_tree[u] = 1;
    length += key[u];
    ++degree[u];
    ++degree[parent[u]];
  }
  // Node 0's two cheapest edges (ties: lowest ids).
  int first = -1;
  int second = -1;
  double c_first = std::numeric_limits<double>::infinity();
  double c_second = c_first;
  for (int v = 1; v < n; ++v) {
    const double c = costs(0, v) + pi[0] + pi[v];
    if (c < c_first) {
      second = first;
      c_second = c_first;
      first = v;
      c_first = c;
    } else if (c < c_second) {
      second = v;
      c_second = c;
    }
  }
  degree[0] = 2;
  ++degree[first];
  ++degree[second];
  return length + c_first + c_second;
}

// Volgenant & Jonker's step size for iteration k of m (1-based), relative to
// t_1: a parabola from 1 at k = 1 to 0 at k = m. Linear for m < 3, where the
// formula's denominators vanish.
double StepScale(int k, int m) {
  if (m < 3) return static_cast<double>(m - k + 1) / m;
  const double kk = k;
  const double mm = m;
  return (kk - 1) * (2 * mm - 5) / (2 * (mm - 1)) - (kk - 2) +
         (kk - 1) * (kk - 2) / (2 * (mm - 1) * (mm - 2));
}

}  // namespace

Status HeldKarpBoundOptions::Check() const {
  if (max_iterations < 1) {
    return InvalidArgumentError(fmt::format(
        "HeldKarpBoundOptions::max_iterations = {} must be >= 1 (1,000 is usual)", max_iterations));
  }
  if (!std::isfinite(initial_step_fraction) || initial_step_fraction <= 0) {
    return InvalidArgumentError(
        fmt::format("HeldKarpBoundOptions::initial_step_fraction = {} must be finite and > 0 "
                    "(0.1 is the default)",
                    initial_step_fraction));
  }
  return OkStatus();
}

StatusOr<HeldKarpBound> HeldKarpLowerBound(const CostMatrix& costs,
                                           const HeldKarpBoundOptions& options) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(CheckCostMatrix(costs));
  const int n = static_cast<int>(costs.rows());
  HeldKarpBound result;
  if (n <= 1) return result;
  if (n == 2) {
    result.bound = 2.0 * costs(0, 1);
    result.tour_found = true;
    return result;
  }
  std::vector<double> pi(n, 0.0);
  std::vector<int> degree(n, 0);
  std::vector<double> previous_direction(n, 0.0);
  double t1 = 0.0;
  result.bound = -std::numeric_limits<double>::infinity();
  for (int k = 1; k <= options.max_iterations; ++k) {
    const double tree = MinimumOneTree(costs, pi, degree);
    const double w = tree - 2.0 * std::accumulate(pi.begin(), pi.end(), 0.0);
    result.iterations = k;
    if (w > result.bound) {
      result.bound = w;
      result.penalties = pi;
    }
    if (std::all_of(degree.begin(), degree.end(), [](int d) { return d == 2; })) {
      result.tour_found = true;  // the 1-tree is a tour: W = its length = optimum
      break;
    }
    if (k == 1) {
      t1 = options.initial_step_fraction * std::max(w, 0.0) / n;
      if (t1 <= 0) break;  // all costs 0: the bound 0 is the optimum
      for (int v = 0; v < n; ++v) previous_direction[v] = degree[v] - 2;
    }
    const double t = t1 * StepScale(k, options.max_iterations);
    for (int v = 0; v < n; ++v) {
      const double direction = degree[v] - 2;
      pi[v] += t * (0.6 * direction + 0.4 * previous_direction[v]);
      previous_direction[v] = direction;
    }
  }
  return result;
}

}  // namespace scanplan
