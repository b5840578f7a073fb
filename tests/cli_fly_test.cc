// `scanplan fly`, run as a user runs it: a box scene written as OBJ, missions
// written with WriteMission, the exit code, the report and the photos.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "scanplan/geometry/camera.h"
#include "scanplan/io/mission.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::ReadWholeFile;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;
using ::testing::Not;

class CliFlyTest : public ::scanplan::testing::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    scene_ = WriteBox();
  }

  // The box [0, 10]^3 as OBJ: 8 vertices, 12 triangles, counter-clockwise
  // seen from outside.
  fs::path WriteBox() {
    std::string obj;
    for (int i = 0; i < 8; ++i) {
      obj += "v " + std::to_string(i & 1 ? 10 : 0) + " " + std::to_string(i & 2 ? 10 : 0) + " " +
             std::to_string(i & 4 ? 10 : 0) + "\n";
    }
    obj +=
        "f 1 3 4\nf 1 4 2\nf 5 6 8\nf 5 8 7\nf 1 2 6\nf 1 6 5\n"
        "f 3 7 8\nf 3 8 4\nf 1 5 7\nf 1 7 3\nf 2 4 8\nf 2 8 6\n";
    const fs::path path = dir_ / "box.obj";
    std::ofstream(path) << obj;
    return path;
  }

  // A mission from home through `positions`, one flight, every waypoint a
  // capture looking at the box's centre, a 64 x 48 camera unless
  // `with_camera` is false.
  fs::path WriteMission(const std::string& name, const Eigen::Vector3d& home,
                        const std::vector<Eigen::Vector3d>& positions, bool capture = true,
                        bool with_camera = true) {
    Mission mission{.home_in_enu = home};
    if (with_camera) mission.camera = Camera::FromHorizontalFov(64, 48, 1.2);
    Flight flight;
    for (const Eigen::Vector3d& p : positions) {
      flight.waypoints.push_back(Waypoint{.position_in_enu = p,
                                          .gimbal_pitch_deg = -20.0,
                                          .capture = capture,
                                          .look_at_in_enu = Eigen::Vector3d(5, 5, 5)});
    }
    mission.flights.push_back(std::move(flight));
    const fs::path path = dir_ / name;
    EXPECT_TRUE(scanplan::WriteMission(mission, path).ok());
    return path;
  }

  // Orbit 3 m from every face at half height (see flight_check_test.cc).
  fs::path WriteSafeMission() {
    return WriteMission("safe.json", {-3, 5, 5},
                        {{-3, -3, 5}, {13, -3, 5}, {13, 13, 5}, {-3, 13, 5}});
  }

  // Segment 1 goes straight through the box at half height.
  fs::path WriteCollidingMission() {
    return WriteMission("colliding.json", {-5, 5, 15}, {{-5, 5, 5}, {15, 5, 5}, {15, 5, 15}});
  }

  std::string Fly(const fs::path& mission, const std::string& extra = "") {
    return "fly --scene " + scene_.string() + " --mission " + mission.string() + " --out " +
           out().string() + " --samples 1 " + extra;
  }

  nlohmann::json Report() {
    return nlohmann::json::parse(ReadWholeFile(out() / "flight_report.json"));
  }

  std::vector<std::string> Images() {
    std::vector<std::string> names;
    if (!fs::exists(out() / "images")) return names;
    for (const auto& entry : fs::directory_iterator(out() / "images")) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path out() const { return dir_ / "out"; }

  fs::path scene_;
};

TEST_F(CliFlyTest, SafeMissionWritesTheReportAndThePhotos) {
  const CliResult result = RunCli(Fly(WriteSafeMission()));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("min clearance 3.000 m"));
  EXPECT_THAT(result.out, HasSubstr("0 violations, 4 photos"));
  const nlohmann::json report = Report();
  EXPECT_EQ(report["format"], "scanplan-flight-report");
  EXPECT_TRUE(report["ok"].get<bool>());
  EXPECT_NEAR(report["min_clearance_m"].get<double>(), 3.0, 1e-6);
  EXPECT_EQ(report["required_clearance_m"].get<double>(), 1.0);
  EXPECT_NEAR(report["path_length_m"].get<double>(), 64.0, 1e-9);
  EXPECT_EQ(report["segments_checked"], 5);
  EXPECT_TRUE(report["violations"].empty());
  EXPECT_TRUE(report["rendered"].get<bool>());
  ASSERT_EQ(report["photos"].size(), 4u);
  EXPECT_EQ(report["photos"][1]["name"], "f00_w0001.jpg");
  EXPECT_EQ(Images(), (std::vector<std::string>{"f00_w0000.jpg", "f00_w0001.jpg", "f00_w0002.jpg",
                                                "f00_w0003.jpg"}));
  EXPECT_TRUE(fs::exists(out() / "sparse" / "images.txt"));
  EXPECT_THAT(ReadWholeFile(out() / "sparse" / "images.txt"), HasSubstr("f00_w0003.jpg"));
  EXPECT_FALSE(fs::exists(out() / "depth"));
}

TEST_F(CliFlyTest, PngAndDepth) {
  const CliResult result = RunCli(Fly(WriteSafeMission(), "--format png --depth"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(Images().size(), 4u);
  EXPECT_EQ(Images().front(), "f00_w0000.png");
  EXPECT_TRUE(fs::exists(out() / "depth"));
  EXPECT_EQ(Report()["depth_dir"], "depth");
}

TEST_F(CliFlyTest, CollidingMissionFailsAndNamesTheSegment) {
  const CliResult result = RunCli(Fly(WriteCollidingMission()));
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("flight 0 segment 1 comes within 0.000 m of the scene at ("));
  EXPECT_THAT(result.err, HasSubstr("5.000, 5.000)"));
  EXPECT_THAT(result.err, HasSubstr("--allow-collisions"));
  const nlohmann::json report = Report();
  EXPECT_FALSE(report["ok"].get<bool>());
  EXPECT_EQ(report["min_clearance_m"].get<double>(), 0.0);
  EXPECT_EQ(report["min_segment"], 1);
  ASSERT_EQ(report["violations"].size(), 1u);
  EXPECT_EQ(report["violations"][0]["segment"], 1);
  EXPECT_EQ(report["violations"][0]["clearance_m"].get<double>(), 0.0);
  EXPECT_FALSE(report["rendered"].get<bool>());
  EXPECT_TRUE(Images().empty());  // nothing rendered
}

TEST_F(CliFlyTest, AllowCollisionsRendersAnyway) {
  const CliResult result = RunCli(Fly(WriteCollidingMission(), "--allow-collisions"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("1 violation, 3 photos"));
  EXPECT_FALSE(Report()["ok"].get<bool>());
  EXPECT_EQ(Report()["violations"].size(), 1u);
  EXPECT_EQ(Images().size(), 3u);
}

TEST_F(CliFlyTest, BigDroneViolatesTheSafeMission) {
  const CliResult result = RunCli(Fly(WriteSafeMission(), "--drone-radius 2 --margin 1.5"));
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("flight 0 segment 0 comes within 3.000 m"));
  EXPECT_THAT(result.err, HasSubstr("needs 3.500 m"));
  EXPECT_EQ(Report()["violations"].size(), 5u);
}

TEST_F(CliFlyTest, WaypointInsideTheBox) {
  const CliResult result =
      RunCli(Fly(WriteMission("inside.json", {-3, 5, 5}, {{-3, -3, 5}, {5, 5, 5}})));
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("flight 0 segment 1: (5.000, 5.000, 5.000) is inside a closed "
                                    "solid of the scene, 5.000 m from its surface"));
  EXPECT_EQ(Report()["waypoints_inside"], 1);
  EXPECT_TRUE(Report()["violations"][0]["inside_geometry"].get<bool>());
}

TEST_F(CliFlyTest, MissionWithoutCapturesNeedsNoCamera) {
  const fs::path mission = WriteMission("nophotos.json", {-3, 5, 5}, {{-3, 13, 5}},
                                        /*capture=*/false, /*with_camera=*/false);
  const CliResult result = RunCli(Fly(mission));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("0 photos"));
  EXPECT_NEAR(Report()["min_clearance_m"].get<double>(), 3.0, 1e-6);
  EXPECT_TRUE(Report()["photos"].empty());
  EXPECT_TRUE(Images().empty());
}

TEST_F(CliFlyTest, CapturesWithoutACamera) {
  const fs::path mission = WriteMission("nocamera.json", {-3, 5, 5}, {{-3, 13, 5}},
                                        /*capture=*/true, /*with_camera=*/false);
  const CliResult result = RunCli(Fly(mission));
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("nocamera.json"));
  EXPECT_THAT(result.err, HasSubstr("1 capture waypoint but no camera"));
}

TEST_F(CliFlyTest, BadInputs) {
  const fs::path mission = WriteSafeMission();
  const CliResult radius = RunCli(Fly(mission, "--drone-radius -1"));
  EXPECT_EQ(radius.exit_code, 1);
  EXPECT_THAT(radius.err, HasSubstr("--drone-radius = -1"));

  const CliResult missing_scene =
      RunCli("fly --scene " + (dir_ / "nothing.obj").string() + " --mission " + mission.string() +
             " --out " + out().string());
  EXPECT_EQ(missing_scene.exit_code, 1);
  EXPECT_THAT(missing_scene.err, HasSubstr("nothing.obj"));

  const CliResult missing_mission =
      RunCli("fly --scene " + scene_.string() + " --mission " + (dir_ / "none.json").string() +
             " --out " + out().string());
  EXPECT_EQ(missing_mission.exit_code, 1);
  EXPECT_THAT(missing_mission.err, HasSubstr("none.json"));

  std::ofstream(dir_ / "broken.json") << "{\"format\": ";
  const CliResult broken = RunCli(Fly(dir_ / "broken.json"));
  EXPECT_EQ(broken.exit_code, 1);
  EXPECT_THAT(broken.err, HasSubstr("broken.json"));

  EXPECT_EQ(RunCli(Fly(mission, "--format gif")).exit_code, 2);
  EXPECT_EQ(RunCli(Fly(mission, "--samples 0")).exit_code, 2);
  EXPECT_EQ(RunCli("fly --scene " + scene_.string()).exit_code, 2);  // --mission, --out required
  EXPECT_THAT(RunCli("fly --help").out, HasSubstr("--allow-collisions"));
}

TEST_F(CliFlyTest, SameInputsSameReport) {
  const fs::path mission = WriteSafeMission();
  ASSERT_EQ(RunCli(Fly(mission)).exit_code, 0);
  const std::string first = ReadWholeFile(out() / "flight_report.json");
  const std::string first_image = ReadWholeFile(out() / "images" / "f00_w0002.jpg");
  fs::remove_all(out());
  ASSERT_EQ(RunCli("-v " + Fly(mission)).exit_code, 0);
  EXPECT_EQ(ReadWholeFile(out() / "flight_report.json"), first);
  EXPECT_EQ(ReadWholeFile(out() / "images" / "f00_w0002.jpg"), first_image);
  EXPECT_THAT(first, Not(HasSubstr("seconds")));
}

}  // namespace
}  // namespace scanplan
