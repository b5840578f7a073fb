#pragma once

// Flight-time model of a multicopter mission: how long a drone needs to fly
// polylines (from MetricGraph::Path) through the views, hover and shoot at
// each, and take off and land at home. The thesis measures only path length;
// the time model is what a battery budget needs (its Future work "maximal
// flight time").
//
// The model (units: metres, seconds; frame: local ENU, z up):
//  * The drone STOPS at the first and last point of a polyline and at every
//    interior waypoint where the direction turns by more than
//    stop_turn_angle_deg (the angle between the incoming and the outgoing
//    3D directions; 0 = stop at every corner, collinear points never stop).
//    Between two stops it flies through the waypoints without slowing (the
//    corner-cutting of a real autopilot is ignored).
//  * A RUN between two stops is flown from rest to rest. Its horizontal need
//    is a trapezoidal speed profile over the run's horizontal length with
//    cruise_speed_mps and horizontal_acceleration_mps2 (triangular when the
//    run is too short to reach cruise speed); its vertical need is the same
//    profile over the run's total climb with climb_rate_mps plus that over
//    its total descent with descent_rate_mps, both with
//    vertical_acceleration_mps2. The run takes the larger of the two, as
//    autopilots limit horizontal and vertical speed separately (ArduPilot's
//    WPNAV_SPEED / WPNAV_SPEED_UP / WPNAV_SPEED_DN, DJI's separate
//    horizontal and ascent/descent limits).
//
//   speed                        trapezoid: t = d / v + v / a   (d >= v^2 / a)
//     v |    ________            triangle:  t = 2 sqrt(d / a)   (d <  v^2 / a)
//       |   /        \ .
//       |__/__________\___ time
//
//  * A mission home -> view 1 -> ... -> view n -> home adds, per view, a
//    hover (the drone settles and turns the gimbal) and the photo, and once
//    the take-off and the landing.

#include <Eigen/Core>
#include <vector>

#include "scanplan/util/status.h"

namespace scanplan {

// Defaults: a DJI Mavic / Phantom-class quadcopter flying a photo mission.
// Those drones reach 15-20 m/s, 5-6 m/s up and 3-4 m/s down in their normal
// modes (DJI's published specifications); photogrammetry missions fly much
// slower so that photos are sharp and the drone is gentle near structures,
// and DJI's own mission planners default to a few m/s. The values below are
// such conservative mission values, not the airframe's limits.
struct FlightTimeModelOptions {
  // Horizontal cruise speed between stops, m/s. > 0.
  double cruise_speed_mps = 5.0;
  // Horizontal acceleration and braking, m/s^2 (ArduPilot's WPNAV_ACCEL is
  // of this order). > 0.
  double horizontal_acceleration_mps2 = 2.0;
  // Vertical speed limit going up, m/s. > 0.
  double climb_rate_mps = 3.0;
  // Vertical speed limit going down, m/s (lower than the climb rate: a
  // multicopter descending fast sinks into its own downwash). > 0.
  double descent_rate_mps = 2.0;
  // Vertical acceleration and braking, m/s^2. > 0.
  double vertical_acceleration_mps2 = 1.0;
  // The drone stops at an interior waypoint whose turn angle exceeds this,
  // degrees, in [0, 180]; 0 = stop at every corner, 180 = never (only at the
  // ends of a polyline and at views).
  double stop_turn_angle_deg = 30.0;
  // Hover at each view before the photo (settle, gimbal), seconds. >= 0.
  double hover_time_s = 2.0;
  // Taking the photo at each view (trigger, exposure, write), seconds. >= 0.
  double photo_time_s = 1.0;
  // Take-off at home before the first leg (motors start, auto take-off to a
  // hover a metre up), seconds. >= 0.
  double takeoff_time_s = 5.0;
  // Landing at home after the last leg (final descent, motors stop),
  // seconds. >= 0.
  double landing_time_s = 10.0;

  // INVALID_ARGUMENT naming `FlightTimeModelOptions::field = value` when a
  // field is out of range or not finite.
  Status Check() const;
};

// The parts of a mission's time, seconds.
struct FlightTimeBreakdown {
  // Flying the legs (the speed profiles), s.
  double flying_s = 0.0;
  // Hovering at the views, s.
  double hover_s = 0.0;
  // Taking the photos, s.
  double photo_s = 0.0;
  // Take-off plus landing, s.
  double takeoff_landing_s = 0.0;
  // All of the above, s.
  double total_s = 0.0;
  // 3D length of the legs, m.
  double length_m = 0.0;
  // Views visited (legs - 1).
  int num_views = 0;
  // Full stops: home at the start, each view, home at the end (legs + 1),
  // plus the sharp turns inside the legs.
  int num_stops = 0;
};

// Time from rest to rest over `distance_m` with speed limit `max_speed_mps`
// and acceleration (and braking) `acceleration_mps2`, s: d / v + v / a when
// d >= v^2 / a (trapezoid), else 2 sqrt(d / a) (triangle); 0 for d <= 0.
// Speed and acceleration must be > 0 (CHECK).
double RestToRestTime(double distance_m, double max_speed_mps, double acceleration_mps2);

// Thread safety: immutable; all methods are const and safe from many threads.
class FlightTimeModel {
 public:
  // INVALID_ARGUMENT when options.Check() fails.
  static StatusOr<FlightTimeModel> Create(const FlightTimeModelOptions& options = {});

  // NOLINTNEXTLINE(readability-identifier-naming): accessor
  const FlightTimeModelOptions& options() const { return options_; }

  // Time of one straight segment from rest at `from` to rest at `to`, ENU
  // metres -> seconds; 0 when they coincide.
  double SegmentTime(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const;

  // Time of a polyline from rest to rest, stopping at sharp turns (see the
  // file comment), s. Repeated consecutive points are skipped; 0 for fewer
  // than two distinct points.
  double PolylineTime(const std::vector<Eigen::Vector3d>& points) const;

  // Time of a whole flight: `legs[0]` starts at home and ends at view 1,
  // `legs[i]` goes from view i to view i+1, the last leg returns home; the
  // drone hovers and takes one photo at the end of every leg but the last.
  // INVALID_ARGUMENT when there are no legs, a leg is empty or not finite,
  // or a leg does not start within 1e-6 m of where the previous one ended
  // (naming the leg).
  StatusOr<FlightTimeBreakdown> FlightTime(
      const std::vector<std::vector<Eigen::Vector3d>>& legs) const;

 private:
  explicit FlightTimeModel(const FlightTimeModelOptions& options) : options_(options) {}

  // Time of a run between two stops, from its horizontal length and its
  // total climb and descent, s.
  double RunTime(double horizontal_m, double climb_m, double descent_m) const;

  // Splits at stops and sums the runs; counts the interior stops.
  double PolylineTimeAndStops(const std::vector<Eigen::Vector3d>& points,
                              int* interior_stops) const;

  FlightTimeModelOptions options_;
};

}  // namespace scanplan
