#pragma once

// From chosen views to a mission a drone can fly safely (thesis section 2.4,
// and past it): the flight zone, safe legs between nearby views, their
// metric closure, the tour, the battery split and the waypoints.
//
//   views.json --> FlightZone (voxel grid, clearance r, reachable from home)
//              --> reachable views (the others are reported and dropped)
//              --> MetricGraph (legs to the k nearest views: Lazy Theta* or
//                  A*, string pulled, every segment keeping r exactly;
//                  Floyd-Warshall; home's component)
//              --> SolveTour (closed tour from home over the closure)
//              --> SplitByBattery (flights that each fit the battery,
//                  optimal for the tour order, Beasley 1983)
//              --> Mission (transit waypoints at the legs' turns, a capture
//                  waypoint with yaw and gimbal pitch at each view)
//
// Safety: every segment of the mission, home to home, is checked once more
// with the exact segment-to-mesh distance; a segment closer than the
// clearance is an INTERNAL error (a bug), never a mission. Frames: local ENU
// metres.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "scanplan/flight/flight_time.h"
#include "scanplan/flight/flight_zone.h"
#include "scanplan/flight/metric_graph.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/mission.h"
#include "scanplan/tour/tsp.h"
#include "scanplan/util/progress.h"
#include "scanplan/util/status.h"
#include "scanplan/viewpoints/view_plan.h"

namespace scanplan {

enum class FlightPlanMethod {
  // The thesis: legs by A* on the 26-neighbour grid (string pulled), the
  // MST 2-approximation tour.
  kThesis,
  // Lazy Theta* legs, local-search tour (2-opt + Or-opt + perturbation).
  kDefault,
};

struct ViewMissionOptions {
  FlightPlanMethod method = FlightPlanMethod::kDefault;
  // The flight zone (resolution, clearance r).
  FlightZoneOptions zone;
  // Where the drone may fly: ROI and heights.
  FlightRegion region;
  // Legs only between each node and its nearest nodes (MetricGraphOptions).
  MetricGraphOptions graph;
  // Time limit and seed of the tour search (method and closed are set from
  // `method`; the tour is closed through home).
  TourOptions tour;
  // The flight-time model (speeds, hover and photo time per view).
  FlightTimeModelOptions flight_time;
  // The longest one flight may last, seconds (battery), > 0.
  double max_flight_time_s = 1200.0;
  // The tour search's kicks: at most this many per view (and at most
  // tour.max_rounds): 50,000 rounds on 500 views took 0.8 s and gain
  // little over 20 per view (docs/experiments.md). >= 1.
  int64_t max_tour_rounds_per_view = 20;

  // OK, or INVALID_ARGUMENT naming "ViewMissionOptions::field = value" (or
  // the nested options' own Check()).
  Status Check() const;
};

struct ViewMissionResult {
  Mission mission;
  // Views (ids into the plan) left out, each reason separately, ascending.
  std::vector<int> outside_zone;    // no reachable cell (inside geometry, beyond the ROI, cut off)
  std::vector<int> disconnected;    // reachable cell, but no safe leg joins it to home's graph
  std::vector<int> beyond_battery;  // no single flight reaches it and returns
  int num_views = 0;                // in the plan
  int num_flown = 0;                // captured by the mission
  double length_m = 0.0;            // all flights, home to home
  double time_s = 0.0;              // all flights (the flight-time model)
  double min_clearance_m = 0.0;     // least distance of any mission segment from the mesh
  double tour_length_m = 0.0;       // the closed tour over the flown views before the split
  double mean_leg_ratio = 0.0;      // mean leg length / straight distance over the graph's legs
  int64_t reachable_cells = 0;      // of the flight zone
  int legs_planned = 0;             // legs the metric graph asked for
  // Seconds per stage: zone, legs (graph), tour, split, mission (check).
  std::vector<std::pair<std::string, double>> seconds;
};

// Plans the mission for `plan` over the mesh in `caster`, from `home`.
// Errors (INVALID_ARGUMENT unless said): options.Check(); the flight zone's
// errors (home inside geometry, outside the ROI, closer than r, ...); no
// view reachable ("no view can be reached ..."); a flight time too short
// for any view; CANCELLED from `progress`; INTERNAL if a mission segment
// would violate the clearance. Deterministic when options.tour.max_rounds
// ends the tour search before its time limit.
StatusOr<ViewMissionResult> PlanViewMission(const RayCaster& caster, const ViewPlan& plan,
                                            const Eigen::Vector3d& home_in_enu,
                                            const ViewMissionOptions& options,
                                            PointPredicate known_free = nullptr,
                                            const ProgressCallback& progress = {});

// The same in a flight zone built already (FlightZone::Build with
// options.region, options.zone and home_in_enu; the view planner's, so it
// is built once): its mesh is the one every segment is checked against.
// options.zone and options.region are not read again. The "zone" stage
// then takes no time.
StatusOr<ViewMissionResult> PlanViewMission(const FlightZone& zone, const ViewPlan& plan,
                                            const Eigen::Vector3d& home_in_enu,
                                            const ViewMissionOptions& options,
                                            const ProgressCallback& progress = {});

}  // namespace scanplan
