#include "scanplan/pipeline/scan_options.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <numbers>
#include <system_error>
#include <utility>

#include "scanplan/io/json_fields.h"
#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr std::string_view kScanFormat = "scanplan-scan";
constexpr int kScanVersion = 2;

constexpr std::array<std::pair<ScanMethod, std::string_view>, 2> kMethods = {
    {{ScanMethod::kDefault, "default"}, {ScanMethod::kThesis, "thesis"}}};
constexpr std::array<std::pair<StopReason, std::string_view>, 4> kStopReasons = {
    {{StopReason::kMaxIterations, "max iterations"},
     {StopReason::kTargetCoverage, "target coverage met"},
     {StopReason::kCoverageStalled, "coverage stopped improving"},
     {StopReason::kNoViews, "no views"}}};

template <typename Enum, size_t N>
std::string_view NameOf(const std::array<std::pair<Enum, std::string_view>, N>& names, Enum value) {
  for (const auto& [e, name] : names) {
    if (e == value) return name;
  }
  return "?";
}

template <typename Enum, size_t N>
StatusOr<Enum> Parse(const std::array<std::pair<Enum, std::string_view>, N>& names,
                     std::string_view text, std::string_view what) {
  std::string all;
  for (const auto& [e, name] : names) {
    if (name == text) return e;
    all += fmt::format("{}\"{}\"", all.empty() ? "" : ", ", name);
  }
  return InvalidArgumentError(fmt::format("unknown {} \"{}\": one of {}", what, text, all));
}

// The options a resumed run may change: they decide when to stop and what
// to compare, not what any step computes.
constexpr std::array<std::string_view, 7> kMayChangeOnResume = {
    "max_iterations", "target_coverage", "min_coverage_gain", "baseline_qgc",
    "baseline_recon", "compare_thesis",  "write_report"};

ordered_json ReconJson(const ReconOptions& recon) {
  return ordered_json{
      {"max_image_size", recon.max_image_size},
      {"max_num_features", recon.max_num_features},
      {"mode", static_cast<int>(recon.mode)},
      {"matching", static_cast<int>(recon.matching)},
      {"min_registered_fraction", recon.min_registered_fraction},
      {"matcher", recon.guided_matching
                      ? ordered_json{{"guided",
                                      {{"max_epipolar_px", recon.guided.max_epipolar_px},
                                       {"max_depth_m", recon.guided.max_depth_m},
                                       {"max_ratio", recon.guided.max_ratio},
                                       {"max_distance", recon.guided.max_distance},
                                       {"cross_check", recon.guided.cross_check}}}}
                      : ordered_json("colmap")}};
}

Status ReadRecon(const ordered_json& json, const std::string& path, std::string_view source,
                 ReconOptions* recon) {
  FieldReader r(json, path, source);
  r.RejectUnknown({"max_image_size", "max_num_features", "mode", "matching",
                   "min_registered_fraction", "matcher"});
  for (const char* key : {"max_image_size", "max_num_features", "mode", "matching", "matcher"}) {
    if (!r.Has(key)) r.Fail(r.Path(key), "is missing");
  }
  recon->max_image_size = r.Int("max_image_size", 0);
  recon->max_num_features = r.Int("max_num_features", 0);
  const int mode = r.Int("mode", 0);
  const int matching = r.Int("matching", 0);
  if (mode < 0 || mode > static_cast<int>(ReconMode::kSfm)) {
    r.Fail(r.Path("mode"), "must be 0 (known poses) or 1 (structure from motion)");
  }
  if (matching < 0 || matching > static_cast<int>(MatchingMode::kExhaustive)) {
    r.Fail(r.Path("matching"), "must be 0 (auto), 1 (pairs) or 2 (exhaustive)");
  }
  recon->mode = static_cast<ReconMode>(mode);
  recon->matching = static_cast<MatchingMode>(matching);
  recon->min_registered_fraction = r.Number("min_registered_fraction");
  RETURN_IF_ERROR(r.status());
  const ordered_json& matcher = json.at("matcher");
  if (matcher == "colmap") {
    recon->guided_matching = false;
    return OkStatus();
  }
  FieldReader m(matcher, r.Path("matcher"), source);
  m.RejectUnknown({"guided"});
  if (!m.Has("guided")) m.Fail(m.Path("guided"), "is missing (or the matcher is \"colmap\")");
  RETURN_IF_ERROR(m.status());
  FieldReader g(matcher.at("guided"), m.Path("guided"), source);
  g.RejectUnknown({"max_epipolar_px", "max_depth_m", "max_ratio", "max_distance", "cross_check"});
  recon->guided_matching = true;
  recon->guided.max_epipolar_px = g.Number("max_epipolar_px");
  recon->guided.max_depth_m = g.Number("max_depth_m");
  recon->guided.max_ratio = g.Number("max_ratio");
  recon->guided.max_distance = g.Number("max_distance");
  if (!g.Has("cross_check")) g.Fail(g.Path("cross_check"), "is missing");
  recon->guided.cross_check = g.Bool("cross_check", true);
  return g.status();
}

}  // namespace

std::string_view ScanMethodName(ScanMethod method) { return NameOf(kMethods, method); }
StatusOr<ScanMethod> ParseScanMethod(std::string_view text) {
  return Parse(kMethods, text, "scan method");
}
std::string_view StopReasonName(StopReason reason) { return NameOf(kStopReasons, reason); }
StatusOr<StopReason> ParseStopReason(std::string_view text) {
  return Parse(kStopReasons, text, "stop reason");
}

Camera DefaultScanCamera() {
  return Camera::FromHorizontalFov(640, 480, 60.0 * std::numbers::pi / 180.0);
}

SurveyOptions DefaultScanSurvey() {
  SurveyOptions survey;
  survey.altitude_m = 40.0;
  survey.front_overlap = 0.75;
  survey.side_overlap = 0.6;
  survey.margin_footprints = 0.25;
  survey.oblique = true;
  return survey;
}

double ScanOptions::SurveyHeightM() const {
  return survey.ground_height_m + (survey.altitude_m
                                       ? *survey.altitude_m
                                       : camera.DistanceForGsd(survey.gsd_m_per_px.value_or(1.0)));
}

Eigen::Vector3d ScanOptions::Hover() const {
  return home + Eigen::Vector3d(0, 0, clearance_m + 1.0);
}

Status ScanOptions::Check() const {
  if (scene.empty()) return InvalidArgumentError("ScanOptions::scene is empty: name a scene mesh");
  RETURN_IF_ERROR(camera.Validate().WithContext("ScanOptions::camera"));
  RETURN_IF_ERROR(survey.Check());
  if (!home.allFinite()) {
    return InvalidArgumentError(fmt::format("ScanOptions::home = ({}, {}, {}) must be finite",
                                            home.x(), home.y(), home.z()));
  }
  auto in = [](double value, double low, double high) {
    return value >= low && value <= high && std::isfinite(value);
  };
  if (!(target_gsd_m_per_px > 0.0) || !std::isfinite(target_gsd_m_per_px)) {
    return InvalidArgumentError(
        fmt::format("ScanOptions::target_gsd_m_per_px = {} must be > 0 (metres per pixel)",
                    target_gsd_m_per_px));
  }
  if (!(clearance_m > 0.0) || !std::isfinite(clearance_m)) {
    return InvalidArgumentError(
        fmt::format("ScanOptions::clearance_m = {} must be > 0 (metres)", clearance_m));
  }
  if (!in(min_view_gain, 0.0, 1000.0)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::min_view_gain = {} must be in [0, 1000] (a fraction of one photo's "
        "footprint per service time)",
        min_view_gain));
  }
  if (!in(hypothesis_weight, 0.0, 10.0)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::hypothesis_weight = {} must be in [0, 10] (0 = off)", hypothesis_weight));
  }
  if (!(practical_angle_deg > 0.0 && practical_angle_deg < 90.0)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::practical_angle_deg = {} must be in (0, 90) degrees", practical_angle_deg));
  }
  if (!(wide_angle_deg > 0.0 && wide_angle_deg < 90.0)) {
    return InvalidArgumentError(
        fmt::format("ScanOptions::wide_angle_deg = {} must be in (0, 90) degrees", wide_angle_deg));
  }
  if (!(point_margin_m >= 0.0) || !std::isfinite(point_margin_m)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::point_margin_m = {} must be >= 0 and finite (metres)", point_margin_m));
  }
  if (!(edge_extension_m >= 0.0) || !std::isfinite(edge_extension_m)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::edge_extension_m = {} must be >= 0 and finite (metres)", edge_extension_m));
  }
  if (!(point_rise_m >= 0.0) || !std::isfinite(point_rise_m)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::point_rise_m = {} must be >= 0 and finite (metres)", point_rise_m));
  }
  if (max_iterations < 0 || max_iterations > 100) {
    return InvalidArgumentError(
        fmt::format("ScanOptions::max_iterations = {} must be in [0, 100]", max_iterations));
  }
  if (!(max_flight_time_s > 0.0) || !std::isfinite(max_flight_time_s)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::max_flight_time_s = {} must be > 0 (seconds)", max_flight_time_s));
  }
  if (!(target_coverage > 0.0 && target_coverage <= 1.0)) {
    return InvalidArgumentError(
        fmt::format("ScanOptions::target_coverage = {} must be in (0, 1]", target_coverage));
  }
  if (!(min_coverage_gain >= 0.0 && min_coverage_gain < 1.0)) {
    return InvalidArgumentError(
        fmt::format("ScanOptions::min_coverage_gain = {} must be in [0, 1)", min_coverage_gain));
  }
  if (!(coverage_spacing_m > 0.0) || !std::isfinite(coverage_spacing_m)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::coverage_spacing_m = {} must be > 0 (metres)", coverage_spacing_m));
  }
  RETURN_IF_ERROR(free_space.Check().WithContext("ScanOptions::free_space"));
  return recon.Check().WithContext("ScanOptions::recon");
}

ordered_json ScanOptionsToJson(const ScanOptions& o) {
  std::error_code error;
  const uintmax_t scene_bytes = fs::file_size(o.scene, error);
  ordered_json roi = ordered_json::array();
  for (const Eigen::Vector2d& v : o.roi.vertices) roi.push_back({v.x(), v.y()});
  return ordered_json{
      {"format", kScanFormat},
      {"version", kScanVersion},
      {"scene", fs::absolute(o.scene).lexically_normal().string()},
      {"scene_bytes", error ? 0 : scene_bytes},
      {"roi", roi},
      {"home", Vec3Json(o.home)},
      {"camera", CameraToJson(o.camera)},
      {"survey", SurveyOptionsJson(o.survey)},
      {"target_gsd_m_per_px", o.target_gsd_m_per_px},
      {"clearance_m", o.clearance_m},
      {"point_margin_m", o.point_margin_m},
      {"edge_extension_m", o.edge_extension_m},
      {"point_rise_m", o.point_rise_m},
      {"max_iterations", o.max_iterations},
      {"method", ScanMethodName(o.method)},
      {"uncovered_targets", o.uncovered_targets},
      {"practical_angle_deg", o.practical_angle_deg},
      {"wide_angle_deg", o.wide_angle_deg},
      {"min_view_gain", o.min_view_gain},
      {"hypothesis_weight", o.hypothesis_weight},
      {"max_flight_time_s", o.max_flight_time_s},
      {"target_coverage", o.target_coverage},
      {"min_coverage_gain", o.min_coverage_gain},
      {"coverage_spacing_m", o.coverage_spacing_m},
      {"free_space",
       {{"resolution_m", o.free_space.resolution_m},
        {"stop_short_m", o.free_space.stop_short_m},
        {"closing_cells", o.free_space.closing_cells},
        {"erosion_cells", o.free_space.erosion_cells}}},
      {"recon", ReconJson(o.recon)},
      {"baseline_qgc", o.baseline_qgc},
      {"baseline_recon", o.baseline_recon},
      {"compare_thesis", o.compare_thesis},
      {"write_report", o.write_report},
      {"seed", o.seed},
  };
}

StatusOr<ScanOptions> ScanOptionsFromJson(const ordered_json& json, std::string_view source) {
  FieldReader r(json, "", source);
  RETURN_IF_ERROR(r.status());
  if (r.String("format", "") != kScanFormat) {
    return InvalidArgumentError(fmt::format(
        "{}: not a scan work folder's scan.json (format must be \"{}\")", source, kScanFormat));
  }
  if (const int version = r.Int("version", 0); version != kScanVersion) {
    return InvalidArgumentError(fmt::format(
        "{}: version {} is not this scanplan's scan.json (version {}); a folder started by "
        "another version cannot be resumed: use another --out",
        source, version, kScanVersion));
  }
  r.RejectUnknown({"format",
                   "version",
                   "scene",
                   "scene_bytes",
                   "roi",
                   "home",
                   "camera",
                   "survey",
                   "target_gsd_m_per_px",
                   "clearance_m",
                   "point_margin_m",
                   "edge_extension_m",
                   "point_rise_m",
                   "max_iterations",
                   "method",
                   "uncovered_targets",
                   "practical_angle_deg",
                   "wide_angle_deg",
                   "min_view_gain",
                   "hypothesis_weight",
                   "max_flight_time_s",
                   "target_coverage",
                   "min_coverage_gain",
                   "coverage_spacing_m",
                   "free_space",
                   "recon",
                   "baseline_qgc",
                   "baseline_recon",
                   "compare_thesis",
                   "write_report",
                   "seed"});
  for (const char* key :
       {"scene", "roi", "camera", "survey", "method", "free_space", "recon", "max_iterations",
        "uncovered_targets", "baseline_qgc", "baseline_recon", "compare_thesis", "write_report"}) {
    if (!r.Has(key)) r.Fail(r.Path(key), "is missing");
  }
  RETURN_IF_ERROR(r.status());
  ScanOptions o;
  o.scene = r.String("scene", "");
  o.roi.vertices.clear();
  const ordered_json& roi = json.at("roi");
  if (!roi.is_array()) r.Fail("roi", "must be an array of [x, y]");
  for (size_t i = 0; roi.is_array() && i < roi.size(); ++i) {
    if (!roi[i].is_array() || roi[i].size() != 2 || !roi[i][0].is_number() ||
        !roi[i][1].is_number()) {
      r.Fail(fmt::format("roi[{}]", i), "must be [x, y]");
      break;
    }
    o.roi.vertices.emplace_back(roi[i][0].get<double>(), roi[i][1].get<double>());
  }
  o.home = r.Vector3("home");
  RETURN_IF_ERROR(r.status());
  ASSIGN_OR_RETURN(o.camera, CameraFromJson(json.at("camera"), "camera", source));
  ASSIGN_OR_RETURN(o.survey, SurveyOptionsFromJson(json.at("survey"), "survey", source));
  o.target_gsd_m_per_px = r.Number("target_gsd_m_per_px");
  o.clearance_m = r.Number("clearance_m");
  o.point_margin_m = r.Number("point_margin_m");
  o.edge_extension_m = r.Number("edge_extension_m");
  o.point_rise_m = r.Number("point_rise_m");
  o.max_iterations = r.Int("max_iterations", 0);
  const std::string method = r.String("method", "");
  o.uncovered_targets = r.Bool("uncovered_targets", false);
  o.practical_angle_deg = r.Number("practical_angle_deg");
  o.wide_angle_deg = r.Number("wide_angle_deg");
  o.min_view_gain = r.Number("min_view_gain");
  o.hypothesis_weight = r.Number("hypothesis_weight");
  o.max_flight_time_s = r.Number("max_flight_time_s");
  o.target_coverage = r.Number("target_coverage");
  o.min_coverage_gain = r.Number("min_coverage_gain");
  o.coverage_spacing_m = r.Number("coverage_spacing_m");
  o.baseline_qgc = r.Bool("baseline_qgc", false);
  o.baseline_recon = r.Bool("baseline_recon", false);
  o.compare_thesis = r.Bool("compare_thesis", false);
  o.write_report = r.Bool("write_report", true);
  o.seed = r.UInt64("seed");
  RETURN_IF_ERROR(r.status());
  StatusOr<ScanMethod> parsed = ParseScanMethod(method);
  if (!parsed.ok()) return parsed.status().WithContext(fmt::format("{}: method", source));
  o.method = *parsed;
  FieldReader f(json.at("free_space"), "free_space", source);
  f.RejectUnknown({"resolution_m", "stop_short_m", "closing_cells", "erosion_cells"});
  for (const char* key : {"closing_cells", "erosion_cells"}) {
    if (!f.Has(key)) f.Fail(f.Path(key), "is missing");
  }
  o.free_space.resolution_m = f.Number("resolution_m");
  o.free_space.stop_short_m = f.Number("stop_short_m");
  o.free_space.closing_cells = f.Int("closing_cells", 0);
  o.free_space.erosion_cells = f.Int("erosion_cells", 0);
  RETURN_IF_ERROR(f.status());
  RETURN_IF_ERROR(ReadRecon(json.at("recon"), "recon", source, &o.recon));
  RETURN_IF_ERROR(o.Check().WithContext(source));
  return o;
}

StatusOr<ScanOptions> ReadScanOptions(const fs::path& work_dir) {
  const fs::path path = work_dir / "scan.json";
  if (!fs::exists(path)) {
    return NotFoundError(fmt::format("{}: no such file: not a scan work folder", path.string()));
  }
  ASSIGN_OR_RETURN(const std::string text, ReadTextFile(path, "scan work folder's scan.json"));
  ordered_json json;
  try {
    json = ordered_json::parse(text);
  } catch (const ordered_json::exception& e) {
    return DataLossError(fmt::format("{}: not valid JSON: {}", path.string(), e.what()));
  }
  return ScanOptionsFromJson(json, path.string());
}

Status CheckResumable(const ScanOptions& started, const ScanOptions& now, const fs::path& path) {
  const ordered_json theirs = ScanOptionsToJson(started);
  const ordered_json mine = ScanOptionsToJson(now);
  for (const auto& [key, value] : mine.items()) {
    if (std::find(kMayChangeOnResume.begin(), kMayChangeOnResume.end(), key) !=
        kMayChangeOnResume.end()) {
      continue;
    }
    if (!theirs.contains(key) || theirs.at(key) != value) {
      return FailedPreconditionError(fmt::format(
          "{}: this work folder was started with {} = {}, not {}; refusing to mix two scans "
          "(use another --out, or the same options)",
          path.string(), key, theirs.contains(key) ? JsonText(theirs.at(key)) : "nothing",
          JsonText(value)));
    }
  }
  return OkStatus();
}

CoverageOptions ScanCoverageOptions(const ScanOptions& options) {
  return CoverageOptions{.target_gsd_m_per_px = options.target_gsd_m_per_px,
                         .sampling = {.density_per_m2 = 1.0 / (options.coverage_spacing_m *
                                                               options.coverage_spacing_m),
                                      .seed = options.seed},
                         .clearance_m = options.clearance_m};
}

}  // namespace scanplan
