#include "scanplan/sim/fly.h"

#include <fmt/format.h>

#include <cctype>

#include "scanplan/io/json_fields.h"
#include "scanplan/util/file_util.h"
#include "scanplan/util/log.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

std::string Point(const Eigen::Vector3d& v) {
  return fmt::format("({:.3f}, {:.3f}, {:.3f})", v.x(), v.y(), v.z());
}

// A photo to take: which waypoint, and how it is rendered.
struct Capture {
  int flight;
  int waypoint;
  RenderView view;
};

std::vector<Capture> CapturesOf(const Mission& mission, const std::string& format,
                                const std::string& prefix) {
  std::vector<Capture> captures;
  for (size_t f = 0; f < mission.flights.size(); ++f) {
    const std::vector<Waypoint>& waypoints = mission.flights[f].waypoints;
    for (size_t w = 0; w < waypoints.size(); ++w) {
      if (!waypoints[w].capture) continue;
      captures.push_back(
          {.flight = static_cast<int>(f),
           .waypoint = static_cast<int>(w),
           .view = RenderView{.name = fmt::format("{}f{:02d}_w{:04d}.{}", prefix, f, w, format),
                              .camera = *mission.camera,
                              .cam_from_world = waypoints[w].CamFromWorld()}});
    }
  }
  return captures;
}

ordered_json ViolationJson(const ClearanceViolation& v) {
  return ordered_json{{"flight", v.flight},
                      {"segment", v.segment},
                      {"position", Vec3Json(v.position)},
                      {"surface_point", Vec3Json(v.surface_point)},
                      {"clearance_m", v.clearance_m},
                      {"triangle", v.triangle},
                      {"inside_geometry", v.inside_geometry}};
}

// The report: deterministic (no timings), so the same inputs give the same
// bytes. `rendered`: whether the photos have been written.
ordered_json ReportJson(const FlyOptions& options, const Mission& mission,
                        const FlightCheckResult& check, const std::vector<Capture>& captures,
                        bool rendered) {
  const bool has_min = check.min_flight >= 0;
  ordered_json violations = ordered_json::array();
  for (const ClearanceViolation& v : check.violations) violations.push_back(ViolationJson(v));
  ordered_json photos = ordered_json::array();
  for (const Capture& capture : captures) {
    photos.push_back(
        ordered_json{{"name", capture.view.name},
                     {"flight", capture.flight},
                     {"waypoint", capture.waypoint},
                     {"position", Vec3Json(CameraCenter(capture.view.cam_from_world))}});
  }
  return ordered_json{
      {"format", "scanplan-flight-report"},
      {"version", kFlightReportVersion},
      {"scene", options.scene_name},
      {"mission", options.mission_name},
      {"drone_radius_m", options.check.drone_radius_m},
      {"margin_m", options.check.margin_m},
      {"required_clearance_m", check.required_clearance_m},
      {"ok", check.ok()},
      {"collisions_allowed", options.allow_collisions},
      {"min_clearance_m", has_min ? ordered_json(check.min_clearance_m) : ordered_json(nullptr)},
      {"min_clearance_position",
       has_min ? Vec3Json(check.min_clearance_position) : ordered_json(nullptr)},
      {"min_clearance_surface_point",
       has_min ? Vec3Json(check.min_clearance_surface_point) : ordered_json(nullptr)},
      {"min_flight", check.min_flight},
      {"min_segment", check.min_segment},
      {"path_length_m", check.path_length_m},
      {"flights", mission.flights.size()},
      {"waypoints", mission.NumWaypoints()},
      {"segments_checked", check.segments_checked},
      {"home_inside_geometry", check.inside_geometry_start},
      {"waypoints_inside", check.waypoints_inside},
      {"violations", std::move(violations)},
      {"segment_clearance_m", check.segment_clearance_m},
      {"rendered", rendered},
      {"image_format", options.render_set.image_format},
      {"images_dir", "images"},
      {"sparse_dir", "sparse"},
      {"depth_dir", options.render_set.write_depth ? ordered_json("depth") : ordered_json(nullptr)},
      {"photos", std::move(photos)},
  };
}

}  // namespace

Status FlightViolationError(const FlightCheckResult& check,
                            const std::filesystem::path& report_path) {
  if (check.ok()) return OkStatus();
  return FailedPreconditionError(fmt::format(
      "{}; {} violating segment{} in all, see {}; hint: re-plan with more clearance, or allow "
      "collisions to render the photos anyway",
      DescribeViolation(check.violations.front(), check), check.violations.size(),
      check.violations.size() == 1 ? "" : "s", report_path.string()));
}

std::string DescribeViolation(const ClearanceViolation& v, const FlightCheckResult& check) {
  if (v.inside_geometry) {
    return fmt::format(
        "flight {} segment {}: {} is inside a closed solid of the scene, {:.3f} m from its "
        "surface",
        v.flight, v.segment, Point(v.position), -v.clearance_m);
  }
  return fmt::format(
      "flight {} segment {} comes within {:.3f} m of the scene at {} (needs {:.3f} m)", v.flight,
      v.segment, v.clearance_m, Point(v.position), check.required_clearance_m);
}

Status FlyOptions::Check() const {
  RETURN_IF_ERROR(check.Check());
  RETURN_IF_ERROR(render_set.Check());
  for (const char c : name_prefix) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') {
      return InvalidArgumentError(
          fmt::format("FlyOptions::name_prefix = \"{}\" may hold only letters, digits, '_' and '-'",
                      name_prefix));
    }
  }
  return OkStatus();
}

StatusOr<FlyResult> FlyMission(const Mission& mission, const Renderer& renderer,
                               const fs::path& out_dir, const FlyOptions& options,
                               const ProgressCallback& progress) {
  RETURN_IF_ERROR(options.Check());
  const size_t num_captures = mission.NumCaptures();
  if (num_captures > 0 && !mission.camera) {
    return InvalidArgumentError(fmt::format(
        "{}: the mission has {} capture waypoint{} but no camera; hint: plan it with a camera "
        "(\"camera\": {{\"model\": \"PINHOLE\", ...}})",
        options.mission_name, num_captures, num_captures == 1 ? "" : "s"));
  }
  FlyResult result;
  ASSIGN_OR_RETURN(result.check, CheckFlight(mission, renderer.ray_caster(), options.check));
  const FlightCheckResult& check = result.check;
  const std::vector<Capture> captures =
      num_captures > 0 ? CapturesOf(mission, options.render_set.image_format, options.name_prefix)
                       : std::vector<Capture>{};
  const fs::path report_path = out_dir / "flight_report.json";
  result.report = ReportJson(options, mission, check, captures, false);
  RETURN_IF_ERROR(WriteFileAtomically(report_path, JsonText(result.report, 2) + "\n"));
  if (!check.ok() && !options.allow_collisions) return result;  // nothing rendered
  for (const ClearanceViolation& v : check.violations) {
    LogWarning("fly: {} (collisions allowed)", DescribeViolation(v, check));
  }
  if (captures.empty()) return result;
  for (const Capture& capture : captures) result.photos.push_back(capture.view);
  RenderSetOptions set_options = options.render_set;
  // Flying with collisions allowed renders whatever the camera sees, from
  // inside a solid too.
  set_options.refuse_inside_views = !options.allow_collisions;
  ASSIGN_OR_RETURN(const RenderSetResult rendered,
                   RenderSet(renderer, result.photos, out_dir, set_options, progress));
  result.render_seconds = rendered.seconds;
  LogInfo("fly: rendered {} photos in {:.1f} s ({:.2f} Mpx/s)", rendered.images_written,
          rendered.seconds, rendered.megapixels_per_second);
  result.report = ReportJson(options, mission, check, captures, true);
  RETURN_IF_ERROR(WriteFileAtomically(report_path, JsonText(result.report, 2) + "\n"));
  return result;
}

}  // namespace scanplan
