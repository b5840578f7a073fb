#include "scanplan/flight/path_search.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace scanplan {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;
constexpr double kSqrt3 = 1.7320508075688772;
constexpr double kInf = std::numeric_limits<double>::infinity();

double EuclideanCells(const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
  return (a - b).cast<double>().norm();
}

// Linear index offsets of the 27 block positions around a cell.
std::array<int64_t, 27> BlockOffsets(const VoxelGrid& grid) {
  std::array<int64_t, 27> offsets{};
  for (int k = 0; k < 27; ++k) {
    const Eigen::Vector3i d = VoxelGrid::Move(k);
    offsets[static_cast<size_t>(k)] =
        d.x() + int64_t{grid.dims().x()} * (d.y() + int64_t{grid.dims().y()} * d.z());
  }
  return offsets;
}

}  // namespace

Status PathSearchOptions::Check() const {
  if (max_expansions < 0) {
    return InvalidArgumentError(fmt::format(
        "PathSearchOptions::max_expansions = {} must be >= 0 (0 = no limit)", max_expansions));
  }
  return OkStatus();
}

double OctileDistanceCells(const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
  std::array<int, 3> d = {std::abs(a.x() - b.x()), std::abs(a.y() - b.y()),
                          std::abs(a.z() - b.z())};
  std::sort(d.begin(), d.end());  // d[0] <= d[1] <= d[2]
  return kSqrt3 * d[0] + kSqrt2 * (d[1] - d[0]) + (d[2] - d[1]);
}

PathSearcher::PathSearcher(const VoxelGrid& grid)
    : grid_(grid),
      g_(static_cast<size_t>(grid.num_cells()), kInf),
      parent_(static_cast<size_t>(grid.num_cells()), -1),
      stamp_(static_cast<size_t>(grid.num_cells()), 0) {}

void PathSearcher::NewSearch() {
  // Two stamps per query (seen, closed); on wrap-around clear once.
  if (search_stamp_ >= std::numeric_limits<uint32_t>::max() - 4) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    search_stamp_ = 0;
  }
  search_stamp_ += 2;
  open_.clear();
}

// Heap order: smallest f first, then largest g, then smallest index.
namespace {
struct LaterInOpenList {
  template <typename Entry>
  bool operator()(const Entry& a, const Entry& b) const {
    if (a.f != b.f) return a.f > b.f;
    if (a.g != b.g) return a.g < b.g;
    return a.index > b.index;
  }
};
}  // namespace

void PathSearcher::Push(double f, double g, int32_t index) {
  open_.push_back({.f = f, .g = g, .index = index});
  std::push_heap(open_.begin(), open_.end(), LaterInOpenList());
}

PathSearcher::OpenEntry PathSearcher::Pop() {
  std::pop_heap(open_.begin(), open_.end(), LaterInOpenList());
  const OpenEntry top = open_.back();
  open_.pop_back();
  return top;
}

GridPath PathSearcher::Finish(int32_t goal, int64_t expanded) {
  GridPath path;
  path.outcome = SearchOutcome::kFound;
  path.expanded = expanded;
  path.cost = g_[static_cast<size_t>(goal)] * grid_.resolution();
  for (int32_t i = goal;; i = parent_[static_cast<size_t>(i)]) {
    path.cells.push_back(grid_.Cell(i));
    if (parent_[static_cast<size_t>(i)] == i) break;
  }
  std::reverse(path.cells.begin(), path.cells.end());
  return path;
}

// kStartBlocked or kGoalBlocked when an end is not free, else kUnreachable
// (the search decides).
SearchOutcome PathSearcher::EndOutcome(const Eigen::Vector3i& start,
                                       const Eigen::Vector3i& goal) const {
  if (!grid_.IsFree(start)) return SearchOutcome::kStartBlocked;
  if (!grid_.IsFree(goal)) return SearchOutcome::kGoalBlocked;
  return SearchOutcome::kUnreachable;
}

GridPath PathSearcher::Search(SearchMethod method, const Eigen::Vector3i& start,
                              const Eigen::Vector3i& goal, const PathSearchOptions& options) {
  return method == SearchMethod::kAStar ? AStar(start, goal, options)
                                        : LazyThetaStar(start, goal, options);
}

GridPath PathSearcher::AStar(const Eigen::Vector3i& start, const Eigen::Vector3i& goal,
                             const PathSearchOptions& options) {
  SCANPLAN_CHECK_OK(options.Check());
  GridPath result;
  result.outcome = EndOutcome(start, goal);
  if (result.outcome != SearchOutcome::kUnreachable) return result;
  NewSearch();
  const std::array<int64_t, 27> offsets = BlockOffsets(grid_);
  const int32_t start_index = static_cast<int32_t>(grid_.Index(start));
  const int32_t goal_index = static_cast<int32_t>(grid_.Index(goal));
  const bool check_moves = options.check_moves && options.segment_predicate;
  g_[static_cast<size_t>(start_index)] = 0.0;
  parent_[static_cast<size_t>(start_index)] = start_index;
  stamp_[static_cast<size_t>(start_index)] = search_stamp_;
  Push(OctileDistanceCells(start, goal), 0.0, start_index);
  int64_t expanded = 0;
  // Costs are kept in cells and scaled to world units in Finish().
  while (!open_.empty()) {
    const OpenEntry top = Pop();
    const int32_t i = top.index;
    if (Closed(i) || top.g > g_[static_cast<size_t>(i)]) continue;  // stale entry
    stamp_[static_cast<size_t>(i)] = search_stamp_ + 1;
    ++expanded;
    if (i == goal_index) return Finish(goal_index, expanded);
    if (options.max_expansions > 0 && expanded >= options.max_expansions) {
      result.outcome = SearchOutcome::kExpansionLimit;
      result.expanded = expanded;
      return result;
    }
    const Eigen::Vector3i cell = grid_.Cell(i);
    const uint32_t mask = grid_.FreeNeighbourMask(cell);
    const double g = g_[static_cast<size_t>(i)];
    for (int k = 0; k < 27; ++k) {
      const uint32_t required = VoxelGrid::RequiredMask(k);
      if (required == 0 || (mask & required) != required) continue;
      const int32_t j = static_cast<int32_t>(i + offsets[static_cast<size_t>(k)]);
      if (Closed(j)) continue;
      const double ng = g + VoxelGrid::MoveLengthCells(k);
      if (Seen(j) && ng >= g_[static_cast<size_t>(j)]) continue;
      const Eigen::Vector3i next = cell + VoxelGrid::Move(k);
      if (check_moves && !options.segment_predicate(grid_.Centre(cell), grid_.Centre(next))) {
        continue;
      }
      g_[static_cast<size_t>(j)] = ng;
      parent_[static_cast<size_t>(j)] = i;
      stamp_[static_cast<size_t>(j)] = search_stamp_;
      Push(ng + OctileDistanceCells(next, goal), ng, j);
    }
  }
  result.outcome = SearchOutcome::kUnreachable;
  result.expanded = expanded;
  return result;
}

GridPath PathSearcher::LazyThetaStar(const Eigen::Vector3i& start, const Eigen::Vector3i& goal,
                                     const PathSearchOptions& options) {
  SCANPLAN_CHECK_OK(options.Check());
  GridPath result;
  result.outcome = EndOutcome(start, goal);
  if (result.outcome != SearchOutcome::kUnreachable) return result;
  NewSearch();
  const std::array<int64_t, 27> offsets = BlockOffsets(grid_);
  const int32_t start_index = static_cast<int32_t>(grid_.Index(start));
  const int32_t goal_index = static_cast<int32_t>(grid_.Index(goal));
  const SegmentPredicate& predicate = options.segment_predicate;
  auto sees = [&](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
    return grid_.LineOfSightCells(a, b) &&
           (!predicate || predicate(grid_.Centre(a), grid_.Centre(b)));
  };
  g_[static_cast<size_t>(start_index)] = 0.0;
  parent_[static_cast<size_t>(start_index)] = start_index;
  stamp_[static_cast<size_t>(start_index)] = search_stamp_;
  Push(EuclideanCells(start, goal), 0.0, start_index);
  int64_t expanded = 0;
  while (!open_.empty()) {
    const OpenEntry top = Pop();
    const int32_t s = top.index;
    if (Closed(s) || top.g > g_[static_cast<size_t>(s)]) continue;  // stale entry
    stamp_[static_cast<size_t>(s)] = search_stamp_ + 1;
    const Eigen::Vector3i cell = grid_.Cell(s);
    const uint32_t mask = grid_.FreeNeighbourMask(cell);
    // SetVertex: the parent was assumed visible (path 2); check it now, and
    // otherwise take the best expanded neighbour (path 1).
    int32_t parent = parent_[static_cast<size_t>(s)];
    if (parent != s && !sees(grid_.Cell(parent), cell)) {
      std::array<std::pair<double, int32_t>, 26> candidates;
      int num_candidates = 0;
      for (int k = 0; k < 27; ++k) {
        const uint32_t required = VoxelGrid::RequiredMask(k);
        if (required == 0 || (mask & required) != required) continue;
        const int32_t n = static_cast<int32_t>(s + offsets[static_cast<size_t>(k)]);
        if (!Closed(n) || !std::isfinite(g_[static_cast<size_t>(n)])) continue;
        candidates[static_cast<size_t>(num_candidates++)] = {
            g_[static_cast<size_t>(n)] + VoxelGrid::MoveLengthCells(k), n};
      }
      std::sort(candidates.begin(), candidates.begin() + num_candidates);
      parent = -1;
      for (int c = 0; c < num_candidates; ++c) {
        const int32_t n = candidates[static_cast<size_t>(c)].second;
        if (predicate && !predicate(grid_.Centre(grid_.Cell(n)), grid_.Centre(cell))) continue;
        parent = n;
        g_[static_cast<size_t>(s)] = candidates[static_cast<size_t>(c)].first;
        break;
      }
      if (parent < 0) {
        // Every way in was rejected by the predicate: reopen the cell with
        // no cost, so a later expanded neighbour can offer a parent again.
        g_[static_cast<size_t>(s)] = kInf;
        stamp_[static_cast<size_t>(s)] = search_stamp_;
        continue;
      }
      parent_[static_cast<size_t>(s)] = parent;
    }
    ++expanded;
    if (s == goal_index) return Finish(goal_index, expanded);
    if (options.max_expansions > 0 && expanded >= options.max_expansions) {
      result.outcome = SearchOutcome::kExpansionLimit;
      result.expanded = expanded;
      return result;
    }
    const Eigen::Vector3i parent_cell = grid_.Cell(parent);
    const double parent_g = g_[static_cast<size_t>(parent)];
    for (int k = 0; k < 27; ++k) {
      const uint32_t required = VoxelGrid::RequiredMask(k);
      if (required == 0 || (mask & required) != required) continue;
      const int32_t n = static_cast<int32_t>(s + offsets[static_cast<size_t>(k)]);
      if (Closed(n)) continue;
      const Eigen::Vector3i next = cell + VoxelGrid::Move(k);
      // Path 2, lazily: through s's parent, line of sight checked on expansion.
      const double ng = parent_g + EuclideanCells(parent_cell, next);
      if (Seen(n) && ng >= g_[static_cast<size_t>(n)]) continue;
      g_[static_cast<size_t>(n)] = ng;
      parent_[static_cast<size_t>(n)] = parent;
      stamp_[static_cast<size_t>(n)] = search_stamp_;
      Push(ng + EuclideanCells(next, goal), ng, n);
    }
  }
  result.outcome = SearchOutcome::kUnreachable;
  result.expanded = expanded;
  return result;
}

std::vector<Eigen::Vector3i> StringPull(const VoxelGrid& grid,
                                        const std::vector<Eigen::Vector3i>& cells,
                                        const SegmentPredicate& segment_predicate) {
  if (cells.size() < 3) return cells;
  auto sees = [&](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
    return grid.LineOfSightCells(a, b) &&
           (!segment_predicate || segment_predicate(grid.Centre(a), grid.Centre(b)));
  };
  //   anchor ---- k-1   k        the anchor sees k-1 but not k:
  //        \____/   \__/         keep k-1, which becomes the anchor.
  std::vector<Eigen::Vector3i> out = {cells.front()};
  size_t anchor = 0;
  for (size_t k = 2; k < cells.size(); ++k) {
    if (!sees(cells[anchor], cells[k])) {
      anchor = k - 1;
      out.push_back(cells[anchor]);
    }
  }
  out.push_back(cells.back());
  return out;
}

double PathLength(const VoxelGrid& grid, const std::vector<Eigen::Vector3i>& cells) {
  double length = 0.0;
  for (size_t i = 1; i < cells.size(); ++i) length += EuclideanCells(cells[i - 1], cells[i]);
  return length * grid.resolution();
}

}  // namespace scanplan
