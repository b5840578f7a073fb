#pragma once

// Shortest paths on a VoxelGrid (voxel_grid.h): A* on the grid's moves,
// Lazy Theta* (any-angle), and string pulling of a grid path.
//
// Frames and units: cells are grid cells; costs and lengths are in world
// units (metres: cells x VoxelGrid::resolution()); segment predicates get
// world points (cell centres).
//
// Which heuristic. A* uses the octile-3D distance ("voxel distance"): with
// the cell offsets to the goal sorted |d1| >= |d2| >= |d3|,
//   h = resolution * (sqrt3 |d3| + sqrt2 (|d2| - |d3|) + (|d1| - |d2|)),
// the exact cost on an empty grid. It is a metric for which every move's
// cost equals its own h, so h(n) <= c(n, n') + h(n') (consistent) and
// h <= the true cost (admissible): A* returns the OPTIMAL cost with no
// reopening. The Euclidean distance (the thesis's choice, section 2.4.2) is
// consistent too but smaller, so A* expands more cells for the same answer.
// Lazy Theta* uses the Euclidean distance: any-angle paths can be shorter
// than the octile distance, which would not be admissible there.
//
// Ties. The open list orders by f, then by larger g (nearer the goal), then
// by smaller cell index, so results do not depend on the heap's internals.
//
// "No path" is an outcome (SearchOutcome), never an error.
//
// Thread safety: a PathSearcher holds the search buffers; use one per
// thread (they may share one const VoxelGrid).

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "scanplan/flight/voxel_grid.h"
#include "scanplan/util/status.h"

namespace scanplan {

enum class SearchMethod {
  kAStar,          // optimal on the grid's 26-neighbour moves
  kLazyThetaStar,  // any angle: parents need only a line of sight (Nash, Koenig & Tovey 2010)
};

// What a search found.
enum class SearchOutcome {
  kFound,           // cells holds a path from start to goal
  kUnreachable,     // start and goal are free but not connected (whole component searched)
  kStartBlocked,    // start is outside the grid or not free
  kGoalBlocked,     // goal is outside the grid or not free
  kExpansionLimit,  // PathSearchOptions::max_expansions reached first
};

// An extra test on a straight segment between two world points (for the
// flight zone: the exact segment-to-mesh clearance test). Must be
// deterministic; called from the searching thread only.
using SegmentPredicate =
    std::function<bool(const Eigen::Vector3d& from_world, const Eigen::Vector3d& to_world)>;

struct PathSearchOptions {
  // Applied, besides the grid's line of sight, to every line of sight that
  // Lazy Theta* and StringPull test (between cell centres, world
  // coordinates), and by A* to every move when check_moves is set. Empty:
  // the grid alone decides.
  SegmentPredicate segment_predicate;
  // Whether A* tests segment_predicate on each move it relaxes (costly: one
  // call per relaxed move). Lazy Theta* always tests it on parents.
  bool check_moves = false;
  // Stop with kExpansionLimit after this many expanded cells; 0 = no limit;
  // >= 0.
  int64_t max_expansions = 0;

  // OK, or INVALID_ARGUMENT naming PathSearchOptions::max_expansions.
  Status Check() const;
};

struct GridPath {
  SearchOutcome outcome = SearchOutcome::kUnreachable;
  // Start to goal, both included (one cell when start == goal); for A*
  // consecutive cells are grid moves, for Lazy Theta* they see each other.
  // Empty unless found().
  std::vector<Eigen::Vector3i> cells;
  // Length of the polyline through the cell centres, world units; +inf
  // unless found(). For A* the optimal grid cost.
  double cost = std::numeric_limits<double>::infinity();
  // Cells taken off the open list and expanded.
  int64_t expanded = 0;

  bool found() const { return outcome == SearchOutcome::kFound; }
};

// Search buffers for one grid (g, parent, a per-cell stamp: about 16 bytes
// per cell, allocated once), reused by every query, so thousands of queries
// cost no allocation and no clearing (a new stamp per query). Not
// thread-safe; `grid` must outlive the searcher and must not change while a
// query runs (labels may change between queries).
class PathSearcher {
 public:
  explicit PathSearcher(const VoxelGrid& grid);

  // A* from start to goal on the grid's moves with the octile-3D heuristic
  // (see the file comment): optimal cost. options.Check() must hold (CHECK).
  GridPath AStar(const Eigen::Vector3i& start, const Eigen::Vector3i& goal,
                 const PathSearchOptions& options = {});

  // Lazy Theta* (Nash, Koenig & Tovey, "Lazy Theta*: Any-Angle Path
  // Planning and Path Length Analysis in 3D", AAAI 2010) on cell centres:
  // a cell's parent may be any cell it sees (VoxelGrid::LineOfSightCells and
  // segment_predicate), checked lazily when the cell is expanded, falling
  // back to the best expanded neighbour. Not guaranteed optimal among
  // any-angle paths, usually within a few percent and shorter than A*'s.
  // Finds a path whenever one exists on the grid. With segment_predicate, a
  // cell none of whose expanded neighbours passes it is reopened without a
  // cost, to be reached again from a later neighbour; the path then exists
  // on the moves the predicate accepts, when one does.
  GridPath LazyThetaStar(const Eigen::Vector3i& start, const Eigen::Vector3i& goal,
                         const PathSearchOptions& options = {});

  // AStar or LazyThetaStar.
  GridPath Search(SearchMethod method, const Eigen::Vector3i& start, const Eigen::Vector3i& goal,
                  const PathSearchOptions& options = {});

  const VoxelGrid& grid() const { return grid_; }

 private:
  // kStartBlocked / kGoalBlocked for an end that is not free, else kUnreachable.
  SearchOutcome EndOutcome(const Eigen::Vector3i& start, const Eigen::Vector3i& goal) const;
  struct OpenEntry {
    double f;
    double g;
    int32_t index;
  };
  void NewSearch();
  bool Seen(int32_t i) const { return stamp_[static_cast<size_t>(i)] >= search_stamp_; }
  bool Closed(int32_t i) const { return stamp_[static_cast<size_t>(i)] == search_stamp_ + 1; }
  void Push(double f, double g, int32_t index);
  OpenEntry Pop();
  GridPath Finish(int32_t goal, int64_t expanded);

  const VoxelGrid& grid_;
  std::vector<double> g_;
  std::vector<int32_t> parent_;
  // stamp_[i] == search_stamp_: seen this query (g_, parent_ valid);
  // search_stamp_ + 1: closed; anything lower: untouched this query.
  std::vector<uint32_t> stamp_;
  uint32_t search_stamp_ = 0;
  std::vector<OpenEntry> open_;
};

// Greedy string pulling: from each kept cell, skips ahead to the farthest
// later cell of `cells` it still sees (VoxelGrid::LineOfSightCells and, when
// set, `segment_predicate` on the centres), testing each next cell in
// order, so it costs O(cells.size()) line-of-sight tests. Keeps the first
// and last cell; the result is never longer than the input (a shortcut
// replaces a sub-path by a straight segment). Consecutive input cells are
// assumed to see each other (a path from a search). Fewer than 3 cells are
// returned as they are.
std::vector<Eigen::Vector3i> StringPull(const VoxelGrid& grid,
                                        const std::vector<Eigen::Vector3i>& cells,
                                        const SegmentPredicate& segment_predicate = nullptr);

// Length of the polyline through the centres of `cells`, world units; 0 for
// fewer than 2 cells.
double PathLength(const VoxelGrid& grid, const std::vector<Eigen::Vector3i>& cells);

// The octile-3D distance between two cells in cells (see the file comment).
double OctileDistanceCells(const Eigen::Vector3i& a, const Eigen::Vector3i& b);

}  // namespace scanplan
