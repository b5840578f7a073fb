// `scanplan survey` run as a user runs it: the built binary, its exit code,
// what it prints and the mission file it writes.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "cli_runner.h"
#include "scanplan/io/mission.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::ReadWholeFile;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

// PINHOLE 1000 x 800, f = 1000: at GSD 0.02 the drone flies 20 m up and a
// photo covers 20 m across x 16 m along.
constexpr char kCamera[] = "--camera PINHOLE,1000,800,1000,1000,500,400";

class CliSurveyTest : public ::scanplan::testing::CliTest {
 protected:
  std::string Out(const std::string& name) const { return " --out " + (dir_ / name).string(); }
};

TEST_F(CliSurveyTest, RectangleHandCount) {
  // 96 x 60 m, overlaps 0.5, no margin: 6 lines of 13 photos (see
  // survey_test.cc).
  const CliResult result =
      RunCli(std::string("survey --roi rect:0,0,96,60 --gsd 0.02 --front-overlap 0.5 "
                         "--side-overlap 0.5 --margin 0 ") +
             kCamera + Out("m.json"));
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("78 photos (78 nadir on 6 lines"));
  const auto mission = ReadMission(dir_ / "m.json");
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  EXPECT_EQ(mission->NumCaptures(), 78u);
  EXPECT_DOUBLE_EQ(mission->metadata["survey"]["altitude_m"].get<double>(), 20.0);
  ASSERT_TRUE(mission->camera.has_value());
  EXPECT_EQ(mission->camera->width, 1000);
  EXPECT_EQ(mission->home_in_enu, Eigen::Vector3d::Zero());
}

TEST_F(CliSurveyTest, SameInputsGiveTheSameBytes) {
  const std::string args =
      "survey --roi '0,0;100,0;100,30;30,30;30,100;0,100' --altitude 25 --oblique --orbit "
      "--camera sim640 --home 5,-5,0";
  ASSERT_EQ(RunCli(args + Out("a.json")).exit_code, 0);
  ASSERT_EQ(RunCli(args + Out("b.json")).exit_code, 0);
  const std::string a = ReadWholeFile(dir_ / "a.json");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, ReadWholeFile(dir_ / "b.json"));
  const auto mission = ReadMission(dir_ / "a.json");
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  EXPECT_EQ(mission->flights.size(), 6u);  // nadir, 4 oblique, orbit
  EXPECT_EQ(mission->home_in_enu, Eigen::Vector3d(5, -5, 0));
}

TEST_F(CliSurveyTest, RoiFromTextAndGeoJsonFiles) {
  const std::string common = " --altitude 20 --camera sim1000";
  ASSERT_EQ(RunCli("survey --roi '0,0;40,0;40,30;0,30'" + common + Out("inline.json")).exit_code,
            0);
  const fs::path text = Write("roi.txt", "# x y\n0 0\n40,0\n\n40 30\n0 30\n0 0\n");
  const CliResult from_text = RunCli("survey --roi @" + text.string() + common + Out("text.json"));
  ASSERT_EQ(from_text.exit_code, 0) << from_text.err;
  const fs::path geojson =
      Write("roi.geojson",
            R"({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {},
          "geometry": {"type": "Polygon",
                       "coordinates": [[[0, 0], [40, 0], [40, 30], [0, 30], [0, 0]]]}}]})");
  const CliResult from_json =
      RunCli("survey --roi @" + geojson.string() + common + Out("geo.json"));
  ASSERT_EQ(from_json.exit_code, 0) << from_json.err;
  const std::string expected = ReadWholeFile(dir_ / "inline.json");
  EXPECT_EQ(ReadWholeFile(dir_ / "text.json"), expected);
  EXPECT_EQ(ReadWholeFile(dir_ / "geo.json"), expected);
}

TEST_F(CliSurveyTest, CameraPresets) {
  // Phantom 3: fx = 3.61 / 6.17 x 4000 = 2340.36 px; 1.71 cm/px -> 40.02 m.
  ASSERT_EQ(RunCli("survey --roi rect:0,0,100,80 --gsd 0.0171 --camera phantom3" + Out("p.json"))
                .exit_code,
            0);
  const auto phantom = ReadMission(dir_ / "p.json");
  ASSERT_TRUE(phantom.ok());
  EXPECT_NEAR(phantom->metadata["survey"]["altitude_m"].get<double>(), 40.020, 1e-3);
  EXPECT_EQ(phantom->camera->width, 4000);
  EXPECT_EQ(phantom->camera->height, 2250);
  // sim640: 60 degrees over 640 px: fx = 320 / tan(30) = 554.26 px.
  ASSERT_EQ(
      RunCli("survey --roi rect:0,0,50,50 --gsd 0.02 --camera sim640" + Out("s.json")).exit_code,
      0);
  const auto sim = ReadMission(dir_ / "s.json");
  ASSERT_TRUE(sim.ok());
  EXPECT_NEAR(sim->camera->FocalLengthX(), 554.256, 1e-3);
  EXPECT_NEAR(sim->metadata["survey"]["altitude_m"].get<double>(), 11.085, 1e-3);
  for (const char* preset : {"sim1000", "mavic3"}) {
    EXPECT_EQ(RunCli(std::string("survey --roi rect:0,0,100,100 --altitude 40 --camera ") + preset +
                     Out("x.json"))
                  .exit_code,
              0)
        << preset;
  }
}

TEST_F(CliSurveyTest, BadInputExitsWithOneAndSaysWhy) {
  struct Case {
    std::string args;
    std::string message;
  };
  const std::string roi = " --roi rect:0,0,50,40";
  const std::string cam = std::string(" ") + kCamera;
  const std::vector<Case> cases = {
      {" --roi '0,0;10,0' --altitude 20" + cam, "--roi: ROI has 2 vertices"},
      {" --roi '0,0;10,10;10,0;0,10' --altitude 20" + cam,
       "ROI edges 0 (vertex 0 -> 1) and 2 (vertex 2 -> 3) intersect"},
      {" --roi '0,0;10,0;3,x' --altitude 20" + cam, "--roi: vertex 2 '3,x' is not two numbers"},
      {" --roi rect:0,0,0,10 --altitude 20" + cam, "is an empty rectangle"},
      {" --roi @" + (dir_ / "missing.txt").string() + " --altitude 20" + cam, "no such file"},
      {roi + " --altitude 20 --front-overlap 0" + cam, "--front-overlap = 0 must be in (0, 1)"},
      {roi + " --altitude 20 --front-overlap 1" + cam, "--front-overlap = 1 must be in (0, 1)"},
      {roi + " --altitude 20 --front-overlap 1.2" + cam, "--front-overlap = 1.2 must be in (0, 1)"},
      {roi + " --altitude 20 --side-overlap 1.2" + cam, "--side-overlap = 1.2 must be in (0, 1)"},
      {roi + " --gsd 0" + cam, "--gsd = 0 must be > 0"},
      {roi + " --gsd=-0.01" + cam, "--gsd = -0.01 must be > 0"},
      {roi + " --altitude 0" + cam, "--altitude = 0 must be > 0"},
      {roi + " --altitude=-5" + cam, "--altitude = -5 must be > 0"},
      {roi + " --altitude 20 --gsd 0.02" + cam, "exactly one of --altitude and --gsd"},
      {roi + cam, "but neither is"},
      {roi + " --gsd 0.001" + cam, "needs an altitude of 1.000 m with this camera"},
      {roi + " --altitude 20 --camera PINHOLE,640,480,500", "PINHOLE needs W,H and 4 parameters"},
      {roi + " --altitude 20 --camera FISHEYE,640,480,500", "unknown camera model 'FISHEYE'"},
      {roi + " --altitude 20 --camera nikon", "--camera: 'nikon' is neither a preset"},
      {roi + " --altitude 20 --home 1,2" + cam, "--home: '1,2' is not three numbers"},
      // Finite but absurd: never written as a mission (its exports would
      // hold inf or null heights).
      {roi + " --altitude 20 --home 1e308,0,0" + cam, "more than 1000 km from the local frame"},
      {roi + " --altitude 20 --ground-height 1e308" + cam, "is not a ground height"},
  };
  for (const Case& c : cases) {
    const CliResult result = RunCli("survey" + c.args + Out("bad.json"));
    EXPECT_EQ(result.exit_code, 1) << c.args << "\n" << result.err;
    EXPECT_THAT(result.err, HasSubstr("scanplan survey: error: ")) << c.args;
    EXPECT_THAT(result.err, HasSubstr(c.message)) << c.args;
    EXPECT_FALSE(fs::exists(dir_ / "bad.json")) << c.args;
  }
  // A broken ROI file names the file and line.
  const fs::path text = Write("roi.txt", "0 0\n10 0\n3 x\n");
  const CliResult bad_line = RunCli("survey --roi @" + text.string() + " --altitude 20" + cam);
  EXPECT_EQ(bad_line.exit_code, 1);
  EXPECT_THAT(bad_line.err, HasSubstr("roi.txt:3: '3 x' is not two numbers"));
  const fs::path hole = Write(
      "hole.geojson",
      R"({"type": "Polygon", "coordinates": [[[0,0],[9,0],[9,9],[0,9]], [[1,1],[2,1],[2,2]]]})");
  const CliResult bad_json = RunCli("survey --roi @" + hole.string() + " --altitude 20" + cam);
  EXPECT_EQ(bad_json.exit_code, 1);
  EXPECT_THAT(bad_json.err, HasSubstr("holes are not supported"));
  // Found by fuzz_cli_values: a Polygon (or FeatureCollection) without its
  // member was undefined behaviour (nlohmann's const operator[]), an abort
  // under the sanitizers; now named.
  for (const auto& [content, message] : std::vector<std::pair<std::string, std::string>>{
           {R"({"type":"Polygon","coordinatWes":[[[0,0],[41,0],[40,30],[0,0]]]})",
            "(top level).coordinates must be an array of rings"},
           {R"({"type":"FeatureCollection"})", "features must hold exactly one Feature"},
           {R"({"type":"Feature","geometry":null})", "has type '', not Polygon"}}) {
    const CliResult missing =
        RunCli("survey --roi @" + Write("m.geojson", content).string() + " --altitude 20" + cam);
    EXPECT_EQ(missing.exit_code, 1) << content;
    EXPECT_THAT(missing.err, HasSubstr(message)) << content;
  }
}

TEST_F(CliSurveyTest, UsageErrorsExitWithTwo) {
  EXPECT_EQ(RunCli(std::string("survey --altitude 20 ") + kCamera).exit_code, 2);  // no --roi
  EXPECT_EQ(RunCli("survey --roi rect:0,0,9,9 --altitude 20").exit_code, 2);       // no --camera
  EXPECT_EQ(RunCli(std::string("survey --roi rect:0,0,9,9 --altitude high ") + kCamera).exit_code,
            2);
  const CliResult help = RunCli("survey --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("--oblique-pitch"));
}

}  // namespace
}  // namespace scanplan
