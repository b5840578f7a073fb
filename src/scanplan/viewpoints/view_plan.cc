#include "scanplan/viewpoints/view_plan.h"

#include <fmt/format.h>

#include <string>

#include "scanplan/io/json_fields.h"
#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

using nlohmann::ordered_json;

constexpr std::string_view kFormatName = "scanplan-views";
// The keys ViewPlan owns; the rest of the file is the report.
constexpr std::string_view kOwnKeys[] = {"format", "version", "gsd_m_per_px", "clearance_m",
                                         "camera", "home",    "views"};

bool IsOwnKey(std::string_view key) {
  for (const std::string_view own : kOwnKeys) {
    if (key == own) return true;
  }
  return false;
}

}  // namespace

ordered_json ViewPlanToJson(const ViewPlan& plan) {
  ordered_json json = {{"format", kFormatName},
                       {"version", kViewPlanVersion},
                       {"gsd_m_per_px", plan.gsd_m_per_px},
                       {"clearance_m", plan.clearance_m},
                       {"camera", CameraToJson(plan.camera)},
                       {"home", plan.home ? Vec3Json(*plan.home) : ordered_json(nullptr)}};
  if (plan.report.is_object()) {
    for (const auto& [key, value] : plan.report.items()) {
      if (!IsOwnKey(key)) json[key] = value;
    }
  }
  ordered_json views = ordered_json::array();
  for (const PlannedView& view : plan.views) {
    views.push_back({{"id", view.id},
                     {"position", Vec3Json(view.position)},
                     {"look_at", Vec3Json(view.look_at)},
                     {"yaw_deg", view.yaw_deg},
                     {"gimbal_pitch_deg", view.gimbal_pitch_deg},
                     {"cluster", view.cluster}});
  }
  json["views"] = std::move(views);
  return json;
}

StatusOr<ViewPlan> ViewPlanFromJson(const ordered_json& json, std::string_view source) {
  FieldReader top(json, "", source);
  RETURN_IF_ERROR(top.status());
  const std::string format = top.String("format", "");
  const int version = top.Int("version", 0);
  RETURN_IF_ERROR(top.status());
  if (format != kFormatName) {
    return InvalidArgumentError(fmt::format(
        "{}: format is \"{}\", expected \"{}\" (a views file written by scanplan views)", source,
        format, kFormatName));
  }
  if (version != kViewPlanVersion) {
    return InvalidArgumentError(
        fmt::format("{}: version {} is not supported (this scanplan reads version {})", source,
                    version, kViewPlanVersion));
  }
  ViewPlan plan;
  plan.gsd_m_per_px = top.Number("gsd_m_per_px");
  plan.clearance_m = top.Number("clearance_m");
  if (top.Has("home")) plan.home = top.Vector3("home");
  RETURN_IF_ERROR(top.status());
  if (!(plan.gsd_m_per_px > 0.0)) {
    return InvalidArgumentError(
        fmt::format("{}: gsd_m_per_px = {} must be > 0", source, plan.gsd_m_per_px));
  }
  if (!(plan.clearance_m >= 0.0)) {
    return InvalidArgumentError(
        fmt::format("{}: clearance_m = {} must be >= 0", source, plan.clearance_m));
  }
  if (!top.Has("camera")) return InvalidArgumentError(fmt::format("{}: camera is missing", source));
  ASSIGN_OR_RETURN(plan.camera, CameraFromJson(top.Child("camera"), "camera", source));
  if (!json.contains("views") || !json.at("views").is_array()) {
    return InvalidArgumentError(fmt::format("{}: views must be an array", source));
  }
  const ordered_json& views = json.at("views");
  for (size_t i = 0; i < views.size(); ++i) {
    const std::string path = fmt::format("views[{}]", i);
    FieldReader reader(views[i], path, source);
    PlannedView view{.id = reader.Int("id", -1),
                     .position = reader.Vector3("position"),
                     .look_at = reader.Vector3("look_at"),
                     .yaw_deg = reader.Number("yaw_deg"),
                     .gimbal_pitch_deg = reader.Number("gimbal_pitch_deg"),
                     .cluster = reader.Int("cluster", -1)};
    RETURN_IF_ERROR(reader.status());
    if (view.id != static_cast<int>(i)) {
      return InvalidArgumentError(fmt::format(
          "{}: {}.id = {} must be {} (ids are 0, 1, 2, ... in order)", source, path, view.id, i));
    }
    if (!(view.yaw_deg >= 0.0 && view.yaw_deg < 360.0)) {
      return InvalidArgumentError(
          fmt::format("{}: {}.yaw_deg = {} must be in [0, 360)", source, path, view.yaw_deg));
    }
    if (!(view.gimbal_pitch_deg >= -90.0 && view.gimbal_pitch_deg <= 90.0)) {
      return InvalidArgumentError(fmt::format("{}: {}.gimbal_pitch_deg = {} must be in [-90, 90]",
                                              source, path, view.gimbal_pitch_deg));
    }
    plan.views.push_back(view);
  }
  for (const auto& [key, value] : json.items()) {
    if (!IsOwnKey(key)) plan.report[key] = value;
  }
  return plan;
}

StatusOr<ViewPlan> ReadViewPlan(const std::filesystem::path& path) {
  ASSIGN_OR_RETURN(const std::string text, ReadTextFile(path, "views file"));
  ordered_json json;
  try {
    json = ordered_json::parse(text);
  } catch (const ordered_json::exception& e) {
    return DataLossError(fmt::format("{}: not valid JSON: {}", path.string(), e.what()));
  }
  return ViewPlanFromJson(json, path.string());
}

Status WriteViewPlan(const ViewPlan& plan, const std::filesystem::path& path) {
  return WriteFileAtomically(path, JsonText(ViewPlanToJson(plan), 2) + "\n");
}

}  // namespace scanplan
