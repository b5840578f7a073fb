#pragma once

// scanplan's own mission format: what a flight plan holds before it is
// exported to a flight app (QGroundControl, DJI, Litchi, ...), and what the
// simulator flies.
//
// A mission is one or more flights; each flight starts at home, visits its
// waypoints in order and returns home. Positions are local ENU metres (the
// one internal frame); `origin` anchors that frame on the globe when known.
// Yaw is degrees clockwise from north, gimbal pitch degrees from the horizon
// (-90 = nadir); see geometry/drone_pose.h.
//
// JSON on disk (mission.json), version 1:
//   {
//     "format": "scanplan-mission", "version": 1,
//     "origin": {"latitude_deg": .., "longitude_deg": .., "height_m": ..} | null,
//     "home": [x, y, z],
//     "takeoff": [x, y, z],          (optional; absent = home)
//     "camera": {"model": "PINHOLE", "width": .., "height": .., "params": [..]} | null,
//     "flights": [ {"waypoints": [
//         {"position": [x, y, z], "yaw_deg": .., "gimbal_pitch_deg": ..,
//          "capture": true, "speed_mps": .., "hold_s": 0,
//          "look_at": [x, y, z] | null, "view_id": -1, "kind": "survey"}, ...]}, ...],
//     "metadata": { free-form: generator, options, summary }
//   }
// Numbers are written with 17 significant digits where needed, so
// write(read(file)) == file byte for byte, and the same mission always gives
// the same bytes.

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/geodesy.h"
#include "scanplan/geometry/transform.h"
#include "scanplan/util/status.h"

namespace scanplan {

inline constexpr int kMissionFormatVersion = 1;

struct Waypoint {
  Eigen::Vector3d position_in_enu = Eigen::Vector3d::Zero();  // metres
  double yaw_deg = 0.0;                                       // clockwise from north, [0, 360)
  double gimbal_pitch_deg = -90.0;                // [-90, 30] for typical gimbals; 0 = horizon
  bool capture = false;                           // take a photo here
  double speed_mps = 5.0;                         // speed on the leg that ends here, > 0
  double hold_s = 0.0;                            // hover time before the photo, >= 0
  std::optional<Eigen::Vector3d> look_at_in_enu;  // the point the camera aims at, if any
  int view_id = -1;                               // id of the planned view this captures, -1 = none
  std::string kind;                               // "survey", "view", "transit", ... (free text)

  // The camera pose this waypoint's yaw and pitch give at its position.
  Rigid3d CamFromWorld() const;
};

struct Flight {
  std::vector<Waypoint> waypoints;  // in flying order, home excluded
};

// The farthest a mission's point may lie from its local ENU frame's
// origin, metres per axis: 1000 km, far past any flight, short of where
// the local frame stops being one.
inline constexpr double kMaxMissionCoordinateM = 1e6;

struct Mission {
  std::optional<GeodeticPoint> origin;  // geographic anchor of the ENU frame
  // Where every flight starts and ends: a hover point (or the ground).
  Eigen::Vector3d home_in_enu = Eigen::Vector3d::Zero();
  // The ground point the drone takes off from and lands on, directly below
  // (or at) home: the vertical between them is climbed and descended, and
  // heights relative to the take-off (MAVLink frame 3, DJI, Litchi) are
  // measured from it. Absent: home is the take-off point.
  std::optional<Eigen::Vector3d> takeoff_in_enu;
  std::optional<Camera> camera;  // the camera the photos are planned for
  std::vector<Flight> flights;
  nlohmann::ordered_json metadata = nlohmann::ordered_json::object();

  size_t NumWaypoints() const;
  size_t NumCaptures() const;
  // Path length in metres of all flights, each home -> waypoints -> home,
  // along straight segments.
  double PathLengthM() const;

  // The take-off point: takeoff_in_enu, or home.
  Eigen::Vector3d TakeoffInEnu() const { return takeoff_in_enu.value_or(home_in_enu); }

  // OK, or INVALID_ARGUMENT naming the flight and waypoint index and the
  // field that is wrong (non-finite value, a coordinate beyond
  // kMaxMissionCoordinateM, speed <= 0, hold < 0, yaw outside [0, 360),
  // pitch outside [-90, 90]), or a take-off not directly below home.
  Status Validate() const;
};

// The mission as JSON (the format above).
nlohmann::ordered_json MissionToJson(const Mission& mission);
// Parses and validates; INVALID_ARGUMENT naming `source` (a file name for
// messages) and the JSON path of the bad field ("flights[0].waypoints[3].speed_mps").
StatusOr<Mission> MissionFromJson(const nlohmann::ordered_json& json, std::string_view source);

// Reads mission.json. NOT_FOUND for a missing file, DATA_LOSS for broken
// JSON (with line and column), INVALID_ARGUMENT for a bad field.
StatusOr<Mission> ReadMission(const std::filesystem::path& path);
// Writes atomically (temp file + rename), creating the parent folder.
Status WriteMission(const Mission& mission, const std::filesystem::path& path);

}  // namespace scanplan
