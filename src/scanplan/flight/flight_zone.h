#pragma once

// The flight zone (thesis section 2.4.1): a voxel grid over the region of
// interest whose cells are SAFE (centre inside the ROI and its height range,
// at least the clearance r from the model, and known to be free when a
// free-space test is given) and REACHABLE (26-connected to home through safe
// cells, with VoxelGrid's no-corner-cutting rule); and legs between views
// through it (thesis 2.4.2), by A* or Lazy Theta* and string pulling, each
// segment checked EXACTLY against the mesh.
//
// Frames and units: local ENU metres, z up (the RayCaster's mesh frame).
//
// Why the exact segment test: safe cell centres keep r from the mesh, but a
// straight segment between two of them can pass closer (the mesh can poke
// between centres), so every segment of a leg is accepted only when
// RayCaster::SegmentKeepsClearance(p, q, r) holds. Why the resolution rule
// (FlightZoneOptions::resolution_m < 2 r / sqrt 3): a move between two safe
// centres, each >= r from the mesh, is at most resolution * sqrt 3 long, so
// a surface crossing it would be within half that, < r, of one of its ends.
// So no move steps through a surface, and the reachable cells never leak into
// a closed solid or through a thin wall.
//
// Thread safety: a built FlightZone is immutable; its const functions may
// run on many threads at once, each PlanLeg call with its own PathSearcher
// (the overload without one makes its own).

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "scanplan/flight/path_search.h"
#include "scanplan/flight/voxel_grid.h"
#include "scanplan/geometry/point_predicate.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct FlightZoneOptions {
  // Cell edge, metres; > 0 and < 2 clearance_m / sqrt 3 (see the file
  // comment). Legs are any-angle, so a coarse grid mostly costs reachability
  // in narrow gaps, not leg length.
  double resolution_m = 1.0;
  // r: the least distance of the drone's centre from the model, metres; > 0.
  double clearance_m = 2.0;
  // The most cells the grid may have (1 byte each, plus ~16 per cell in each
  // PathSearcher); >= 1 and <= 2^31 - 1. Guards against a tiny resolution
  // over a large ROI.
  int64_t max_cells = 200'000'000;

  // OK, or INVALID_ARGUMENT naming FlightZoneOptions::<field> = <value>.
  Status Check() const;
};

// Where the drone may fly: inside `roi` (ENU x, y; a simple polygon, see
// ValidateRoi) and between the heights z_min_m and z_max_m (ENU z, metres).
struct FlightRegion {
  Polygon2d roi;
  double z_min_m = 0.0;
  double z_max_m = 100.0;
};

// The flight region of a scan: the ROI's bounding rectangle grown to hold
// the take-off point, then by margin_m on every side (legs round a scene's
// edge, views of the outer faces of walls near the ROI's edge, which are
// seen from outside it). margin_m >= 0.
Polygon2d FlightRegionAround(const Polygon2d& roi, const Eigen::Vector3d& home, double margin_m);

// Cell labels of FlightZone::grid().
enum class ZoneCell : uint8_t {
  kReachable = VoxelGrid::kFree,  // safe and connected to home (the searches pass only these)
  kUnsafe = 1,                    // centre closer than r to the mesh, or not known free
  kOutside = 2,                   // centre outside the ROI or the height range
  kSafeUnreachable = 3,           // safe, but cut off from home
};

enum class LegOutcome {
  kFound,             // points holds the leg
  kStartUnreachable,  // ReachableCellFor(a) found no cell
  kGoalUnreachable,   // ReachableCellFor(b) found no cell
  // The grid path could not be made into segments that keep clearance (a
  // gap narrower than the exact test allows), even with A* checking every
  // move exactly.
  kNoSafePath,
};

struct Leg {
  LegOutcome outcome = LegOutcome::kNoSafePath;
  // a, turning points, b (a == b gives {a}); every segment keeps clearance_m
  // by RayCaster::SegmentKeepsClearance and stays in reachable cells (see
  // PlanLeg). Empty unless found().
  std::vector<Eigen::Vector3d> points;
  double length_m = 0.0;  // sum of the segment lengths; 0 unless found()
  int64_t expanded = 0;   // cells expanded by the search(es)
  bool repaired = false;  // the first path failed the exact test; A* with exact moves was run
  bool found() const { return outcome == LegOutcome::kFound; }
};

class FlightZone {
 public:
  // Builds the zone over the bounding box of region.roi (x, y) and
  // [z_min_m, z_max_m] (z), cells of options.resolution_m from the box's
  // minimum corner. Safe cells: centre inside the ROI and height range,
  // distance to the mesh >= clearance_m (RayCaster::ClosestPointBatch with
  // that bound, on all OpenMP threads), and known_free(centre) when
  // known_free is given. Reachable: breadth-first search from home's cell.
  // `caster` must outlive the zone. Deterministic for any thread count.
  // Errors (INVALID_ARGUMENT): options.Check(); ValidateRoi's error; a
  // non-finite or empty height range; more than options.max_cells cells;
  // a home that is not finite, outside the ROI or height range, inside the
  // model (RayCaster::InsideClosedMesh), closer than clearance_m to it, not
  // known free, or with no safe cell it reaches (its own cell, or a
  // neighbour's centre by a segment keeping clearance).
  static StatusOr<FlightZone> Build(const RayCaster& caster, const FlightRegion& region,
                                    const Eigen::Vector3d& home_in_enu,
                                    const FlightZoneOptions& options = {},
                                    PointPredicate known_free = nullptr);

  // Labels are ZoneCell values.
  const VoxelGrid& grid() const { return grid_; }
  // The mesh the zone keeps clearance from (Build's caster).
  const RayCaster& caster() const { return *caster_; }
  const FlightRegion& region() const { return region_; }
  const FlightZoneOptions& options() const { return options_; }
  const Eigen::Vector3i& home_cell() const { return home_cell_; }
  int64_t num_safe_cells() const { return num_safe_cells_; }
  int64_t num_reachable_cells() const { return num_reachable_cells_; }
  bool IsReachable(const Eigen::Vector3i& cell) const { return grid_.IsFree(cell); }

  // The reachable cell a view at `point` connects to: its own cell when
  // reachable and the segment from the point to its centre keeps clearance,
  // else the first of the 26 neighbours, nearest centre first (ties by block
  // index), for which that holds. nullopt when none does, or the point is
  // not finite, outside the ROI or height range, or not known free. A view
  // connected this way can reach home (thesis theorem 2.4.1).
  std::optional<Eigen::Vector3i> ReachableCellFor(const Eigen::Vector3d& point) const;

  // A leg from a to b: ReachableCellFor both; the straight segment when
  // SegmentAllowed; else A* or Lazy Theta* (the
  // latter testing SegmentKeepsClearance on its lines of sight) between the
  // two cells; then the polyline a, cell centres, b is string-pulled
  // greedily, every kept segment tested by the exact clearance test and by
  // the grid (it may cross only reachable cells, besides the cells holding
  // its end points). If a segment of the polyline itself fails (possible
  // for A*'s grid-only moves), A* is re-run testing every move exactly and
  // the result pulled again (Leg::repaired); if that fails too, kNoSafePath.
  // Unreachable ends are outcomes, not errors. `searcher` must be built on
  // grid(); one per thread.
  Leg PlanLeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b, SearchMethod method,
              PathSearcher& searcher) const;
  // The same with a searcher made for this call (allocates ~16 bytes per cell).
  Leg PlanLeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
              SearchMethod method = SearchMethod::kLazyThetaStar) const;

  // Whether a leg segment p-q is acceptable: it keeps clearance_m, and
  // every cell it touches (VoxelGrid::TraverseSegment) is reachable or
  // holds p or q. The clearance is decided on the distance field first: a
  // segment whose cells are all wholly clear (centre at least clearance_m +
  // half the cell's diagonal from the mesh) keeps it; otherwise the exact
  // test (RayCaster::SegmentKeepsClearance) decides. Exact either way.
  bool SegmentAllowed(const Eigen::Vector3d& p, const Eigen::Vector3d& q) const;
  // Whether p-q keeps clearance_m from the mesh: the distance field, then
  // the exact test, as SegmentAllowed (without its zone test).
  bool SegmentKeepsClearance(const Eigen::Vector3d& p, const Eigen::Vector3d& q) const;

 private:
  FlightZone() = default;
  bool InRegion(const Eigen::Vector3d& point) const;
  // String pulling of `points` with SegmentAllowed; false when some point
  // does not see the next one.
  bool Pull(const std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>& out) const;

  const RayCaster* caster_ = nullptr;
  FlightRegion region_;
  FlightZoneOptions options_;
  PointPredicate known_free_;
  VoxelGrid grid_;
  // The distance field, thresholded: 1 for a safe cell whose centre is at
  // least clearance_m + half its diagonal from the mesh (every point of it
  // keeps the clearance), per cell index.
  std::vector<uint8_t> clear_;
  Eigen::Vector3i home_cell_ = Eigen::Vector3i::Zero();
  int64_t num_safe_cells_ = 0;
  int64_t num_reachable_cells_ = 0;
};

// The flights' ceiling, ENU metres (the usual legal limit over the ground).
inline constexpr double kFlightCeilingM = 120.0;

// How far a scan's flight region reaches past its ROI (FlightRegionAround's
// margin_m): two clearances and 5 m, room to round a wall at the clearance.
double FlightRegionMarginM(double clearance_m);

// Where a scan's flights from `hover` go among `caster`'s mesh: the region
// FlightRegionAround(roi, hover, FlightRegionMarginM(clearance_m)) from
// z_min_m up to kFlightCeilingM, keeping clearance_m. What "a flight
// reaches it" means when a surface's coverability is judged (the rooms
// behind a narrow arch are not coverable). `caster` must outlive the zone.
// Errors: FlightZone::Build's.
StatusOr<FlightZone> ScanReachZone(const RayCaster& caster, const Polygon2d& roi,
                                   const Eigen::Vector3d& hover, double z_min_m,
                                   double clearance_m);

// "Does a flight from the zone's home reach this point?"
// (FlightZone::ReachableCellFor). The zone must outlive the predicate.
PointPredicate ReachableTest(const FlightZone& zone);

}  // namespace scanplan
