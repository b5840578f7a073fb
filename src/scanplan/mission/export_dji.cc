// Exports for DJI drones: Litchi's mission CSV and DJI's WPML KMZ (DJI
// Pilot 2, Mavic 3 Enterprise), formats.md sections 3a and 3b.
//
// Both list the flight as waypoints the drone stops at: home (the hover
// point above the take-off, so reaching the first waypoint is the vertical
// climb), every mission waypoint, home again. Heights are relative to the
// take-off point. At a photo: yaw (the heading), gimbal pitch, hover
// settle_s + hold_s, one photo, hover photo_s. The flight ends at home;
// WPML's finish action is goHome, Litchi's is not stored in the CSV (set
// "Finish action: land" or RTH in Mission Hub; formats.md 3b).

#include <fmt/format.h>

#include <cmath>

#include "scanplan/io/zip_archive.h"
#include "scanplan/mission/export_geo.h"

namespace scanplan::export_internal {
namespace {

// A stop of the DJI formats: a mission waypoint, or home (waypoint null).
struct Stop {
  const GeoPoint* point = nullptr;
  const Waypoint* waypoint = nullptr;
  Eigen::Vector3d position_in_enu = Eigen::Vector3d::Zero();
  double yaw_deg = 0.0;
  double pitch_deg = -90.0;
  double speed_mps = 0.0;  // on the leg that ends here
  bool capture = false;
};

double ClampPitch(double pitch, const ExportOptions& options) {
  return std::clamp(pitch, options.gimbal_min_pitch_deg, options.gimbal_max_pitch_deg);
}

std::vector<Stop> Stops(const GeoMission& geo, const GeoFlight& flight,
                        const ExportOptions& options) {
  const Eigen::Vector3d home = geo.mission->home_in_enu;
  const Waypoint& first = *flight.waypoints.front().waypoint;
  const Waypoint& last = *flight.waypoints.back().waypoint;
  std::vector<Stop> stops;
  stops.push_back(Stop{.point = &geo.home,
                       .position_in_enu = home,
                       .yaw_deg = first.yaw_deg,
                       .pitch_deg = ClampPitch(first.gimbal_pitch_deg, options),
                       .speed_mps = first.speed_mps});
  for (const GeoWaypoint& gw : flight.waypoints) {
    const Waypoint& w = *gw.waypoint;
    // A transit waypoint's pitch aims at nothing: kept inside the gimbal's
    // range. A photo's was checked (ToGeo).
    stops.push_back(Stop{.point = &gw.point,
                         .waypoint = &w,
                         .position_in_enu = w.position_in_enu,
                         .yaw_deg = w.yaw_deg,
                         .pitch_deg = ClampPitch(w.gimbal_pitch_deg, options),
                         .speed_mps = w.speed_mps,
                         .capture = w.capture});
  }
  stops.push_back(Stop{.point = &geo.home,
                       .position_in_enu = home,
                       .yaw_deg = last.yaw_deg,
                       .pitch_deg = ClampPitch(last.gimbal_pitch_deg, options),
                       .speed_mps = last.speed_mps});
  return stops;
}

std::string Where(size_t flight, size_t stop, const std::vector<Stop>& stops) {
  if (stops[stop].waypoint == nullptr) {
    return fmt::format("flight {} {}", flight + 1, stop == 0 ? "start (home)" : "end (home)");
  }
  return fmt::format("flight {} waypoint {}", flight + 1, stop - 1);
}

Status CheckSpeeds(const std::vector<Stop>& stops, size_t flight, double min_mps, double max_mps,
                   std::string_view format) {
  for (size_t i = 0; i < stops.size(); ++i) {
    if (stops[i].speed_mps < min_mps || stops[i].speed_mps > max_mps) {
      return InvalidArgumentError(fmt::format("{}: speed {} m/s is outside {}'s range [{}, {}] m/s",
                                              Where(flight, i, stops), stops[i].speed_mps, format,
                                              min_mps, max_mps));
    }
  }
  return OkStatus();
}

// ---- Litchi CSV (formats.md 3b)

constexpr int kLitchiActions = 15;
constexpr int kLitchiStay = 0;   // param: milliseconds, 0..32767
constexpr int kLitchiPhoto = 1;  // param: 0
constexpr int kLitchiMaxStayMs = 32767;

std::string LitchiHeader() {
  std::string header =
      "latitude,longitude,altitude(m),heading(deg),curvesize(m),rotationdir,gimbalmode,"
      "gimbalpitchangle";
  for (int a = 1; a <= kLitchiActions; ++a) {
    header += fmt::format(",actiontype{},actionparam{}", a, a);
  }
  header +=
      ",altitudemode,speed(m/s),poi_latitude,poi_longitude,poi_altitude(m),poi_altitudemode,"
      "photo_timeinterval,photo_distinterval\n";
  return header;
}

// One Litchi waypoint: the stops within 0.6 m of its first stop (the
// anchor), with every photo among them.
struct LitchiPoint {
  const Stop* anchor = nullptr;
  std::vector<const Stop*> photos;
  double speed_mps = 0.0;  // towards the next Litchi waypoint (0: the cruise speed)
};

constexpr double kLitchiMinSpacingM = 0.6;
constexpr int kLitchiRotate = 4;  // param: heading, degrees -180..180
constexpr int kLitchiTilt = 5;    // param: gimbal pitch, degrees

std::vector<LitchiPoint> LitchiPoints(const std::vector<Stop>& stops, double* max_moved_m,
                                      int* moved_photos, int* dropped) {
  std::vector<LitchiPoint> points;
  for (const Stop& stop : stops) {
    const bool merge =
        !points.empty() &&
        (stop.position_in_enu - points.back().anchor->position_in_enu).norm() < kLitchiMinSpacingM;
    if (!merge) {
      points.push_back(LitchiPoint{.anchor = &stop});
    } else if (!stop.capture) {
      ++*dropped;
    } else {
      ++*moved_photos;
      *max_moved_m = std::max(
          *max_moved_m, (stop.position_in_enu - points.back().anchor->position_in_enu).norm());
    }
    if (stop.capture) points.back().photos.push_back(&stop);
  }
  for (size_t i = 0; i + 1 < points.size(); ++i)
    points[i].speed_mps = points[i + 1].anchor->speed_mps;
  return points;
}

StatusOr<std::string> LitchiRow(const LitchiPoint& point, const std::string& where,
                                const ExportOptions& options) {
  std::vector<std::pair<int, long>> actions;
  const long photo_ms = std::lround(options.photo_s * 1000.0);
  for (size_t k = 0; k < point.photos.size(); ++k) {
    const Stop& photo = *point.photos[k];
    if (k > 0) {
      // The row's heading and pitch serve the first photo; the others turn.
      actions.push_back({kLitchiRotate, std::lround(SignedYaw(photo.yaw_deg))});
      actions.push_back({kLitchiTilt, std::lround(photo.pitch_deg)});
    }
    const long settle_ms = std::lround((options.settle_s + photo.waypoint->hold_s) * 1000.0);
    if (settle_ms > kLitchiMaxStayMs || photo_ms > kLitchiMaxStayMs) {
      return InvalidArgumentError(
          fmt::format("{}: a hover of {} ms is longer than Litchi's 32767 ms stay", where,
                      std::max(settle_ms, photo_ms)));
    }
    if (settle_ms > 0) actions.push_back({kLitchiStay, settle_ms});
    actions.push_back({kLitchiPhoto, 0});
  }
  if (!point.photos.empty() && photo_ms > 0) actions.push_back({kLitchiStay, photo_ms});
  if (actions.size() > static_cast<size_t>(kLitchiActions)) {
    return InvalidArgumentError(fmt::format(
        "{}: {} photos within Litchi's 0.6 m minimum spacing need {} actions; Litchi has 15 per "
        "waypoint",
        where, point.photos.size(), actions.size()));
  }
  const Stop& first = point.photos.empty() ? *point.anchor : *point.photos.front();
  // heading 0..360, curvesize 0 (stop at the point), rotationdir 0,
  // gimbalmode 2 (interpolate, the pitch at each waypoint).
  std::string row = fmt::format("{},{},{},{},0,0,2,{}", Deg9(point.anchor->point->latitude_deg),
                                Deg9(point.anchor->point->longitude_deg),
                                Metres(point.anchor->point->height_rel_m), Angle(first.yaw_deg),
                                Angle(first.pitch_deg));
  for (int a = 0; a < kLitchiActions; ++a) {
    if (a < static_cast<int>(actions.size())) {
      row += fmt::format(",{},{}", actions[a].first, actions[a].second);
    } else {
      row += ",-1,0";
    }
  }
  // altitudemode 0 (relative to take-off), speed, no POI, no interval photos.
  row += fmt::format(",0,{},0,0,0,0,-1,-1\n", Metres(point.speed_mps));
  return row;
}

// ---- DJI WPML (formats.md 3a)

constexpr double kDjiMinSpeedMps = 1.0;
constexpr double kDjiMaxSpeedMps = 15.0;

std::string MissionConfig(const GeoMission& geo, const ExportOptions& options) {
  // Take-off security height and RTH height: home's own height above the
  // take-off (the checked vertical), inside DJI's ranges.
  const double security = std::clamp(geo.home.height_rel_m, 1.2, 1500.0);
  const double rth = std::clamp(geo.home.height_rel_m, 2.0, 1500.0);
  return fmt::format(
      "  <wpml:missionConfig>\n"
      "    <wpml:flyToWaylineMode>safely</wpml:flyToWaylineMode>\n"
      "    <wpml:finishAction>goHome</wpml:finishAction>\n"
      "    <wpml:exitOnRCLost>executeLostAction</wpml:exitOnRCLost>\n"
      "    <wpml:executeRCLostAction>hover</wpml:executeRCLostAction>\n"
      "    <wpml:takeOffSecurityHeight>{}</wpml:takeOffSecurityHeight>\n"
      "    <wpml:globalTransitionalSpeed>{}</wpml:globalTransitionalSpeed>\n"
      "    <wpml:globalRTHHeight>{}</wpml:globalRTHHeight>\n"
      "    <wpml:droneInfo>\n"
      "      <wpml:droneEnumValue>{}</wpml:droneEnumValue>\n"
      "      <wpml:droneSubEnumValue>{}</wpml:droneSubEnumValue>\n"
      "    </wpml:droneInfo>\n"
      "    <wpml:payloadInfo>\n"
      "      <wpml:payloadEnumValue>{}</wpml:payloadEnumValue>\n"
      "      <wpml:payloadPositionIndex>0</wpml:payloadPositionIndex>\n"
      "    </wpml:payloadInfo>\n"
      "  </wpml:missionConfig>\n",
      Metres(security),
      Metres(std::clamp(geo.flights.front().waypoints.front().waypoint->speed_mps, kDjiMinSpeedMps,
                        kDjiMaxSpeedMps)),
      Metres(rth), options.dji_drone_enum, options.dji_drone_sub_enum, options.dji_payload_enum);
}

std::string HeadingParam(const Stop& stop, const char* indent) {
  return fmt::format(
      "{0}<wpml:waypointHeadingParam>\n"
      "{0}  <wpml:waypointHeadingMode>smoothTransition</wpml:waypointHeadingMode>\n"
      "{0}  <wpml:waypointHeadingAngle>{1}</wpml:waypointHeadingAngle>\n"
      "{0}  <wpml:waypointHeadingPathMode>followBadArc</wpml:waypointHeadingPathMode>\n"
      "{0}</wpml:waypointHeadingParam>\n",
      indent, Angle(SignedYaw(stop.yaw_deg)));
}

std::string Action(int id, const char* function, const std::string& params) {
  return fmt::format(
      "        <wpml:action>\n"
      "          <wpml:actionId>{}</wpml:actionId>\n"
      "          <wpml:actionActuatorFunc>{}</wpml:actionActuatorFunc>\n"
      "          <wpml:actionActuatorFuncParam>{}</wpml:actionActuatorFuncParam>\n"
      "        </wpml:action>\n",
      id, function, params);
}

// Gimbal pitch, hover, photo, hover: one action group at the stop.
std::string ActionGroup(const Stop& stop, size_t index, int group_id, int photo,
                        const ExportOptions& options) {
  std::string group = fmt::format(
      "      <wpml:actionGroup>\n"
      "        <wpml:actionGroupId>{}</wpml:actionGroupId>\n"
      "        <wpml:actionGroupStartIndex>{}</wpml:actionGroupStartIndex>\n"
      "        <wpml:actionGroupEndIndex>{}</wpml:actionGroupEndIndex>\n"
      "        <wpml:actionGroupMode>sequence</wpml:actionGroupMode>\n"
      "        <wpml:actionTrigger><wpml:actionTriggerType>reachPoint</wpml:actionTriggerType>"
      "</wpml:actionTrigger>\n",
      group_id, index, index);
  int id = 0;
  group += Action(id++, "gimbalRotate",
                  fmt::format("<wpml:gimbalHeadingYawBase>north</wpml:gimbalHeadingYawBase>"
                              "<wpml:gimbalRotateMode>absoluteAngle</wpml:gimbalRotateMode>"
                              "<wpml:gimbalPitchRotateEnable>1</wpml:gimbalPitchRotateEnable>"
                              "<wpml:gimbalPitchRotateAngle>{}</wpml:gimbalPitchRotateAngle>"
                              "<wpml:gimbalRollRotateEnable>0</wpml:gimbalRollRotateEnable>"
                              "<wpml:gimbalRollRotateAngle>0</wpml:gimbalRollRotateAngle>"
                              "<wpml:gimbalYawRotateEnable>0</wpml:gimbalYawRotateEnable>"
                              "<wpml:gimbalYawRotateAngle>0</wpml:gimbalYawRotateAngle>"
                              "<wpml:gimbalRotateTimeEnable>0</wpml:gimbalRotateTimeEnable>"
                              "<wpml:gimbalRotateTime>0</wpml:gimbalRotateTime>"
                              "<wpml:payloadPositionIndex>0</wpml:payloadPositionIndex>",
                              Angle(stop.pitch_deg)));
  const double settle = options.settle_s + stop.waypoint->hold_s;
  if (settle > 0.0) {
    group +=
        Action(id++, "hover", fmt::format("<wpml:hoverTime>{}</wpml:hoverTime>", Seconds(settle)));
  }
  group += Action(id++, "takePhoto",
                  fmt::format("<wpml:fileSuffix>p{}</wpml:fileSuffix>"
                              "<wpml:payloadPositionIndex>0</wpml:payloadPositionIndex>"
                              "<wpml:useGlobalPayloadLensIndex>1</wpml:useGlobalPayloadLensIndex>",
                              photo));
  if (options.photo_s > 0.0) {
    group += Action(id++, "hover",
                    fmt::format("<wpml:hoverTime>{}</wpml:hoverTime>", Seconds(options.photo_s)));
  }
  group += "      </wpml:actionGroup>\n";
  return group;
}

std::string WpmlHead(const GeoMission& geo, const ExportOptions& options) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- scanplan export: " +
         ProvenanceComment(options.provenance) +
         " -->\n<kml xmlns=\"http://www.opengis.net/kml/2.2\" "
         "xmlns:wpml=\"http://www.dji.com/wpmz/1.0.2\">\n<Document>\n" +
         MissionConfig(geo, options);
}

std::string Template(const GeoMission& geo, const std::vector<Stop>& stops,
                     const ExportOptions& options) {
  std::string kml = WpmlHead(geo, options);
  // The editors (Pilot 2, FlightHub 2) read the template; heights relative
  // to the take-off, and each point's ellipsoidal height beside it.
  kml += fmt::format(
      "  <Folder>\n"
      "    <wpml:templateType>waypoint</wpml:templateType>\n"
      "    <wpml:templateId>0</wpml:templateId>\n"
      "    <wpml:waylineCoordinateSysParam>\n"
      "      <wpml:coordinateMode>WGS84</wpml:coordinateMode>\n"
      "      <wpml:heightMode>relativeToStartPoint</wpml:heightMode>\n"
      "    </wpml:waylineCoordinateSysParam>\n"
      "    <wpml:autoFlightSpeed>{}</wpml:autoFlightSpeed>\n"
      "    <wpml:globalHeight>{}</wpml:globalHeight>\n"
      "    <wpml:gimbalPitchMode>usePointSetting</wpml:gimbalPitchMode>\n"
      "    <wpml:globalWaypointHeadingParam>\n"
      "      <wpml:waypointHeadingMode>followWayline</wpml:waypointHeadingMode>\n"
      "      <wpml:waypointHeadingPathMode>followBadArc</wpml:waypointHeadingPathMode>\n"
      "    </wpml:globalWaypointHeadingParam>\n"
      "    <wpml:globalWaypointTurnMode>toPointAndStopWithDiscontinuityCurvature"
      "</wpml:globalWaypointTurnMode>\n"
      "    <wpml:globalUseStraightLine>1</wpml:globalUseStraightLine>\n"
      "    <wpml:payloadParam>\n"
      "      <wpml:payloadPositionIndex>0</wpml:payloadPositionIndex>\n"
      "      <wpml:imageFormat>wide</wpml:imageFormat>\n"
      "    </wpml:payloadParam>\n",
      Metres(stops.front().speed_mps), Metres(geo.home.height_rel_m));
  int group = 0;
  int photo = 0;
  for (size_t i = 0; i < stops.size(); ++i) {
    const Stop& stop = stops[i];
    kml += fmt::format(
        "    <Placemark>\n"
        "      <Point><coordinates>{},{}</coordinates></Point>\n"
        "      <wpml:index>{}</wpml:index>\n"
        "      <wpml:useGlobalHeight>0</wpml:useGlobalHeight>\n"
        "      <wpml:ellipsoidHeight>{}</wpml:ellipsoidHeight>\n"
        "      <wpml:height>{}</wpml:height>\n"
        "      <wpml:useGlobalSpeed>0</wpml:useGlobalSpeed>\n"
        "      <wpml:waypointSpeed>{}</wpml:waypointSpeed>\n"
        "      <wpml:useGlobalHeadingParam>0</wpml:useGlobalHeadingParam>\n",
        Deg9(stop.point->longitude_deg), Deg9(stop.point->latitude_deg), i,
        Metres(stop.point->height_ellipsoid_m), Metres(stop.point->height_rel_m),
        Metres(i + 1 < stops.size() ? stops[i + 1].speed_mps : stop.speed_mps));
    kml += HeadingParam(stop, "      ");
    kml += "      <wpml:useGlobalTurnParam>1</wpml:useGlobalTurnParam>\n";
    kml += fmt::format("      <wpml:gimbalPitchAngle>{}</wpml:gimbalPitchAngle>\n",
                       Angle(stop.pitch_deg));
    if (stop.capture) kml += ActionGroup(stop, i, group++, ++photo, options);
    kml += "    </Placemark>\n";
  }
  kml += "  </Folder>\n</Document>\n</kml>\n";
  return kml;
}

std::string Waylines(const GeoMission& geo, const std::vector<Stop>& stops,
                     const ExportOptions& options) {
  // What the aircraft executes: heights relative to the take-off point.
  std::string wpml = WpmlHead(geo, options);
  wpml += fmt::format(
      "  <Folder>\n"
      "    <wpml:templateId>0</wpml:templateId>\n"
      "    <wpml:executeHeightMode>relativeToStartPoint</wpml:executeHeightMode>\n"
      "    <wpml:waylineId>0</wpml:waylineId>\n"
      "    <wpml:autoFlightSpeed>{}</wpml:autoFlightSpeed>\n",
      Metres(stops.front().speed_mps));
  int group = 0;
  int photo = 0;
  for (size_t i = 0; i < stops.size(); ++i) {
    const Stop& stop = stops[i];
    // DJI's waypointSpeed is the speed from this waypoint to the next.
    wpml += fmt::format(
        "    <Placemark>\n"
        "      <Point><coordinates>{},{}</coordinates></Point>\n"
        "      <wpml:index>{}</wpml:index>\n"
        "      <wpml:executeHeight>{}</wpml:executeHeight>\n"
        "      <wpml:waypointSpeed>{}</wpml:waypointSpeed>\n",
        Deg9(stop.point->longitude_deg), Deg9(stop.point->latitude_deg), i,
        Metres(stop.point->height_rel_m),
        Metres(i + 1 < stops.size() ? stops[i + 1].speed_mps : stop.speed_mps));
    wpml += HeadingParam(stop, "      ");
    wpml +=
        "      <wpml:waypointTurnParam>\n"
        "        <wpml:waypointTurnMode>toPointAndStopWithDiscontinuityCurvature"
        "</wpml:waypointTurnMode>\n"
        "        <wpml:waypointTurnDampingDist>0</wpml:waypointTurnDampingDist>\n"
        "      </wpml:waypointTurnParam>\n";
    if (stop.capture) wpml += ActionGroup(stop, i, group++, ++photo, options);
    wpml += "    </Placemark>\n";
  }
  wpml += "  </Folder>\n</Document>\n</kml>\n";
  return wpml;
}

}  // namespace

StatusOr<ExportResult> ExportLitchi(const GeoMission& geo, std::string_view stem,
                                    const ExportOptions& options) {
  ExportResult result;
  const size_t max = static_cast<size_t>(options.litchi_max_waypoints);
  double max_moved_m = 0.0;
  int moved_photos = 0;
  int dropped = 0;
  for (size_t f = 0; f < geo.flights.size(); ++f) {
    const std::vector<Stop> stops = Stops(geo, geo.flights[f], options);
    RETURN_IF_ERROR(CheckSpeeds(stops, f, 0.0, 15.0, "Litchi"));
    for (size_t i = 0; i < stops.size(); ++i) {
      const double height = stops[i].point->height_rel_m;
      if (height < -200.0 || height > 500.0) {
        return InvalidArgumentError(
            fmt::format("{}: height {} m above the take-off is outside Litchi's -200..500 m",
                        Where(f, i, stops), Metres(height)));
      }
    }
    const std::vector<LitchiPoint> points =
        LitchiPoints(stops, &max_moved_m, &moved_photos, &dropped);
    std::vector<std::string> rows;
    for (size_t i = 0; i < points.size(); ++i) {
      const size_t stop = static_cast<size_t>(points[i].anchor - stops.data());
      if (i > 0) {
        const double d =
            (points[i].anchor->position_in_enu - points[i - 1].anchor->position_in_enu).norm();
        if (d > 1999.0) {
          return InvalidArgumentError(
              fmt::format("{} is {} m from the waypoint before it; Litchi allows at most 1999 m",
                          Where(f, stop, stops), Metres(d)));
        }
      }
      ASSIGN_OR_RETURN(std::string row, LitchiRow(points[i], Where(f, stop, stops), options));
      rows.push_back(std::move(row));
    }
    // Parts of at most `max` waypoints; each starts at the waypoint the
    // previous one ended at, so flown in order they fly the whole path.
    std::vector<std::pair<size_t, size_t>> parts;  // [begin, end)
    for (size_t begin = 0; begin + 1 < rows.size() || parts.empty(); begin += max - 1) {
      parts.push_back({begin, std::min(rows.size(), begin + max)});
    }
    const std::string flight_stem =
        geo.flights.size() > 1 ? fmt::format("{}-{:02}", stem, f + 1) : std::string(stem);
    for (size_t p = 0; p < parts.size(); ++p) {
      std::string csv = LitchiHeader();
      for (size_t i = parts[p].first; i < parts[p].second; ++i) csv += rows[i];
      result.files.push_back(
          ExportedFile{.name = parts.size() > 1 ? fmt::format("{}-part{}.csv", flight_stem, p + 1)
                                                : flight_stem + ".csv",
                       .bytes = std::move(csv)});
    }
  }
  if (moved_photos > 0 || dropped > 0) {
    result.notes.push_back(fmt::format(
        "Litchi needs 0.6 m between waypoints: {} photo(s) are taken up to {} m from their "
        "planned position (the aircraft turns there by actions) and {} transit waypoint(s) "
        "within 0.6 m of a neighbour are left out; the path stays within 0.6 m of the planned "
        "one",
        moved_photos, Metres(max_moved_m), dropped));
  }
  result.notes.push_back(
      "Litchi CSV does not store the finish action: set it to Land (the flight ends over the "
      "take-off point) in Mission Hub");
  return result;
}

StatusOr<ExportResult> ExportWpml(const GeoMission& geo, std::string_view stem,
                                  const ExportOptions& options) {
  ExportResult result;
  for (size_t f = 0; f < geo.flights.size(); ++f) {
    const std::vector<Stop> stops = Stops(geo, geo.flights[f], options);
    RETURN_IF_ERROR(CheckSpeeds(stops, f, kDjiMinSpeedMps, kDjiMaxSpeedMps, "DJI WPML"));
    ASSIGN_OR_RETURN(
        std::string kmz,
        ZipArchive({{.name = "wpmz/template.kml", .bytes = Template(geo, stops, options)},
                    {.name = "wpmz/waylines.wpml", .bytes = Waylines(geo, stops, options)}}));
    result.files.push_back(ExportedFile{.name = FlightFileName(stem, f, geo.flights.size(), ".kmz"),
                                        .bytes = std::move(kmz)});
  }
  return result;
}

}  // namespace scanplan::export_internal
