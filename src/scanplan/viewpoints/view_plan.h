#pragma once

// The views file (views.json, "scanplan-views" version 1) that view planning
// writes and flight planning reads: the chosen views with their look-at
// points, the camera and GSD they were planned for, and the planning report
// (surface classes, clusters, candidates, timings) as free-form JSON.
//
//   {"format": "scanplan-views", "version": 1,
//    "gsd_m_per_px": .., "clearance_m": .., "distance_m": ..,
//    "camera": {"model", "width", "height", "params"},
//    "home": [x, y, z] | null,
//    ... report fields ...,
//    "views": [{"id": 0, "position": [x, y, z], "look_at": [x, y, z],
//               "yaw_deg": .., "gimbal_pitch_deg": .., "cluster": 3}, ...]}
//
// Frames: local ENU metres; yaw clockwise from north, gimbal pitch from the
// horizon (-90 = nadir), as geometry/drone_pose.h.

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "scanplan/geometry/camera.h"
#include "scanplan/util/status.h"

namespace scanplan {

inline constexpr int kViewPlanVersion = 1;

// One view to fly to and photograph from.
struct PlannedView {
  int id = 0;                                          // its index in the file
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // camera centre, ENU metres
  Eigen::Vector3d look_at = Eigen::Vector3d::Zero();   // the point it aims at, ENU metres
  double yaw_deg = 0.0;                                // [0, 360)
  double gimbal_pitch_deg = 0.0;                       // [-90, 90]
  int cluster = -1;                                    // the target it was chosen for
};

struct ViewPlan {
  Camera camera;
  double gsd_m_per_px = 0.0;  // target GSD, > 0
  double clearance_m = 0.0;   // clearance the views keep from the mesh, >= 0
  std::optional<Eigen::Vector3d> home;
  std::vector<PlannedView> views;
  // Everything else in the file (the planning report), written after the
  // fields above and before "views".
  nlohmann::ordered_json report = nlohmann::ordered_json::object();
};

// The file's JSON; report keys that clash with the fields above are
// overwritten by the fields.
nlohmann::ordered_json ViewPlanToJson(const ViewPlan& plan);
// Parses and validates: INVALID_ARGUMENT naming `source` and the JSON path of
// the bad field ("views[3].yaw_deg must be in [0, 360)"); a wrong format or
// version is named too. Ids must be 0, 1, 2, ... in order.
StatusOr<ViewPlan> ViewPlanFromJson(const nlohmann::ordered_json& json, std::string_view source);

// Reads views.json: NOT_FOUND for a missing file, DATA_LOSS for broken JSON
// (with line and column), INVALID_ARGUMENT as ViewPlanFromJson.
StatusOr<ViewPlan> ReadViewPlan(const std::filesystem::path& path);
// Writes atomically (temp file + rename), creating the parent folder.
Status WriteViewPlan(const ViewPlan& plan, const std::filesystem::path& path);

}  // namespace scanplan
