#include "scanplan/flight/flight_time.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>

namespace scanplan {
namespace {

// Turns at or below this (radians) are straight: collinear points computed
// in floating point never stop the drone.
constexpr double kStraightTurnRad = 1e-6;

// Joints of consecutive legs may differ by this much, metres.
constexpr double kJointToleranceMetres = 1e-6;

Status CheckPositive(std::string_view field, double value, std::string_view unit) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    return InvalidArgumentError(fmt::format(
        "FlightTimeModelOptions::{} = {} must be finite and > 0 {}", field, value, unit));
  }
  return OkStatus();
}

Status CheckNonNegative(std::string_view field, double value, std::string_view unit) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    return InvalidArgumentError(fmt::format(
        "FlightTimeModelOptions::{} = {} must be finite and >= 0 {}", field, value, unit));
  }
  return OkStatus();
}

}  // namespace

Status FlightTimeModelOptions::Check() const {
  RETURN_IF_ERROR(CheckPositive("cruise_speed_mps", cruise_speed_mps, "m/s"));
  RETURN_IF_ERROR(
      CheckPositive("horizontal_acceleration_mps2", horizontal_acceleration_mps2, "m/s^2"));
  RETURN_IF_ERROR(CheckPositive("climb_rate_mps", climb_rate_mps, "m/s"));
  RETURN_IF_ERROR(CheckPositive("descent_rate_mps", descent_rate_mps, "m/s"));
  RETURN_IF_ERROR(CheckPositive("vertical_acceleration_mps2", vertical_acceleration_mps2, "m/s^2"));
  if (!(stop_turn_angle_deg >= 0.0 && stop_turn_angle_deg <= 180.0)) {
    return InvalidArgumentError(
        fmt::format("FlightTimeModelOptions::stop_turn_angle_deg = {} must be in [0, 180] degrees",
                    stop_turn_angle_deg));
  }
  RETURN_IF_ERROR(CheckNonNegative("hover_time_s", hover_time_s, "s"));
  RETURN_IF_ERROR(CheckNonNegative("photo_time_s", photo_time_s, "s"));
  RETURN_IF_ERROR(CheckNonNegative("takeoff_time_s", takeoff_time_s, "s"));
  RETURN_IF_ERROR(CheckNonNegative("landing_time_s", landing_time_s, "s"));
  return OkStatus();
}

double RestToRestTime(double distance_m, double max_speed_mps, double acceleration_mps2) {
  SCANPLAN_CHECK(max_speed_mps > 0.0 && acceleration_mps2 > 0.0)
      << "RestToRestTime: speed " << max_speed_mps << ", acceleration " << acceleration_mps2;
  if (!(distance_m > 0.0)) return 0.0;
  // Accelerating to v and braking from it takes v^2 / a metres in all.
  const double ramp_m = max_speed_mps * max_speed_mps / acceleration_mps2;
  if (distance_m >= ramp_m) return distance_m / max_speed_mps + max_speed_mps / acceleration_mps2;
  // Triangle: half the distance accelerating, half braking.
  return 2.0 * std::sqrt(distance_m / acceleration_mps2);
}

StatusOr<FlightTimeModel> FlightTimeModel::Create(const FlightTimeModelOptions& options) {
  RETURN_IF_ERROR(options.Check());
  return FlightTimeModel(options);
}

double FlightTimeModel::RunTime(double horizontal_m, double climb_m, double descent_m) const {
  const double horizontal_s = RestToRestTime(horizontal_m, options_.cruise_speed_mps,
                                             options_.horizontal_acceleration_mps2);
  const double vertical_s =
      RestToRestTime(climb_m, options_.climb_rate_mps, options_.vertical_acceleration_mps2) +
      RestToRestTime(descent_m, options_.descent_rate_mps, options_.vertical_acceleration_mps2);
  return std::max(horizontal_s, vertical_s);
}

double FlightTimeModel::SegmentTime(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const {
  const Eigen::Vector3d delta = to - from;
  return RunTime(delta.head<2>().norm(), std::max(delta.z(), 0.0), std::max(-delta.z(), 0.0));
}

double FlightTimeModel::PolylineTimeAndStops(const std::vector<Eigen::Vector3d>& points,
                                             int* interior_stops) const {
  *interior_stops = 0;
  // The distinct points, in order.
  std::vector<Eigen::Vector3d> path;
  path.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    if (path.empty() || p != path.back()) path.push_back(p);
  }
  if (path.size() < 2) return 0.0;

  const double stop_rad =
      std::max(options_.stop_turn_angle_deg * std::numbers::pi / 180.0, kStraightTurnRad);
  double total_s = 0.0;
  double horizontal_m = 0.0;
  double climb_m = 0.0;
  double descent_m = 0.0;
  for (size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector3d delta = path[i] - path[i - 1];
    horizontal_m += delta.head<2>().norm();
    climb_m += std::max(delta.z(), 0.0);
    descent_m += std::max(-delta.z(), 0.0);
    bool stop = i + 1 == path.size();
    if (!stop) {
      const Eigen::Vector3d out = path[i + 1] - path[i];
      const double turn_rad = std::atan2(delta.cross(out).norm(), delta.dot(out));
      stop = turn_rad > stop_rad;
      if (stop) ++*interior_stops;
    }
    if (stop) {
      total_s += RunTime(horizontal_m, climb_m, descent_m);
      horizontal_m = climb_m = descent_m = 0.0;
    }
  }
  return total_s;
}

double FlightTimeModel::PolylineTime(const std::vector<Eigen::Vector3d>& points) const {
  int interior_stops = 0;
  return PolylineTimeAndStops(points, &interior_stops);
}

StatusOr<FlightTimeBreakdown> FlightTimeModel::FlightTime(
    const std::vector<std::vector<Eigen::Vector3d>>& legs) const {
  if (legs.empty()) {
    return InvalidArgumentError(
        "FlightTimeModel::FlightTime: no legs; hint: a flight is home -> views -> home, at least "
        "one leg");
  }
  FlightTimeBreakdown result;
  for (size_t l = 0; l < legs.size(); ++l) {
    const std::vector<Eigen::Vector3d>& leg = legs[l];
    if (leg.empty()) {
      return InvalidArgumentError(fmt::format("FlightTimeModel::FlightTime: leg {} is empty", l));
    }
    for (size_t p = 0; p < leg.size(); ++p) {
      if (!leg[p].allFinite()) {
        return InvalidArgumentError(
            fmt::format("FlightTimeModel::FlightTime: leg {} point {} is not finite", l, p));
      }
    }
    if (l > 0 && (leg.front() - legs[l - 1].back()).norm() > kJointToleranceMetres) {
      return InvalidArgumentError(fmt::format(
          "FlightTimeModel::FlightTime: leg {} starts {:.6g} m from where leg {} ended; hint: "
          "consecutive legs must share their view",
          l, (leg.front() - legs[l - 1].back()).norm(), l - 1));
    }
    int interior_stops = 0;
    result.flying_s += PolylineTimeAndStops(leg, &interior_stops);
    result.num_stops += interior_stops;
    for (size_t p = 1; p < leg.size(); ++p) result.length_m += (leg[p] - leg[p - 1]).norm();
  }
  result.num_views = static_cast<int>(legs.size()) - 1;
  result.num_stops += static_cast<int>(legs.size()) + 1;
  result.hover_s = result.num_views * options_.hover_time_s;
  result.photo_s = result.num_views * options_.photo_time_s;
  result.takeoff_landing_s = options_.takeoff_time_s + options_.landing_time_s;
  result.total_s = result.flying_s + result.hover_s + result.photo_s + result.takeoff_landing_s;
  return result;
}

}  // namespace scanplan
