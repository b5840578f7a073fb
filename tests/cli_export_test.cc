// `scanplan export` run as a user runs it, on a mission planned for the
// castle (scene -> views -> plan, about 15 s), and every file it writes read
// back by third-party parsers: GDAL's ogrinfo (KML, GeoJSON, Litchi CSV, the
// KMZ's waylines), xmllint (KML, WPML) and the npm parsers of tests/js
// (@tmcw/togeojson + @xmldom/xmldom, @placemarkio/check-geojson, jszip, and
// node-mavlink for .plan and .waypoints: MAVLink's own definitions).
// scripts/install_deps.sh installs them all; a missing one fails the test.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "scanplan/io/mission.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

using ::scanplan::testing::RunShell;

// ogrinfo -so's "Layer name: X" ... "Feature Count: N" pairs (by hand:
// GCC 12's std::regex trips -Wmaybe-uninitialized under the sanitizers).
std::map<std::string, int> OgrLayerCounts(const std::string& ogrinfo) {
  std::map<std::string, int> counts;
  const std::string layer = "Layer name: ", count = "Feature Count: ";
  for (size_t at = ogrinfo.find(layer); at != std::string::npos; at = ogrinfo.find(layer, at)) {
    at += layer.size();
    const std::string name = ogrinfo.substr(at, ogrinfo.find('\n', at) - at);
    const size_t c = ogrinfo.find(count, at);
    if (c == std::string::npos) break;
    counts[name] = std::stoi(ogrinfo.substr(c + count.size()));
  }
  return counts;
}

const fs::path kReaders = fs::path(SCANPLAN_TEST_DATA_DIR).parent_path() / "js";

class CliExportTest : public ::testing::Test {
 protected:
  // One castle mission for the suite: views of the whole ground truth at
  // 4 cm/px, planned from the ground truth itself.
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("scanplan_cli_export_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    const std::string d = dir_->string();
    const CliResult scene = RunCli("scene --kind castle --out " + d + "/castle.obj");
    ASSERT_EQ(scene.exit_code, 0) << scene.err;
    const CliResult views =
        RunCli("views --mesh " + d +
               "/castle.obj --roi rect:-34,-34,34,34 --home 0,-42,3.6 "
               "--camera PINHOLE,640,480,554.26,554.26,320,240 --gsd 0.04 --target all --out " +
               d + "/views.json");
    ASSERT_EQ(views.exit_code, 0) << views.err;
    const CliResult plan =
        RunCli("plan --mesh " + d + "/castle.obj --views " + d +
               "/views.json --roi rect:-40,-50,40,40 --max-flight-time-s 600 --out " + d +
               "/mission.json");
    ASSERT_EQ(plan.exit_code, 0) << plan.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }
  static CliResult Export(const std::string& format, const std::string& out,
                          const std::string& extra = "") {
    return RunCli("export --mission " + Path("mission.json") +
                  " --origin 47.397742,8.545594,488 --format " + format + " --out " + Path(out) +
                  " " + extra);
  }

  static fs::path* dir_;
};

fs::path* CliExportTest::dir_ = nullptr;

TEST_F(CliExportTest, AllSixFormatsOfACastleMissionReadByThirdPartyParsers) {
  const StatusOr<Mission> mission = ReadMission(Path("mission.json"));
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  const size_t flights = mission->flights.size();
  ASSERT_GE(flights, 2u);  // the castle needs several batteries
  std::vector<size_t> photos, waypoints;
  for (const Flight& flight : mission->flights) {
    size_t n = 0;
    for (const Waypoint& w : flight.waypoints) n += w.capture ? 1 : 0;
    photos.push_back(n);
    waypoints.push_back(flight.waypoints.size());
  }
  const size_t all_photos = mission->NumCaptures();
  ASSERT_GT(all_photos, 100u);
  auto flight_file = [&](const std::string& stem, size_t f, const std::string& ext) {
    return Path(fmt::format("{}-{:02}{}", stem, f + 1, ext));
  };

  // QGroundControl .plan: one per flight, one photo command per capture.
  const CliResult plan = Export("plan", "castle.plan");
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  for (size_t f = 0; f < flights; ++f) {
    const ordered_json json =
        ordered_json::parse(::scanplan::testing::ReadWholeFile(flight_file("castle", f, ".plan")));
    size_t shots = 0;
    for (const ordered_json& item : json["mission"]["items"]) shots += item["command"] == 2000;
    EXPECT_EQ(shots, photos[f]) << f;
    EXPECT_EQ(json["mission"]["items"].back()["command"], 20);
  }

  // QGC WPL 110 (ArduPilot by default): one DO_DIGICAM_CONTROL per photo.
  const CliResult wpl = Export("waypoints", "castle.waypoints");
  ASSERT_EQ(wpl.exit_code, 0) << wpl.err;
  for (size_t f = 0; f < flights; ++f) {
    const std::string text =
        ::scanplan::testing::ReadWholeFile(flight_file("castle", f, ".waypoints"));
    EXPECT_EQ(text.rfind("QGC WPL 110\n", 0), 0u);
    size_t shots = 0;
    for (size_t at = text.find("\t203\t"); at != std::string::npos;
         at = text.find("\t203\t", at + 1))
      ++shots;
    EXPECT_EQ(shots, photos[f]) << f;
  }
  // Both read by node-mavlink: every item a MAV_CMD in a known MAV_FRAME, sent
  // through MISSION_ITEM_INT and back unchanged; the photo and return commands
  // counted by their MAVLink names.
  std::string mavlink_files;
  for (size_t f = 0; f < flights; ++f) {
    mavlink_files +=
        " " + flight_file("castle", f, ".plan") + " " + flight_file("castle", f, ".waypoints");
  }
  const CliResult mavlink =
      RunShell("node " + (kReaders / "read_exports.mjs").string() + mavlink_files);
  ASSERT_EQ(mavlink.exit_code, 0) << mavlink.out;
  std::vector<ordered_json> items;
  for (size_t start = 0, end; (end = mavlink.out.find('\n', start)) != std::string::npos;
       start = end + 1) {
    items.push_back(ordered_json::parse(mavlink.out.substr(start, end - start)));
  }
  ASSERT_EQ(items.size(), 2 * flights) << mavlink.out;
  for (size_t f = 0; f < flights; ++f) {
    const ordered_json& px4 = items[2 * f];
    const ordered_json& ardupilot = items[2 * f + 1];
    EXPECT_EQ(px4["commands"]["IMAGE_START_CAPTURE"], photos[f]) << px4.dump();
    EXPECT_EQ(ardupilot["commands"]["DO_DIGICAM_CONTROL"], photos[f]) << ardupilot.dump();
    for (const ordered_json* read : {&px4, &ardupilot}) {
      EXPECT_EQ((*read)["commands"]["NAV_TAKEOFF"], 1) << read->dump();
      EXPECT_EQ((*read)["commands"]["NAV_RETURN_TO_LAUNCH"], 1) << read->dump();
      EXPECT_GE((*read)["commands"]["NAV_WAYPOINT"].get<size_t>(), waypoints[f]) << read->dump();
    }
  }

  // KML: xmllint, ogrinfo (a layer per flight folder: its path and photos;
  // the document's layer: the take-off), togeojson.
  const CliResult kml = Export("kml", "castle.kml");
  ASSERT_EQ(kml.exit_code, 0) << kml.err;
  CliResult lint = RunShell("xmllint --noout " + Path("castle.kml"));
  EXPECT_EQ(lint.exit_code, 0) << lint.out;
  CliResult ogr = RunShell("ogrinfo -ro -al -so " + Path("castle.kml"));
  ASSERT_EQ(ogr.exit_code, 0) << ogr.out;
  std::map<std::string, int> layers = OgrLayerCounts(ogr.out);
  EXPECT_EQ(layers["castle"], 1) << ogr.out;
  for (size_t f = 0; f < flights; ++f) {
    EXPECT_EQ(layers[fmt::format("Flight {}", f + 1)], static_cast<int>(1 + photos[f])) << ogr.out;
  }

  // GeoJSON: ogrinfo and check-geojson: take-off + a path per flight + photos.
  const CliResult geojson = Export("geojson", "castle.geojson");
  ASSERT_EQ(geojson.exit_code, 0) << geojson.err;
  ogr = RunShell("ogrinfo -ro -al -so " + Path("castle.geojson"));
  ASSERT_EQ(ogr.exit_code, 0) << ogr.out;
  layers = OgrLayerCounts(ogr.out);
  ASSERT_EQ(layers.size(), 1u) << ogr.out;
  EXPECT_EQ(layers.begin()->second, static_cast<int>(1 + flights + all_photos));

  // Litchi CSV: ogrinfo reads every part; parts of at most 99 waypoints.
  const CliResult litchi = Export("litchi", "castle.csv");
  ASSERT_EQ(litchi.exit_code, 0) << litchi.err;
  int litchi_points = 0;
  int litchi_files = 0;
  for (const auto& entry : fs::directory_iterator(*dir_)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("castle-", 0) != 0 || entry.path().extension() != ".csv") continue;
    ++litchi_files;
    ogr = RunShell(
        "ogrinfo -ro -al -so -oo X_POSSIBLE_NAMES=longitude -oo Y_POSSIBLE_NAMES=latitude " +
        entry.path().string());
    ASSERT_EQ(ogr.exit_code, 0) << ogr.out;
    layers = OgrLayerCounts(ogr.out);
    ASSERT_EQ(layers.size(), 1u) << ogr.out;
    EXPECT_LE(layers.begin()->second, 99) << name;
    EXPECT_THAT(ogr.out, HasSubstr("Geometry: Point")) << name;
    litchi_points += layers.begin()->second;
  }
  EXPECT_GE(litchi_files, static_cast<int>(flights));
  EXPECT_GT(litchi_points, static_cast<int>(all_photos));

  // DJI WPML: each member well-formed (xmllint), the waylines read by
  // ogrinfo through /vsizip/: home, every waypoint, home.
  const CliResult wpml = Export("wpml", "castle.kmz");
  ASSERT_EQ(wpml.exit_code, 0) << wpml.err;
  std::vector<std::string> kmz_files;
  for (size_t f = 0; f < flights; ++f) {
    const std::string kmz = flight_file("castle", f, ".kmz");
    kmz_files.push_back(kmz);
    for (const char* member : {"wpmz/template.kml", "wpmz/waylines.wpml"}) {
      lint = RunShell("unzip -p " + kmz + " " + member + " | xmllint --noout -");
      EXPECT_EQ(lint.exit_code, 0) << member << ": " << lint.out;
    }
    ogr = RunShell("ogrinfo -ro -al -so /vsizip/" + kmz + "/wpmz/waylines.wpml");
    ASSERT_EQ(ogr.exit_code, 0) << ogr.out;
    layers = OgrLayerCounts(ogr.out);
    ASSERT_EQ(layers.size(), 1u) << ogr.out;
    EXPECT_EQ(layers.begin()->second, static_cast<int>(waypoints[f] + 2)) << kmz;
  }

  // The npm parsers.
  std::string files = Path("castle.kml") + " " + Path("castle.geojson");
  for (const std::string& kmz : kmz_files) files += " " + kmz;
  const CliResult node = RunShell("node " + (kReaders / "read_exports.mjs").string() + " " + files);
  ASSERT_EQ(node.exit_code, 0) << node.out;
  std::vector<ordered_json> reads;
  for (size_t start = 0, end; (end = node.out.find('\n', start)) != std::string::npos;
       start = end + 1) {
    reads.push_back(ordered_json::parse(node.out.substr(start, end - start)));
  }
  ASSERT_EQ(reads.size(), 2 + flights) << node.out;
  EXPECT_EQ(reads[0]["features"], 1 + flights + all_photos) << reads[0].dump();
  EXPECT_EQ(reads[0]["geometries"]["LineString"], flights);
  EXPECT_EQ(reads[0]["cameras"], all_photos);
  EXPECT_EQ(reads[1]["features"], 1 + flights + all_photos) << reads[1].dump();
  EXPECT_EQ(reads[1]["geometries"]["Point"], 1 + all_photos);
  for (size_t f = 0; f < flights; ++f) {
    const ordered_json& members = reads[2 + f]["members"];
    for (const char* member : {"wpmz/template.kml", "wpmz/waylines.wpml"}) {
      EXPECT_EQ(members[member]["placemarks"], waypoints[f] + 2) << member;
      EXPECT_EQ(members[member]["photos"], photos[f]) << member;
    }
  }
}

// A small mission of its own (no castle to plan) for the tests below.
class CliExportInputTest : public ::scanplan::testing::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    Write("mission.json", R"({"format": "scanplan-mission", "version": 1, "origin": null,
      "home": [0, 0, 20], "camera": null, "flights": [{"waypoints": [
        {"position": [20, 30, 25], "yaw_deg": 306.87, "gimbal_pitch_deg": -38.66,
         "capture": true, "speed_mps": 3}]}]})");
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
};

TEST_F(CliExportInputTest, TheReadersRejectABrokenFile) {
  // The checks above can fail: a truncated KML and a 4-value position.
  const std::string kml = Path("broken.kml");
  std::ofstream(kml) << "<kml xmlns=\"http://www.opengis.net/kml/2.2\"><Document>";
  EXPECT_NE(RunShell("xmllint --noout " + kml).exit_code, 0);
  const std::string geojson = Path("broken.geojson");
  std::ofstream(geojson)
      << R"({"type":"FeatureCollection","features":[{"type":"Feature",)"
         R"("properties":{},"geometry":{"type":"Point","coordinates":[1,2,3,4]}}]})";
  const CliResult node =
      RunShell("node " + (kReaders / "read_exports.mjs").string() + " " + kml + " " + geojson);
  EXPECT_EQ(node.exit_code, 1) << node.out;
  EXPECT_THAT(node.out, HasSubstr("2 or 3 elements"));
}

TEST_F(CliExportInputTest, BadInputExitsOneWithAClearMessage) {
  struct Case {
    std::string args;
    std::string message;
  };
  const std::string mission = " --mission " + Path("mission.json");
  const std::vector<Case> cases = {
      {"export" + mission + " --format plan --out " + Path("x.plan"),
       "--origin LAT,LON,H_AMSL is needed"},
      {"export" + mission + " --origin 91,8,400 --format plan --out " + Path("x.plan"),
       "latitude_deg = 91 is outside [-90, 90]"},
      {"export" + mission + " --origin 47,8 --format plan --out " + Path("x.plan"), "--origin"},
      {"export" + mission + " --origin 47,8,400 --format mavlink --out " + Path("x.plan"),
       "--format mavlink is not a known format"},
      {"export" + mission + " --origin 47,8,400 --format plan --out " + Path("x.json"),
       "a plan export is a .plan file"},
      {"export" + mission + " --origin 47,8,400 --format plan --firmware inav --out " +
           Path("x.plan"),
       "--firmware inav"},
      {"export" + mission + " --origin 47,8,400 --format wpml --gimbal-range -90,-60 --out " +
           Path("x.kmz"),
       "outside the gimbal's range [-90, -60]"},
      {"export --mission " + Path("none.json") + " --origin 47,8,400 --format kml --out " +
           Path("x.kml"),
       "none.json"},
      {"export" + mission + " --origin 47,8,400 --format wpml --out " + Path("x.kmz") +
           " --settle -1",
       "--settle = -1 is outside [0, 60]"},
  };
  for (const Case& c : cases) {
    const CliResult result = RunCli(c.args);
    EXPECT_EQ(result.exit_code, 1) << c.args << "\n" << result.err;
    EXPECT_THAT(result.err, HasSubstr(c.message)) << c.args;
  }
  EXPECT_FALSE(fs::exists(Path("x.plan")));
  EXPECT_FALSE(fs::exists(Path("x.kmz")));
  // A number too large for a double is bad input named by its file, not an
  // internal error (the JSON library's out_of_range).
  std::ofstream(Path("huge.json")) << R"({"format": "scanplan-mission", "version": 1e400})";
  const CliResult huge = RunCli("export --mission " + Path("huge.json") +
                                " --origin 47,8,400 --format plan --out " + Path("y.plan"));
  EXPECT_EQ(huge.exit_code, 1) << huge.err;
  EXPECT_THAT(huge.err, HasSubstr("huge.json"));
  // And the same mission with an origin exports. Over an earlier export of
  // three flights: its flight files go (a pilot could fly a stale one), a
  // file of another name stays.
  for (const char* stale : {"x-01.plan", "x-02.plan", "x-03.plan", "x-2.plan", "y-01.plan"}) {
    std::ofstream(Path(stale)) << "{}";
  }
  const CliResult good =
      RunCli("export" + mission + " --origin 47,8,400 --format plan --out " + Path("x.plan"));
  EXPECT_EQ(good.exit_code, 0) << good.err;
  EXPECT_THAT(good.out, HasSubstr("1 flight(s), 1 waypoints, 1 photos -> 1 plan file(s)"));
  EXPECT_THAT(good.out,
              HasSubstr("removed " + Path("x-03.plan") + " (a file of an earlier export"));
  EXPECT_TRUE(fs::exists(Path("x.plan")));
  for (const char* gone : {"x-01.plan", "x-02.plan", "x-03.plan"}) {
    EXPECT_FALSE(fs::exists(Path(gone))) << gone;
  }
  EXPECT_TRUE(fs::exists(Path("x-2.plan")));
  EXPECT_TRUE(fs::exists(Path("y-01.plan")));
}

}  // namespace
}  // namespace scanplan
