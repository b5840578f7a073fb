#include "scanplan/mission/view_mission.h"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>

#include "scanplan/flight/path_search.h"
#include "scanplan/geometry/drone_pose.h"
#include "scanplan/tour/battery_split.h"
#include "scanplan/util/timer.h"

namespace scanplan {
namespace {

// A transit waypoint at a leg's turn: no photo, camera level, facing the
// way the drone flies next.
Waypoint TransitWaypoint(const Eigen::Vector3d& at, const Eigen::Vector3d& next, double speed_mps) {
  Waypoint waypoint{
      .position_in_enu = at, .gimbal_pitch_deg = 0.0, .speed_mps = speed_mps, .kind = "transit"};
  const Eigen::Vector3d direction = next - at;
  if (direction.head<2>().norm() > 1e-9) {
    waypoint.yaw_deg = YawPitchFromDirection(direction).yaw_deg;
  }
  return waypoint;
}

}  // namespace

Status ViewMissionOptions::Check() const {
  if (method != FlightPlanMethod::kThesis && method != FlightPlanMethod::kDefault) {
    return InvalidArgumentError(fmt::format(
        "ViewMissionOptions::method = {} is not a FlightPlanMethod", static_cast<int>(method)));
  }
  RETURN_IF_ERROR(zone.Check());
  RETURN_IF_ERROR(graph.Check());
  RETURN_IF_ERROR(tour.Check());
  RETURN_IF_ERROR(flight_time.Check());
  if (max_tour_rounds_per_view < 1) {
    return InvalidArgumentError(
        fmt::format("ViewMissionOptions::max_tour_rounds_per_view = {} must be >= 1",
                    max_tour_rounds_per_view));
  }
  if (!(max_flight_time_s > 0.0) || !std::isfinite(max_flight_time_s)) {
    return InvalidArgumentError(
        fmt::format("ViewMissionOptions::max_flight_time_s = {} must be > 0 and finite (seconds)",
                    max_flight_time_s));
  }
  return OkStatus();
}

StatusOr<ViewMissionResult> PlanViewMission(const RayCaster& caster, const ViewPlan& plan,
                                            const Eigen::Vector3d& home_in_enu,
                                            const ViewMissionOptions& options,
                                            PointPredicate known_free,
                                            const ProgressCallback& progress) {
  RETURN_IF_ERROR(options.Check());
  Timer timer;
  ASSIGN_OR_RETURN(const FlightZone zone, FlightZone::Build(caster, options.region, home_in_enu,
                                                            options.zone, std::move(known_free)));
  const double zone_s = timer.ElapsedSeconds();
  ASSIGN_OR_RETURN(ViewMissionResult result,
                   PlanViewMission(zone, plan, home_in_enu, options, progress));
  result.seconds.front().second += zone_s;
  return result;
}

StatusOr<ViewMissionResult> PlanViewMission(const FlightZone& zone, const ViewPlan& plan,
                                            const Eigen::Vector3d& home_in_enu,
                                            const ViewMissionOptions& options,
                                            const ProgressCallback& progress) {
  RETURN_IF_ERROR(options.Check());
  const RayCaster& caster = zone.caster();
  ASSIGN_OR_RETURN(const FlightTimeModel model, FlightTimeModel::Create(options.flight_time));
  ViewMissionResult result;
  result.num_views = static_cast<int>(plan.views.size());
  Timer timer;
  auto mark = [&](const char* stage) {
    result.seconds.emplace_back(stage, timer.ElapsedSeconds());
    timer.Restart();
  };

  // ---- 1. The views the zone reaches. Node 0 is home, node k the view
  // node_view[k].
  result.reachable_cells = zone.num_reachable_cells();
  std::vector<Eigen::Vector3d> nodes = {home_in_enu};
  std::vector<int> node_view = {-1};
  for (const PlannedView& view : plan.views) {
    if (zone.ReachableCellFor(view.position)) {
      nodes.push_back(view.position);
      node_view.push_back(view.id);
    } else {
      result.outside_zone.push_back(view.id);
    }
  }
  if (nodes.size() == 1) {
    return InvalidArgumentError(fmt::format(
        "no view can be reached: all {} views are outside the flight zone (inside or closer "
        "than {} m to the model, outside the ROI or heights, or cut off from home); hint: check "
        "--home, --roi and --clearance",
        plan.views.size(), zone.options().clearance_m));
  }
  mark("zone");

  // ---- 2. Legs between nearby views, and their metric closure.
  const SearchMethod search = options.method == FlightPlanMethod::kThesis
                                  ? SearchMethod::kAStar
                                  : SearchMethod::kLazyThetaStar;
  // One searcher per OpenMP thread, made by that thread on first use.
  std::vector<std::unique_ptr<PathSearcher>> searchers(std::max(1, omp_get_max_threads()));
  const LegPlanner planner = [&](int from, int to) -> std::optional<GraphLeg> {
    const int thread = omp_get_thread_num();
    SCANPLAN_CHECK(thread < static_cast<int>(searchers.size()));
    if (!searchers[thread]) searchers[thread] = std::make_unique<PathSearcher>(zone.grid());
    Leg leg = zone.PlanLeg(nodes[from], nodes[to], search, *searchers[thread]);
    if (!leg.found()) return std::nullopt;
    return GraphLeg{.points = std::move(leg.points), .length_m = leg.length_m};
  };
  ASSIGN_OR_RETURN(const MetricGraph graph,
                   MetricGraph::Build(nodes, planner, options.graph, progress));
  result.legs_planned = graph.stats().legs_requested;
  for (const int node : graph.disconnected()) result.disconnected.push_back(node_view[node]);
  std::sort(result.disconnected.begin(), result.disconnected.end());
  const std::vector<int>& component = graph.component();  // component[0] == 0, home
  if (component.size() < 2) {
    return InvalidArgumentError(fmt::format(
        "no view can be reached: {} views are in the flight zone but no safe leg joins any of "
        "them to home; hint: a finer --resolution or a smaller --clearance may open a gap",
        nodes.size() - 1));
  }
  mark("legs");

  // ---- 3. Tour through home over the closure.
  TourOptions tour_options = options.tour;
  tour_options.method = options.method == FlightPlanMethod::kThesis ? TourMethod::kMstTwoApprox
                                                                    : TourMethod::kLocalSearch;
  tour_options.closed = true;
  if (tour_options.max_rounds > 0) {
    tour_options.max_rounds =
        std::min(tour_options.max_rounds,
                 options.max_tour_rounds_per_view * static_cast<int64_t>(component.size()));
  }
  ASSIGN_OR_RETURN(const TourResult tour, SolveTour(graph.component_distances(), tour_options));
  result.tour_length_m = tour.length;
  mark("tour");

  // ---- 4. Battery split (indices into `component`). Take-off and landing
  // are part of the legs from and to home.
  auto travel_s = [&](int a, int b) {
    double t = model.PolylineTime(graph.Path(component[a], component[b]));
    if (a == 0) t += options.flight_time.takeoff_time_s;
    if (b == 0) t += options.flight_time.landing_time_s;
    return t;
  };
  std::vector<double> service_s(
      component.size(), options.flight_time.hover_time_s + options.flight_time.photo_time_s);
  service_s[0] = 0.0;
  std::vector<int> order;
  for (const int c : tour.order) {
    if (c != 0) order.push_back(c);
  }
  ASSIGN_OR_RETURN(
      const BatterySplit split,
      SplitByBattery(order, travel_s, service_s,
                     BatterySplitOptions{.max_flight_time_s = options.max_flight_time_s}));
  for (const int c : split.unreachable_views) {
    result.beyond_battery.push_back(node_view[component[c]]);
  }
  std::sort(result.beyond_battery.begin(), result.beyond_battery.end());
  if (split.flights.empty()) {
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t c = 1; c < component.size(); ++c) {
      nearest = std::min(nearest, travel_s(0, static_cast<int>(c)) + service_s[c] +
                                      travel_s(static_cast<int>(c), 0));
    }
    return InvalidArgumentError(fmt::format(
        "max flight time {:.0f} s is too short for any view: the nearest needs {:.0f} s there and "
        "back",
        options.max_flight_time_s, nearest));
  }
  mark("split");

  // ---- 5. Waypoints, times and the final clearance check.
  Mission& mission = result.mission;
  mission.home_in_enu = home_in_enu;
  mission.camera = plan.camera;
  const double speed = options.flight_time.cruise_speed_mps;
  double leg_ratio_sum = 0.0;
  int leg_count = 0;
  for (const auto& battery_flight : split.flights) {
    Flight flight;
    std::vector<std::vector<Eigen::Vector3d>> legs;
    int previous = 0;
    auto add_leg = [&](int to) {
      std::vector<Eigen::Vector3d> path = graph.Path(component[previous], component[to]);
      const double straight = (path.back() - path.front()).norm();
      if (straight > 1e-9) {
        double length = 0.0;
        for (size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
        leg_ratio_sum += length / straight;
        ++leg_count;
      }
      for (size_t i = 1; i + 1 < path.size(); ++i) {
        flight.waypoints.push_back(TransitWaypoint(path[i], path[i + 1], speed));
      }
      legs.push_back(std::move(path));
      previous = to;
    };
    for (const int c : battery_flight.views) {
      add_leg(c);
      const PlannedView& view = plan.views[node_view[component[c]]];
      flight.waypoints.push_back(Waypoint{.position_in_enu = view.position,
                                          .yaw_deg = view.yaw_deg,
                                          .gimbal_pitch_deg = view.gimbal_pitch_deg,
                                          .capture = true,
                                          .speed_mps = speed,
                                          .hold_s = options.flight_time.hover_time_s,
                                          .look_at_in_enu = view.look_at,
                                          .view_id = view.id,
                                          .kind = "view"});
      ++result.num_flown;
    }
    add_leg(0);
    ASSIGN_OR_RETURN(const FlightTimeBreakdown time, model.FlightTime(legs));
    result.time_s += time.total_s;
    result.length_m += time.length_m;
    mission.flights.push_back(std::move(flight));
  }
  result.mean_leg_ratio = leg_count > 0 ? leg_ratio_sum / leg_count : 1.0;

  // Every segment, home to home, against the mesh: the last word on safety.
  std::vector<Eigen::Vector3d> from, to;
  for (const Flight& flight : mission.flights) {
    Eigen::Vector3d previous = home_in_enu;
    for (const Waypoint& waypoint : flight.waypoints) {
      from.push_back(previous);
      to.push_back(waypoint.position_in_enu);
      previous = waypoint.position_in_enu;
    }
    from.push_back(previous);
    to.push_back(home_in_enu);
  }
  const std::vector<SegmentDistanceResult> distances = caster.ClosestPointToSegmentBatch(from, to);
  result.min_clearance_m = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < distances.size(); ++i) {
    const double d =
        distances[i].found ? distances[i].distance : std::numeric_limits<double>::infinity();
    result.min_clearance_m = std::min(result.min_clearance_m, d);
    if (d < zone.options().clearance_m * (1.0 - 1e-9)) {
      return InternalError(fmt::format(
          "mission segment {} ({:.3f}, {:.3f}, {:.3f}) -> ({:.3f}, {:.3f}, {:.3f}) passes {:.3f} m "
          "from the model, closer than the clearance {} m: a bug in flight planning; no mission "
          "is written",
          i, from[i].x(), from[i].y(), from[i].z(), to[i].x(), to[i].y(), to[i].z(), d,
          zone.options().clearance_m));
    }
  }
  RETURN_IF_ERROR(mission.Validate().WithContext("planned mission"));
  mark("mission");
  return result;
}

}  // namespace scanplan
