#include "scanplan/mission/export.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "scanplan/geometry/geodesy.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/mission/export_geo.h"

namespace scanplan {

namespace {

constexpr std::array<std::pair<ExportFormat, std::string_view>, 6> kFormats = {{
    {ExportFormat::kPlan, "plan"},
    {ExportFormat::kWaypoints, "waypoints"},
    {ExportFormat::kKml, "kml"},
    {ExportFormat::kGeoJson, "geojson"},
    {ExportFormat::kLitchi, "litchi"},
    {ExportFormat::kWpml, "wpml"},
}};

// Drops trailing zeros (and a trailing dot) of fixed-point text, and the
// sign of a zero.
std::string Trim(std::string text) {
  if (text.find('.') != std::string::npos) {
    while (text.back() == '0') text.pop_back();
    if (text.back() == '.') text.pop_back();
  }
  if (text == "-0") text = "0";
  return text;
}

double RoundTo(double value, double scale) {
  const double rounded = std::round(value * scale) / scale;
  return rounded == 0.0 ? 0.0 : rounded;  // no -0
}

}  // namespace

std::string_view ExportFormatName(ExportFormat format) {
  for (const auto& [value, name] : kFormats) {
    if (value == format) return name;
  }
  return "?";
}

StatusOr<ExportFormat> ParseExportFormat(std::string_view name) {
  std::string names;
  for (const auto& [value, known] : kFormats) {
    if (known == name) return value;
    names += (names.empty() ? "" : ", ") + std::string(known);
  }
  return InvalidArgumentError(
      fmt::format("--format {} is not a known format (known: {})", name, names));
}

std::string_view ExportExtension(ExportFormat format) {
  switch (format) {
    case ExportFormat::kPlan:
      return ".plan";
    case ExportFormat::kWaypoints:
      return ".waypoints";
    case ExportFormat::kKml:
      return ".kml";
    case ExportFormat::kGeoJson:
      return ".geojson";
    case ExportFormat::kLitchi:
      return ".csv";
    case ExportFormat::kWpml:
      return ".kmz";
  }
  return "";
}

std::string_view FirmwareName(Firmware firmware) {
  return firmware == Firmware::kPx4 ? "px4" : "ardupilot";
}

StatusOr<Firmware> ParseFirmware(std::string_view name) {
  if (name == "px4") return Firmware::kPx4;
  if (name == "ardupilot") return Firmware::kArduPilot;
  return InvalidArgumentError(
      fmt::format("--firmware {} is not known (known: px4, ardupilot)", name));
}

Status ExportOptions::Check() const {
  const GeodeticPoint point{.latitude_deg = origin.latitude_deg,
                            .longitude_deg = origin.longitude_deg,
                            .height_m = origin.height_amsl_m};
  RETURN_IF_ERROR(CheckGeodeticPoint(point, "--origin"));
  if (!(origin.height_amsl_m >= -500.0 && origin.height_amsl_m <= 9000.0)) {
    return InvalidArgumentError(
        fmt::format("--origin: height above mean sea level {} m is outside [-500, 9000]",
                    origin.height_amsl_m));
  }
  if (!(settle_s >= 0.0 && settle_s <= 60.0)) {
    return InvalidArgumentError(
        fmt::format("ExportOptions::settle_s = {} is outside [0, 60]", settle_s));
  }
  if (!(photo_s >= 0.0 && photo_s <= 60.0)) {
    return InvalidArgumentError(
        fmt::format("ExportOptions::photo_s = {} is outside [0, 60]", photo_s));
  }
  if (!(transit_hold_s >= 0.0 && transit_hold_s <= 60.0)) {
    return InvalidArgumentError(
        fmt::format("ExportOptions::transit_hold_s = {} is outside [0, 60]", transit_hold_s));
  }
  if (!(yaw_rate_dps > 0.0 && yaw_rate_dps <= 90.0)) {
    return InvalidArgumentError(
        fmt::format("ExportOptions::yaw_rate_dps = {} is outside (0, 90]", yaw_rate_dps));
  }
  if (!(gimbal_min_pitch_deg >= -90.0 && gimbal_min_pitch_deg < gimbal_max_pitch_deg &&
        gimbal_max_pitch_deg <= 90.0)) {
    return InvalidArgumentError(fmt::format(
        "ExportOptions: gimbal pitch range [{}, {}] must lie in [-90, 90] and not be empty",
        gimbal_min_pitch_deg, gimbal_max_pitch_deg));
  }
  if (litchi_max_waypoints < 2 || litchi_max_waypoints > 99) {
    return InvalidArgumentError(fmt::format(
        "ExportOptions::litchi_max_waypoints = {} is outside [2, 99]", litchi_max_waypoints));
  }
  return OkStatus();
}

bool IsExportFileName(std::string_view name, std::string_view stem, ExportFormat format) {
  // Mirrors FlightFileName and the Litchi part names below.
  const std::string_view extension = ExportExtension(format);
  if (!name.starts_with(stem) || !name.ends_with(extension) ||
      name.size() < stem.size() + extension.size()) {
    return false;
  }
  std::string_view rest = name.substr(stem.size(), name.size() - stem.size() - extension.size());
  // "-NN" (a flight, at least two digits), then for Litchi "-partP"; each optional.
  const auto take_number = [&rest](std::string_view prefix, size_t min_digits) {
    if (!rest.starts_with(prefix)) return;
    size_t end = prefix.size();
    while (end < rest.size() && rest[end] >= '0' && rest[end] <= '9') ++end;
    if (end - prefix.size() >= min_digits) rest.remove_prefix(end);
  };
  take_number("-", 2);
  if (format == ExportFormat::kLitchi) take_number("-part", 1);
  return rest.empty();
}

namespace export_internal {

std::string Deg9(double degrees) { return Trim(fmt::format("{:.9f}", RoundTo(degrees, 1e9))); }
std::string Metres(double metres) { return Trim(fmt::format("{:.3f}", RoundTo(metres, 1e3))); }
std::string Angle(double degrees) { return Trim(fmt::format("{:.2f}", RoundTo(degrees, 1e2))); }
std::string Seconds(double seconds) { return Trim(fmt::format("{:.3f}", RoundTo(seconds, 1e3))); }
std::string Number(double value) {
  if (value == 0.0) return "0";
  return fmt::format("{}", value);
}
double Round9(double degrees) { return RoundTo(degrees, 1e9); }
double RoundMm(double metres) { return RoundTo(metres, 1e3); }
double RoundAngle(double degrees) { return RoundTo(degrees, 1e2); }

double SignedYaw(double yaw_deg) { return yaw_deg > 180.0 ? yaw_deg - 360.0 : yaw_deg; }

std::string FlightFileName(std::string_view stem, size_t flight, size_t num_flights,
                           std::string_view extension) {
  if (num_flights <= 1) return fmt::format("{}{}", stem, extension);
  return fmt::format("{}-{:02}{}", stem, flight + 1, extension);
}

std::string ProvenanceComment(const nlohmann::ordered_json& provenance) {
  std::string text = JsonText(provenance);
  // "--" may not appear inside an XML comment; JSON text only has it inside
  // strings ("--format"), where "-\u002d" means the same.
  for (size_t at = text.find("--"); at != std::string::npos; at = text.find("--", at)) {
    text.replace(at + 1, 1, "\\u002d");
  }
  if (!text.empty() && text.back() == '-') text += ' ';
  return text;
}

std::string XmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace {

double HeadingDeg(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double fallback) {
  const Eigen::Vector2d d = (to - from).head<2>();
  if (d.norm() < 1e-6) return fallback;
  double heading = std::atan2(d.x(), d.y()) * 180.0 / M_PI;
  if (heading < 0.0) heading += 360.0;
  return heading >= 360.0 ? 0.0 : heading;
}

}  // namespace

StatusOr<GeoMission> ToGeo(const Mission& mission, const ExportOptions& options) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(mission.Validate());
  if (mission.NumWaypoints() == 0) {
    return InvalidArgumentError("the mission has no waypoints: there is nothing to export");
  }
  const ExportOrigin& o = options.origin;
  ASSIGN_OR_RETURN(const double origin_ellipsoid_m,
                   EllipsoidalFromAmslM(o.latitude_deg, o.longitude_deg, o.height_amsl_m));
  const GeodeticPoint origin{.latitude_deg = o.latitude_deg,
                             .longitude_deg = o.longitude_deg,
                             .height_m = origin_ellipsoid_m};
  if (mission.origin) {
    const GeodeticPoint& own = *mission.origin;
    if (std::abs(own.latitude_deg - origin.latitude_deg) > 1e-9 ||
        std::abs(own.longitude_deg - origin.longitude_deg) > 1e-9 ||
        std::abs(own.height_m - origin.height_m) > 1e-3) {
      return InvalidArgumentError(fmt::format(
          "the mission's own origin (lat {}, lon {}, ellipsoidal height {} m) differs from "
          "--origin (lat {}, lon {}, {} m AMSL = {} m ellipsoidal); export with the mission's "
          "origin",
          own.latitude_deg, own.longitude_deg, own.height_m, o.latitude_deg, o.longitude_deg,
          o.height_amsl_m, origin_ellipsoid_m));
    }
  }
  ASSIGN_OR_RETURN(const EnuFrame frame, EnuFrame::Create(origin));

  GeoMission geo;
  geo.mission = &mission;
  geo.origin = o;
  double takeoff_ellipsoid_m = 0.0;
  auto to_geo = [&](const Eigen::Vector3d& enu) -> StatusOr<GeoPoint> {
    const GeodeticPoint p = frame.GeodeticFromEnu(enu);
    ASSIGN_OR_RETURN(const double amsl,
                     AmslFromEllipsoidalM(p.latitude_deg, p.longitude_deg, p.height_m));
    return GeoPoint{.latitude_deg = p.latitude_deg,
                    .longitude_deg = p.longitude_deg,
                    .height_ellipsoid_m = p.height_m,
                    .height_amsl_m = amsl,
                    .height_rel_m = p.height_m - takeoff_ellipsoid_m};
  };
  ASSIGN_OR_RETURN(geo.takeoff, to_geo(mission.TakeoffInEnu()));
  takeoff_ellipsoid_m = geo.takeoff.height_ellipsoid_m;
  geo.takeoff.height_rel_m = 0.0;
  ASSIGN_OR_RETURN(geo.home, to_geo(mission.home_in_enu));

  for (size_t f = 0; f < mission.flights.size(); ++f) {
    const Flight& flight = mission.flights[f];
    if (flight.waypoints.empty()) {
      return InvalidArgumentError(fmt::format("flight {} has no waypoints", f + 1));
    }
    GeoFlight geo_flight;
    Eigen::Vector3d previous = mission.home_in_enu;
    double heading = flight.waypoints.empty() ? 0.0 : flight.waypoints.front().yaw_deg;
    for (size_t w = 0; w < flight.waypoints.size(); ++w) {
      const Waypoint& waypoint = flight.waypoints[w];
      if (waypoint.capture && (waypoint.gimbal_pitch_deg < options.gimbal_min_pitch_deg ||
                               waypoint.gimbal_pitch_deg > options.gimbal_max_pitch_deg)) {
        return InvalidArgumentError(fmt::format(
            "flight {} waypoint {}: gimbal pitch {} deg is outside the gimbal's range [{}, {}]",
            f + 1, w, waypoint.gimbal_pitch_deg, options.gimbal_min_pitch_deg,
            options.gimbal_max_pitch_deg));
      }
      GeoWaypoint geo_waypoint;
      geo_waypoint.waypoint = &waypoint;
      ASSIGN_OR_RETURN(geo_waypoint.point, to_geo(waypoint.position_in_enu));
      if (waypoint.look_at_in_enu) {
        ASSIGN_OR_RETURN(geo_waypoint.look_at, to_geo(*waypoint.look_at_in_enu));
      }
      heading = HeadingDeg(previous, waypoint.position_in_enu, heading);
      geo_waypoint.arrival_heading_deg = heading;
      previous = waypoint.position_in_enu;
      geo_flight.waypoints.push_back(std::move(geo_waypoint));
    }
    geo.flights.push_back(std::move(geo_flight));
  }
  return geo;
}

}  // namespace export_internal

StatusOr<ExportResult> ExportMission(const Mission& mission, std::string_view stem,
                                     const ExportOptions& options) {
  if (stem.empty()) return InvalidArgumentError("the export's file name stem is empty");
  ASSIGN_OR_RETURN(const export_internal::GeoMission geo, export_internal::ToGeo(mission, options));
  switch (options.format) {
    case ExportFormat::kPlan:
    case ExportFormat::kWaypoints:
      return export_internal::ExportMavlink(geo, stem, options);
    case ExportFormat::kKml:
      return export_internal::ExportKml(geo, stem, options);
    case ExportFormat::kGeoJson:
      return export_internal::ExportGeoJson(geo, stem, options);
    case ExportFormat::kLitchi:
      return export_internal::ExportLitchi(geo, stem, options);
    case ExportFormat::kWpml:
      return export_internal::ExportWpml(geo, stem, options);
  }
  return InternalError("unknown export format");
}

}  // namespace scanplan
