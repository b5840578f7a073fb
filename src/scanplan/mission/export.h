#pragma once

// Mission export: the files a pilot loads into the app that flies the drone
// (../shared/reference/formats.md documents every field and the rules real
// readers enforce; the comments in export_*.cc cite its sections).
//
//   format     app                          file(s)
//   plan       QGroundControl (PX4/ArduPilot) one .plan (JSON) per flight
//   waypoints  Mission Planner / ArduPilot  one QGC WPL 110 text per flight
//   kml        Google Earth                 one .kml: a folder per flight with its path
//                                           and a Camera view per photo
//   geojson    QGIS and other GIS           one .geojson: a path per flight, a point
//                                           per photo
//   litchi     Litchi (DJI)                 one .csv per flight, split into parts of at
//                                           most 99 waypoints (Litchi's limit)
//   wpml       DJI Pilot 2 (Mavic 3E)       one .kmz (wpmz/template.kml and
//                                           wpmz/waylines.wpml) per flight
//
// Frames and heights. The mission's local ENU frame is anchored at the
// origin (latitude, longitude, height above mean sea level); its ellipsoidal
// height comes from EGM96 (geometry/geodesy.h). Each point's latitude,
// longitude and ellipsoidal height come from GeographicLib's exact ENU
// inverse; each format then takes the height it documents: relative to the
// take-off point (MAVLink frame 3, Litchi, DJI relativeToStartPoint),
// AMSL (QGC's planned home, KML absolute) or ellipsoidal (GeoJSON).
//
// Every flight is flown as planned: take off vertically to home (the
// mission's hover point above the take-off), every waypoint in order (the
// transit waypoints keep the checked path's clearance; formats that stop at
// each waypoint stop there too), back to home, then return to launch, which
// from home is the vertical descent. At each photo the drone turns to the
// waypoint's yaw, sets the gimbal pitch, waits `settle_s` plus the
// waypoint's hold and takes one photo: explicit stop-and-shoot, no distance
// triggering (formats.md section 7 has why).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "scanplan/io/mission.h"
#include "scanplan/util/status.h"

namespace scanplan {

enum class ExportFormat { kPlan, kWaypoints, kKml, kGeoJson, kLitchi, kWpml };
enum class Firmware { kPx4, kArduPilot };

// "plan", "waypoints", "kml", "geojson", "litchi", "wpml".
std::string_view ExportFormatName(ExportFormat format);
// INVALID_ARGUMENT listing the names for an unknown one.
StatusOr<ExportFormat> ParseExportFormat(std::string_view name);
// ".plan", ".waypoints", ".kml", ".geojson", ".csv", ".kmz".
std::string_view ExportExtension(ExportFormat format);
std::string_view FirmwareName(Firmware firmware);  // "px4", "ardupilot"
StatusOr<Firmware> ParseFirmware(std::string_view name);

// Where the mission's ENU origin is on the globe.
struct ExportOrigin {
  double latitude_deg = 0.0;   // [-90, 90]
  double longitude_deg = 0.0;  // [-180, 180]
  double height_amsl_m = 0.0;  // above mean sea level (EGM96), [-500, 9000]
};

struct ExportOptions {
  ExportFormat format = ExportFormat::kPlan;
  // plan and waypoints: the autopilot's command set (formats.md 1.3).
  Firmware firmware = Firmware::kPx4;
  ExportOrigin origin;
  // Hover before each photo, seconds, on top of the waypoint's hold_s.
  double settle_s = 1.0;
  // Hover after each photo before flying on, seconds (the exposure).
  double photo_s = 1.0;
  // Hold at each transit waypoint, seconds (plan, waypoints). Above 0 the
  // autopilot stops at every turn of the planned path instead of cutting the
  // corner (PX4 and ArduPilot round corners within their acceptance radius,
  // about 2 m, which the planned clearance does not cover). ArduPilot
  // counts whole seconds, so it is rounded up there.
  double transit_hold_s = 1.0;
  // ArduPilot's CONDITION_YAW rate, degrees per second (0, 90].
  double yaw_rate_dps = 20.0;
  // The gimbal's pitch range, degrees; a photo outside it is refused. The
  // defaults are the narrower of Litchi's (-90..30) and the Mavic 3E's
  // (-90..35).
  double gimbal_min_pitch_deg = -90.0;
  double gimbal_max_pitch_deg = 30.0;
  // Litchi missions hold at most this many waypoints; longer flights are
  // split into parts, each starting where the previous one ended.
  int litchi_max_waypoints = 99;
  // DJI drone and camera enums (formats.md 3a; Mavic 3E: 77/0, camera 66).
  int dji_drone_enum = 77;
  int dji_drone_sub_enum = 0;
  int dji_payload_enum = 66;
  // What produced the export (command line, version, source mission): it is
  // recorded where the format has room for it (plan: "scanplan" key; KML and
  // WPML: an XML comment and the document's description; GeoJSON: a
  // "scanplan" foreign member). QGC WPL and Litchi CSV have none.
  nlohmann::ordered_json provenance = nlohmann::ordered_json::object();

  // OK, or INVALID_ARGUMENT naming the option and its value.
  Status Check() const;
};

struct ExportedFile {
  std::string name;   // file name: the stem, "-NN" per flight, Litchi "-partP", the extension
  std::string bytes;  // content
};

struct ExportResult {
  std::vector<ExportedFile> files;
  // What the format changed and the user should know ("Litchi: 33 photos
  // taken up to 0.55 m from their planned position"), one line each.
  std::vector<std::string> notes;
};

// Whether `name` is a file ExportMission names for `stem` in `format`, for
// any number of flights and parts: "<stem><ext>", "<stem>-NN<ext>" (two
// digits or more), "<stem>[-NN]-partP<ext>" (Litchi). What an export over an earlier one
// removes when the new set lacks it.
bool IsExportFileName(std::string_view name, std::string_view stem, ExportFormat format);

// The files of `mission` in `options.format`, named after `stem`: one file
// "<stem><ext>" when the format holds the whole mission (or it has one
// flight), else "<stem>-01<ext>", "<stem>-02<ext>", ... per flight; Litchi
// parts add "-part1", "-part2", ....
// Errors (INVALID_ARGUMENT, naming the flight and waypoint and the value):
// bad options or origin; a mission without waypoints; a mission whose own
// origin differs from options.origin (by more than 1 mm or 1e-9 degrees);
// a photo's gimbal pitch outside the range; a speed a format cannot fly
// (DJI: 1..15 m/s; Litchi: up to 15 m/s); an empty flight; a Litchi height
// outside -200..500 m or two consecutive Litchi waypoints farther than
// 1999 m apart; more than 3 photos within Litchi's 0.6 m minimum spacing;
// FAILED_PRECONDITION when the EGM96 grid is missing.
//
// Litchi needs 0.6 m between consecutive waypoints; planned views are often
// closer (several targets seen from one spot). Consecutive stops within
// 0.6 m of the first of them become one Litchi waypoint: transit waypoints
// among them are dropped, and each photo turns the aircraft and tilts the
// gimbal by actions, so a photo is taken at most 0.6 m from its planned
// position and the flown path stays within 0.6 m of the planned one; the
// notes say how far.
StatusOr<ExportResult> ExportMission(const Mission& mission, std::string_view stem,
                                     const ExportOptions& options);

}  // namespace scanplan
