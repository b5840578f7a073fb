// QGroundControl .plan and QGC WPL 110 exports: MAVLink mission items for
// PX4 or ArduPilot (formats.md sections 1 and 2).
//
// One flight, PX4:
//   NAV_TAKEOFF to home (frame 3, relative to the take-off point)
//   DO_CHANGE_SPEED (again wherever the planned speed changes)
//   DO_GIMBAL_MANAGER_CONFIGURE (take gimbal control; MAVSDK PR #1432)
//   per transit waypoint: NAV_WAYPOINT, hold transit_hold_s, yaw NaN (the
//     autopilot's yaw mode: face the direction of travel)
//   per photo: DO_GIMBAL_MANAGER_PITCHYAW (pitch, during the leg there)
//              NAV_WAYPOINT, hold settle_s + hold_s, yaw = the view's yaw
//              IMAGE_START_CAPTURE (one photo)
//              NAV_DELAY photo_s (stay while the shutter runs)
//   NAV_WAYPOINT home, DO_GIMBAL_MANAGER_CONFIGURE (release), NAV_RETURN_TO_LAUNCH
// ArduPilot, which ignores the waypoint's yaw and knows neither 1001 nor
// 2000 (formats.md 1.3):
//   per transit waypoint: NAV_WAYPOINT, hold transit_hold_s rounded up
//   per photo: NAV_WAYPOINT, CONDITION_YAW (absolute), DO_MOUNT_CONTROL
//              (MAVLink targeting), CONDITION_DELAY settle_s + hold_s,
//              DO_DIGICAM_CONTROL (shoot), NAV_DELAY (turn + settle + hold +
//              photo: keeps the drone on station while that chain runs)
// Return to launch from home is the vertical descent when the autopilot
// does not climb first: PX4 with RTL_CONE_ANG > 0 (the default), ArduPilot
// with RTL_ALT at or below home's height (its default climbs to 15 m over
// home, inside the column the take-off climbed only up to home; the header
// of the plan says so).
//
// Every command without a location uses frame 2 (MAV_FRAME_MISSION): MAVSDK
// scales params 5 and 6 by 1e7 otherwise (formats.md 1.2).

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "scanplan/io/json_fields.h"
#include "scanplan/mission/export_geo.h"

namespace scanplan::export_internal {
namespace {

using nlohmann::ordered_json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// MAV_CMD and MAV_FRAME numbers (mavlink common.xml; formats.md 1.3).
enum Command : int {
  kNavWaypoint = 16,
  kNavReturnToLaunch = 20,
  kNavTakeoff = 22,
  kNavDelay = 93,
  kConditionDelay = 112,
  kConditionYaw = 115,
  kDoChangeSpeed = 178,
  kDoDigicamControl = 203,
  kDoMountControl = 205,
  kDoGimbalManagerPitchYaw = 1000,
  kDoGimbalManagerConfigure = 1001,
  kImageStartCapture = 2000,
};
constexpr int kFrameGlobal = 0;          // AMSL
constexpr int kFrameMission = 2;         // no location
constexpr int kFrameGlobalRelative = 3;  // relative to home (the take-off point)
constexpr int kAutopilotPx4 = 12;        // MAV_AUTOPILOT
constexpr int kAutopilotArduPilot = 3;
constexpr int kVehicleQuadrotor = 2;      // MAV_TYPE
constexpr int kAltitudeModeRelative = 1;  // QGC AltMode
// DO_GIMBAL_MANAGER_PITCHYAW flags: ROLL_LOCK | PITCH_LOCK (yaw follows the
// vehicle, which turns to the view's yaw).
constexpr int kGimbalFlagsRollPitchLock = 12;
constexpr int kMountModeMavlinkTargeting = 2;

struct Item {
  int command = 0;
  int frame = kFrameMission;
  std::array<double, 7> params{};
  bool has_location() const { return frame != kFrameMission; }
};

Item At(int command, const GeoPoint& point, std::array<double, 4> first) {
  return Item{.command = command,
              .frame = kFrameGlobalRelative,
              .params = {first[0], first[1], first[2], first[3], Round9(point.latitude_deg),
                         Round9(point.longitude_deg), RoundMm(point.height_rel_m)}};
}

Item Do(int command, std::array<double, 7> params) {
  return Item{.command = command, .frame = kFrameMission, .params = params};
}

Item Speed(double speed_mps) { return Do(kDoChangeSpeed, {1, RoundMm(speed_mps), -1, 0, 0, 0, 0}); }

// The smaller angle between two headings, degrees [0, 180].
double TurnDeg(double from, double to) {
  const double d = std::fmod(std::abs(to - from), 360.0);
  return d > 180.0 ? 360.0 - d : d;
}

std::vector<Item> FlightItems(const GeoMission& geo, const GeoFlight& flight,
                              const ExportOptions& options) {
  const bool px4 = options.firmware == Firmware::kPx4;
  // ArduPilot's hold is whole seconds.
  const double transit_hold = px4 ? options.transit_hold_s : std::ceil(options.transit_hold_s);
  std::vector<Item> items;
  items.push_back(At(kNavTakeoff, geo.home, {0, 0, 0, px4 ? kNaN : 0}));
  double speed = flight.waypoints.front().waypoint->speed_mps;
  items.push_back(Speed(speed));
  if (px4) items.push_back(Do(kDoGimbalManagerConfigure, {-2, -2, -1, -1, 0, 0, 0}));
  for (const GeoWaypoint& geo_waypoint : flight.waypoints) {
    const Waypoint& w = *geo_waypoint.waypoint;
    if (w.speed_mps != speed) {
      speed = w.speed_mps;
      items.push_back(Speed(speed));
    }
    const double yaw = RoundAngle(w.yaw_deg) >= 360.0 ? 0.0 : RoundAngle(w.yaw_deg);
    const double pitch = RoundAngle(w.gimbal_pitch_deg);
    const double hold = RoundMm(options.settle_s + w.hold_s);
    if (!w.capture) {
      items.push_back(
          At(kNavWaypoint, geo_waypoint.point, {RoundMm(transit_hold), 0, 0, px4 ? kNaN : 0}));
      continue;
    }
    if (px4) {
      items.push_back(
          Do(kDoGimbalManagerPitchYaw, {pitch, 0, kNaN, kNaN, kGimbalFlagsRollPitchLock, 0, 0}));
      items.push_back(At(kNavWaypoint, geo_waypoint.point, {hold, 0, 0, yaw}));
      items.push_back(Do(kImageStartCapture, {0, 0, 1, 0, kNaN, kNaN, kNaN}));
      items.push_back(Do(kNavDelay, {RoundMm(options.photo_s), -1, -1, -1, 0, 0, 0}));
    } else {
      const double turn_s = TurnDeg(geo_waypoint.arrival_heading_deg, yaw) / options.yaw_rate_dps;
      items.push_back(At(kNavWaypoint, geo_waypoint.point, {0, 0, 0, 0}));
      items.push_back(Do(kConditionYaw, {yaw, RoundAngle(options.yaw_rate_dps), 0, 0, 0, 0, 0}));
      items.push_back(Do(kDoMountControl, {pitch, 0, 0, 0, 0, 0, kMountModeMavlinkTargeting}));
      items.push_back(Do(kConditionDelay, {std::ceil(turn_s + hold), 0, 0, 0, 0, 0, 0}));
      items.push_back(Do(kDoDigicamControl, {0, 0, 0, 0, 1, 0, 0}));
      items.push_back(
          Do(kNavDelay, {std::ceil(turn_s + hold + options.photo_s), -1, -1, -1, 0, 0, 0}));
    }
  }
  items.push_back(At(kNavWaypoint, geo.home, {RoundMm(transit_hold), 0, 0, px4 ? kNaN : 0}));
  if (px4) items.push_back(Do(kDoGimbalManagerConfigure, {-3, -3, -1, -1, 0, 0, 0}));
  items.push_back(Do(kNavReturnToLaunch, {0, 0, 0, 0, 0, 0, 0}));
  return items;
}

ordered_json Param(double value) {
  // QGC writes NaN as null and MAVSDK reads null as NaN (formats.md 1.1).
  return std::isnan(value) ? ordered_json(nullptr) : ordered_json(value);
}

double MaxSpeed(const GeoFlight& flight) {
  double speed = 0.0;
  for (const GeoWaypoint& w : flight.waypoints) speed = std::max(speed, w.waypoint->speed_mps);
  return RoundMm(speed);
}

// An inclusion circle around the take-off holding every waypoint with 20 m
// to spare, whole metres.
ordered_json GeoFence(const GeoMission& geo, const GeoFlight& flight) {
  const Eigen::Vector3d takeoff = geo.mission->TakeoffInEnu();
  double radius = 0.0;
  for (const GeoWaypoint& w : flight.waypoints) {
    radius = std::max(radius, (w.waypoint->position_in_enu - takeoff).head<2>().norm());
  }
  ordered_json circle = {
      {"circle",
       {{"center", {Round9(geo.takeoff.latitude_deg), Round9(geo.takeoff.longitude_deg)}},
        {"radius", std::ceil(radius + 20.0)}}},
      {"inclusion", true},
      {"version", 1}};
  return ordered_json{{"version", 2}, {"circles", {circle}}, {"polygons", ordered_json::array()}};
}

std::string PlanFile(const GeoMission& geo, size_t f, const ExportOptions& options) {
  const GeoFlight& flight = geo.flights[f];
  ordered_json items = ordered_json::array();
  int sequence = 1;
  for (const Item& item : FlightItems(geo, flight, options)) {
    ordered_json json;
    json["type"] = "SimpleItem";
    json["command"] = item.command;
    json["frame"] = item.frame;
    json["autoContinue"] = true;  // a JSON bool: MAVSDK reads 1 as false
    json["doJumpId"] = sequence++;
    ordered_json params = ordered_json::array();
    for (double p : item.params) params.push_back(Param(p));
    json["params"] = std::move(params);
    if (item.has_location()) {
      // QGC requires all three when one is present.
      json["AMSLAltAboveTerrain"] = nullptr;
      json["Altitude"] = item.params[6];
      json["AltitudeMode"] = kAltitudeModeRelative;
    }
    items.push_back(std::move(json));
  }
  const double speed = MaxSpeed(flight);
  ordered_json plan;
  plan["fileType"] = "Plan";
  plan["groundStation"] = "QGroundControl";
  plan["version"] = 1;  // an integer: MAVSDK rejects 1.0
  ordered_json provenance = options.provenance;
  provenance["flight"] = f + 1;
  provenance["flights"] = geo.flights.size();
  provenance["firmware"] = FirmwareName(options.firmware);
  provenance["heights"] =
      "items: metres above the take-off point (frame 3); plannedHomePosition: AMSL (EGM96)";
  provenance["return_to_launch"] =
      options.firmware == Firmware::kPx4
          ? "from home, the vertical descent (RTL_CONE_ANG > 0)"
          : fmt::format("from home, the vertical descent when RTL_ALT <= {} m",
                        Metres(geo.home.height_rel_m));
  plan["scanplan"] = std::move(provenance);
  plan["mission"] = ordered_json{
      {"version", 2},
      {"firmwareType", options.firmware == Firmware::kPx4 ? kAutopilotPx4 : kAutopilotArduPilot},
      {"vehicleType", kVehicleQuadrotor},
      {"cruiseSpeed", speed},
      {"hoverSpeed", speed},
      {"globalPlanAltitudeMode", kAltitudeModeRelative},
      {"plannedHomePosition",
       {Round9(geo.takeoff.latitude_deg), Round9(geo.takeoff.longitude_deg),
        RoundMm(geo.takeoff.height_amsl_m)}},
      {"items", std::move(items)}};
  plan["geoFence"] = GeoFence(geo, flight);
  plan["rallyPoints"] = ordered_json{{"version", 2}, {"points", ordered_json::array()}};
  return JsonText(plan, 2) + "\n";
}

std::string WplNumber(double value) {
  if (std::isnan(value)) return "nan";  // PX4 only; MAVSDK's reader takes it
  return Number(value);
}

std::string WaypointsFile(const GeoMission& geo, size_t f, const ExportOptions& options) {
  // Tabs between the 12 fields, LF line ends, no blank line: QGC and MAVSDK
  // reject anything else (formats.md 2).
  std::string text = "QGC WPL 110\n";
  // Line 0 is the planned home: the take-off point, AMSL.
  text += fmt::format("0\t1\t{}\t{}\t0\t0\t0\t0\t{:.9f}\t{:.9f}\t{}\t1\n", kFrameGlobal,
                      static_cast<int>(kNavWaypoint), Round9(geo.takeoff.latitude_deg),
                      Round9(geo.takeoff.longitude_deg), Metres(geo.takeoff.height_amsl_m));
  int index = 1;
  for (const Item& item : FlightItems(geo, geo.flights[f], options)) {
    text += fmt::format("{}\t0\t{}\t{}", index++, item.frame, item.command);
    for (size_t p = 0; p < 7; ++p) {
      if (item.has_location() && (p == 4 || p == 5)) {
        text += fmt::format("\t{:.9f}", item.params[p]);
      } else {
        text += '\t';
        text += WplNumber(item.params[p]);
      }
    }
    text += "\t1\n";
  }
  return text;
}

}  // namespace

StatusOr<ExportResult> ExportMavlink(const GeoMission& geo, std::string_view stem,
                                     const ExportOptions& options) {
  const bool plan = options.format == ExportFormat::kPlan;
  ExportResult result;
  for (size_t f = 0; f < geo.flights.size(); ++f) {
    result.files.push_back(ExportedFile{
        .name = FlightFileName(stem, f, geo.flights.size(), ExportExtension(options.format)),
        .bytes = plan ? PlanFile(geo, f, options) : WaypointsFile(geo, f, options)});
  }
  return result;
}

}  // namespace scanplan::export_internal
