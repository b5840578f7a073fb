#include "scanplan/mission/mission_time.h"

#include <gtest/gtest.h>

namespace scanplan {
namespace {

StatusOr<FlightTimeModel> Model() {
  // No turn stops' ambiguity: 10 m/s, 10 m/s^2 horizontally and vertically.
  StatusOr<FlightTimeModel> model = FlightTimeModel::Create({.cruise_speed_mps = 10.0,
                                                             .horizontal_acceleration_mps2 = 10.0,
                                                             .climb_rate_mps = 10.0,
                                                             .descent_rate_mps = 10.0,
                                                             .vertical_acceleration_mps2 = 10.0,
                                                             .hover_time_s = 2.0,
                                                             .photo_time_s = 1.0,
                                                             .takeoff_time_s = 5.0,
                                                             .landing_time_s = 7.0});
  return model;
}

TEST(MissionTimeTest, HoldsSplitTheRunAndAddTheirTime) {
  const StatusOr<FlightTimeModel> made = Model();
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  const FlightTimeModel& model = *made;
  Mission mission;
  Waypoint a{.position_in_enu = {100, 0, 0}, .capture = true, .hold_s = 2.0};
  Waypoint b{.position_in_enu = {100, 0, 0}};
  mission.flights.push_back(Flight{.waypoints = {a}});
  // Home -> 100 m east (rest to rest: 100/10 + 10/10 = 11 s), hold 2 s +
  // photo 1 s, back 11 s; take-off 5 and landing 7.
  const MissionTime one = EstimateMissionTime(mission, model);
  EXPECT_NEAR(one.total_s, 11 + 3 + 11 + 12, 1e-9);
  EXPECT_NEAR(one.length_m, 200.0, 1e-9);
  // Without a hold the drone turns round at 180 degrees: still a stop, but
  // no hover or photo time.
  mission.flights[0].waypoints = {b};
  EXPECT_NEAR(EstimateMissionTime(mission, model).total_s, 11 + 11 + 12, 1e-9);
  // Two flights add up; an empty flight is take-off and landing.
  mission.flights.push_back(Flight{});
  const MissionTime two = EstimateMissionTime(mission, model);
  ASSERT_EQ(two.flight_s.size(), 2u);
  EXPECT_NEAR(two.flight_s[1], 12.0, 1e-9);
  EXPECT_NEAR(two.total_s, 34 + 12, 1e-9);
}

}  // namespace
}  // namespace scanplan
