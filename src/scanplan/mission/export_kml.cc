// KML (Google Earth) and GeoJSON (QGIS, GIS) exports, for looking at a
// mission on a map (formats.md section 4). Both hold the whole mission in
// one file:
//   KML: the take-off point, then a Folder per flight with its path (a
//     LineString, AMSL heights, altitudeMode absolute: take-off, home, every
//     waypoint, home, take-off) and a Placemark per photo with a Camera (so
//     a double click in Google Earth shows the drone's view: heading = yaw,
//     tilt = 90 + gimbal pitch), ExtendedData with its numbers and a Point.
//   GeoJSON (RFC 7946): the take-off point, a LineString per flight and a
//     Point per photo; positions [lon, lat, h] with h ELLIPSOIDAL as the RFC
//     says, and each feature's AMSL and take-off-relative heights as
//     properties so nobody misreads the third value.

#include <fmt/format.h>

#include <array>
#include <nlohmann/json.hpp>

#include "scanplan/io/json_fields.h"
#include "scanplan/mission/export_geo.h"

namespace scanplan::export_internal {
namespace {

using nlohmann::ordered_json;

// Line colours per flight, KML's aabbggrr (opaque): yellow, magenta, cyan,
// orange, green, blue, red, white.
constexpr std::array<const char*, 8> kKmlColours = {"ff00ffff", "ffff00ff", "ffffff00", "ff0080ff",
                                                    "ff00ff00", "ffff0000", "ff0000ff", "ffffffff"};

std::string KmlCoordinate(const GeoPoint& p) {
  return fmt::format("{},{},{}", Deg9(p.longitude_deg), Deg9(p.latitude_deg),
                     Metres(p.height_amsl_m));
}

std::string KmlData(std::string_view name, std::string_view value) {
  return fmt::format("<Data name=\"{}\"><value>{}</value></Data>", name, XmlEscape(value));
}

// The flight's path, home to home through the take-off.
std::vector<const GeoPoint*> PathPoints(const GeoMission& geo, const GeoFlight& flight) {
  std::vector<const GeoPoint*> points = {&geo.takeoff, &geo.home};
  for (const GeoWaypoint& w : flight.waypoints) points.push_back(&w.point);
  points.push_back(&geo.home);
  points.push_back(&geo.takeoff);
  return points;
}

size_t NumPhotos(const GeoFlight& flight) {
  size_t n = 0;
  for (const GeoWaypoint& w : flight.waypoints) n += w.waypoint->capture ? 1 : 0;
  return n;
}

}  // namespace

StatusOr<ExportResult> ExportKml(const GeoMission& geo, std::string_view stem,
                                 const ExportOptions& options) {
  std::string kml;
  kml += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  kml += "<!-- scanplan export: " + ProvenanceComment(options.provenance) + " -->\n";
  kml += "<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n";
  kml += fmt::format("  <name>{}</name>\n", XmlEscape(stem));
  kml += fmt::format(
      "  <description>{} flight(s), {} photo(s). Heights are AMSL (EGM96). Made by: "
      "{}</description>\n",
      geo.flights.size(), geo.mission->NumCaptures(), XmlEscape(JsonText(options.provenance)));
  for (size_t f = 0; f < geo.flights.size(); ++f) {
    kml += fmt::format(
        "  <Style id=\"flight{}\"><LineStyle><color>{}</color><width>3</width></LineStyle></"
        "Style>\n",
        f + 1, kKmlColours[f % kKmlColours.size()]);
  }
  kml += "  <Style id=\"photo\"><IconStyle><scale>0.6</scale></IconStyle></Style>\n";
  kml += fmt::format(
      "  <Placemark>\n    <name>Take-off</name>\n    <ExtendedData>{}{}</ExtendedData>\n"
      "    <Point><altitudeMode>absolute</altitudeMode><coordinates>{}</coordinates></Point>\n"
      "  </Placemark>\n",
      KmlData("alt_amsl_m", Metres(geo.takeoff.height_amsl_m)),
      KmlData("height_ellipsoid_m", Metres(geo.takeoff.height_ellipsoid_m)),
      KmlCoordinate(geo.takeoff));
  for (size_t f = 0; f < geo.flights.size(); ++f) {
    const GeoFlight& flight = geo.flights[f];
    kml += fmt::format("  <Folder>\n    <name>Flight {}</name>\n", f + 1);
    kml += fmt::format(
        "    <Placemark>\n      <name>Flight {} path</name>\n      <styleUrl>#flight{}</styleUrl>\n"
        "      <ExtendedData>{}{}</ExtendedData>\n"
        "      <LineString>\n        <altitudeMode>absolute</altitudeMode>\n        <coordinates>",
        f + 1, f + 1, KmlData("flight", std::to_string(f + 1)),
        KmlData("photos", std::to_string(NumPhotos(flight))));
    for (const GeoPoint* p : PathPoints(geo, flight)) {
      kml += "\n          ";
      kml += KmlCoordinate(*p);
    }
    kml += "\n        </coordinates>\n      </LineString>\n    </Placemark>\n";
    int photo = 0;
    for (size_t w = 0; w < flight.waypoints.size(); ++w) {
      const GeoWaypoint& gw = flight.waypoints[w];
      const Waypoint& wp = *gw.waypoint;
      if (!wp.capture) continue;
      ++photo;
      kml += fmt::format("    <Placemark>\n      <name>Photo {}.{}</name>\n", f + 1, photo);
      kml += fmt::format(
          "      <Camera><longitude>{}</longitude><latitude>{}</latitude><altitude>{}</altitude>"
          "<heading>{}</heading><tilt>{}</tilt><roll>0</roll><altitudeMode>absolute</altitudeMode>"
          "</Camera>\n",
          Deg9(gw.point.longitude_deg), Deg9(gw.point.latitude_deg), Metres(gw.point.height_amsl_m),
          Angle(wp.yaw_deg), Angle(90.0 + wp.gimbal_pitch_deg));
      kml += "      <styleUrl>#photo</styleUrl>\n";
      kml += "      <ExtendedData>" + KmlData("flight", std::to_string(f + 1)) +
             KmlData("waypoint", std::to_string(w)) +
             KmlData("view_id", std::to_string(wp.view_id)) + KmlData("kind", wp.kind) +
             KmlData("yaw_deg", Angle(wp.yaw_deg)) +
             KmlData("gimbal_pitch_deg", Angle(wp.gimbal_pitch_deg)) +
             KmlData("alt_amsl_m", Metres(gw.point.height_amsl_m)) +
             KmlData("alt_rel_takeoff_m", Metres(gw.point.height_rel_m)) + "</ExtendedData>\n";
      kml += fmt::format(
          "      "
          "<Point><altitudeMode>absolute</altitudeMode><coordinates>{}</coordinates></Point>\n"
          "    </Placemark>\n",
          KmlCoordinate(gw.point));
    }
    kml += "  </Folder>\n";
  }
  kml += "</Document>\n</kml>\n";
  ExportResult result;
  result.files.push_back({.name = fmt::format("{}.kml", stem), .bytes = std::move(kml)});
  return result;
}

namespace {

ordered_json Position(const GeoPoint& p) {
  return ordered_json::array(
      {Round9(p.longitude_deg), Round9(p.latitude_deg), RoundMm(p.height_ellipsoid_m)});
}

ordered_json Heights(const GeoPoint& p) {
  return ordered_json{{"height_ellipsoid_m", RoundMm(p.height_ellipsoid_m)},
                      {"alt_amsl_m", RoundMm(p.height_amsl_m)},
                      {"alt_rel_takeoff_m", RoundMm(p.height_rel_m)}};
}

}  // namespace

StatusOr<ExportResult> ExportGeoJson(const GeoMission& geo, std::string_view stem,
                                     const ExportOptions& options) {
  ordered_json features = ordered_json::array();
  ordered_json takeoff = {{"kind", "takeoff"}};
  takeoff.update(Heights(geo.takeoff));
  features.push_back({{"type", "Feature"},
                      {"properties", std::move(takeoff)},
                      {"geometry", {{"type", "Point"}, {"coordinates", Position(geo.takeoff)}}}});
  for (size_t f = 0; f < geo.flights.size(); ++f) {
    const GeoFlight& flight = geo.flights[f];
    ordered_json line = ordered_json::array();
    for (const GeoPoint* p : PathPoints(geo, flight)) line.push_back(Position(*p));
    features.push_back({{"type", "Feature"},
                        {"properties",
                         {{"kind", "path"},
                          {"flight", f + 1},
                          {"photos", NumPhotos(flight)},
                          {"height_ref", "WGS84 ellipsoid (RFC 7946)"}}},
                        {"geometry", {{"type", "LineString"}, {"coordinates", std::move(line)}}}});
    int photo = 0;
    for (size_t w = 0; w < flight.waypoints.size(); ++w) {
      const GeoWaypoint& gw = flight.waypoints[w];
      const Waypoint& wp = *gw.waypoint;
      if (!wp.capture) continue;
      ordered_json properties = {{"kind", "photo"},
                                 {"flight", f + 1},
                                 {"photo", ++photo},
                                 {"waypoint", w},
                                 {"view_id", wp.view_id},
                                 {"view_kind", wp.kind},
                                 {"yaw_deg", RoundAngle(wp.yaw_deg)},
                                 {"gimbal_pitch_deg", RoundAngle(wp.gimbal_pitch_deg)}};
      properties.update(Heights(gw.point));
      properties["look_at"] = gw.look_at ? Position(*gw.look_at) : ordered_json(nullptr);
      features.push_back({{"type", "Feature"},
                          {"properties", std::move(properties)},
                          {"geometry", {{"type", "Point"}, {"coordinates", Position(gw.point)}}}});
    }
  }
  ordered_json json;
  json["type"] = "FeatureCollection";
  json["scanplan"] = options.provenance;  // a foreign member (RFC 7946 6.1)
  json["features"] = std::move(features);
  ExportResult result;
  result.files.push_back(
      {.name = fmt::format("{}.geojson", stem), .bytes = JsonText(json, 1) + "\n"});
  return result;
}

}  // namespace scanplan::export_internal
