// `scanplan plan` end to end (issue 6): views around a 10 m box, planned
// from home beside it. Every view is flown once, every segment of the
// mission keeps the clearance from the box (checked here with the exact
// segment distance), and bad input is named.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "cli_runner.h"
#include "scanplan/geometry/primitives.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/io/mission.h"
#include "scanplan/mission/mission_time.h"
#include "scanplan/viewpoints/test_scene.h"
#include "scanplan/viewpoints/view_plan.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

class CliPlanTest : public ::scanplan::testing::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    box_ = MakeBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 10, 10));
    ASSERT_TRUE(WritePly(box_, dir_ / "box.ply").ok());
    // Eight views 5 m out from the middle of each side face, low and high,
    // each looking at the face; the -x ones are on the far side from home.
    ViewPlan plan{
        .camera = viewpoints_test::TestCamera(), .gsd_m_per_px = 0.01, .clearance_m = 2.0};
    const Eigen::Vector3d centre(5, 5, 0);
    const Eigen::Vector3d outward[4] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                        -Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY()};
    const double yaw[4] = {270.0, 180.0, 90.0, 0.0};
    for (int side = 0; side < 4; ++side) {
      for (const double z : {3.0, 8.0}) {
        const Eigen::Vector3d look = centre + 5.0 * outward[side] + Eigen::Vector3d(0, 0, z);
        plan.views.push_back({.id = static_cast<int>(plan.views.size()),
                              .position = look + 5.0 * outward[side],
                              .look_at = look,
                              .yaw_deg = yaw[side],
                              .gimbal_pitch_deg = 0.0,
                              .cluster = side});
      }
    }
    ASSERT_TRUE(WriteViewPlan(plan, dir_ / "views.json").ok());
  }

  std::string Plan(const std::string& extra) const {
    return "plan --mesh " + (dir_ / "box.ply").string() + " --views " +
           (dir_ / "views.json").string() + " --roi rect:-20,-20,30,30 --max-height 25 --out " +
           (dir_ / "mission.json").string() + " " + extra;
  }

  TriangleMesh box_;
};

TEST_F(CliPlanTest, EveryViewFlownOnceAndEverySegmentKeepsClearance) {
  for (const std::string method : {"default", "thesis"}) {
    const CliResult result = RunCli(Plan("--home 20,5,1 --tour-rounds 200 --method " + method));
    ASSERT_EQ(result.exit_code, 0) << result.err;
    EXPECT_THAT(result.out, HasSubstr("8 views, 8 flown"));
    StatusOr<Mission> mission = ReadMission(dir_ / "mission.json");
    ASSERT_TRUE(mission.ok()) << mission.status().ToString();
    std::multiset<int> flown;
    StatusOr<std::unique_ptr<RayCaster>> caster = RayCaster::Build(box_);
    ASSERT_TRUE(caster.ok());
    double min_distance = 1e300;
    for (const Flight& flight : mission->flights) {
      Eigen::Vector3d previous = mission->home_in_enu;
      for (const Waypoint& waypoint : flight.waypoints) {
        if (waypoint.capture) flown.insert(waypoint.view_id);
        min_distance =
            std::min(min_distance,
                     (*caster)->ClosestPointToSegment(previous, waypoint.position_in_enu).distance);
        previous = waypoint.position_in_enu;
      }
      min_distance = std::min(
          min_distance, (*caster)->ClosestPointToSegment(previous, mission->home_in_enu).distance);
    }
    EXPECT_EQ(flown, (std::multiset<int>{0, 1, 2, 3, 4, 5, 6, 7})) << method;
    EXPECT_GE(min_distance, 2.0 - 1e-9) << method;
    // Home to the far side and back is at least around the box: more than
    // the 2 x 20 m straight line through it.
    EXPECT_GT(mission->PathLengthM(), 40.0) << method;
  }
}

// A point the mesh lacks, 2.3 m below view 0 (at (15, 5, 3)): with
// --points the flight keeps 2 + 0.5 m from it, so view 0 is out of the zone
// (--point-margin 0: 2 m, and it is flown).
TEST_F(CliPlanTest, PointsTheMeshLacksAreKeptClearOfWithTheMargin) {
  // Seen by three photos (a two-view point would be left out).
  ColmapModel model;
  ASSERT_TRUE(model.AddCamera(1, viewpoints_test::TestCamera()).ok());
  const Eigen::Vector3d point(15, 5, 0.7);
  ColmapPoint3d seen{.point3d_id = 1, .xyz = point};
  for (uint32_t id = 1; id <= 3; ++id) {
    ASSERT_TRUE(model
                    .AddImage({.image_id = id,
                               .name = fmt::format("p{}.jpg", id),
                               .camera_id = 1,
                               .points2d = {ColmapPoint2D{}}})
                    .ok());
    seen.track.push_back({.image_id = id, .point2d_idx = 0});
  }
  ASSERT_TRUE(model.AddPoint3dWithTrack(seen).ok());
  ASSERT_TRUE(WriteColmapModel(model, dir_ / "model", ColmapFormat::kText).ok());
  const std::string points = "--home 20,5,1 --points " + (dir_ / "model").string();
  const CliResult kept = RunCli(Plan(points));
  ASSERT_EQ(kept.exit_code, 0) << kept.err;
  EXPECT_THAT(kept.out, HasSubstr("8 views, 7 flown (1 outside the zone"));
  StatusOr<Mission> mission = ReadMission(dir_ / "mission.json");
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  double min_distance = 1e300;
  for (const Flight& flight : mission->flights) {
    Eigen::Vector3d previous = mission->home_in_enu;
    for (const Waypoint& waypoint : flight.waypoints) {
      EXPECT_FALSE(waypoint.capture && waypoint.view_id == 0);
      // The point's distance to the segment previous -> waypoint.
      const Eigen::Vector3d d = waypoint.position_in_enu - previous;
      const double t = d.squaredNorm() > 0
                           ? std::clamp((point - previous).dot(d) / d.squaredNorm(), 0.0, 1.0)
                           : 0.0;
      min_distance = std::min(min_distance, (previous + t * d - point).norm());
      previous = waypoint.position_in_enu;
    }
  }
  EXPECT_GE(min_distance, 2.5 - 1e-6);
  EXPECT_EQ(mission->metadata.at("point_margin_m"), 0.5);
  EXPECT_EQ(mission->metadata.at("edge_extension_m"), 1.5);
  EXPECT_EQ(mission->metadata.at("point_rise_m"), 1.5);

  const CliResult no_margin = RunCli(Plan(points + " --point-margin 0"));
  ASSERT_EQ(no_margin.exit_code, 0) << no_margin.err;
  EXPECT_THAT(no_margin.out, HasSubstr("8 views, 8 flown"));

  const CliResult negative = RunCli(Plan(points + " --point-margin -1"));
  EXPECT_EQ(negative.exit_code, 1);
  EXPECT_THAT(negative.err, HasSubstr("--point-margin = -1"));
  const CliResult bad_extension = RunCli(Plan(points + " --edge-extension -2"));
  EXPECT_EQ(bad_extension.exit_code, 1);
  EXPECT_THAT(bad_extension.err, HasSubstr("--edge-extension = -2"));
  const CliResult bad_rise = RunCli(Plan(points + " --point-rise nan"));
  EXPECT_EQ(bad_rise.exit_code, 1);
  EXPECT_THAT(bad_rise.err, HasSubstr("--point-rise"));
  const CliResult missing = RunCli(Plan("--home 20,5,1 --points " + (dir_ / "nope").string()));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr("--points"));
}

TEST_F(CliPlanTest, ShortBatterySplitsIntoSeveralFlights) {
  const CliResult one = RunCli(Plan("--home 20,5,1 --tour-rounds 200"));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_THAT(one.out, HasSubstr(" 1 flights"));
  StatusOr<Mission> single = ReadMission(dir_ / "mission.json");
  ASSERT_TRUE(single.ok());
  const double one_flight_s = single->metadata["summary"]["time_s"].get<double>();
  // A battery for 60 % of that flight needs at least two flights, each
  // within it, and still flies every view.
  const double limit = 0.6 * one_flight_s;
  const CliResult several =
      RunCli(Plan(fmt::format("--home 20,5,1 --tour-rounds 200 --max-flight-time-s {}", limit)));
  ASSERT_EQ(several.exit_code, 0) << several.err;
  EXPECT_THAT(several.out, HasSubstr("8 views, 8 flown"));
  StatusOr<Mission> mission = ReadMission(dir_ / "mission.json");
  ASSERT_TRUE(mission.ok());
  EXPECT_GE(mission->flights.size(), 2u);
  EXPECT_EQ(mission->NumCaptures(), 8u);
  // Every flight, home to home with take-off, hovers, photos and landing,
  // fits the battery by the flight-time model plan uses (its defaults).
  StatusOr<FlightTimeModel> model = FlightTimeModel::Create();
  ASSERT_TRUE(model.ok());
  const MissionTime time = EstimateMissionTime(*mission, *model);
  ASSERT_EQ(time.flight_s.size(), mission->flights.size());
  for (size_t f = 0; f < time.flight_s.size(); ++f) {
    EXPECT_LE(time.flight_s[f], limit) << "flight " << f << " is longer than the battery";
    EXPECT_GT(time.flight_s[f], 0.0) << "flight " << f;
  }
  // The estimate is the one plan wrote, and splitting costs extra trips home.
  EXPECT_NEAR(time.total_s, mission->metadata["summary"]["time_s"].get<double>(), 1e-6);
  EXPECT_GT(time.total_s, one_flight_s);
}

TEST_F(CliPlanTest, SameInputsGiveTheSameMissionByteForByte) {
  ASSERT_EQ(RunCli(Plan("--home 20,5,1 --tour-rounds 2000")).exit_code, 0);
  const std::string first = ::scanplan::testing::ReadWholeFile(dir_ / "mission.json");
  ASSERT_EQ(RunCli(Plan("--home 20,5,1 --tour-rounds 2000")).exit_code, 0);
  EXPECT_EQ(::scanplan::testing::ReadWholeFile(dir_ / "mission.json"), first);
}

TEST_F(CliPlanTest, APointCloudIsAFullInput) {
  // The box's surface as a cloud of points 0.25 m apart (no faces): plan
  // keeps the clearance plus --cloud-margin (0.3 m) from every point, so
  // every segment keeps at least 2 m from the box, and the 8 views 5 m
  // out are flown.
  PointCloud cloud;
  for (int i = 0; i <= 40; ++i) {
    for (int j = 0; j <= 40; ++j) {
      const double u = 0.25 * i, v = 0.25 * j;
      for (const Eigen::Vector3d& p :
           {Eigen::Vector3d(0, u, v), Eigen::Vector3d(10, u, v), Eigen::Vector3d(u, 0, v),
            Eigen::Vector3d(u, 10, v), Eigen::Vector3d(u, v, 10)}) {
        cloud.positions.push_back(p);
      }
    }
  }
  ASSERT_TRUE(WritePly(cloud, dir_ / "box_cloud.ply").ok());
  const CliResult result =
      RunCli("plan --mesh " + (dir_ / "box_cloud.ply").string() + " --views " +
             (dir_ / "views.json").string() +
             " --roi rect:-20,-20,30,30 --max-height 25 --home 20,5,1 --tour-rounds 200 --out " +
             (dir_ / "mission.json").string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("8 views, 8 flown"));
  StatusOr<Mission> mission = ReadMission(dir_ / "mission.json");
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  EXPECT_EQ(mission->metadata["model_is_point_cloud"], true);
  StatusOr<std::unique_ptr<RayCaster>> caster = RayCaster::Build(box_);
  ASSERT_TRUE(caster.ok());
  for (const Flight& flight : mission->flights) {
    Eigen::Vector3d previous = mission->home_in_enu;
    for (const Waypoint& waypoint : flight.waypoints) {
      EXPECT_GE((*caster)->ClosestPointToSegment(previous, waypoint.position_in_enu).distance,
                2.0 - 1e-9);
      previous = waypoint.position_in_enu;
    }
  }
  // A margin that is no size is named.
  const CliResult bad = RunCli("plan --mesh " + (dir_ / "box_cloud.ply").string() + " --views " +
                               (dir_ / "views.json").string() +
                               " --roi rect:-20,-20,30,30 --home 20,5,1 --cloud-margin 0 --out " +
                               (dir_ / "m2.json").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.err, HasSubstr("--cloud-margin = 0"));
}

TEST_F(CliPlanTest, BadInputIsNamed) {
  const CliResult inside = RunCli(Plan("--home 5,5,5"));
  EXPECT_EQ(inside.exit_code, 1);
  EXPECT_THAT(inside.err, HasSubstr("home"));
  const CliResult outside = RunCli(Plan("--home 50,5,1"));
  EXPECT_EQ(outside.exit_code, 1);
  EXPECT_THAT(outside.err, HasSubstr("home"));
  const CliResult clearance = RunCli(Plan("--home 20,5,1 --clearance -1"));
  EXPECT_EQ(clearance.exit_code, 1);
  EXPECT_THAT(clearance.err, HasSubstr("--clearance"));
  // An ROI that holds only some of the views, then none of them.
  const CliResult unreachable = RunCli(
      "plan --mesh " + (dir_ / "box.ply").string() + " --views " + (dir_ / "views.json").string() +
      " --roi rect:-20,-20,12,30 --home -10,5,1 --out " + (dir_ / "m2.json").string());
  EXPECT_EQ(unreachable.exit_code, 0) << unreachable.err;
  EXPECT_THAT(unreachable.out, HasSubstr("8 views, 6 flown (2 outside the zone"));
  const CliResult none = RunCli(
      "plan --mesh " + (dir_ / "box.ply").string() + " --views " + (dir_ / "views.json").string() +
      " --roi rect:-20,-20,-6,30 --home -10,5,1 --out " + (dir_ / "m3.json").string());
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_THAT(none.err, HasSubstr("no view can be reached"));
  EXPECT_FALSE(fs::exists(dir_ / "m3.json"));
  const CliResult battery = RunCli(Plan("--home 20,5,1 --max-flight-time-s 10"));
  EXPECT_EQ(battery.exit_code, 1);
  EXPECT_THAT(battery.err, HasSubstr("too short for any view"));
  const CliResult no_views = RunCli(
      "plan --mesh " + (dir_ / "box.ply").string() + " --views " + (dir_ / "none.json").string() +
      " --roi rect:0,0,1,1 --home 0,0,0 --out " + (dir_ / "m.json").string());
  EXPECT_EQ(no_views.exit_code, 1);
  EXPECT_THAT(no_views.err, HasSubstr("none.json"));
  EXPECT_FALSE(fs::exists(dir_ / "m.json"));
}

}  // namespace
}  // namespace scanplan
