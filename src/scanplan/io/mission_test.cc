#include "scanplan/io/mission.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

Mission MakeMission() {
  Mission mission;
  mission.origin = GeodeticPoint{.latitude_deg = 48.1, .longitude_deg = 17.1, .height_m = 180.5};
  mission.home_in_enu = {0, 0, 0};
  mission.camera = *Camera::Create(CameraModelId::kPinhole, 640, 480, {500, 500, 320, 240});
  Flight flight;
  flight.waypoints.push_back(Waypoint{.position_in_enu = {0, 0, 30},
                                      .yaw_deg = 0,
                                      .gimbal_pitch_deg = -90,
                                      .capture = false,
                                      .speed_mps = 3,
                                      .kind = "transit"});
  flight.waypoints.push_back(Waypoint{.position_in_enu = {40, 0, 30},
                                      .yaw_deg = 90.25,
                                      .gimbal_pitch_deg = -45,
                                      .capture = true,
                                      .speed_mps = 5,
                                      .hold_s = 1.5,
                                      .look_at_in_enu = Eigen::Vector3d(50, 0, 0),
                                      .view_id = 7,
                                      .kind = "view"});
  mission.flights = {flight, flight};
  mission.metadata["generator"] = "test";
  return mission;
}

class MissionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("scanplan_mission_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(MissionTest, CountsAndLength) {
  const Mission mission = MakeMission();
  EXPECT_EQ(mission.NumWaypoints(), 4u);
  EXPECT_EQ(mission.NumCaptures(), 2u);
  // Each flight: up 30, across 40, back along the hypotenuse 50.
  EXPECT_DOUBLE_EQ(mission.PathLengthM(), 2 * (30 + 40 + 50));
}

TEST_F(MissionTest, RoundTripIsByteExact) {
  const fs::path path = dir_ / "sub" / "mission.json";
  ASSERT_TRUE(WriteMission(MakeMission(), path).ok());
  StatusOr<Mission> read = ReadMission(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->NumCaptures(), 2u);
  EXPECT_EQ(read->flights[0].waypoints[1].view_id, 7);
  EXPECT_EQ(*read->flights[0].waypoints[1].look_at_in_enu, Eigen::Vector3d(50, 0, 0));
  EXPECT_EQ(read->camera->params, (std::vector<double>{500, 500, 320, 240}));
  EXPECT_EQ(read->origin->height_m, 180.5);
  EXPECT_EQ(read->metadata["generator"], "test");
  const fs::path again = dir_ / "again.json";
  ASSERT_TRUE(WriteMission(*read, again).ok());
  EXPECT_EQ(*ReadTextFile(path, "mission"), *ReadTextFile(again, "mission"));
}

TEST_F(MissionTest, TakeoffBelowHome) {
  Mission mission = MakeMission();
  EXPECT_EQ(mission.TakeoffInEnu(), mission.home_in_enu);
  // Without a take-off the file has no "takeoff" key (older missions keep
  // their bytes).
  EXPECT_FALSE(MissionToJson(mission).contains("takeoff"));
  mission.home_in_enu = {1, 2, 3};
  mission.takeoff_in_enu = Eigen::Vector3d(1, 2, 0.5);
  const fs::path path = dir_ / "takeoff.json";
  ASSERT_TRUE(WriteMission(mission, path).ok());
  StatusOr<Mission> read = ReadMission(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->TakeoffInEnu(), Eigen::Vector3d(1, 2, 0.5));
  // Beside home, or above it: refused.
  mission.takeoff_in_enu = Eigen::Vector3d(1.1, 2, 0.5);
  EXPECT_THAT(mission.Validate().message(), HasSubstr("must be directly below home"));
  mission.takeoff_in_enu = Eigen::Vector3d(1, 2, 3.5);
  EXPECT_THAT(mission.Validate().message(), HasSubstr("must be directly below home"));
}

TEST_F(MissionTest, WaypointPoseLooksWhereYawAndPitchSay) {
  const Waypoint waypoint{.position_in_enu = {0, 0, 10}, .yaw_deg = 90, .gimbal_pitch_deg = -45};
  const Eigen::Vector3d in_cam = waypoint.CamFromWorld() * Eigen::Vector3d(10, 0, 0);
  EXPECT_NEAR(in_cam.x(), 0.0, 1e-12);
  EXPECT_NEAR(in_cam.y(), 0.0, 1e-12);
  EXPECT_NEAR(in_cam.z(), std::sqrt(200.0), 1e-12);
}

struct BadCase {
  const char* name;
  std::string edit_from;
  std::string edit_to;
  const char* message;
};

TEST_F(MissionTest, BadFieldsNameTheirPath) {
  const std::string good = MissionToJson(MakeMission()).dump(2);
  const std::vector<BadCase> cases = {
      {"speed", "\"speed_mps\": 5.0", "\"speed_mps\": 0", "flights[0].waypoints[1].speed_mps = 0"},
      {"yaw", "\"yaw_deg\": 90.25", "\"yaw_deg\": 400", "yaw_deg = 400 is outside [0, 360)"},
      {"type", "\"capture\": true", "\"capture\": 1", "waypoints[1].capture must be true or false"},
      {"position", "\"position\": [\n", "\"position\": [\n1,\n", "position must be [x, y, z]"},
      {"format", "scanplan-mission", "other", "not a scanplan mission"},
      {"version", "\"version\": 1", "\"version\": 2", "version 2 is not supported"},
      {"camera", "\"PINHOLE\"", "\"FISHEYE\"", "camera.model \"FISHEYE\""},
  };
  for (const BadCase& c : cases) {
    std::string text = good;
    const size_t at = text.find(c.edit_from);
    ASSERT_NE(at, std::string::npos) << c.name;
    text.replace(at, c.edit_from.size(), c.edit_to);
    const fs::path path = dir_ / (std::string(c.name) + ".json");
    std::ofstream(path) << text;
    const StatusOr<Mission> read = ReadMission(path);
    ASSERT_FALSE(read.ok()) << c.name;
    EXPECT_EQ(read.status().code(), StatusCode::kInvalidArgument) << c.name;
    EXPECT_THAT(read.status().message(), HasSubstr(c.message)) << c.name;
    EXPECT_THAT(read.status().message(), HasSubstr(path.string())) << c.name;
  }
}

TEST_F(MissionTest, MissingAndBrokenFiles) {
  EXPECT_EQ(ReadMission(dir_ / "none.json").status().code(), StatusCode::kNotFound);
  std::ofstream(dir_ / "broken.json") << "{\"format\": ";
  const StatusOr<Mission> broken = ReadMission(dir_ / "broken.json");
  EXPECT_EQ(broken.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(broken.status().message(), HasSubstr("broken.json: not valid JSON"));
}

}  // namespace
}  // namespace scanplan
