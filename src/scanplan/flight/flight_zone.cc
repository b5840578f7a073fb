#include "scanplan/flight/flight_zone.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>

namespace scanplan {
namespace {

constexpr double kSqrt3 = 1.7320508075688772;

std::string Point(const Eigen::Vector3d& p) {
  return fmt::format("({:.3f}, {:.3f}, {:.3f})", p.x(), p.y(), p.z());
}

// Whether `p` (grid coordinates) lies in the closed box of `cell`.
bool CellHolds(const Eigen::Vector3i& cell, const Eigen::Vector3d& p) {
  for (int a = 0; a < 3; ++a) {
    if (p[a] < cell[a] || p[a] > cell[a] + 1.0) return false;
  }
  return true;
}

// The cell a point connects to: its own cell if `connects` accepts it, else
// the first accepted of the 26 neighbours, nearest centre first (ties by
// block index).
template <typename Connects>
std::optional<Eigen::Vector3i> FirstConnectingCell(const VoxelGrid& grid,
                                                   const Eigen::Vector3d& point,
                                                   Connects&& connects) {
  const Eigen::Vector3i own = grid.CellContaining(point);
  if (connects(own)) return own;
  std::array<std::pair<double, int>, 26> neighbours;
  int count = 0;
  for (int k = 0; k < 27; ++k) {
    if (k == VoxelGrid::kNoMove) continue;
    neighbours[static_cast<size_t>(count++)] = {
        (grid.Centre(own + VoxelGrid::Move(k)) - point).squaredNorm(), k};
  }
  std::sort(neighbours.begin(), neighbours.end());
  for (const auto& [distance, k] : neighbours) {
    const Eigen::Vector3i c = own + VoxelGrid::Move(k);
    if (connects(c)) return c;
  }
  return std::nullopt;
}

}  // namespace

Polygon2d FlightRegionAround(const Polygon2d& roi, const Eigen::Vector3d& home, double margin_m) {
  Eigen::AlignedBox2d box;
  for (const Eigen::Vector2d& v : roi.vertices) box.extend(v);
  box.extend(home.head<2>());
  return Polygon2d::Rectangle(box.min().x() - margin_m, box.min().y() - margin_m,
                              box.max().x() + margin_m, box.max().y() + margin_m);
}

Status FlightZoneOptions::Check() const {
  if (!(std::isfinite(clearance_m) && clearance_m > 0)) {
    return InvalidArgumentError(fmt::format(
        "FlightZoneOptions::clearance_m = {} must be finite and > 0 (metres)", clearance_m));
  }
  if (!(std::isfinite(resolution_m) && resolution_m > 0)) {
    return InvalidArgumentError(fmt::format(
        "FlightZoneOptions::resolution_m = {} must be finite and > 0 (metres)", resolution_m));
  }
  if (!(resolution_m < 2.0 * clearance_m / kSqrt3)) {
    return InvalidArgumentError(fmt::format(
        "FlightZoneOptions::resolution_m = {} must be < 2 clearance_m / sqrt 3 = {:.4f}, so that "
        "no grid move between safe cells can cross the model; use a finer grid or a larger "
        "clearance",
        resolution_m, 2.0 * clearance_m / kSqrt3));
  }
  if (max_cells < 1 || max_cells > std::numeric_limits<int32_t>::max()) {
    return InvalidArgumentError(
        fmt::format("FlightZoneOptions::max_cells = {} must be in [1, 2^31 - 1]", max_cells));
  }
  return OkStatus();
}

bool FlightZone::InRegion(const Eigen::Vector3d& point) const {
  return point.allFinite() && point.z() >= region_.z_min_m && point.z() <= region_.z_max_m &&
         Contains(region_.roi, point.head<2>()) && (!known_free_ || known_free_(point));
}

StatusOr<FlightZone> FlightZone::Build(const RayCaster& caster, const FlightRegion& region,
                                       const Eigen::Vector3d& home_in_enu,
                                       const FlightZoneOptions& options,
                                       PointPredicate known_free) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(ValidateRoi(region.roi).WithContext("FlightZone: ROI"));
  if (!(std::isfinite(region.z_min_m) && std::isfinite(region.z_max_m) &&
        region.z_min_m < region.z_max_m)) {
    return InvalidArgumentError(fmt::format(
        "FlightZone: height range [z_min_m = {}, z_max_m = {}] must be finite with z_min_m < "
        "z_max_m",
        region.z_min_m, region.z_max_m));
  }
  const double r = options.clearance_m;
  const double res = options.resolution_m;
  const Eigen::AlignedBox2d box = BoundingBox(region.roi);
  const Eigen::Vector3d origin(box.min().x(), box.min().y(), region.z_min_m);
  const Eigen::Vector3d extent(box.sizes().x(), box.sizes().y(), region.z_max_m - region.z_min_m);
  Eigen::Vector3i dims;
  for (int a = 0; a < 3; ++a) {
    const double cells = std::max(1.0, std::ceil(extent[a] / res));
    if (cells > 2e9) {
      return InvalidArgumentError(
          fmt::format("FlightZone: the zone is {:.4g} m along {} ({}), {:.4g} cells; raise "
                      "FlightZoneOptions::resolution_m = {} or shrink it",
                      extent[a], a == 2 ? "z" : (a == 0 ? "x" : "y"),
                      a == 2 ? "z_min_m to z_max_m" : "the ROI", cells, res));
    }
    dims[a] = static_cast<int>(cells);
  }
  const double total = double{1.0} * dims.x() * dims.y() * dims.z();
  if (total > static_cast<double>(options.max_cells)) {
    return InvalidArgumentError(
        fmt::format("FlightZone: the grid would have {} x {} x {} = {:.0f} cells, more than "
                    "FlightZoneOptions::max_cells = {}; raise resolution_m = {} or shrink the ROI",
                    dims.x(), dims.y(), dims.z(), total, options.max_cells, res));
  }
  FlightZone zone;
  zone.caster_ = &caster;
  zone.region_ = region;
  zone.options_ = options;
  zone.known_free_ = std::move(known_free);
  ASSIGN_OR_RETURN(zone.grid_,
                   VoxelGrid::Create(dims, origin, res, static_cast<uint8_t>(ZoneCell::kOutside)));
  VoxelGrid& grid = zone.grid_;

  // ---- Home first: a bad home is the caller's most likely mistake.
  if (!home_in_enu.allFinite()) return InvalidArgumentError("FlightZone: home is not finite");
  if (!(home_in_enu.z() >= region.z_min_m && home_in_enu.z() <= region.z_max_m &&
        Contains(region.roi, home_in_enu.head<2>()))) {
    return InvalidArgumentError(fmt::format(
        "FlightZone: home {} is outside the ROI or its height range [{}, {}] m; take off "
        "inside the region",
        Point(home_in_enu), region.z_min_m, region.z_max_m));
  }
  if (caster.InsideClosedMesh(home_in_enu)) {
    return InvalidArgumentError(fmt::format(
        "FlightZone: home {} is inside the model; move it into free space", Point(home_in_enu)));
  }
  const ClosestPointResult home_closest = caster.ClosestPoint(home_in_enu, r);
  if (home_closest.found && home_closest.distance < r) {
    return InvalidArgumentError(
        fmt::format("FlightZone: home {} is {:.3f} m from the model, closer than "
                    "FlightZoneOptions::clearance_m = {}; move it away or lower the clearance",
                    Point(home_in_enu), home_closest.distance, r));
  }
  if (zone.known_free_ && !zone.known_free_(home_in_enu)) {
    return InvalidArgumentError(
        fmt::format("FlightZone: home {} is not in the known free space", Point(home_in_enu)));
  }

  // ---- Safe cells: centres inside the region, then the distance test.
  std::vector<int64_t> inside;  // indices, ascending
  std::vector<Eigen::Vector3d> centres;
  for (int y = 0; y < dims.y(); ++y) {
    for (int x = 0; x < dims.x(); ++x) {
      const Eigen::Vector3d column = grid.Centre(Eigen::Vector3i(x, y, 0));
      if (!Contains(region.roi, column.head<2>())) continue;
      for (int z = 0; z < dims.z(); ++z) {
        const Eigen::Vector3d centre = grid.Centre(Eigen::Vector3i(x, y, z));
        if (centre.z() > region.z_max_m) continue;
        inside.push_back(grid.Index(Eigen::Vector3i(x, y, z)));
        centres.push_back(centre);
      }
    }
  }
  // The distances go up to r plus the cell's half diagonal: beyond that a
  // cell is wholly clear (the distance field's "far"), which is all the
  // segment pre-check needs.
  const double half_diagonal = 0.5 * std::sqrt(3.0) * res;
  const double far = r + half_diagonal;
  const std::vector<ClosestPointResult> closest = caster.ClosestPointBatch(centres, far);
  std::vector<uint8_t> safe(centres.size(), 0);
  zone.clear_.assign(static_cast<size_t>(grid.num_cells()), 0);
  const int64_t n = static_cast<int64_t>(centres.size());
#pragma omp parallel for schedule(dynamic, 1024)
  for (int64_t i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    bool ok = !(closest[k].found && closest[k].distance < r);
    if (ok && zone.known_free_) ok = zone.known_free_(centres[k]);
    safe[k] = ok ? 1 : 0;
    // Every point of the cell is at least r from the mesh.
    if (ok && !(closest[k].found && closest[k].distance < far)) {
      zone.clear_[static_cast<size_t>(inside[k])] = 1;
    }
  }
  for (size_t k = 0; k < inside.size(); ++k) {
    // Safe cells are marked free for the reachability search below.
    grid.set_label(inside[k], safe[k] ? VoxelGrid::kFree : static_cast<uint8_t>(ZoneCell::kUnsafe));
    zone.num_safe_cells_ += safe[k];
  }

  // ---- Home's cell: its own, or a safe neighbour it reaches by a clear segment.
  const std::optional<Eigen::Vector3i> home_cell =
      FirstConnectingCell(grid, home_in_enu, [&](const Eigen::Vector3i& c) {
        return grid.IsFree(c) && caster.SegmentKeepsClearance(home_in_enu, grid.Centre(c), r);
      });
  if (!home_cell) {
    return InvalidArgumentError(fmt::format(
        "FlightZone: home {} has no safe grid cell around it (cell centres within {} m are "
        "closer than {} m to the model or outside the region); move home or use a finer "
        "FlightZoneOptions::resolution_m",
        Point(home_in_enu), res, r));
  }
  zone.home_cell_ = *home_cell;

  // ---- Reachable: breadth-first search over safe cells by allowed moves.
  std::vector<uint8_t> reached(static_cast<size_t>(grid.num_cells()), 0);
  std::deque<int64_t> queue = {grid.Index(*home_cell)};
  reached[static_cast<size_t>(queue.front())] = 1;
  while (!queue.empty()) {
    const int64_t i = queue.front();
    queue.pop_front();
    const Eigen::Vector3i cell = grid.Cell(i);
    const uint32_t mask = grid.FreeNeighbourMask(cell);
    for (int k = 0; k < 27; ++k) {
      const uint32_t required = VoxelGrid::RequiredMask(k);
      if (required == 0 || (mask & required) != required) continue;
      const int64_t j = grid.Index(cell + VoxelGrid::Move(k));
      if (reached[static_cast<size_t>(j)]) continue;
      reached[static_cast<size_t>(j)] = 1;
      queue.push_back(j);
    }
  }
  for (int64_t i = 0; i < grid.num_cells(); ++i) {
    if (grid.label(i) != VoxelGrid::kFree) continue;
    if (reached[static_cast<size_t>(i)]) {
      ++zone.num_reachable_cells_;
    } else {
      grid.set_label(i, static_cast<uint8_t>(ZoneCell::kSafeUnreachable));
    }
  }
  return zone;
}

std::optional<Eigen::Vector3i> FlightZone::ReachableCellFor(const Eigen::Vector3d& point) const {
  if (!InRegion(point)) return std::nullopt;
  return FirstConnectingCell(grid_, point, [&](const Eigen::Vector3i& c) {
    return IsReachable(c) &&
           caster_->SegmentKeepsClearance(point, grid_.Centre(c), options_.clearance_m);
  });
}

bool FlightZone::SegmentAllowed(const Eigen::Vector3d& p, const Eigen::Vector3d& q) const {
  const Eigen::Vector3d gp = grid_.ToGrid(p);
  const Eigen::Vector3d gq = grid_.ToGrid(q);
  bool all_clear = true;  // every touched cell wholly r from the mesh
  const bool in_zone = grid_.TraverseSegment(gp, gq, [&](const Eigen::Vector3i& c) {
    const bool ok = IsReachable(c) || CellHolds(c, gp) || CellHolds(c, gq);
    // An end point's cell may lie outside the grid (CellHolds): then there
    // is no clear_ entry (UBSan found the read before the grid) and the exact
    // test decides.
    all_clear =
        all_clear && ok && grid_.InBounds(c) && clear_[static_cast<size_t>(grid_.Index(c))] != 0;
    return ok;
  });
  // The segment lies in the cells it touches; when each of them is wholly
  // clear the segment is too, and the exact test is not needed.
  return in_zone && (all_clear || caster_->SegmentKeepsClearance(p, q, options_.clearance_m));
}

bool FlightZone::SegmentKeepsClearance(const Eigen::Vector3d& p, const Eigen::Vector3d& q) const {
  bool all_clear = true;
  grid_.TraverseSegment(grid_.ToGrid(p), grid_.ToGrid(q), [&](const Eigen::Vector3i& c) {
    all_clear = grid_.InBounds(c) && clear_[static_cast<size_t>(grid_.Index(c))] != 0;
    return all_clear;
  });
  return all_clear || caster_->SegmentKeepsClearance(p, q, options_.clearance_m);
}

bool FlightZone::Pull(const std::vector<Eigen::Vector3d>& points,
                      std::vector<Eigen::Vector3d>& out) const {
  //   anchor ---- last   k      the anchor sees every point up to `last` but
  //        \____/     \__/      not k: keep `last`, it becomes the anchor.
  // Every kept segment was tested; a point that does not see its successor
  // makes the polyline unusable.
  out = {points.front()};
  size_t anchor = 0;
  size_t k = 1;
  while (k < points.size()) {
    size_t last = anchor;
    while (k < points.size() && SegmentAllowed(points[anchor], points[k])) last = k++;
    if (last == anchor) return false;
    out.push_back(points[last]);
    anchor = last;
  }
  return true;
}

Leg FlightZone::PlanLeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        SearchMethod method) const {
  PathSearcher searcher(grid_);
  return PlanLeg(a, b, method, searcher);
}

Leg FlightZone::PlanLeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b, SearchMethod method,
                        PathSearcher& searcher) const {
  SCANPLAN_CHECK(&searcher.grid() == &grid_) << "PlanLeg: the searcher is for another grid";
  Leg leg;
  const std::optional<Eigen::Vector3i> cell_a = ReachableCellFor(a);
  if (!cell_a) {
    leg.outcome = LegOutcome::kStartUnreachable;
    return leg;
  }
  const std::optional<Eigen::Vector3i> cell_b = ReachableCellFor(b);
  if (!cell_b) {
    leg.outcome = LegOutcome::kGoalUnreachable;
    return leg;
  }
  if (a == b) {
    leg.outcome = LegOutcome::kFound;
    leg.points = {a};
    return leg;
  }
  // Most legs between nearby views are straight and clear: the segment
  // first, the search only when it fails.
  if (SegmentAllowed(a, b)) {
    leg.outcome = LegOutcome::kFound;
    leg.points = {a, b};
    leg.length_m = (b - a).norm();
    return leg;
  }
  const SegmentPredicate keeps_clearance = [this](const Eigen::Vector3d& p,
                                                  const Eigen::Vector3d& q) {
    return SegmentKeepsClearance(p, q);
  };
  // The polyline a, centres, b, without repeated points.
  auto polyline = [&](const GridPath& path) {
    std::vector<Eigen::Vector3d> points = {a};
    for (const Eigen::Vector3i& c : path.cells) {
      const Eigen::Vector3d centre = grid_.Centre(c);
      if (centre != points.back()) points.push_back(centre);
    }
    if (b != points.back()) points.push_back(b);
    return points;
  };
  PathSearchOptions search_options;
  if (method == SearchMethod::kLazyThetaStar) search_options.segment_predicate = keeps_clearance;
  GridPath path = searcher.Search(method, *cell_a, *cell_b, search_options);
  leg.expanded = path.expanded;
  // Both cells are reachable, so connected: a search finds a path (Lazy
  // Theta* with the predicate may still miss one; then A* below).
  bool ok = path.found() && Pull(polyline(path), leg.points);
  if (!ok) {
    leg.repaired = true;
    path = searcher.AStar(*cell_a, *cell_b,
                          {.segment_predicate = keeps_clearance, .check_moves = true});
    leg.expanded += path.expanded;
    ok = path.found() && Pull(polyline(path), leg.points);
  }
  if (!ok) {
    leg.points.clear();
    leg.outcome = LegOutcome::kNoSafePath;
    return leg;
  }
  leg.outcome = LegOutcome::kFound;
  for (size_t i = 1; i < leg.points.size(); ++i) {
    leg.length_m += (leg.points[i] - leg.points[i - 1]).norm();
  }
  return leg;
}

double FlightRegionMarginM(double clearance_m) { return 2.0 * clearance_m + 5.0; }

StatusOr<FlightZone> ScanReachZone(const RayCaster& caster, const Polygon2d& roi,
                                   const Eigen::Vector3d& hover, double z_min_m,
                                   double clearance_m) {
  const FlightRegion region{.roi = FlightRegionAround(roi, hover, FlightRegionMarginM(clearance_m)),
                            .z_min_m = z_min_m,
                            .z_max_m = kFlightCeilingM};
  return FlightZone::Build(caster, region, hover, FlightZoneOptions{.clearance_m = clearance_m});
}

PointPredicate ReachableTest(const FlightZone& zone) {
  return [&zone](const Eigen::Vector3d& p) { return zone.ReachableCellFor(p).has_value(); };
}

}  // namespace scanplan
