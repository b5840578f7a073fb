#include "scanplan/sim/flight_check.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace scanplan {
namespace {

// One straight piece of a flight.
struct Segment {
  int flight;
  int segment;
  int from_point;  // indices into the list of tested points (home = 0)
  int to_point;
};

}  // namespace

Status FlightCheckOptions::Check() const {
  // 100 m: far beyond any drone and any clearance, and a bound that keeps
  // the check's distances and messages finite.
  if (!(drone_radius_m >= 0.0 && drone_radius_m <= 100.0)) {
    return InvalidArgumentError(fmt::format(
        "FlightCheckOptions::drone_radius_m = {} must be in [0, 100] (metres)", drone_radius_m));
  }
  if (!(margin_m >= 0.0 && margin_m <= 100.0)) {
    return InvalidArgumentError(
        fmt::format("FlightCheckOptions::margin_m = {} must be in [0, 100] (metres)", margin_m));
  }
  return OkStatus();
}

StatusOr<FlightCheckResult> CheckFlight(const Mission& mission, const RayCaster& scene,
                                        const FlightCheckOptions& options) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(mission.Validate().WithContext("CheckFlight"));

  // The points of the path: home first, then every waypoint of every
  // flight in order; each segment joins two of them.
  std::vector<Eigen::Vector3d> points = {mission.home_in_enu};
  std::vector<Segment> segments;
  for (size_t f = 0; f < mission.flights.size(); ++f) {
    const std::vector<Waypoint>& waypoints = mission.flights[f].waypoints;
    int previous = 0;
    for (size_t w = 0; w < waypoints.size(); ++w) {
      points.push_back(waypoints[w].position_in_enu);
      const int current = static_cast<int>(points.size()) - 1;
      segments.push_back({static_cast<int>(f), static_cast<int>(w), previous, current});
      previous = current;
    }
    segments.push_back({static_cast<int>(f), static_cast<int>(waypoints.size()), previous, 0});
  }

  // Which points are inside a closed solid, and how deep (distance to the
  // surface). Each point is independent, so the loop is deterministic.
  const auto num_points = static_cast<int64_t>(points.size());
  std::vector<uint8_t> inside(points.size(), 0);
  std::vector<ClosestPointResult> depth(points.size());
  if (options.detect_inside) {
#pragma omp parallel for schedule(dynamic, 16) if (num_points > 16)
    for (int64_t i = 0; i < num_points; ++i) {
      if (scene.InsideClosedMesh(points[i])) {
        inside[i] = 1;
        depth[i] = scene.ClosestPoint(points[i]);
      }
    }
  }

  std::vector<Eigen::Vector3d> from(segments.size());
  std::vector<Eigen::Vector3d> to(segments.size());
  for (size_t s = 0; s < segments.size(); ++s) {
    from[s] = points[segments[s].from_point];
    to[s] = points[segments[s].to_point];
  }
  // Exact segment distances, every segment on its own (all threads).
  const std::vector<SegmentDistanceResult> distances = scene.ClosestPointToSegmentBatch(from, to);

  FlightCheckResult result;
  result.required_clearance_m = options.RequiredClearanceM();
  result.path_length_m = mission.PathLengthM();
  result.segments_checked = segments.size();
  result.inside_geometry_start = inside[0] != 0;
  for (size_t i = 1; i < points.size(); ++i) result.waypoints_inside += inside[i];
  result.segment_clearance_m.resize(mission.flights.size());
  for (size_t f = 0; f < mission.flights.size(); ++f) {
    result.segment_clearance_m[f].reserve(mission.flights[f].waypoints.size() + 1);
  }

  for (size_t s = 0; s < segments.size(); ++s) {
    const Segment& segment = segments[s];
    ClearanceViolation place{.flight = segment.flight, .segment = segment.segment};
    const SegmentDistanceResult& distance = distances[s];
    if (distance.found) {
      place.position = distance.point_on_segment;
      place.surface_point = distance.point_on_mesh;
      place.clearance_m = distance.distance;
      place.triangle = distance.triangle;
    } else {
      // Only for an empty scene, which RayCaster::Build refuses.
      place.position = from[s];
      place.clearance_m = std::numeric_limits<double>::infinity();
    }
    // An end point inside a solid overrides the distance: the deepest one.
    for (const int point : {segment.from_point, segment.to_point}) {
      if (inside[point] == 0 || !depth[point].found) continue;
      const double clearance = -depth[point].distance;
      if (!place.inside_geometry || clearance < place.clearance_m) {
        place.position = points[point];
        place.surface_point = depth[point].point;
        place.clearance_m = clearance;
        place.triangle = depth[point].triangle;
        place.inside_geometry = true;
      }
    }
    result.segment_clearance_m[segment.flight].push_back(place.clearance_m);
    // Strictly smaller: the first of equal minima (in flight, segment
    // order) is reported.
    if (place.clearance_m < result.min_clearance_m) {
      result.min_clearance_m = place.clearance_m;
      result.min_clearance_position = place.position;
      result.min_clearance_surface_point = place.surface_point;
      result.min_flight = place.flight;
      result.min_segment = place.segment;
    }
    if (place.inside_geometry || place.clearance_m < result.required_clearance_m) {
      result.violations.push_back(place);
    }
  }
  return result;
}

}  // namespace scanplan
