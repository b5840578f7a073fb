#pragma once

// Flying a mission in the simulator: every segment of every flight is
// checked against the ground-truth scene exactly (flight_check.h), then the
// photo of every capture waypoint is rendered with the mission's camera at
// the waypoint's pose (render_set.h). What `scanplan fly` and the scan loop
// both do.
//
// out_dir receives flight_report.json (deterministic: no timings), and when
// the flight is clear: images/<prefix>fNN_wNNNN.<jpg|png>, sparse/ (the TRUE
// poses, COLMAP TXT) and, when asked, depth/.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scanplan/io/mission.h"
#include "scanplan/sim/flight_check.h"
#include "scanplan/sim/render_set.h"
#include "scanplan/sim/renderer.h"
#include "scanplan/util/progress.h"
#include "scanplan/util/status.h"

namespace scanplan {

inline constexpr int kFlightReportVersion = 1;

struct FlyOptions {
  FlightCheckOptions check;
  // Image format, depth maps; refuse_inside_views is set from
  // allow_collisions.
  RenderSetOptions render_set;
  // Render the photos even when a segment violates the clearance (the
  // result then reports the violations; nothing is refused).
  bool allow_collisions = false;
  // Prefix of every photo name ("i02_"), so photos of several missions can
  // share one folder; letters, digits, '_' and '-' only.
  std::string name_prefix;
  // Names written into the report ("scene", "mission").
  std::string scene_name;
  std::string mission_name;

  // OK, or INVALID_ARGUMENT naming the field (the nested options' Check()).
  Status Check() const;
};

struct FlyResult {
  FlightCheckResult check;
  // The photos rendered (empty when the check failed and collisions are
  // not allowed), in capture order.
  std::vector<RenderView> photos;
  double render_seconds = 0.0;
  nlohmann::ordered_json report;  // as written to flight_report.json
};

// A one-line description of a violation ("flight 0 segment 3 comes within
// 0.412 m of the scene at (...) (needs 1.000 m)").
std::string DescribeViolation(const ClearanceViolation& violation, const FlightCheckResult& check);

// FAILED_PRECONDITION describing the first violation and naming the report,
// or OK when the check passed.
Status FlightViolationError(const FlightCheckResult& check,
                            const std::filesystem::path& report_path);

// Flies `mission` over the scene of `renderer` into out_dir (see the file
// comment). A flight that violates the clearance is an outcome, not an
// error: result.check says so, flight_report.json is written, and nothing is
// rendered unless collisions are allowed (FlightViolationError makes it an
// error). Errors: INVALID_ARGUMENT for options, a mission with captures but
// no camera; the renderer's and file errors.
StatusOr<FlyResult> FlyMission(const Mission& mission, const Renderer& renderer,
                               const std::filesystem::path& out_dir, const FlyOptions& options,
                               const ProgressCallback& progress = {});

}  // namespace scanplan
