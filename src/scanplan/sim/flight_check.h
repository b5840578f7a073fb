#pragma once

// Flight execution against the ground truth: how close every metre of a
// mission's path comes to the scene (thesis 3.4, the collision detector,
// done exactly).
//
// The thesis tests clearance by the distance from the drone's position to
// the VERTICES of a model whose triangles were subdivided below the radius,
// bucketed into vertical columns for speed. That is an approximation (a
// vertex grid under-estimates nothing only when edges are shorter than the
// radius) and it checks points, not the path between them. Here every
// straight segment of every flight is measured exactly against every
// triangle (RayCaster::ClosestPointToSegment: the minimum distance between
// the segment and the surface, solved in double, candidates from Embree's
// BVH), so a segment that cuts a corner between two safe waypoints is
// caught, and nothing is sampled.
//
// A flight is home -> waypoint 0 -> ... -> waypoint n-1 -> home: n + 1
// segments, numbered 0 (home -> waypoint 0), i (waypoint i-1 -> waypoint i),
// n (waypoint n-1 -> home); a flight without waypoints is the single
// zero-length segment home -> home. Positions are local ENU metres, in the
// scene's frame.
//
// Inside a solid. A segment far from every wall but inside a closed solid
// (a building modelled as a closed mesh) keeps its distance and would pass a
// pure distance test. It cannot reach the inside without crossing the
// surface (distance 0) unless an end point is inside, so each end point
// (home and every waypoint) is also tested with RayCaster::InsideClosedMesh
// (ray parity in 3 directions; see its comment for open meshes). A segment
// with an end point inside is a violation, whatever its distance, and its
// clearance is reported NEGATIVE: minus the distance from the deepest
// inside end point to the surface. So "clearance < required" holds for
// every violation, and min_clearance_m < 0 says "inside geometry".
//
// Thread safety: CheckFlight is reentrant; it runs the segments on all
// OpenMP threads and gives the same result for any thread count.

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <vector>

#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/mission.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct FlightCheckOptions {
  // Radius of the sphere that holds the drone with its propellers, metres,
  // in [0, 100].
  double drone_radius_m = 0.5;
  // Safety margin on top of the radius, metres, in [0, 100]. Every
  // segment that comes closer than drone_radius_m + margin_m to the scene
  // is a violation.
  double margin_m = 0.5;
  // Test home and every waypoint for lying inside a closed solid (ray
  // parity); off: distance only.
  bool detect_inside = true;

  // drone_radius_m + margin_m: the clearance every segment must keep.
  double RequiredClearanceM() const { return drone_radius_m + margin_m; }

  // OK, or INVALID_ARGUMENT naming "FlightCheckOptions::<field> = <value>"
  // and the rule it breaks.
  Status Check() const;
};

// One segment that comes too close to the scene (or has an end point inside
// a closed solid), at its closest point.
struct ClearanceViolation {
  int flight = -1;  // index into Mission::flights
  // Segment index within the flight: 0 = home -> waypoint 0, i = waypoint
  // i-1 -> waypoint i, waypoints.size() = last waypoint -> home.
  int segment = -1;
  // The point of the path closest to the scene, ENU metres; for an end
  // point inside a solid, that end point.
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d surface_point = Eigen::Vector3d::Zero();  // nearest scene point to it
  // Distance from `position` to `surface_point`, metres; negative (minus
  // that distance) when the segment has an end point inside a closed solid.
  double clearance_m = 0.0;
  int triangle = -1;             // scene triangle holding surface_point
  bool inside_geometry = false;  // an end point is inside a closed solid
};

struct FlightCheckResult {
  // The clearance every segment had to keep (FlightCheckOptions).
  double required_clearance_m = 0.0;
  // Minimum clearance over every segment of every flight, metres (negative:
  // inside a solid, see the file comment); +inf when no scene triangle is
  // anywhere (cannot happen for a built RayCaster) or the mission has no
  // flights. Its place, and the segment (-1 when no flights):
  double min_clearance_m = std::numeric_limits<double>::infinity();
  Eigen::Vector3d min_clearance_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d min_clearance_surface_point = Eigen::Vector3d::Zero();
  int min_flight = -1;
  int min_segment = -1;
  // One entry per segment whose clearance is below required_clearance_m,
  // sorted by flight, then segment.
  std::vector<ClearanceViolation> violations;
  // Clearance of each segment: segment_clearance_m[flight][segment], metres
  // (signed as ClearanceViolation::clearance_m).
  std::vector<std::vector<double>> segment_clearance_m;
  double path_length_m = 0.0;          // sum of segment lengths (Mission::PathLengthM)
  size_t segments_checked = 0;         // segments over all flights
  bool inside_geometry_start = false;  // home is inside a closed solid
  size_t waypoints_inside = 0;         // waypoints inside a closed solid

  // No violations.
  bool ok() const { return violations.empty(); }
};

// Measures every segment of every flight of `mission` against `scene`
// exactly (see the file comment). Errors: INVALID_ARGUMENT from
// options.Check() or mission.Validate() (prefixed "CheckFlight"). An empty
// mission (no flights) is OK: nothing checked, min_clearance_m = +inf.
StatusOr<FlightCheckResult> CheckFlight(const Mission& mission, const RayCaster& scene,
                                        const FlightCheckOptions& options = {});

}  // namespace scanplan
