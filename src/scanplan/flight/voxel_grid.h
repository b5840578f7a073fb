#pragma once

// A dense 3D label grid over an axis-aligned box: the discrete space that the
// flight zone (flight_zone.h) and the path searches (path_search.h) work on.
//
// Frames and units. Cell (x, y, z), 0 <= x < dims.x() etc., is the box
// [origin + resolution * (x, y, z), origin + resolution * (x+1, y+1, z+1)) in
// world coordinates (scanplan: local ENU metres, z up); its centre is
// origin + resolution * (x + 0.5, y + 0.5, z + 0.5). "Grid coordinates" are
// the continuous coordinates (world - origin) / resolution, in which cell c
// is [c, c + 1) and its centre c + 0.5. Cells are stored x fastest, then y,
// then z: index = x + W * (y + H * z).
//
// Labels. One byte per cell. Label kFree (0) is the only label the moves and
// the line-of-sight test may pass through; every other label blocks (callers
// give the other values their own meanings, as FlightZone does). Cells
// outside the grid block.
//
// Moves (the movement rule of the Moving AI 3D benchmark, Brewer &
// Sturtevant, "Benchmarks for Pathfinding in 3D Voxel Space", SoCS 2018):
// 26-connected, a step d = (dx, dy, dz) in {-1, 0, 1}^3 \ {0} costs
// resolution * sqrt(|dx| + |dy| + |dz|) (1, sqrt 2 or sqrt 3 cells), and
// there is NO CORNER CUTTING: the step from p to p + d needs every cell
// p + (a dx, b dy, c dz), a, b, c in {0, 1}, free (a face step needs 1 cell,
// an edge step 3, a corner step 7).
//
// Thread safety: const member functions may be called from any number of
// threads at once; set_label() must not race with anything.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "scanplan/util/status.h"

namespace scanplan {

class VoxelGrid {
 public:
  static constexpr uint8_t kFree = 0;
  static constexpr uint8_t kBlocked = 1;
  // Index of the move d in the 3x3x3 block around a cell: (dx+1) + 3 (dy+1)
  // + 9 (dz+1); 13 is "no move".
  static constexpr int kNoMove = 13;

  // An empty 0x0x0 grid (every cell query is out of bounds).
  VoxelGrid() = default;

  // A grid of dims cells, every label `fill`. INVALID_ARGUMENT when a
  // dimension is < 1, the cell count exceeds 2^31 - 1 (cell indices are
  // int32 in the search buffers), resolution is not finite and > 0, or the
  // origin is not finite.
  static StatusOr<VoxelGrid> Create(const Eigen::Vector3i& dims, const Eigen::Vector3d& origin,
                                    double resolution, uint8_t fill = kFree);

  const Eigen::Vector3i& dims() const { return dims_; }
  // World position of the minimum corner of cell (0, 0, 0).
  const Eigen::Vector3d& origin() const { return origin_; }
  // Cell edge length, world units (metres).
  double resolution() const { return resolution_; }
  int64_t num_cells() const { return static_cast<int64_t>(labels_.size()); }

  bool InBounds(const Eigen::Vector3i& cell) const {
    return cell.x() >= 0 && cell.y() >= 0 && cell.z() >= 0 && cell.x() < dims_.x() &&
           cell.y() < dims_.y() && cell.z() < dims_.z();
  }
  // Linear index of an in-bounds cell (not checked).
  int64_t Index(const Eigen::Vector3i& cell) const {
    return cell.x() + static_cast<int64_t>(dims_.x()) * (cell.y() + int64_t{dims_.y()} * cell.z());
  }
  // The cell of a linear index in [0, num_cells()) (not checked).
  Eigen::Vector3i Cell(int64_t index) const {
    const int64_t plane = int64_t{dims_.x()} * dims_.y();
    const int64_t z = index / plane;
    const int64_t rest = index - z * plane;
    return Eigen::Vector3i(static_cast<int>(rest % dims_.x()), static_cast<int>(rest / dims_.x()),
                           static_cast<int>(z));
  }
  // World position of a cell's centre (also for cells outside the grid).
  Eigen::Vector3d Centre(const Eigen::Vector3i& cell) const {
    return origin_ + resolution_ * (cell.cast<double>().array() + 0.5).matrix();
  }
  // Grid coordinates of a world point (see the file comment).
  Eigen::Vector3d ToGrid(const Eigen::Vector3d& point) const {
    return (point - origin_) / resolution_;
  }
  // The cell whose half-open box holds a world point; may be outside the
  // grid (check InBounds). Non-finite points give a cell far outside.
  Eigen::Vector3i CellContaining(const Eigen::Vector3d& point) const;

  uint8_t label(int64_t index) const { return labels_[static_cast<size_t>(index)]; }
  uint8_t label(const Eigen::Vector3i& cell) const { return label(Index(cell)); }
  void set_label(int64_t index, uint8_t value) { labels_[static_cast<size_t>(index)] = value; }
  void set_label(const Eigen::Vector3i& cell, uint8_t value) { set_label(Index(cell), value); }
  std::span<const uint8_t> labels() const { return labels_; }
  // In bounds and labelled kFree.
  bool IsFree(const Eigen::Vector3i& cell) const {
    return InBounds(cell) && labels_[static_cast<size_t>(Index(cell))] == kFree;
  }

  // The move of index k (0..26, see kNoMove) as (dx, dy, dz).
  static Eigen::Vector3i Move(int k) {
    return Eigen::Vector3i(k % 3 - 1, k / 3 % 3 - 1, k / 9 - 1);
  }
  // Bit mask (bit j = block index j) of the cells that move k needs free,
  // the target included: the no-corner-cutting rule. 0 for kNoMove.
  static uint32_t RequiredMask(int k);
  // Length of move k in cells: 1, sqrt 2 or sqrt 3 (0 for kNoMove).
  static double MoveLengthCells(int k);

  // Bit j set when the cell at block index j around `cell` (j = 13 is the
  // cell itself) is in bounds and free. Move k is allowed from `cell` iff
  // (mask & RequiredMask(k)) == RequiredMask(k).
  uint32_t FreeNeighbourMask(const Eigen::Vector3i& cell) const;
  // Whether the step from `cell` by move k (k != kNoMove) is allowed by the
  // no-corner-cutting rule; false when any needed cell is outside the grid.
  bool MoveAllowed(const Eigen::Vector3i& cell, int k) const {
    const uint32_t required = RequiredMask(k);
    return required != 0 && (FreeNeighbourMask(cell) & required) == required;
  }

  // Visits every cell the closed segment from `from` to `to` (GRID
  // coordinates) touches, conservatively, in order from `from`, calling
  // visit(cell) (cells may lie outside the grid); stops early and returns
  // false when visit returns false, else returns true. A 3D voxel traversal
  // (Amanatides & Woo, "A Fast Voxel Traversal Algorithm for Ray Tracing",
  // Eurographics 1987) with one change: where the segment crosses two or
  // three cell boundaries at once (through an edge or a corner shared by 4
  // or 8 cells), every cell sharing that edge or corner is visited, and a
  // segment lying in a boundary plane visits the cells on both sides, so a
  // segment that only grazes a cell still visits it. Crossings whose
  // parameters along the segment differ by <= 1e-9 count as one; for
  // segments between cell centres this is exact (distinct crossing
  // parameters there differ by >= 1 / (4 D^2), D the longest dimension,
  // which is > 1e-9 for D < 15,000). Each crossing re-computes its parameter
  // from the end points (no accumulated error). A degenerate segment visits
  // the cells touching its point. Non-finite input, or a coordinate beyond
  // 1e9 cells, visits nothing and returns false.
  template <typename Visit>
  bool TraverseSegment(const Eigen::Vector3d& from, const Eigen::Vector3d& to, Visit&& visit) const;

  // Whether every cell TraverseSegment visits between the two points (grid
  // coordinates) is in bounds and free. Used from cell centre to cell centre
  // it agrees with the move rule: a single step passes iff MoveAllowed.
  bool LineOfSight(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const {
    return TraverseSegment(from, to, [this](const Eigen::Vector3i& c) { return IsFree(c); });
  }
  // LineOfSight between the centres of two cells.
  bool LineOfSightCells(const Eigen::Vector3i& a, const Eigen::Vector3i& b) const {
    return LineOfSight(a.cast<double>().array() + 0.5, b.cast<double>().array() + 0.5);
  }

 private:
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double resolution_ = 1.0;
  std::vector<uint8_t> labels_;
};

// ---- implementation of the template

template <typename Visit>
bool VoxelGrid::TraverseSegment(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                Visit&& visit) const {
  constexpr double kTie = 1e-9;
  if (!from.allFinite() || !to.allFinite() || from.cwiseAbs().maxCoeff() > 1e9 ||
      to.cwiseAbs().maxCoeff() > 1e9) {
    return false;
  }
  const Eigen::Vector3d d = to - from;
  Eigen::Vector3i cell;
  Eigen::Vector3i step;
  // Axes along which the segment lies in a cell boundary plane: cells on
  // both sides (offset -1) are visited too.
  std::array<bool, 3> flat = {false, false, false};
  std::array<double, 3> t_next;
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor(from[a]);
    cell[a] = static_cast<int>(f);
    if (d[a] > 0) {
      step[a] = 1;
      t_next[a] = (f + 1 - from[a]) / d[a];
    } else if (d[a] < 0) {
      step[a] = -1;
      // Starting exactly on a boundary and moving down: the first crossing is at t = 0.
      t_next[a] = (f - from[a]) / d[a];
    } else {
      step[a] = 0;
      t_next[a] = INFINITY;
      flat[a] = from[a] == f;
    }
  }
  // Visits `c` and its copies shifted by -1 along the flat axes.
  auto visit_thick = [&](const Eigen::Vector3i& c) -> bool {
    for (int m = 0; m < 8; ++m) {
      if (((m & 1) && !flat[0]) || ((m & 2) && !flat[1]) || ((m & 4) && !flat[2])) continue;
      const Eigen::Vector3i shifted(c.x() - (m & 1), c.y() - ((m >> 1) & 1),
                                    c.z() - ((m >> 2) & 1));
      if (!visit(shifted)) return false;
    }
    return true;
  };
  // Every cell whose closed box holds p: on a boundary, both sides of it.
  auto visit_point = [&](const Eigen::Vector3d& p) -> bool {
    const Eigen::Vector3i base(static_cast<int>(std::floor(p.x())),
                               static_cast<int>(std::floor(p.y())),
                               static_cast<int>(std::floor(p.z())));
    for (int m = 0; m < 8; ++m) {
      bool skip = false;
      for (int a = 0; a < 3; ++a) skip |= ((m >> a) & 1) && p[a] != base[a];
      if (skip) continue;
      const Eigen::Vector3i c(base.x() - (m & 1), base.y() - ((m >> 1) & 1),
                              base.z() - ((m >> 2) & 1));
      if (!visit(c)) return false;
    }
    return true;
  };
  if (!visit_point(from)) return false;
  while (true) {
    const double t_min = std::min({t_next[0], t_next[1], t_next[2]});
    if (!(t_min <= 1.0 + kTie)) break;
    std::array<bool, 3> crossing;
    for (int a = 0; a < 3; ++a) crossing[a] = t_next[a] <= t_min + kTie;
    // Every cell sharing the crossed edge or corner: cell + any non-empty
    // subset of the crossing steps (the full subset is the next cell).
    for (int m = 1; m < 8; ++m) {
      if (((m & 1) && !crossing[0]) || ((m & 2) && !crossing[1]) || ((m & 4) && !crossing[2])) {
        continue;
      }
      const Eigen::Vector3i c(cell.x() + ((m & 1) ? step.x() : 0),
                              cell.y() + ((m & 2) ? step.y() : 0),
                              cell.z() + ((m & 4) ? step.z() : 0));
      if (!visit_thick(c)) return false;
    }
    for (int a = 0; a < 3; ++a) {
      if (!crossing[a]) continue;
      cell[a] += step[a];
      // The next boundary: for step > 0 the cell's upper face, else its lower face.
      const double boundary = step[a] > 0 ? cell[a] + 1.0 : static_cast<double>(cell[a]);
      t_next[a] = (boundary - from[a]) / d[a];
    }
  }
  return visit_point(to);
}

}  // namespace scanplan
