#include "scanplan/tour/tsp.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/maximum_weighted_matching.hpp>
#include <cmath>
#include <deque>
#include <limits>
#include <numeric>
#include <utility>

#include "scanplan/util/check.h"
#include "scanplan/util/random.h"
#include "scanplan/util/timer.h"

namespace scanplan {
namespace {

double MaxCost(const CostMatrix& costs) { return costs.size() == 0 ? 0.0 : costs.maxCoeff(); }

// ---- Prim's minimum spanning tree, O(n^2) on the dense matrix.

struct SpanningTree {
  std::vector<int> parent;                 // parent[0] == -1
  std::vector<std::vector<int>> children;  // in the order Prim added them
};

SpanningTree PrimTree(const CostMatrix& costs) {
  const int n = static_cast<int>(costs.rows());
  SpanningTree tree{.parent = std::vector<int>(n, -1),
                    .children = std::vector<std::vector<int>>(n)};
  std::vector<double> key(n, std::numeric_limits<double>::infinity());
  std::vector<char> in_tree(n, 0);
  key[0] = 0.0;
  for (int step = 0; step < n; ++step) {
    int u = -1;
    for (int v = 0; v < n; ++v) {
      if (!in_tree[v] && (u < 0 || key[v] < key[u])) u = v;  // ties: lowest id
    }
    in_tree[u] = 1;
    if (tree.parent[u] >= 0) tree.children[tree.parent[u]].push_back(u);
    for (int v = 0; v < n; ++v) {
      if (!in_tree[v] && costs(u, v) < key[v]) {
        key[v] = costs(u, v);
        tree.parent[v] = u;
      }
    }
  }
  return tree;
}

// Preorder walk from node 0, children in the order Prim added them.
std::vector<int> Preorder(const SpanningTree& tree) {
  std::vector<int> order;
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const int u = stack.back();
    stack.pop_back();
    order.push_back(u);
    for (auto it = tree.children[u].rbegin(); it != tree.children[u].rend(); ++it) {
      stack.push_back(*it);
    }
  }
  return order;
}

// Of the two directions of a closed tour starting at 0, the open path that
// drops the longer of node 0's two tour edges.
std::vector<int> OpenFromClosed(const CostMatrix& costs, std::vector<int> order) {
  if (order.size() > 2 && costs(0, order[1]) > costs(0, order.back())) {
    std::reverse(order.begin() + 1, order.end());
  }
  return order;
}

// ---- Christofides.

// Minimum-weight perfect matching of `odd` (even count) by Boost's
// maximum_weighted_matching (Edmonds' blossom algorithm) on weights
// M - cost: with M larger than the sum of any |odd|/2 costs, every maximum
// weight matching on the complete graph is perfect, and among perfect ones
// it has the least cost. Weights are integers (Boost's algorithm compares
// slacks exactly): costs scaled so the largest is 1e9.
std::vector<std::pair<int, int>> MinimumPerfectMatching(const CostMatrix& costs,
                                                        const std::vector<int>& odd) {
  const int m = static_cast<int>(odd.size());
  double max_cost = 0.0;
  for (int a = 0; a < m; ++a) {
    for (int b = a + 1; b < m; ++b) max_cost = std::max(max_cost, costs(odd[a], odd[b]));
  }
  const double scale = max_cost > 0 ? 1e9 / max_cost : 1.0;
  const long long big = (static_cast<long long>(m) / 2 + 1) * 1000000001LL + 1;
  using Graph =
      boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS, boost::no_property,
                            boost::property<boost::edge_weight_t, long long>>;
  Graph graph(m);
  for (int a = 0; a < m; ++a) {
    for (int b = a + 1; b < m; ++b) {
      boost::add_edge(a, b, big - std::llround(costs(odd[a], odd[b]) * scale), graph);
    }
  }
  std::vector<boost::graph_traits<Graph>::vertex_descriptor> mate(m);
  boost::maximum_weighted_matching(graph, &mate[0]);
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> unmatched;
  for (int a = 0; a < m; ++a) {
    const auto b = mate[a];
    if (b == boost::graph_traits<Graph>::null_vertex()) {
      unmatched.push_back(a);
    } else if (static_cast<int>(b) > a) {
      pairs.emplace_back(odd[a], odd[b]);
    }
  }
  // Defensive: should Boost leave vertices unmatched, pair them greedily so
  // the Euler tour still exists.
  SCANPLAN_CHECK(unmatched.size() % 2 == 0);
  for (size_t i = 0; i + 1 < unmatched.size(); i += 2) {
    pairs.emplace_back(odd[unmatched[i]], odd[unmatched[i + 1]]);
  }
  return pairs;
}

std::vector<int> Christofides(const CostMatrix& costs) {
  const int n = static_cast<int>(costs.rows());
  const SpanningTree tree = PrimTree(costs);
  std::vector<std::pair<int, int>> edges;
  std::vector<int> degree(n, 0);
  for (int v = 1; v < n; ++v) {
    edges.emplace_back(tree.parent[v], v);
    ++degree[v];
    ++degree[tree.parent[v]];
  }
  std::vector<int> odd;
  for (int v = 0; v < n; ++v) {
    if (degree[v] % 2 == 1) odd.push_back(v);
  }
  for (const auto& pair : MinimumPerfectMatching(costs, odd)) edges.push_back(pair);

  // Hierholzer's Euler circuit from node 0, then shortcut repeated nodes.
  std::vector<std::vector<int>> incident(n);
  for (int e = 0; e < static_cast<int>(edges.size()); ++e) {
    incident[edges[e].first].push_back(e);
    incident[edges[e].second].push_back(e);
  }
  std::vector<char> used(edges.size(), 0);
  std::vector<size_t> next_edge(n, 0);
  std::vector<int> stack = {0};
  std::vector<int> circuit;
  while (!stack.empty()) {
    const int u = stack.back();
    while (next_edge[u] < incident[u].size() && used[incident[u][next_edge[u]]]) ++next_edge[u];
    if (next_edge[u] == incident[u].size()) {
      circuit.push_back(u);
      stack.pop_back();
    } else {
      const int e = incident[u][next_edge[u]];
      used[e] = 1;
      stack.push_back(edges[e].first == u ? edges[e].second : edges[e].first);
    }
  }
  std::vector<char> seen(n, 0);
  std::vector<int> order;
  for (auto it = circuit.rbegin(); it != circuit.rend(); ++it) {
    if (!seen[*it]) {
      seen[*it] = 1;
      order.push_back(*it);
    }
  }
  SCANPLAN_CHECK(static_cast<int>(order.size()) == n);
  return order;
}

// ---- Local search on a closed tour of an array representation.
//
// tour_[i] is the node at position i, pos_[v] the position of node v. A
// 2-opt move reverses one of the two paths between its edges (the shorter
// one), so "succ" may flip orientation after a move; every move below is
// stated by nodes and edges, not positions, so orientation does not matter.
//
//   2-opt:   a -> b ... c -> d   becomes   a -> c ... b -> d   (b..c reversed)
//   Or-opt:  p [s1..s2] nx ... x y   becomes   p nx ... x [s2..s1] y   (or s1..s2),
//            done as two or three 2-opt moves.
class LocalSearch {
 public:
  LocalSearch(const CostMatrix& costs, int neighbours, int lk_depth, double epsilon)
      : costs_(costs), n_(static_cast<int>(costs.rows())), lk_depth_(lk_depth), epsilon_(epsilon) {
    const int k = std::min(neighbours, n_ - 1);
    neighbours_.assign(n_, {});
    std::vector<int> others(n_);
    for (int v = 0; v < n_; ++v) {
      std::iota(others.begin(), others.end(), 0);
      std::swap(others[v], others[n_ - 1]);
      std::partial_sort(others.begin(), others.begin() + k, others.end() - 1, [&](int a, int b) {
        return costs_(v, a) != costs_(v, b) ? costs_(v, a) < costs_(v, b) : a < b;
      });
      neighbours_[v].assign(others.begin(), others.begin() + k);
    }
    queued_.assign(n_, 0);
  }

  const std::vector<std::vector<int>>& neighbours() const { return neighbours_; }

  void SetTour(const std::vector<int>& tour) {
    tour_ = tour;
    pos_.assign(n_, 0);
    for (int i = 0; i < n_; ++i) pos_[tour_[i]] = i;
  }
  const std::vector<int>& tour() const { return tour_; }
  const std::vector<int>& positions() const { return pos_; }
  // Puts back a tour saved with tour() and positions().
  void Restore(const std::vector<int>& tour, const std::vector<int>& positions) {
    std::copy(tour.begin(), tour.end(), tour_.begin());
    std::copy(positions.begin(), positions.end(), pos_.begin());
  }
  // The tour's length change since the last ResetChange(), summed from the
  // moves' gains (rounding aside, TourLength after minus before).
  double change() const { return change_; }
  void ResetChange() { change_ = 0.0; }

  // Runs 2-opt and Or-opt until no queued node has an improving move.
  void Optimize() {
    while (!queue_.empty()) {
      const int a = queue_.front();
      queue_.pop_front();
      queued_[a] = 0;
      if (TwoOpt(a) || OrOpt(a) || LinKernighan(a)) Push(a);
    }
  }
  void PushAll() {
    for (int v : tour_) Push(v);
  }

  // Segment double-bridge on a stretch of at most 2 x 50 nodes: the two
  // consecutive segments after a random position swap places
  // (A B C D -> A C B D), three edges change.
  void DoubleBridge(Random& random) {
    const int max_length = std::max(1, std::min(50, (n_ - 2) / 2));
    const int start = static_cast<int>(random.UniformInt(n_));
    const int length_b = 1 + static_cast<int>(random.UniformInt(max_length));
    const int length_c = 1 + static_cast<int>(random.UniformInt(max_length));
    // A = ..a, B = b1..b2, C = c1..c2, D = d..: (a,b1), (b2,c1), (c2,d)
    // become (a,c1), (c2,b1), (b2,d).
    const int a = tour_[start];
    const int b1 = tour_[(start + 1) % n_];
    const int b2 = tour_[(start + length_b) % n_];
    const int c1 = tour_[(start + length_b + 1) % n_];
    const int c2 = tour_[(start + length_b + length_c) % n_];
    const int d = tour_[(start + length_b + length_c + 1) % n_];
    change_ += C(a, c1) + C(c2, b1) + C(b2, d) - C(a, b1) - C(b2, c1) - C(c2, d);
    std::vector<int> moved;
    moved.reserve(length_b + length_c);
    for (int i = 0; i < length_c; ++i) moved.push_back(tour_[(start + 1 + length_b + i) % n_]);
    for (int i = 0; i < length_b; ++i) moved.push_back(tour_[(start + 1 + i) % n_]);
    for (int i = 0; i < length_b + length_c; ++i) {
      const int p = (start + 1 + i) % n_;
      tour_[p] = moved[i];
      pos_[moved[i]] = p;
    }
    Push(tour_[start]);
    Push(tour_[(start + 1) % n_]);
    Push(tour_[(start + length_c) % n_]);
    Push(tour_[(start + length_c + 1) % n_]);
    Push(tour_[(start + length_b + length_c) % n_]);
    Push(tour_[(start + length_b + length_c + 1) % n_]);
  }

  // A random tour (restarts for tiny instances, where a double-bridge has
  // no room).
  void Shuffle(Random& random) {
    std::vector<int> tour = tour_;
    for (int i = n_ - 1; i > 0; --i) {
      std::swap(tour[i], tour[random.UniformInt(static_cast<uint64_t>(i) + 1)]);
    }
    SetTour(tour);
    PushAll();
  }

 private:
  double C(int a, int b) const { return costs_(a, b); }
  int Succ(int v) const { return tour_[pos_[v] + 1 == n_ ? 0 : pos_[v] + 1]; }
  int Pred(int v) const { return tour_[pos_[v] == 0 ? n_ - 1 : pos_[v] - 1]; }
  int Next(int v, bool forward) const { return forward ? Succ(v) : Pred(v); }

  void Push(int v) {
    if (!queued_[v]) {
      queued_[v] = 1;
      queue_.push_back(v);
    }
  }

  // Reverses the tour path from node `from` forward to node `to`.
  void Reverse(int from, int to) {
    int i = pos_[from];
    int j = pos_[to];
    const int length = (j - i + n_) % n_ + 1;
    for (int s = 0; s < length / 2; ++s) {
      std::swap(tour_[i], tour_[j]);
      pos_[tour_[i]] = i;
      pos_[tour_[j]] = j;
      i = i + 1 == n_ ? 0 : i + 1;
      j = j == 0 ? n_ - 1 : j - 1;
    }
  }

  // b == Succ(a), d == Succ(c): edges (a,b), (c,d) become (a,c), (b,d).
  void Move(int a, int b, int c, int d) {
    SCANPLAN_CHECK(Succ(a) == b && Succ(c) == d);
    const int inner = (pos_[c] - pos_[b] + n_) % n_ + 1;
    if (2 * inner <= n_) {
      Reverse(b, c);
    } else {
      Reverse(d, a);
    }
  }

  // Edges {u1,v1}, {u2,v2} (met in that order along the tour, in either
  // orientation) become {u1,u2}, {v1,v2}.
  void Exchange(int u1, int v1, int u2, int v2) {
    if (Succ(u1) == v1) {
      Move(u1, v1, u2, v2);
    } else {
      Move(v2, u2, v1, u1);
    }
  }

  bool TwoOpt(int a) {
    for (const bool forward : {true, false}) {
      const int b = Next(a, forward);
      const double ab = C(a, b);
      for (const int c : neighbours_[a]) {
        const double g1 = ab - C(a, c);
        if (g1 <= epsilon_) break;
        const int d = Next(c, forward);
        if (c == b || d == a) continue;
        const double gain = g1 + C(c, d) - C(b, d);
        if (gain > epsilon_) {
          change_ -= gain;
          if (forward) {
            Move(a, b, c, d);
          } else {
            Move(b, a, d, c);
          }
          Push(b);
          Push(c);
          Push(d);
          return true;
        }
      }
    }
    return false;
  }

  bool OrOpt(int a) {
    for (int length = 1; length <= 3; ++length) {
      if (n_ < length + 3) break;
      for (const bool forward : {true, false}) {
        int segment[3] = {a, -1, -1};
        for (int i = 1; i < length; ++i) segment[i] = Next(segment[i - 1], forward);
        const int s1 = a;
        const int s2 = segment[length - 1];
        const int p = Next(s1, !forward);
        const int nx = Next(s2, forward);
        const double g1 = C(p, s1) + C(s2, nx) - C(p, nx);
        if (g1 <= epsilon_) continue;
        const auto in_segment = [&](int v) {
          return v == segment[0] || v == segment[1] || v == segment[2];
        };
        for (const int end : {s1, s2}) {
          if (length == 1 && end == s2) break;
          const int other = end == s1 ? s2 : s1;
          for (const int c : neighbours_[end]) {
            const double ec = C(end, c);
            if (ec >= g1 - epsilon_) break;
            if (in_segment(c)) continue;
            for (const bool after : {true, false}) {
              const int e = Next(c, after == forward);
              if (in_segment(e)) continue;
              const double gain = g1 - (ec + C(other, e) - C(c, e));
              if (gain <= epsilon_) continue;
              // Orient the target edge along `forward`: y follows x.
              const int x = after ? c : e;
              const int y = after ? e : c;
              const bool x_next_to_s2 = (x == c) == (end == s2);
              change_ -= gain;
              ApplyOrMove(p, s1, s2, nx, x, y, x_next_to_s2);
              for (int v : {p, s1, s2, nx, x, y}) Push(v);
              return true;
            }
          }
        }
      }
    }
    return false;
  }

  // Along the orientation `forward`: p s1..s2 nx ... x y ... p. Moves the
  // segment between x and y, x next to s2 when `x_next_to_s2`, else to s1.
  void ApplyOrMove(int p, int s1, int s2, int nx, int x, int y, bool x_next_to_s2) {
    if (y == p) {  // mirror: read the tour the other way round
      std::swap(p, nx);
      std::swap(s1, s2);
      std::swap(x, y);
    }
    Exchange(p, s1, x, y);                      // p x ... nx s2..s1 y
    if (x != nx) Exchange(p, x, nx, s2);        // p nx ... x s2..s1 y
    if (!x_next_to_s2) Exchange(x, s2, s1, y);  // p nx ... x s1..s2 y
  }

  // ---- Lin-Kernighan (Lin & Kernighan 1973), in the flip form of Johnson &
  // McGeoch 1997 and Applegate et al. 2003: from t1 and its tour neighbour
  // t2, remove (t1, t2), add (t2, t3) for a near neighbour t3 of t2 with
  // positive partial gain, remove (t3, t4) with t4 the one neighbour of t3
  // that lets (t4, t1) close a tour, and apply that 2-opt flip; t4 becomes
  // the new t2 and the step repeats up to lk_depth_ times. The best closed
  // tour seen along the way is kept (the flips after it are undone); when
  // none is shorter every flip is undone. Breadth: the 3 best t3 (by
  // c(t3, t4) - c(t2, t3)) at the first step, 2 at the second, 1 deeper,
  // backtracking only when no improvement was found. An edge added by the
  // move is never removed by it.
  struct Flip {
    int t1, t2, t4, t3;
  };

  bool LinKernighan(int t1) {
    if (lk_depth_ <= 0 || n_ < 8) return false;
    for (const bool forward : {true, false}) {
      const int t2 = Next(t1, forward);
      best_gain_ = 0.0;
      best_flips_ = 0;
      flips_.clear();
      added_.clear();
      if (LinKernighanStep(0, t1, t2, C(t1, t2))) {
        while (flips_.size() > best_flips_) UndoFlip();
        change_ -= best_gain_;
        for (const Flip& flip : flips_) {
          for (int v : {flip.t1, flip.t2, flip.t3, flip.t4}) Push(v);
        }
        return true;
      }
    }
    return false;
  }

  // One step with (t1, t2) a tour edge to remove and `gain` = the removed
  // minus the added lengths so far, (t1, t2) included. Returns true when an
  // improvement was recorded (then the flips stay applied); else the tour is
  // as on entry.
  bool LinKernighanStep(int level, int t1, int t2, double gain) {
    constexpr int kBreadth[] = {3, 2};
    const int breadth = level < 2 ? kBreadth[level] : 1;
    struct Candidate {
      int t3, t4;
      double score;
    };
    std::array<Candidate, kBreadth[0]> candidates;
    int count = 0;
    const bool t2_is_succ = Succ(t1) == t2;
    const int t2_succ = Succ(t2);
    const int t2_pred = Pred(t2);
    for (const int t3 : neighbours_[t2]) {
      const double g1 = gain - C(t2, t3);
      if (g1 <= epsilon_) break;
      if (t3 == t1 || t3 == t2_succ || t3 == t2_pred) continue;
      const int t4 = t2_is_succ ? Pred(t3) : Succ(t3);
      if (IsAdded(t3, t4)) continue;
      const double score = C(t3, t4) - C(t2, t3);
      int i = count < breadth ? count++ : breadth;
      if (i == breadth && score <= candidates[breadth - 1].score) continue;
      if (i == breadth) i = breadth - 1;
      while (i > 0 && candidates[i - 1].score < score) {
        candidates[i] = candidates[i - 1];
        --i;
      }
      candidates[i] = {.t3 = t3, .t4 = t4, .score = score};
    }
    for (int c = 0; c < count; ++c) {
      const auto [t3, t4, score] = candidates[c];
      Exchange(t1, t2, t4, t3);  // (t1,t2), (t4,t3) -> (t1,t4), (t2,t3)
      flips_.push_back({.t1 = t1, .t2 = t2, .t4 = t4, .t3 = t3});
      added_.emplace_back(t2, t3);
      const double open_gain = gain - C(t2, t3) + C(t3, t4);
      const double closed_gain = open_gain - C(t4, t1);
      if (closed_gain > best_gain_ + epsilon_) {
        best_gain_ = closed_gain;
        best_flips_ = flips_.size();
      }
      if (level + 1 < lk_depth_) LinKernighanStep(level + 1, t1, t4, open_gain);
      if (best_gain_ > epsilon_) return true;
      UndoFlip();
    }
    return false;
  }

  bool IsAdded(int a, int b) const {
    for (const auto& [u, v] : added_) {
      if ((u == a && v == b) || (u == b && v == a)) return true;
    }
    return false;
  }

  // Undoes the last flip: (t1,t4), (t2,t3) -> (t1,t2), (t4,t3).
  void UndoFlip() {
    const Flip flip = flips_.back();
    flips_.pop_back();
    added_.pop_back();
    Exchange(flip.t1, flip.t4, flip.t2, flip.t3);
  }

  const CostMatrix& costs_;
  const int n_;
  const int lk_depth_;
  const double epsilon_;
  std::vector<Flip> flips_;
  std::vector<std::pair<int, int>> added_;
  double best_gain_ = 0.0;
  size_t best_flips_ = 0;
  double change_ = 0.0;
  std::vector<std::vector<int>> neighbours_;
  std::vector<int> tour_;
  std::vector<int> pos_;
  std::deque<int> queue_;
  std::vector<char> queued_;
};

// Greedy edge construction (Bentley 1992) over the neighbour-list edges:
// shortest first, an edge is taken when both ends have degree < 2 and it
// closes no cycle; the fragments left are chained nearest endpoint first,
// starting from node 0's fragment.
std::vector<int> GreedyTour(const CostMatrix& costs, const std::vector<std::vector<int>>& nbrs) {
  const int n = static_cast<int>(costs.rows());
  std::vector<std::pair<int, int>> candidates;
  for (int v = 0; v < n; ++v) {
    for (int w : nbrs[v]) candidates.emplace_back(std::min(v, w), std::max(v, w));
  }
  std::sort(candidates.begin(), candidates.end(), [&](const auto& a, const auto& b) {
    const double ca = costs(a.first, a.second);
    const double cb = costs(b.first, b.second);
    return ca != cb ? ca < cb : a < b;
  });
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  std::vector<int> root(n);
  std::iota(root.begin(), root.end(), 0);
  const auto find = [&](int v) {
    while (root[v] != v) v = root[v] = root[root[v]];
    return v;
  };
  std::vector<std::array<int, 2>> adjacent(n, {-1, -1});
  std::vector<int> degree(n, 0);
  for (const auto& [u, v] : candidates) {
    if (degree[u] == 2 || degree[v] == 2 || find(u) == find(v)) continue;
    root[find(u)] = find(v);
    adjacent[u][degree[u]++] = v;
    adjacent[v][degree[v]++] = u;
  }
  // Fragments (paths) from one endpoint to the other.
  std::vector<std::vector<int>> fragments;
  std::vector<char> seen(n, 0);
  for (int v = 0; v < n; ++v) {
    if (seen[v] || degree[v] == 2) continue;
    std::vector<int> path = {v};
    seen[v] = 1;
    int previous = -1;
    int current = v;
    while (true) {
      int next = -1;
      for (int k = 0; k < degree[current]; ++k) {
        if (adjacent[current][k] != previous) next = adjacent[current][k];
      }
      if (next < 0) break;
      previous = current;
      current = next;
      seen[current] = 1;
      path.push_back(current);
    }
    fragments.push_back(std::move(path));
  }
  // The candidate edges never close a cycle, so there are >= 1 fragments.
  SCANPLAN_CHECK(!fragments.empty());
  std::vector<int> tour;
  std::vector<char> used(fragments.size(), 0);
  int current = 0;
  for (size_t f = 0; f < fragments.size(); ++f) {
    if (std::find(fragments[f].begin(), fragments[f].end(), 0) != fragments[f].end()) {
      current = static_cast<int>(f);
    }
  }
  for (size_t step = 0; step < fragments.size(); ++step) {
    used[current] = 1;
    tour.insert(tour.end(), fragments[current].begin(), fragments[current].end());
    const int end = tour.back();
    int best = -1;
    bool best_reversed = false;
    double best_cost = std::numeric_limits<double>::infinity();
    for (size_t f = 0; f < fragments.size(); ++f) {
      if (used[f]) continue;
      for (const bool reversed : {false, true}) {
        const int head = reversed ? fragments[f].back() : fragments[f].front();
        if (costs(end, head) < best_cost) {
          best_cost = costs(end, head);
          best = static_cast<int>(f);
          best_reversed = reversed;
        }
      }
    }
    if (best < 0) break;
    if (best_reversed) std::reverse(fragments[best].begin(), fragments[best].end());
    current = best;
  }
  SCANPLAN_CHECK(static_cast<int>(tour.size()) == n);
  return tour;
}

// Iterated local search on the closed tour of `costs` (n >= 4). Returns the
// tour (any rotation) and the number of rounds.
std::pair<std::vector<int>, int64_t> IteratedLocalSearch(const CostMatrix& costs, double epsilon,
                                                         const TourOptions& options,
                                                         const Timer& timer) {
  const int n = static_cast<int>(costs.rows());
  LocalSearch search(costs, options.neighbours, options.lin_kernighan_depth, epsilon);
  search.SetTour(GreedyTour(costs, search.neighbours()));
  search.PushAll();
  search.Optimize();
  std::vector<int> best = search.tour();
  std::vector<int> best_positions = search.positions();
  double best_length = TourLength(costs, best, true);
  // The moves' summed gains estimate each round's length; only a round that
  // may be kept (within `slack` of the best, far above their rounding
  // error) is measured exactly, so a rejected round costs no O(n) sum.
  const double slack = 1e-9 * std::max(1.0, best_length);
  Random random(options.seed);
  int64_t round = 0;
  for (; options.max_rounds == 0 || round < options.max_rounds; ++round) {
    if (options.time_limit_s > 0 && timer.ElapsedSeconds() >= options.time_limit_s) break;
    search.ResetChange();
    if (n < 8) {
      search.Shuffle(random);
    } else {
      search.DoubleBridge(random);
    }
    search.Optimize();
    const bool may_keep = n < 8 || search.change() <= epsilon + slack;
    const double length = may_keep ? TourLength(costs, search.tour(), true) : best_length;
    if (may_keep && length <= best_length + epsilon) {  // sideways moves walk plateaus
      best_length = std::min(best_length, length);      // no drift by epsilon
      best = search.tour();
      best_positions = search.positions();
    } else {
      search.Restore(best, best_positions);
    }
  }
  return {best, round};
}

// Rotates a closed tour so it starts at `start`.
std::vector<int> RotateTo(std::vector<int> tour, int start) {
  std::rotate(tour.begin(), std::find(tour.begin(), tour.end(), start), tour.end());
  return tour;
}

std::vector<int> SolveLocalSearch(const CostMatrix& costs, const TourOptions& options,
                                  const Timer& timer, int64_t& rounds) {
  const int n = static_cast<int>(costs.rows());
  const double epsilon = 1e-10 * std::max(1.0, MaxCost(costs));
  if (options.closed) {
    auto [tour, done] = IteratedLocalSearch(costs, epsilon, options, timer);
    rounds = done;
    return RotateTo(std::move(tour), 0);
  }
  // Open path: an extra node `extra` with cost 0 to node 0 and `big` to all
  // others. Any tour that does not put it next to node 0 pays `big` twice,
  // more than any path is long, so the best tour reads
  // extra, 0, ..., end, extra: the open path plus `big`.
  const double big = (n + 1) * std::max(1.0, MaxCost(costs)) + 1.0;
  CostMatrix augmented(n + 1, n + 1);
  augmented.topLeftCorner(n, n) = costs;
  augmented.row(n).setConstant(big);
  augmented.col(n).setConstant(big);
  augmented(n, n) = 0.0;
  augmented(n, 0) = augmented(0, n) = 0.0;
  auto [tour, done] = IteratedLocalSearch(augmented, epsilon, options, timer);
  rounds = done;
  tour = RotateTo(std::move(tour), n);  // extra first
  if (tour[1] != 0) std::reverse(tour.begin() + 1, tour.end());
  SCANPLAN_CHECK(tour[1] == 0) << "the open path's extra node is not next to node 0";
  tour.erase(tour.begin());
  return tour;
}

// Exact answers for n <= 3.
std::vector<int> SolveTiny(const CostMatrix& costs, bool closed) {
  const int n = static_cast<int>(costs.rows());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (n == 3 && !closed && costs(0, 2) + costs(2, 1) < costs(0, 1) + costs(1, 2)) order = {0, 2, 1};
  return order;
}

}  // namespace

std::string_view TourMethodName(TourMethod method) {
  switch (method) {
    case TourMethod::kMstTwoApprox:
      return "mst";
    case TourMethod::kChristofides:
      return "christofides";
    case TourMethod::kLocalSearch:
      return "local";
  }
  return "unknown";
}

StatusOr<TourMethod> ParseTourMethod(std::string_view name) {
  for (TourMethod method :
       {TourMethod::kMstTwoApprox, TourMethod::kChristofides, TourMethod::kLocalSearch}) {
    if (name == TourMethodName(method)) return method;
  }
  return InvalidArgumentError(
      fmt::format("unknown tour method '{}'; expected one of: local, christofides, mst", name));
}

Status TourOptions::Check() const {
  if (!std::isfinite(time_limit_s) || time_limit_s < 0) {
    return InvalidArgumentError(
        fmt::format("TourOptions::time_limit_s = {} must be finite and >= 0 (0 = no time limit)",
                    time_limit_s));
  }
  if (max_rounds < 0) {
    return InvalidArgumentError(
        fmt::format("TourOptions::max_rounds = {} must be >= 0 (0 = no round limit)", max_rounds));
  }
  if (method == TourMethod::kLocalSearch && time_limit_s == 0 && max_rounds == 0) {
    return InvalidArgumentError(
        "TourOptions::time_limit_s = 0 and TourOptions::max_rounds = 0: the local search would "
        "never stop; set a time limit, a round limit or both");
  }
  if (lin_kernighan_depth < 0 || lin_kernighan_depth > 50) {
    return InvalidArgumentError(fmt::format(
        "TourOptions::lin_kernighan_depth = {} must be in 0..50 (0 = 2-opt and Or-opt only)",
        lin_kernighan_depth));
  }
  if (neighbours < 2) {
    return InvalidArgumentError(
        fmt::format("TourOptions::neighbours = {} must be >= 2 (5-10 is usual)", neighbours));
  }
  return OkStatus();
}

Status CheckCostMatrix(const CostMatrix& costs) {
  if (costs.rows() != costs.cols()) {
    return InvalidArgumentError(
        fmt::format("cost matrix is {} x {}; it must be square", costs.rows(), costs.cols()));
  }
  const Eigen::Index n = costs.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      const double c = costs(i, j);
      if (!std::isfinite(c)) {
        return InvalidArgumentError(
            fmt::format("cost matrix entry ({}, {}) = {} is not finite; use a large finite "
                        "cost for unreachable pairs, or leave such nodes out",
                        i, j, c));
      }
      if (c < 0) {
        return InvalidArgumentError(fmt::format(
            "cost matrix entry ({}, {}) = {} is negative; costs must be >= 0", i, j, c));
      }
      if (i == j && c != 0) {
        return InvalidArgumentError(fmt::format(
            "cost matrix entry ({}, {}) = {} is on the diagonal and must be 0", i, j, c));
      }
      if (j > i && std::abs(c - costs(j, i)) > 1e-9 * std::max(1.0, std::abs(c))) {
        return InvalidArgumentError(fmt::format(
            "cost matrix is not symmetric: entry ({}, {}) = {} but ({}, {}) = {}; the tour "
            "solvers need symmetric costs (average the two directions, or use the larger)",
            i, j, c, j, i, costs(j, i)));
      }
    }
  }
  return OkStatus();
}

double TourLength(const CostMatrix& costs, const std::vector<int>& order, bool closed) {
  double length = 0.0;
  for (size_t i = 0; i + 1 < order.size(); ++i) length += costs(order[i], order[i + 1]);
  if (closed && order.size() > 1) length += costs(order.back(), order.front());
  return length;
}

StatusOr<TourResult> SolveTour(const CostMatrix& costs, const TourOptions& options) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(CheckCostMatrix(costs));
  const Timer timer;
  TourResult result;
  const int n = static_cast<int>(costs.rows());
  if (n <= 3) {
    result.order = SolveTiny(costs, options.closed);
  } else {
    switch (options.method) {
      case TourMethod::kMstTwoApprox:
        result.order = Preorder(PrimTree(costs));
        break;
      case TourMethod::kChristofides:
        result.order = Christofides(costs);
        if (!options.closed) result.order = OpenFromClosed(costs, std::move(result.order));
        break;
      case TourMethod::kLocalSearch:
        result.order = SolveLocalSearch(costs, options, timer, result.rounds);
        break;
    }
  }
  result.length = TourLength(costs, result.order, options.closed);
  result.seconds = timer.ElapsedSeconds();
  return result;
}

}  // namespace scanplan
