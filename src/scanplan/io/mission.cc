#include "scanplan/io/mission.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "scanplan/geometry/drone_pose.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

using nlohmann::ordered_json;

constexpr std::string_view kFormatName = "scanplan-mission";

}  // namespace

Rigid3d Waypoint::CamFromWorld() const {
  return CamFromWorldFromYawPitch(position_in_enu, yaw_deg, gimbal_pitch_deg);
}

size_t Mission::NumWaypoints() const {
  size_t n = 0;
  for (const Flight& flight : flights) n += flight.waypoints.size();
  return n;
}

size_t Mission::NumCaptures() const {
  size_t n = 0;
  for (const Flight& flight : flights) {
    for (const Waypoint& waypoint : flight.waypoints) n += waypoint.capture ? 1 : 0;
  }
  return n;
}

double Mission::PathLengthM() const {
  double length = 0.0;
  for (const Flight& flight : flights) {
    Eigen::Vector3d previous = home_in_enu;
    for (const Waypoint& waypoint : flight.waypoints) {
      length += (waypoint.position_in_enu - previous).norm();
      previous = waypoint.position_in_enu;
    }
    length += (home_in_enu - previous).norm();
  }
  return length;
}

Status Mission::Validate() const {
  if (!home_in_enu.allFinite()) return InvalidArgumentError("home is not finite");
  // A local frame: a point farther than this from its origin is a bad input
  // (an absurd --home), never a flight; exports would write inf or null.
  const auto too_far = [](const Eigen::Vector3d& p) {
    return p.cwiseAbs().maxCoeff() > kMaxMissionCoordinateM;
  };
  if (too_far(home_in_enu)) {
    return InvalidArgumentError(fmt::format(
        "home ({}, {}, {}) is more than {:g} km from the local frame's origin", home_in_enu.x(),
        home_in_enu.y(), home_in_enu.z(), kMaxMissionCoordinateM / 1000.0));
  }
  if (takeoff_in_enu) {
    const Eigen::Vector3d& takeoff = *takeoff_in_enu;
    if (!takeoff.allFinite()) return InvalidArgumentError("takeoff is not finite");
    // 1 mm: the two are one vertical.
    if ((takeoff.head<2>() - home_in_enu.head<2>()).norm() > 1e-3 ||
        takeoff.z() > home_in_enu.z()) {
      return InvalidArgumentError(fmt::format(
          "takeoff ({}, {}, {}) must be directly below home ({}, {}, {}) or at it", takeoff.x(),
          takeoff.y(), takeoff.z(), home_in_enu.x(), home_in_enu.y(), home_in_enu.z()));
    }
  }
  if (origin) RETURN_IF_ERROR(CheckGeodeticPoint(*origin, "origin"));
  if (camera) RETURN_IF_ERROR(camera->Validate().WithContext("camera"));
  for (size_t f = 0; f < flights.size(); ++f) {
    for (size_t w = 0; w < flights[f].waypoints.size(); ++w) {
      const Waypoint& waypoint = flights[f].waypoints[w];
      const std::string where = fmt::format("flights[{}].waypoints[{}]", f, w);
      if (!waypoint.position_in_enu.allFinite()) {
        return InvalidArgumentError(where + ".position is not finite");
      }
      if (too_far(waypoint.position_in_enu)) {
        return InvalidArgumentError(
            fmt::format("{}.position is more than {:g} km from the local "
                        "frame's origin",
                        where, kMaxMissionCoordinateM / 1000.0));
      }
      if (!(waypoint.yaw_deg >= 0.0 && waypoint.yaw_deg < 360.0)) {
        return InvalidArgumentError(
            fmt::format("{}.yaw_deg = {} is outside [0, 360)", where, waypoint.yaw_deg));
      }
      if (!(waypoint.gimbal_pitch_deg >= -90.0 && waypoint.gimbal_pitch_deg <= 90.0)) {
        return InvalidArgumentError(fmt::format("{}.gimbal_pitch_deg = {} is outside [-90, 90]",
                                                where, waypoint.gimbal_pitch_deg));
      }
      if (!(waypoint.speed_mps > 0.0) || !std::isfinite(waypoint.speed_mps)) {
        return InvalidArgumentError(
            fmt::format("{}.speed_mps = {} must be > 0", where, waypoint.speed_mps));
      }
      if (!(waypoint.hold_s >= 0.0) || !std::isfinite(waypoint.hold_s)) {
        return InvalidArgumentError(
            fmt::format("{}.hold_s = {} must be >= 0", where, waypoint.hold_s));
      }
      if (waypoint.look_at_in_enu && !waypoint.look_at_in_enu->allFinite()) {
        return InvalidArgumentError(where + ".look_at is not finite");
      }
    }
  }
  return OkStatus();
}

ordered_json MissionToJson(const Mission& mission) {
  ordered_json json;
  json["format"] = kFormatName;
  json["version"] = kMissionFormatVersion;
  if (mission.origin) {
    json["origin"] = ordered_json{{"latitude_deg", mission.origin->latitude_deg},
                                  {"longitude_deg", mission.origin->longitude_deg},
                                  {"height_m", mission.origin->height_m}};
  } else {
    json["origin"] = nullptr;
  }
  json["home"] = Vec3Json(mission.home_in_enu);
  // Written only when set, so missions without one keep their bytes.
  if (mission.takeoff_in_enu) json["takeoff"] = Vec3Json(*mission.takeoff_in_enu);
  if (mission.camera) {
    json["camera"] = CameraToJson(*mission.camera);
  } else {
    json["camera"] = nullptr;
  }
  ordered_json flights = ordered_json::array();
  for (const Flight& flight : mission.flights) {
    ordered_json waypoints = ordered_json::array();
    for (const Waypoint& waypoint : flight.waypoints) {
      waypoints.push_back(ordered_json{
          {"position", Vec3Json(waypoint.position_in_enu)},
          {"yaw_deg", waypoint.yaw_deg},
          {"gimbal_pitch_deg", waypoint.gimbal_pitch_deg},
          {"capture", waypoint.capture},
          {"speed_mps", waypoint.speed_mps},
          {"hold_s", waypoint.hold_s},
          {"look_at",
           waypoint.look_at_in_enu ? Vec3Json(*waypoint.look_at_in_enu) : ordered_json(nullptr)},
          {"view_id", waypoint.view_id},
          {"kind", waypoint.kind},
      });
    }
    flights.push_back(ordered_json{{"waypoints", std::move(waypoints)}});
  }
  json["flights"] = std::move(flights);
  json["metadata"] = mission.metadata;
  return json;
}

StatusOr<Mission> MissionFromJson(const ordered_json& json, std::string_view source) {
  FieldReader top(json, "", source);
  RETURN_IF_ERROR(top.status());
  if (top.String("format", "") != kFormatName) {
    return InvalidArgumentError(
        fmt::format("{}: format must be \"{}\"; this is not a scanplan "
                    "mission",
                    source, kFormatName));
  }
  const int version = top.Int("version", -1);
  if (version != kMissionFormatVersion) {
    return InvalidArgumentError(
        fmt::format("{}: version {} is not supported (this scanplan "
                    "reads version {})",
                    source, version, kMissionFormatVersion));
  }
  Mission mission;
  mission.home_in_enu = top.Vector3("home");
  if (top.Has("takeoff")) mission.takeoff_in_enu = top.Vector3("takeoff");
  if (top.Has("origin")) {
    FieldReader origin(top.Child("origin"), "origin", source);
    mission.origin = GeodeticPoint{.latitude_deg = origin.Number("latitude_deg"),
                                   .longitude_deg = origin.Number("longitude_deg"),
                                   .height_m = origin.Number("height_m")};
    RETURN_IF_ERROR(origin.status());
  }
  if (top.Has("camera")) {
    ASSIGN_OR_RETURN(Camera camera, CameraFromJson(top.Child("camera"), "camera", source));
    mission.camera = std::move(camera);
  }
  if (!json.contains("flights") || !json.at("flights").is_array()) {
    return InvalidArgumentError(fmt::format("{}: flights must be an array", source));
  }
  const ordered_json& flights = json.at("flights");
  for (size_t f = 0; f < flights.size(); ++f) {
    const std::string flight_path = fmt::format("flights[{}]", f);
    FieldReader flight_reader(flights[f], flight_path, source);
    RETURN_IF_ERROR(flight_reader.status());
    if (!flights[f].contains("waypoints") || !flights[f].at("waypoints").is_array()) {
      return InvalidArgumentError(
          fmt::format("{}: {}.waypoints must be an array", source, flight_path));
    }
    Flight flight;
    const ordered_json& waypoints = flights[f].at("waypoints");
    for (size_t w = 0; w < waypoints.size(); ++w) {
      FieldReader reader(waypoints[w], fmt::format("{}.waypoints[{}]", flight_path, w), source);
      Waypoint waypoint;
      waypoint.position_in_enu = reader.Vector3("position");
      waypoint.yaw_deg = reader.Number("yaw_deg");
      waypoint.gimbal_pitch_deg = reader.Number("gimbal_pitch_deg");
      waypoint.capture = reader.Bool("capture", false);
      waypoint.speed_mps = reader.Number("speed_mps");
      waypoint.hold_s = reader.Number("hold_s", 0.0);
      if (reader.Has("look_at")) waypoint.look_at_in_enu = reader.Vector3("look_at");
      waypoint.view_id = reader.Int("view_id", -1);
      waypoint.kind = reader.String("kind", "");
      RETURN_IF_ERROR(reader.status());
      flight.waypoints.push_back(std::move(waypoint));
    }
    mission.flights.push_back(std::move(flight));
  }
  if (json.contains("metadata")) mission.metadata = json.at("metadata");
  RETURN_IF_ERROR(mission.Validate().WithContext(source));
  return mission;
}

StatusOr<Mission> ReadMission(const std::filesystem::path& path) {
  ASSIGN_OR_RETURN(const std::string text, ReadTextFile(path, "mission"));
  ordered_json json;
  try {
    json = ordered_json::parse(text);
  } catch (const ordered_json::exception& e) {
    return DataLossError(fmt::format("{}: not valid JSON: {}", path.string(), e.what()));
  }
  return MissionFromJson(json, path.string());
}

Status WriteMission(const Mission& mission, const std::filesystem::path& path) {
  RETURN_IF_ERROR(mission.Validate().WithContext(path.string()));
  return WriteFileAtomically(path, JsonText(MissionToJson(mission), 2) + "\n");
}

}  // namespace scanplan
