#pragma once

// Internal to the exporters (export_*.cc): the mission on the globe, every
// point with the heights each format needs, and the number formatting they
// share. Not part of the mission module's interface.

#include <fmt/format.h>

#include <optional>
#include <string>
#include <vector>

#include "scanplan/io/mission.h"
#include "scanplan/mission/export.h"
#include "scanplan/util/status.h"

namespace scanplan::export_internal {

// A point of the mission in geographic coordinates.
struct GeoPoint {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double height_ellipsoid_m = 0.0;  // WGS84
  double height_amsl_m = 0.0;       // EGM96
  double height_rel_m = 0.0;        // above the take-off point (ellipsoidal difference)
};

struct GeoWaypoint {
  GeoPoint point;
  const Waypoint* waypoint = nullptr;  // the mission's own waypoint (yaw, pitch, speed, ...)
  std::optional<GeoPoint> look_at;
  // Heading of the leg that ends here, degrees clockwise from north [0, 360):
  // where a drone that turns to face its next waypoint points on arrival.
  double arrival_heading_deg = 0.0;
};

struct GeoFlight {
  std::vector<GeoWaypoint> waypoints;  // home excluded
};

struct GeoMission {
  const Mission* mission = nullptr;
  ExportOrigin origin;
  GeoPoint takeoff;  // on the ground below home
  GeoPoint home;     // the hover point every flight starts and ends at
  std::vector<GeoFlight> flights;
};

// Converts and checks the whole mission (see ExportMission's errors).
StatusOr<GeoMission> ToGeo(const Mission& mission, const ExportOptions& options);

// Numbers as the files write them: latitude and longitude to 1e-9 degrees
// (0.1 mm), heights and distances to 1 mm, angles to 0.01 degrees, times to
// 1 ms; trailing zeros dropped ("25", "47.3980118"). Deterministic: the
// same double always gives the same text.
std::string Deg9(double degrees);
std::string Metres(double metres);
std::string Angle(double degrees);
std::string Seconds(double seconds);
// The shortest text that reads back as `value` ("1", "-38.66", "0.5"); -0
// is "0". For values already rounded by the functions below.
std::string Number(double value);
// The same values rounded as doubles, for JSON writers.
double Round9(double degrees);
double RoundMm(double metres);
double RoundAngle(double degrees);

// Yaw in [0, 360) as (-180, 180] (DJI).
double SignedYaw(double yaw_deg);

// "<stem><suffix><ext>" with suffix "-NN" when `num_flights` > 1.
std::string FlightFileName(std::string_view stem, size_t flight, size_t num_flights,
                           std::string_view extension);

// The provenance as one line of JSON, safe inside an XML comment ("--"
// never appears).
std::string ProvenanceComment(const nlohmann::ordered_json& provenance);
// Escapes &, <, >, " for XML text and attributes.
std::string XmlEscape(std::string_view text);

// One exporter per format family; each returns its files.
StatusOr<ExportResult> ExportMavlink(const GeoMission& geo, std::string_view stem,
                                     const ExportOptions& options);
StatusOr<ExportResult> ExportKml(const GeoMission& geo, std::string_view stem,
                                 const ExportOptions& options);
StatusOr<ExportResult> ExportGeoJson(const GeoMission& geo, std::string_view stem,
                                     const ExportOptions& options);
StatusOr<ExportResult> ExportLitchi(const GeoMission& geo, std::string_view stem,
                                    const ExportOptions& options);
StatusOr<ExportResult> ExportWpml(const GeoMission& geo, std::string_view stem,
                                  const ExportOptions& options);

}  // namespace scanplan::export_internal
