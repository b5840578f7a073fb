#include "cli_parse.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <vector>

#include "scanplan/io/json_fields.h"
#include "scanplan/util/file_util.h"

namespace scanplan::cli {
namespace {

std::string_view Trim(std::string_view text) {
  const size_t begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string_view::npos) return {};
  const size_t end = text.find_last_not_of(" \t\r\n");
  return text.substr(begin, end - begin + 1);
}

std::vector<std::string_view> Split(std::string_view text, char separator) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  while (true) {
    const size_t end = text.find(separator, start);
    parts.push_back(text.substr(start, end == std::string_view::npos ? end : end - start));
    if (end == std::string_view::npos) return parts;
    start = end + 1;
  }
}

// Tokens separated by spaces, tabs or commas.
std::vector<std::string_view> Tokens(std::string_view text) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < text.size()) {
    const size_t begin = text.find_first_not_of(" \t\r,", i);
    if (begin == std::string_view::npos) break;
    const size_t end = text.find_first_of(" \t\r,", begin);
    tokens.push_back(text.substr(begin, end == std::string_view::npos ? end : end - begin));
    i = end == std::string_view::npos ? text.size() : end;
  }
  return tokens;
}

std::optional<double> ToNumber(std::string_view text) {
  text = Trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return std::nullopt;
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

// Exactly two numbers: a vertex x, y.
std::optional<Eigen::Vector2d> ToPoint(const std::vector<std::string_view>& parts) {
  if (parts.size() != 2) return std::nullopt;
  const std::optional<double> x = ToNumber(parts[0]), y = ToNumber(parts[1]);
  if (!x || !y) return std::nullopt;
  return Eigen::Vector2d(*x, *y);
}

std::optional<int> ToInt(std::string_view text) {
  text = Trim(text);
  int value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

// Drops a closing vertex that repeats the first, then validates.
StatusOr<Polygon2d> FinishRoi(Polygon2d roi, std::string_view option, std::string_view source) {
  if (roi.size() >= 2 && roi.vertices.front() == roi.vertices.back()) roi.vertices.pop_back();
  if (Status status = ValidateRoi(roi); !status.ok()) {
    return InvalidArgumentError(fmt::format("{}: {}{}", option, source, status.message()));
  }
  return roi;
}

StatusOr<Polygon2d> RoiFromText(std::string_view text, std::string_view option,
                                const std::string& file) {
  Polygon2d roi;
  int line_number = 0;
  for (std::string_view line : Split(text, '\n')) {
    ++line_number;
    line = Trim(line);
    if (line.empty() || line.front() == '#') continue;
    const std::optional<Eigen::Vector2d> vertex = ToPoint(Tokens(line));
    if (!vertex) {
      return InvalidArgumentError(
          fmt::format("{}: {}:{}: '{}' is not two numbers (one vertex \"x y\" or \"x,y\" per line)",
                      option, file, line_number, line));
    }
    roi.vertices.push_back(*vertex);
  }
  return FinishRoi(std::move(roi), option, file + ": ");
}

// j[key], or null when j is not an object or lacks the key: nlohmann's
// const operator[] on a missing key is undefined behaviour (the fuzzer found
// a Polygon without "coordinates").
const nlohmann::json& Member(const nlohmann::json& j, const char* key) {
  static const nlohmann::json kNull;
  if (!j.is_object()) return kNull;
  const auto it = j.find(key);
  return it == j.end() ? kNull : *it;
}

StatusOr<Polygon2d> RoiFromGeoJson(std::string_view text, std::string_view option,
                                   const std::string& file) {
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    return InvalidArgumentError(fmt::format("{}: {}: broken GeoJSON: {}", option, file, e.what()));
  }
  auto fail = [&](const std::string& path, const std::string& what) {
    return InvalidArgumentError(
        fmt::format("{}: {}: {} {} (expected a GeoJSON Polygon in local ENU metres)", option, file,
                    path, what));
  };
  const nlohmann::json* geometry = &json;
  std::string path = "(top level)";
  auto type_of = [](const nlohmann::json& j) {
    const nlohmann::json& type = Member(j, "type");
    return type.is_string() ? type.get<std::string>() : std::string();
  };
  if (type_of(*geometry) == "FeatureCollection") {
    const nlohmann::json& features = Member(*geometry, "features");
    if (!features.is_array() || features.size() != 1) {
      return fail("features", "must hold exactly one Feature");
    }
    geometry = &features[0];
    path = "features[0]";
  }
  if (type_of(*geometry) == "Feature") {
    if (!geometry->contains("geometry")) return fail(path, "has no geometry");
    geometry = &Member(*geometry, "geometry");
    path += ".geometry";
  }
  if (type_of(*geometry) != "Polygon") {
    return fail(path, fmt::format("has type '{}', not Polygon", type_of(*geometry)));
  }
  const nlohmann::json& rings = Member(*geometry, "coordinates");
  if (!rings.is_array() || rings.empty() || !rings[0].is_array()) {
    return fail(path + ".coordinates", "must be an array of rings");
  }
  if (rings.size() > 1) {
    return fail(path + ".coordinates",
                fmt::format("has {} rings; holes are not supported in an ROI", rings.size()));
  }
  Polygon2d roi;
  for (size_t i = 0; i < rings[0].size(); ++i) {
    const nlohmann::json& p = rings[0][i];
    if (!p.is_array() || p.size() < 2 || p.size() > 3 || !p[0].is_number() || !p[1].is_number()) {
      return fail(fmt::format("{}.coordinates[0][{}]", path, i),
                  fmt::format("= {} is not [x, y]", JsonText(p)));
    }
    roi.vertices.emplace_back(p[0].get<double>(), p[1].get<double>());
  }
  return FinishRoi(std::move(roi), option, file + ": ");
}

struct Preset {
  const char* name;
  CameraModelId model;
  int width;
  int height;
  double focal_px;
};

// See cli_parse.h for where the numbers come from.
std::vector<Preset> Presets() {
  const double fov60 = 60.0 * std::numbers::pi / 180.0;
  return {
      {"sim640", CameraModelId::kPinhole, 640, 480, 320.0 / std::tan(0.5 * fov60)},
      {"sim1000", CameraModelId::kPinhole, 1000, 1000, 500.0 / std::tan(0.5 * fov60)},
      {"phantom3", CameraModelId::kPinhole, 4000, 2250, 3.61 / 6.17 * 4000.0},
      {"mavic3", CameraModelId::kPinhole, 5280, 3956, 12.29 / 17.3 * 5280.0},
  };
}

}  // namespace

StatusOr<double> ParseNumber(std::string_view text, std::string_view option) {
  if (const std::optional<double> value = ToNumber(text)) return *value;
  return InvalidArgumentError(fmt::format("{}: '{}' is not a finite number", option, text));
}

Status CheckGsdKeepsClearance(const Camera& camera, double gsd_m_per_px, double clearance_m) {
  constexpr double kFarthestFactor = 1.2;  // PlanViewsOptions::distance_factors
  const double distance_m = camera.DistanceForGsd(gsd_m_per_px * kFarthestFactor);
  if (distance_m < clearance_m) {
    return InvalidArgumentError(fmt::format(
        "--gsd {} puts the views {:.2f} m from the surface with this camera, closer than "
        "--clearance {} m: the finest GSD that keeps the clearance is {:.4g} m/px",
        gsd_m_per_px, distance_m, clearance_m,
        camera.GsdAtDistance(clearance_m) / kFarthestFactor));
  }
  return OkStatus();
}

StatusOr<std::pair<double, double>> ParseRange(std::string_view text, std::string_view option) {
  const size_t comma = text.find(',');
  if (comma == std::string_view::npos || text.find(',', comma + 1) != std::string_view::npos) {
    return InvalidArgumentError(
        fmt::format("{}: '{}' must be MIN,MAX (two numbers)", option, text));
  }
  ASSIGN_OR_RETURN(const double low, ParseNumber(text.substr(0, comma), option));
  ASSIGN_OR_RETURN(const double high, ParseNumber(text.substr(comma + 1), option));
  if (!(low <= high)) {
    return InvalidArgumentError(
        fmt::format("{}: '{}' has MIN {} above MAX {}", option, text, low, high));
  }
  return std::pair<double, double>(low, high);
}

StatusOr<Eigen::Vector3d> ParseVector3(std::string_view text, std::string_view option) {
  const std::vector<std::string_view> parts = Split(text, ',');
  Eigen::Vector3d v;
  bool ok = parts.size() == 3;
  for (int i = 0; ok && i < 3; ++i) {
    const std::optional<double> value = ToNumber(parts[i]);
    ok = value.has_value();
    if (ok) v[i] = *value;
  }
  if (!ok) {
    return InvalidArgumentError(
        fmt::format("{}: '{}' is not three numbers x,y,z (e.g. 0,0,1.5)", option, text));
  }
  return v;
}

StatusOr<Polygon2d> ParseRoi(std::string_view text, std::string_view option) {
  text = Trim(text);
  if (text.empty()) {
    return InvalidArgumentError(fmt::format(
        "{}: is empty; give \"x1,y1;x2,y2;...\", \"rect:xmin,ymin,xmax,ymax\" or \"@FILE\"",
        option));
  }
  if (text.front() == '@') {
    const std::string file(Trim(text.substr(1)));
    auto content = ReadTextFile(file, "ROI");
    if (!content.ok()) return content.status().WithContext(option);
    const std::string_view body = Trim(*content);
    if (!body.empty() && body.front() == '{') return RoiFromGeoJson(body, option, file);
    return RoiFromText(body, option, file);
  }
  if (text.starts_with("rect:")) {
    const std::vector<std::string_view> parts = Split(text.substr(5), ',');
    std::vector<double> values;
    for (std::string_view part : parts) {
      if (const std::optional<double> value = ToNumber(part)) values.push_back(*value);
    }
    if (parts.size() != 4 || values.size() != 4) {
      return InvalidArgumentError(
          fmt::format("{}: '{}' is not rect:xmin,ymin,xmax,ymax (four numbers)", option, text));
    }
    if (!(values[0] < values[2] && values[1] < values[3])) {
      return InvalidArgumentError(fmt::format(
          "{}: '{}' is an empty rectangle; need xmin < xmax and ymin < ymax", option, text));
    }
    return FinishRoi(Polygon2d::Rectangle(values[0], values[1], values[2], values[3]), option, "");
  }
  Polygon2d roi;
  std::vector<std::string_view> vertices = Split(text, ';');
  if (vertices.size() > 1 && Trim(vertices.back()).empty()) vertices.pop_back();  // "...;"
  for (size_t i = 0; i < vertices.size(); ++i) {
    const std::optional<Eigen::Vector2d> vertex = ToPoint(Split(vertices[i], ','));
    if (!vertex) {
      return InvalidArgumentError(
          fmt::format("{}: vertex {} '{}' is not two numbers (give \"x1,y1;x2,y2;...\" in metres)",
                      option, i, Trim(vertices[i])));
    }
    roi.vertices.push_back(*vertex);
  }
  return FinishRoi(std::move(roi), option, "");
}

StatusOr<Camera> ParseCamera(std::string_view text, std::string_view option) {
  text = Trim(text);
  if (text.find(',') == std::string_view::npos) {
    for (const Preset& preset : Presets()) {
      if (text == preset.name) {
        return Camera::Create(
            preset.model, preset.width, preset.height,
            {preset.focal_px, preset.focal_px, 0.5 * preset.width, 0.5 * preset.height});
      }
    }
    return InvalidArgumentError(
        fmt::format("{}: '{}' is neither a preset ({}) nor MODEL,W,H,p1,p2,... (e.g. "
                    "PINHOLE,640,480,554.3,554.3,320,240)",
                    option, text, CameraPresetNames()));
  }
  const std::vector<std::string_view> parts = Split(text, ',');
  const std::string model_name(Trim(parts[0]));
  const CameraModelId model = CameraModelFromName(model_name);
  if (model == CameraModelId::kInvalid) {
    return InvalidArgumentError(fmt::format(
        "{}: unknown camera model '{}' in '{}'; use SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, "
        "RADIAL or OPENCV",
        option, model_name, text));
  }
  const int num_params = CameraModelNumParams(model);
  if (static_cast<int>(parts.size()) != 3 + num_params) {
    return InvalidArgumentError(fmt::format(
        "{}: '{}' has {} values after the model; {} needs W,H and {} parameters ({})", option, text,
        parts.size() - 1, model_name, num_params, CameraModelParamsInfo(model)));
  }
  const std::optional<int> width = ToInt(parts[1]);
  const std::optional<int> height = ToInt(parts[2]);
  if (!width || !height) {
    return InvalidArgumentError(
        fmt::format("{}: image size '{},{}' in '{}' is not two whole numbers of pixels", option,
                    Trim(parts[1]), Trim(parts[2]), text));
  }
  std::vector<double> params;
  for (size_t i = 3; i < parts.size(); ++i) {
    const std::optional<double> value = ToNumber(parts[i]);
    if (!value) {
      return InvalidArgumentError(fmt::format("{}: parameter {} '{}' in '{}' is not a number",
                                              option, i - 3, Trim(parts[i]), text));
    }
    params.push_back(*value);
  }
  auto camera = Camera::Create(model, *width, *height, std::move(params));
  if (!camera.ok()) return camera.status().WithContext(option);
  return camera;
}

StatusOr<GeodeticPoint> ParseOriginAmsl(std::string_view text, std::string_view option) {
  ASSIGN_OR_RETURN(const Eigen::Vector3d v, ParseVector3(text, option));
  if (!(std::abs(v.x()) <= 90.0) || !(std::abs(v.y()) <= 180.0)) {
    return InvalidArgumentError(fmt::format(
        "{} {}: latitude must be in [-90, 90] and longitude in [-180, 180] degrees", option, text));
  }
  StatusOr<double> ellipsoidal = EllipsoidalFromAmslM(v.x(), v.y(), v.z());
  if (!ellipsoidal.ok()) return ellipsoidal.status().WithContext(std::string(option));
  return GeodeticPoint{.latitude_deg = v.x(), .longitude_deg = v.y(), .height_m = *ellipsoidal};
}

std::string CameraPresetNames() {
  std::string names;
  for (const Preset& preset : Presets()) {
    names += (names.empty() ? "" : ", ") + std::string(preset.name);
  }
  return names;
}

}  // namespace scanplan::cli
