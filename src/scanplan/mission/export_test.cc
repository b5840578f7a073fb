#include "scanplan/mission/export.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "scanplan/geometry/geodesy.h"
#include "scanplan/io/zip_archive.h"
#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using ::testing::HasSubstr;

// The demo geometry of formats.md: origin and take-off at lat 47.397742,
// lon 8.545594, 488 m AMSL; home 20 m above; VP1 at ENU (20, 30, 25) and
// VP2 at (-20, 30, 25), both looking at (0, 45, 5): yaw 306.87 and 53.13,
// pitch -38.66. A transit waypoint between them.
constexpr ExportOrigin kOrigin{
    .latitude_deg = 47.397742, .longitude_deg = 8.545594, .height_amsl_m = 488.0};

Waypoint View(const Eigen::Vector3d& position, int id) {
  const Eigen::Vector3d target(0, 45, 5);
  const Eigen::Vector3d d = target - position;
  double yaw = std::atan2(d.x(), d.y()) * 180.0 / M_PI;
  if (yaw < 0) yaw += 360.0;
  Waypoint w;
  w.position_in_enu = position;
  w.yaw_deg = yaw;
  w.gimbal_pitch_deg = std::atan2(d.z(), d.head<2>().norm()) * 180.0 / M_PI;
  w.capture = true;
  w.speed_mps = 3.0;
  w.look_at_in_enu = target;
  w.view_id = id;
  w.kind = "view";
  return w;
}

Waypoint Transit(const Eigen::Vector3d& position) {
  Waypoint w;
  w.position_in_enu = position;
  w.yaw_deg = 270.0;
  w.gimbal_pitch_deg = -38.66;
  w.speed_mps = 4.0;
  w.kind = "transit";
  return w;
}

Mission DemoMission() {
  Mission mission;
  mission.home_in_enu = {0, 0, 20};
  mission.takeoff_in_enu = Eigen::Vector3d(0, 0, 0);
  Flight flight;
  flight.waypoints = {View({20, 30, 25}, 0), Transit({0, 30, 30}), View({-20, 30, 25}, 1)};
  mission.flights = {flight};
  return mission;
}

ExportOptions Options(ExportFormat format, Firmware firmware = Firmware::kPx4) {
  ExportOptions options;
  options.format = format;
  options.firmware = firmware;
  options.origin = kOrigin;
  options.provenance = {{"generator", "export_test"}};
  return options;
}

ExportResult Export(const Mission& mission, const ExportOptions& options,
                    std::string_view stem = "demo") {
  StatusOr<ExportResult> result = ExportMission(mission, stem, options);
  EXPECT_TRUE(result.ok()) << result.status().ToString();
  return result.ok() ? *std::move(result) : ExportResult{};
}

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.push_back("");
  return parts;
}

std::optional<double> AsNumber(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  return value;
}

// Two texts equal as numbers (within 1e-12, relative for big ones) or as
// text.
void ExpectSameValue(const std::string& a, const std::string& b, const std::string& where) {
  const std::optional<double> x = AsNumber(a);
  const std::optional<double> y = AsNumber(b);
  if (x && y && std::isfinite(*x) && std::isfinite(*y)) {
    EXPECT_NEAR(*x, *y, 1e-12 * std::max(1.0, std::abs(*y))) << where;
  } else {
    EXPECT_EQ(a, b) << where;
  }
}

// JSON documents equal after parsing: the same keys, arrays and values,
// numbers within 1e-12 (relative).
void ExpectSameJson(const ordered_json& a, const ordered_json& b, const std::string& path) {
  if (a.is_number() && b.is_number()) {
    EXPECT_NEAR(a.get<double>(), b.get<double>(), 1e-12 * std::max(1.0, std::abs(b.get<double>())))
        << path;
    return;
  }
  ASSERT_EQ(a.type_name(), std::string(b.type_name())) << path;
  if (a.is_object()) {
    std::set<std::string> keys_a, keys_b;
    for (const auto& [key, value] : a.items()) keys_a.insert(key);
    for (const auto& [key, value] : b.items()) keys_b.insert(key);
    ASSERT_EQ(keys_a, keys_b) << path;
    for (const std::string& key : keys_a) ExpectSameJson(a.at(key), b.at(key), path + "." + key);
  } else if (a.is_array()) {
    ASSERT_EQ(a.size(), b.size()) << path;
    for (size_t i = 0; i < a.size(); ++i) {
      ExpectSameJson(a[i], b[i], path + "[" + std::to_string(i) + "]");
    }
  } else {
    EXPECT_EQ(a, b) << path;
  }
}

// Delimited text (WPL, CSV) equal after splitting into lines and fields.
void ExpectSameTable(const std::string& a, const std::string& b, char separator) {
  const std::vector<std::string> lines_a = Split(a, '\n');
  const std::vector<std::string> lines_b = Split(b, '\n');
  ASSERT_EQ(lines_a.size(), lines_b.size());
  for (size_t l = 0; l < lines_a.size(); ++l) {
    const std::vector<std::string> fields_a = Split(lines_a[l], separator);
    const std::vector<std::string> fields_b = Split(lines_b[l], separator);
    ASSERT_EQ(fields_a.size(), fields_b.size()) << "line " << l + 1;
    for (size_t f = 0; f < fields_a.size(); ++f) {
      ExpectSameValue(fields_a[f], fields_b[f],
                      "line " + std::to_string(l + 1) + " field " + std::to_string(f + 1));
    }
  }
}

// XML as a sequence of tags and texts (whitespace between tags ignored,
// comments dropped), compared tag by tag and value by value.
std::vector<std::string> XmlTokens(const std::string& xml) {
  // By hand rather than std::regex (GCC 12's regex trips
  // -Wmaybe-uninitialized under the sanitizers' -O1).
  std::vector<std::string> tokens;
  auto push = [&](std::string token) {
    const size_t first = token.find_first_not_of(" \t\r\n");
    if (first == std::string::npos) return;
    tokens.push_back(token.substr(first, token.find_last_not_of(" \t\r\n") - first + 1));
  };
  for (size_t at = 0; at < xml.size();) {
    if (xml.compare(at, 4, "<!--") == 0) {
      const size_t end = xml.find("-->", at);
      at = end == std::string::npos ? xml.size() : end + 3;
    } else if (xml[at] == '<') {
      const size_t end = std::min(xml.find('>', at), xml.size() - 1);
      push(xml.substr(at, end - at + 1));
      at = end + 1;
    } else {
      const size_t end = std::min(xml.find('<', at), xml.size());
      push(xml.substr(at, end - at));
      at = end;
    }
  }
  return tokens;
}

// The values of a text: split at whitespace and commas (KML coordinates).
std::vector<std::string> Values(const std::string& text) {
  std::vector<std::string> values;
  std::string value;
  for (char c : text + " ") {
    if (c == ',' || c == ' ' || c == '\n' || c == '\t' || c == '\r') {
      if (!value.empty()) values.push_back(value);
      value.clear();
    } else {
      value += c;
    }
  }
  return values;
}

void ExpectSameXml(const std::string& a, const std::string& b) {
  const std::vector<std::string> tokens_a = XmlTokens(a);
  const std::vector<std::string> tokens_b = XmlTokens(b);
  ASSERT_EQ(tokens_a.size(), tokens_b.size());
  for (size_t t = 0; t < tokens_a.size(); ++t) {
    const std::string where = "token " + std::to_string(t) + " " + tokens_b[t];
    if (tokens_a[t].front() == '<') {
      EXPECT_EQ(tokens_a[t], tokens_b[t]) << where;
      continue;
    }
    // A coordinate list: the tuples and their numbers one by one.
    const std::vector<std::string> values_a = Values(tokens_a[t]);
    const std::vector<std::string> values_b = Values(tokens_b[t]);
    ASSERT_EQ(values_a.size(), values_b.size()) << where;
    for (size_t v = 0; v < values_a.size(); ++v) ExpectSameValue(values_a[v], values_b[v], where);
  }
}

std::map<std::string, std::string> Unzip(const std::string& archive) {
  const StatusOr<std::vector<ZipEntry>> entries = UnzipArchive(archive, "demo.kmz");
  EXPECT_TRUE(entries.ok()) << entries.status().ToString();
  std::map<std::string, std::string> read;
  if (entries.ok()) {
    for (const ZipEntry& entry : *entries) read[entry.name] = entry.bytes;
  }
  return read;
}

const fs::path kGoldenDir = fs::path(SCANPLAN_TEST_DATA_DIR) / "export";

// The golden file `name`; with SCANPLAN_UPDATE_GOLDEN=1 in the environment
// it is written from `bytes` first (review the diff before committing).
std::string Golden(const std::string& name, const std::string& bytes) {
  if (const char* update = std::getenv("SCANPLAN_UPDATE_GOLDEN");
      update && std::string(update) == "1") {
    EXPECT_TRUE(WriteFileAtomically(kGoldenDir / name, bytes).ok());
  }
  const StatusOr<std::string> golden = ReadTextFile(kGoldenDir / name, "golden");
  EXPECT_TRUE(golden.ok()) << golden.status().ToString();
  return golden.ok() ? *golden : "";
}

// ---- golden files, compared after parsing

TEST(ExportGoldenTest, PlanPx4AndArduPilot) {
  for (Firmware firmware : {Firmware::kPx4, Firmware::kArduPilot}) {
    const ExportResult result = Export(DemoMission(), Options(ExportFormat::kPlan, firmware));
    ASSERT_EQ(result.files.size(), 1u);
    EXPECT_EQ(result.files[0].name, "demo.plan");
    const std::string golden =
        Golden(std::string("demo_") + std::string(FirmwareName(firmware)) + ".plan",
               result.files[0].bytes);
    ExpectSameJson(ordered_json::parse(result.files[0].bytes), ordered_json::parse(golden), "plan");
  }
}

TEST(ExportGoldenTest, WaypointsArduPilotAndPx4) {
  for (Firmware firmware : {Firmware::kArduPilot, Firmware::kPx4}) {
    const ExportResult result = Export(DemoMission(), Options(ExportFormat::kWaypoints, firmware));
    ASSERT_EQ(result.files.size(), 1u);
    const std::string golden =
        Golden(std::string("demo_") + std::string(FirmwareName(firmware)) + ".waypoints",
               result.files[0].bytes);
    ExpectSameTable(result.files[0].bytes, golden, '\t');
  }
}

TEST(ExportGoldenTest, KmlGeoJsonLitchiWpml) {
  const Mission mission = DemoMission();
  const ExportResult kml = Export(mission, Options(ExportFormat::kKml));
  ExpectSameXml(kml.files.at(0).bytes, Golden("demo.kml", kml.files.at(0).bytes));
  const ExportResult geojson = Export(mission, Options(ExportFormat::kGeoJson));
  ExpectSameJson(ordered_json::parse(geojson.files.at(0).bytes),
                 ordered_json::parse(Golden("demo.geojson", geojson.files.at(0).bytes)), "geojson");
  const ExportResult litchi = Export(mission, Options(ExportFormat::kLitchi));
  ExpectSameTable(litchi.files.at(0).bytes, Golden("demo_litchi.csv", litchi.files.at(0).bytes),
                  ',');
  const ExportResult wpml = Export(mission, Options(ExportFormat::kWpml));
  ASSERT_EQ(wpml.files.size(), 1u);
  EXPECT_EQ(wpml.files[0].name, "demo.kmz");
  const std::map<std::string, std::string> members = Unzip(wpml.files[0].bytes);
  ASSERT_EQ(members.size(), 2u);
  ExpectSameXml(members.at("wpmz/template.kml"),
                Golden("demo_template.kml", members.at("wpmz/template.kml")));
  ExpectSameXml(members.at("wpmz/waylines.wpml"),
                Golden("demo_waylines.wpml", members.at("wpmz/waylines.wpml")));
}

// The demo's numbers against formats.md's hand-derived ones (its examples/).
TEST(ExportGoldenTest, AgreesWithTheReferenceExamples) {
  const ExportResult plan = Export(DemoMission(), Options(ExportFormat::kPlan));
  const ordered_json json = ordered_json::parse(plan.files.at(0).bytes);
  const ordered_json& home = json["mission"]["plannedHomePosition"];
  EXPECT_DOUBLE_EQ(home[0].get<double>(), 47.397742);
  EXPECT_DOUBLE_EQ(home[1].get<double>(), 8.545594);
  EXPECT_DOUBLE_EQ(home[2].get<double>(), 488.0);
  std::vector<ordered_json> waypoints;
  for (const ordered_json& item : json["mission"]["items"]) {
    if (item["command"] == 16) waypoints.push_back(item);
  }
  ASSERT_EQ(waypoints.size(), 4u);  // VP1, transit, VP2, home
  // formats.md: VP1 47.3980118, 8.5458589 (7 decimals); VP2 lon 8.5453291.
  EXPECT_NEAR(waypoints[0]["params"][4].get<double>(), 47.3980118, 6e-8);
  EXPECT_NEAR(waypoints[0]["params"][5].get<double>(), 8.5458589, 6e-8);
  EXPECT_NEAR(waypoints[2]["params"][5].get<double>(), 8.5453291, 6e-8);
  EXPECT_DOUBLE_EQ(waypoints[0]["params"][6].get<double>(), 25.0);    // relative to the take-off
  EXPECT_DOUBLE_EQ(waypoints[0]["params"][3].get<double>(), 306.87);  // yaw
  EXPECT_TRUE(waypoints[1]["params"][3].is_null());                   // transit: the yaw mode
  EXPECT_DOUBLE_EQ(waypoints[2]["params"][3].get<double>(), 53.13);
  // GeoJSON heights are ellipsoidal: 488 + N, N = 47.336 m (formats.md).
  const ExportResult geojson = Export(DemoMission(), Options(ExportFormat::kGeoJson));
  const ordered_json collection = ordered_json::parse(geojson.files.at(0).bytes);
  const ordered_json& takeoff = collection["features"][0];
  EXPECT_EQ(takeoff["properties"]["kind"], "takeoff");
  EXPECT_NEAR(takeoff["geometry"]["coordinates"][2].get<double>(), 535.336, 0.002);
  // KML camera tilt = 90 + pitch = 51.34 (formats.md's example).
  const ExportResult kml = Export(DemoMission(), Options(ExportFormat::kKml));
  EXPECT_THAT(kml.files.at(0).bytes, HasSubstr("<heading>306.87</heading><tilt>51.34</tilt>"));
}

// ---- the rules MAVSDK's importer and QGC's loader enforce (formats.md 1.1, 1.2, 2)

bool HasLocation(int command) {
  return command == 16 || command == 21 || command == 22 || command == 195 || command == 201;
}

TEST(ExportRulesTest, PlanFollowsMavsdkAndQgcRules) {
  for (Firmware firmware : {Firmware::kPx4, Firmware::kArduPilot}) {
    const ExportResult result = Export(DemoMission(), Options(ExportFormat::kPlan, firmware));
    const std::string& text = result.files.at(0).bytes;
    EXPECT_EQ(text.find("NaN"), std::string::npos);
    EXPECT_EQ(text.find("nan"), std::string::npos);
    const ordered_json plan = ordered_json::parse(text);
    EXPECT_EQ(plan["fileType"], "Plan");
    EXPECT_TRUE(plan["version"].is_number_integer());
    EXPECT_EQ(plan["version"], 1);
    EXPECT_TRUE(plan["groundStation"].is_string());
    const ordered_json& mission = plan["mission"];
    EXPECT_TRUE(mission["version"].is_number_integer());
    EXPECT_EQ(mission["version"], 2);
    EXPECT_EQ(mission["firmwareType"], firmware == Firmware::kPx4 ? 12 : 3);
    ASSERT_TRUE(mission["plannedHomePosition"].is_array());
    EXPECT_EQ(mission["plannedHomePosition"].size(), 3u);
    // geoFence and rallyPoints present and not empty (MAVSDK refuses {}).
    EXPECT_EQ(plan["geoFence"]["version"], 2);
    EXPECT_TRUE(plan["geoFence"]["circles"].is_array());
    EXPECT_TRUE(plan["geoFence"]["polygons"].is_array());
    EXPECT_EQ(plan["rallyPoints"]["version"], 2);
    EXPECT_TRUE(plan["rallyPoints"]["points"].is_array());
    const ordered_json& items = mission["items"];
    ASSERT_GE(items.size(), 3u);
    int jump = 1;
    for (const ordered_json& item : items) {
      const int command = item["command"].get<int>();
      const std::string where = "command " + std::to_string(command);
      EXPECT_EQ(item["type"], "SimpleItem") << where;
      EXPECT_TRUE(item["autoContinue"].is_boolean()) << where;
      EXPECT_EQ(item["doJumpId"], jump++) << where;
      ASSERT_TRUE(item["params"].is_array()) << where;
      EXPECT_EQ(item["params"].size(), 7u) << where;
      for (const ordered_json& p : item["params"])
        EXPECT_TRUE(p.is_number() || p.is_null()) << where;
      if (HasLocation(command)) {
        EXPECT_EQ(item["frame"], 3) << where;
        // QGC: all three altitude keys or none.
        EXPECT_TRUE(item.contains("AltitudeMode") && item.contains("Altitude") &&
                    item.contains("AMSLAltAboveTerrain"))
            << where;
      } else {
        EXPECT_EQ(item["frame"], 2) << where;  // else MAVSDK scales params 5, 6 by 1e7
        EXPECT_FALSE(item.contains("Altitude")) << where;
      }
    }
    EXPECT_EQ(items.front()["command"], 22);  // take-off
    EXPECT_EQ(items.back()["command"], 20);   // return to launch
    if (firmware == Firmware::kArduPilot) {
      for (const ordered_json& item : items) {
        const int command = item["command"].get<int>();
        EXPECT_NE(command, 1001) << "ArduPilot has no gimbal manager configure in missions";
        EXPECT_NE(command, 2000) << "ArduPilot shoots with DO_DIGICAM_CONTROL";
        for (const ordered_json& p : item["params"]) EXPECT_FALSE(p.is_null()) << command;
      }
    }
  }
}

TEST(ExportRulesTest, WaypointsFileIsTabsAndLineFeeds) {
  for (Firmware firmware : {Firmware::kArduPilot, Firmware::kPx4}) {
    const std::string text =
        Export(DemoMission(), Options(ExportFormat::kWaypoints, firmware)).files.at(0).bytes;
    EXPECT_EQ(text.find('\r'), std::string::npos);
    ASSERT_FALSE(text.empty());
    EXPECT_EQ(text.back(), '\n');
    std::vector<std::string> lines = Split(text, '\n');
    lines.pop_back();  // after the last LF
    ASSERT_GE(lines.size(), 3u);
    EXPECT_EQ(lines[0], "QGC WPL 110");
    for (size_t l = 1; l < lines.size(); ++l) {
      ASSERT_FALSE(lines[l].empty()) << "blank line " << l;
      EXPECT_EQ(lines[l].find(' '), std::string::npos) << lines[l];
      const std::vector<std::string> fields = Split(lines[l], '\t');
      ASSERT_EQ(fields.size(), 12u) << lines[l];
      EXPECT_EQ(fields[0], std::to_string(l - 1));  // index
      EXPECT_EQ(fields[1], l == 1 ? "1" : "0");     // current: home only
      EXPECT_EQ(fields[11], "1");                   // autocontinue
      const int command = std::stoi(fields[3]);
      if (l == 1) {
        EXPECT_EQ(fields[2], "0");  // home: AMSL
        EXPECT_EQ(command, 16);
        EXPECT_DOUBLE_EQ(std::stod(fields[10]), 488.0);
      } else {
        EXPECT_EQ(fields[2], HasLocation(command) ? "3" : "2") << lines[l];
      }
    }
    EXPECT_EQ(Split(lines.back(), '\t')[3], "20");
  }
}

// ---- geodesy: ENU -> WGS84 -> ENU within 1 mm over 5 km

TEST(ExportGeodesyTest, RoundTripWithinOneMillimetreOverFiveKilometres) {
  Mission mission;
  mission.home_in_enu = {0, 0, 10};
  Flight flight;
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(5000, 0, 50), Eigen::Vector3d(0, 5000, 120),
        Eigen::Vector3d(-3535.5, -3535.5, 30), Eigen::Vector3d(3535.5, -3535.5, 80),
        Eigen::Vector3d(1234.567, 4321.765, 99.999)}) {
    Waypoint w = Transit(p);
    w.capture = true;
    flight.waypoints.push_back(w);
  }
  mission.flights = {flight};
  const ExportResult result = Export(mission, Options(ExportFormat::kGeoJson));
  const ordered_json collection = ordered_json::parse(result.files.at(0).bytes);
  const StatusOr<double> h0 =
      EllipsoidalFromAmslM(kOrigin.latitude_deg, kOrigin.longitude_deg, kOrigin.height_amsl_m);
  ASSERT_TRUE(h0.ok());
  const StatusOr<EnuFrame> frame = EnuFrame::Create({.latitude_deg = kOrigin.latitude_deg,
                                                     .longitude_deg = kOrigin.longitude_deg,
                                                     .height_m = *h0});
  ASSERT_TRUE(frame.ok());
  size_t checked = 0;
  for (const ordered_json& feature : collection["features"]) {
    if (feature["properties"]["kind"] != "photo") continue;
    const ordered_json& c = feature["geometry"]["coordinates"];
    const Eigen::Vector3d back = frame->EnuFromGeodetic({.latitude_deg = c[1].get<double>(),
                                                         .longitude_deg = c[0].get<double>(),
                                                         .height_m = c[2].get<double>()});
    const Eigen::Vector3d planned = flight.waypoints[checked++].position_in_enu;
    EXPECT_LT((back - planned).norm(), 1e-3)
        << planned.transpose() << " came back as " << back.transpose();
  }
  EXPECT_EQ(checked, flight.waypoints.size());
  // The QGC plan's heights are relative to the take-off (here home, 10 m
  // above the origin): the same points from its latitude, longitude and
  // relative height.
  const ordered_json plan =
      ordered_json::parse(Export(mission, Options(ExportFormat::kPlan)).files.at(0).bytes);
  checked = 0;
  for (const ordered_json& item : plan["mission"]["items"]) {
    if (item["command"] != 16 || checked == flight.waypoints.size()) continue;
    const ordered_json& p = item["params"];
    const Eigen::Vector3d back =
        frame->EnuFromGeodetic({.latitude_deg = p[4].get<double>(),
                                .longitude_deg = p[5].get<double>(),
                                .height_m = *h0 + 10.0 + p[6].get<double>()});
    EXPECT_LT((back - flight.waypoints[checked++].position_in_enu).norm(), 1e-3);
  }
  EXPECT_EQ(checked, flight.waypoints.size());
}

// ---- several flights, Litchi's limits

Mission TwoFlights() {
  Mission mission = DemoMission();
  Flight second;
  second.waypoints = {View({10, 20, 22}, 2)};
  mission.flights.push_back(second);
  return mission;
}

TEST(ExportFlightsTest, OneFilePerFlightEachEndingWithReturnToLaunch) {
  const Mission mission = TwoFlights();
  for (ExportFormat format : {ExportFormat::kPlan, ExportFormat::kWaypoints, ExportFormat::kWpml,
                              ExportFormat::kLitchi}) {
    const ExportResult result = Export(mission, Options(format), "castle");
    ASSERT_EQ(result.files.size(), 2u) << ExportFormatName(format);
    const std::string ext(ExportExtension(format));
    EXPECT_EQ(result.files[0].name, "castle-01" + ext);
    EXPECT_EQ(result.files[1].name, "castle-02" + ext);
  }
  for (const ExportedFile& file : Export(mission, Options(ExportFormat::kPlan), "castle").files) {
    const ordered_json plan = ordered_json::parse(file.bytes);
    EXPECT_EQ(plan["mission"]["items"].back()["command"], 20) << file.name;
  }
  // The last two WPL lines (ArduPilot): fly to home, then return to launch.
  for (const ExportedFile& file :
       Export(mission, Options(ExportFormat::kWaypoints, Firmware::kArduPilot), "castle").files) {
    std::vector<std::string> lines = Split(file.bytes, '\n');
    lines.pop_back();
    EXPECT_EQ(Split(lines.back(), '\t')[3], "20") << file.name;
    const std::vector<std::string> before = Split(lines[lines.size() - 2], '\t');
    EXPECT_EQ(before[3], "16");
    EXPECT_DOUBLE_EQ(std::stod(before[10]), 20.0);  // home, 20 m above the take-off
  }
  // KML and GeoJSON hold the whole mission: a folder / path per flight.
  const ExportResult kml = Export(mission, Options(ExportFormat::kKml), "castle");
  ASSERT_EQ(kml.files.size(), 1u);
  EXPECT_EQ(kml.files[0].name, "castle.kml");
  EXPECT_THAT(kml.files[0].bytes, HasSubstr("<name>Flight 2</name>"));
  const ordered_json geojson =
      ordered_json::parse(Export(mission, Options(ExportFormat::kGeoJson)).files.at(0).bytes);
  int paths = 0, photos = 0;
  for (const ordered_json& f : geojson["features"]) {
    paths += f["properties"]["kind"] == "path";
    photos += f["properties"]["kind"] == "photo";
  }
  EXPECT_EQ(paths, 2);
  EXPECT_EQ(photos, 3);
}

TEST(ExportLitchiTest, LongFlightsSplitIntoPartsThatJoin) {
  Mission mission;
  mission.home_in_enu = {0, 0, 5};
  Flight flight;
  for (int i = 0; i < 250; ++i) flight.waypoints.push_back(Transit({2.0 * i + 2.0, 0, 10}));
  mission.flights = {flight};
  const ExportResult result = Export(mission, Options(ExportFormat::kLitchi), "long");
  // 252 waypoints with home at both ends: 99 + 99 + 56, sharing the two
  // boundary waypoints.
  ASSERT_EQ(result.files.size(), 3u);
  std::vector<std::vector<std::string>> parts;
  for (const ExportedFile& file : result.files) {
    std::vector<std::string> lines = Split(file.bytes, '\n');
    lines.pop_back();
    EXPECT_EQ(Split(lines[0], ',').size(), 46u);
    parts.push_back(std::vector<std::string>(lines.begin() + 1, lines.end()));
  }
  EXPECT_EQ(result.files[0].name, "long-part1.csv");
  EXPECT_EQ(result.files[2].name, "long-part3.csv");
  EXPECT_EQ(parts[0].size(), 99u);
  EXPECT_EQ(parts[1].size(), 99u);
  EXPECT_EQ(parts[2].size(), 252u - 98u - 98u);
  // The first two fields (latitude, longitude) of each part's first row are
  // the previous part's last row's.
  for (size_t p = 1; p < parts.size(); ++p) {
    const std::vector<std::string> last = Split(parts[p - 1].back(), ',');
    const std::vector<std::string> first = Split(parts[p].front(), ',');
    EXPECT_EQ(first[0], last[0]);
    EXPECT_EQ(first[1], last[1]);
    EXPECT_EQ(first[2], last[2]);
  }
}

TEST(ExportLitchiTest, PhotosCloserThanLitchisSpacingShareAWaypoint) {
  Mission mission = DemoMission();
  // A second view 0.3 m from VP1 with another yaw and pitch, and a transit
  // 0.2 m past it.
  Waypoint near = View({20.3, 30, 25}, 5);
  near.yaw_deg = 10.0;
  near.gimbal_pitch_deg = -20.0;
  mission.flights[0].waypoints.insert(mission.flights[0].waypoints.begin() + 1, near);
  mission.flights[0].waypoints.insert(mission.flights[0].waypoints.begin() + 2,
                                      Transit({20.3, 30.2, 25}));
  const ExportResult result = Export(mission, Options(ExportFormat::kLitchi));
  std::vector<std::string> lines = Split(result.files.at(0).bytes, '\n');
  lines.pop_back();
  // Header, home, VP1 (+ near), transit, VP2, home.
  ASSERT_EQ(lines.size(), 6u);
  const std::vector<std::string> vp1 = Split(lines[2], ',');
  // Actions: stay 1000, photo, rotate 10, tilt -20, stay 1000, photo, stay 1000.
  const std::vector<std::string> actions(vp1.begin() + 8, vp1.begin() + 22);
  EXPECT_EQ(actions, (std::vector<std::string>{"0", "1000", "1", "0", "4", "10", "5", "-20", "0",
                                               "1000", "1", "0", "0", "1000"}));
  ASSERT_EQ(result.notes.size(), 2u);
  EXPECT_THAT(result.notes[0], HasSubstr("1 photo(s) are taken up to 0.3 m"));
  EXPECT_THAT(result.notes[0], HasSubstr("1 transit waypoint(s)"));
  // Four photos at one spot need 4 x 4 - 2 + 1 = 15 actions: still fits;
  // five do not.
  for (int extra = 0; extra < 3; ++extra) {
    mission.flights[0].waypoints.insert(mission.flights[0].waypoints.begin() + 1, near);
  }
  const StatusOr<ExportResult> five =
      ExportMission(mission, "demo", Options(ExportFormat::kLitchi));
  ASSERT_FALSE(five.ok());
  EXPECT_THAT(five.status().message(), HasSubstr("5 photos within Litchi's 0.6 m minimum spacing"));
}

// ---- bad input: a clear message, nothing written

TEST(ExportBadInputTest, ClearMessages) {
  struct Case {
    const char* name;
    Mission mission;
    ExportOptions options;
    const char* message;
  };
  std::vector<Case> cases;
  {
    ExportOptions o = Options(ExportFormat::kPlan);
    o.origin.latitude_deg = 91;
    cases.push_back({"latitude", DemoMission(), o, "latitude_deg = 91 is outside [-90, 90]"});
  }
  {
    ExportOptions o = Options(ExportFormat::kPlan);
    o.origin.longitude_deg = 200;
    cases.push_back({"longitude", DemoMission(), o, "outside [-180, 180]"});
  }
  {
    ExportOptions o = Options(ExportFormat::kPlan);
    o.origin.height_amsl_m = 12000;
    cases.push_back({"height", DemoMission(), o, "12000 m is outside [-500, 9000]"});
  }
  {
    Mission empty = DemoMission();
    empty.flights.clear();
    cases.push_back({"no waypoints", empty, Options(ExportFormat::kKml), "has no waypoints"});
  }
  {
    Mission m = DemoMission();
    m.flights[0].waypoints[2].gimbal_pitch_deg = 45;
    cases.push_back(
        {"pitch", m, Options(ExportFormat::kWpml),
         "flight 1 waypoint 2: gimbal pitch 45 deg is outside the gimbal's range [-90, 30]"});
  }
  {
    Mission m = DemoMission();
    m.flights[0].waypoints[1].speed_mps = 20;
    cases.push_back(
        {"dji speed", m, Options(ExportFormat::kWpml), "speed 20 m/s is outside DJI WPML's range"});
    cases.push_back({"litchi speed", m, Options(ExportFormat::kLitchi), "outside Litchi's range"});
  }
  {
    Mission m = DemoMission();
    m.origin = GeodeticPoint{.latitude_deg = 47.0, .longitude_deg = 8.0, .height_m = 500.0};
    cases.push_back({"origin", m, Options(ExportFormat::kPlan), "differs from --origin"});
  }
  {
    Mission m = DemoMission();
    m.flights[0].waypoints[0].position_in_enu.z() = 700;
    cases.push_back(
        {"litchi height", m, Options(ExportFormat::kLitchi), "outside Litchi's -200..500 m"});
  }
  for (const Case& c : cases) {
    const StatusOr<ExportResult> result = ExportMission(c.mission, "demo", c.options);
    ASSERT_FALSE(result.ok()) << c.name;
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument) << c.name;
    EXPECT_THAT(result.status().message(), HasSubstr(c.message)) << c.name;
  }
  EXPECT_THAT(ParseExportFormat("csv").status().message(), HasSubstr("known: plan, waypoints"));
  EXPECT_FALSE(ParseFirmware("inav").ok());
}

TEST(ExportBadInputTest, TheMissionsOwnOriginIsAccepted) {
  Mission m = DemoMission();
  const StatusOr<double> h =
      EllipsoidalFromAmslM(kOrigin.latitude_deg, kOrigin.longitude_deg, kOrigin.height_amsl_m);
  ASSERT_TRUE(h.ok());
  m.origin = GeodeticPoint{
      .latitude_deg = kOrigin.latitude_deg, .longitude_deg = kOrigin.longitude_deg, .height_m = *h};
  EXPECT_TRUE(ExportMission(m, "demo", Options(ExportFormat::kPlan)).ok());
}

// ---- determinism

TEST(ExportDeterminismTest, SameMissionSameBytes) {
  const Mission mission = TwoFlights();
  for (ExportFormat format : {ExportFormat::kPlan, ExportFormat::kWaypoints, ExportFormat::kKml,
                              ExportFormat::kGeoJson, ExportFormat::kLitchi, ExportFormat::kWpml}) {
    const ExportResult a = Export(mission, Options(format));
    const ExportResult b = Export(mission, Options(format));
    ASSERT_EQ(a.files.size(), b.files.size());
    for (size_t i = 0; i < a.files.size(); ++i) {
      EXPECT_EQ(a.files[i].bytes, b.files[i].bytes) << a.files[i].name;
    }
  }
}

}  // namespace
}  // namespace scanplan

namespace scanplan {
namespace {

// What an export over an earlier one removes: every name ExportMission gives
// for that stem and format, and nothing else.
TEST(ExportFileNameTest, MatchesEveryFlightAndPartOfTheStemOnly) {
  EXPECT_TRUE(IsExportFileName("castle.plan", "castle", ExportFormat::kPlan));
  EXPECT_TRUE(IsExportFileName("castle-07.plan", "castle", ExportFormat::kPlan));
  EXPECT_TRUE(IsExportFileName("castle-123.plan", "castle", ExportFormat::kPlan));
  EXPECT_FALSE(IsExportFileName("castle-7.plan", "castle", ExportFormat::kPlan));  // not ours
  EXPECT_FALSE(IsExportFileName("castle-07.kml", "castle", ExportFormat::kPlan));
  EXPECT_FALSE(IsExportFileName("castles-07.plan", "castle", ExportFormat::kPlan));
  EXPECT_FALSE(IsExportFileName("castle-07-part1.plan", "castle", ExportFormat::kPlan));
  EXPECT_TRUE(IsExportFileName("castle-03-part2.csv", "castle", ExportFormat::kLitchi));
  EXPECT_TRUE(IsExportFileName("castle-part2.csv", "castle", ExportFormat::kLitchi));
  EXPECT_TRUE(IsExportFileName("castle-02.kmz", "castle", ExportFormat::kWpml));
  EXPECT_FALSE(IsExportFileName("castle-02.tmp-1234.kmz", "castle", ExportFormat::kWpml));
  // Each name ExportMission gives is one.
  Mission mission = DemoMission();
  mission.flights.push_back(mission.flights[0]);  // two flights: one file each
  for (const ExportFormat format :
       {ExportFormat::kPlan, ExportFormat::kWaypoints, ExportFormat::kKml, ExportFormat::kGeoJson,
        ExportFormat::kLitchi, ExportFormat::kWpml}) {
    StatusOr<ExportResult> result = ExportMission(mission, "m", Options(format));
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    for (const ExportedFile& file : result->files) {
      EXPECT_TRUE(IsExportFileName(file.name, "m", format)) << file.name;
    }
  }
}

}  // namespace
}  // namespace scanplan
