#include "scanplan/flight/flight_time.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace scanplan {
namespace {

using ::testing::HasSubstr;

FlightTimeModel DefaultModel() {
  StatusOr<FlightTimeModel> model = FlightTimeModel::Create();
  SCANPLAN_CHECK_OK(model.status());
  return *model;
}

TEST(FlightTimeModelOptionsTest, DefaultsAreValid) {
  EXPECT_TRUE(FlightTimeModelOptions{}.Check().ok());
}

TEST(FlightTimeModelOptionsTest, BadFieldsAreNamed) {
  const struct {
    FlightTimeModelOptions options;
    const char* message;
  } cases[] = {
      {{.cruise_speed_mps = 0.0}, "FlightTimeModelOptions::cruise_speed_mps = 0"},
      {{.horizontal_acceleration_mps2 = -1.0},
       "FlightTimeModelOptions::horizontal_acceleration_mps2 = -1"},
      {{.climb_rate_mps = std::nan("")}, "FlightTimeModelOptions::climb_rate_mps = nan"},
      {{.descent_rate_mps = 0.0}, "FlightTimeModelOptions::descent_rate_mps = 0"},
      {{.vertical_acceleration_mps2 = 0.0}, "FlightTimeModelOptions::vertical_acceleration_mps2"},
      {{.stop_turn_angle_deg = 181.0}, "FlightTimeModelOptions::stop_turn_angle_deg = 181"},
      {{.hover_time_s = -1.0}, "FlightTimeModelOptions::hover_time_s = -1"},
      {{.photo_time_s = -0.5}, "FlightTimeModelOptions::photo_time_s = -0.5"},
      {{.takeoff_time_s = INFINITY}, "FlightTimeModelOptions::takeoff_time_s = inf"},
      {{.landing_time_s = -2.0}, "FlightTimeModelOptions::landing_time_s = -2"},
  };
  for (const auto& c : cases) {
    const Status status = c.options.Check();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << c.message;
    EXPECT_THAT(status.message(), HasSubstr(c.message));
    const StatusOr<FlightTimeModel> model = FlightTimeModel::Create(c.options);
    EXPECT_EQ(model.status().code(), StatusCode::kInvalidArgument);
  }
}

// v = 5 m/s, a = 2 m/s^2: reaching 5 m/s and braking takes v^2 / a = 12.5 m.
TEST(RestToRestTimeTest, TriangleAndTrapezoid) {
  // 10 m < 12.5 m: triangle, 5 m accelerating in sqrt(2 * 5 / 2) s, twice.
  EXPECT_DOUBLE_EQ(RestToRestTime(10.0, 5.0, 2.0), 2.0 * std::sqrt(5.0));
  // 30 m: 2.5 s up to speed and 2.5 s braking cover 12.5 m; 17.5 m at 5 m/s.
  EXPECT_DOUBLE_EQ(RestToRestTime(30.0, 5.0, 2.0), 8.5);
  // 12.5 m: both formulas give 5 s.
  EXPECT_DOUBLE_EQ(RestToRestTime(12.5, 5.0, 2.0), 5.0);
  EXPECT_EQ(RestToRestTime(0.0, 5.0, 2.0), 0.0);
  EXPECT_EQ(RestToRestTime(-1.0, 5.0, 2.0), 0.0);
}

TEST(FlightTimeModelTest, SegmentTakesTheLargerOfHorizontalAndVertical) {
  const FlightTimeModel model = DefaultModel();
  EXPECT_DOUBLE_EQ(model.SegmentTime({0, 0, 0}, {10, 0, 0}), 2.0 * std::sqrt(5.0));
  EXPECT_DOUBLE_EQ(model.SegmentTime({0, 0, 0}, {0, -30, 0}), 8.5);
  // Pure climb of 30 m at 3 m/s, 1 m/s^2: 3 s + 3 s of ramps cover 9 m,
  // 21 m at 3 m/s take 7 s: 13 s.
  EXPECT_DOUBLE_EQ(model.SegmentTime({0, 0, 0}, {0, 0, 30}), 13.0);
  // Descent of 30 m at 2 m/s: ramps 2 s + 2 s over 4 m, 26 m in 13 s: 17 s.
  EXPECT_DOUBLE_EQ(model.SegmentTime({0, 0, 30}, {0, 0, 0}), 17.0);
  // 30 m across and 4 m up: horizontal 8.5 s beats vertical 2 sqrt(4) = 4 s.
  EXPECT_DOUBLE_EQ(model.SegmentTime({0, 0, 0}, {30, 0, 4}), 8.5);
  // 10 m across and 30 m up: the climb's 13 s.
  EXPECT_DOUBLE_EQ(model.SegmentTime({0, 0, 0}, {10, 0, 30}), 13.0);
  EXPECT_EQ(model.SegmentTime({1, 2, 3}, {1, 2, 3}), 0.0);
}

TEST(FlightTimeModelTest, PolylineStopsAtSharpTurnsOnly) {
  const FlightTimeModel model = DefaultModel();
  // 90 degrees at (10, 0): two 10 m triangles.
  EXPECT_DOUBLE_EQ(model.PolylineTime({{0, 0, 0}, {10, 0, 0}, {10, 10, 0}}), 4.0 * std::sqrt(5.0));
  // Straight through (10, 0): one 20 m trapezoid, 4 s + 2.5 s.
  EXPECT_DOUBLE_EQ(model.PolylineTime({{0, 0, 0}, {10, 0, 0}, {20, 0, 0}}), 6.5);
  // A 10 degree turn is below the 30 degree threshold: flown through.
  const double turn = 10.0 * std::numbers::pi / 180.0;
  const std::vector<Eigen::Vector3d> gentle = {
      {0, 0, 0}, {10, 0, 0}, {10 + 10 * std::cos(turn), 10 * std::sin(turn), 0}};
  EXPECT_DOUBLE_EQ(model.PolylineTime(gentle), 6.5);
  // ... unless every corner stops.
  StatusOr<FlightTimeModel> stopping =
      FlightTimeModel::Create(FlightTimeModelOptions{.stop_turn_angle_deg = 0.0});
  ASSERT_TRUE(stopping.ok());
  EXPECT_DOUBLE_EQ(stopping->PolylineTime(gentle), 4.0 * std::sqrt(5.0));
  EXPECT_DOUBLE_EQ(stopping->PolylineTime({{0, 0, 0}, {10, 0, 0}, {20, 0, 0}}), 6.5);
  // Repeated points are skipped; too few points take no time.
  EXPECT_DOUBLE_EQ(model.PolylineTime({{0, 0, 0}, {0, 0, 0}, {10, 0, 0}, {10, 0, 0}}),
                   2.0 * std::sqrt(5.0));
  EXPECT_EQ(model.PolylineTime({}), 0.0);
  EXPECT_EQ(model.PolylineTime({{4, 4, 4}, {4, 4, 4}}), 0.0);
}

// Climbing over an obstacle: up 30 m (13 s), across 30 m (8.5 s), down 30 m
// (17 s), each a run of its own (90 degree turns).
TEST(FlightTimeModelTest, PolylineOverAnObstacle) {
  const FlightTimeModel model = DefaultModel();
  EXPECT_DOUBLE_EQ(model.PolylineTime({{0, 0, 0}, {0, 0, 30}, {30, 0, 30}, {30, 0, 0}}),
                   13.0 + 8.5 + 17.0);
}

// Home (0,0,0) -> view (30,0,0) -> home: 8.5 s each way, 2 s hover, 1 s
// photo, 5 s take-off and 10 s landing.
TEST(FlightTimeModelTest, WholeFlight) {
  const FlightTimeModel model = DefaultModel();
  const StatusOr<FlightTimeBreakdown> time =
      model.FlightTime({{{0, 0, 0}, {30, 0, 0}}, {{30, 0, 0}, {0, 0, 0}}});
  ASSERT_TRUE(time.ok()) << time.status().ToString();
  EXPECT_DOUBLE_EQ(time->flying_s, 17.0);
  EXPECT_DOUBLE_EQ(time->hover_s, 2.0);
  EXPECT_DOUBLE_EQ(time->photo_s, 1.0);
  EXPECT_DOUBLE_EQ(time->takeoff_landing_s, 15.0);
  EXPECT_DOUBLE_EQ(time->total_s, 35.0);
  EXPECT_DOUBLE_EQ(time->length_m, 60.0);
  EXPECT_EQ(time->num_views, 1);
  EXPECT_EQ(time->num_stops, 3);

  // Two views with a sharp corner inside the second leg.
  const StatusOr<FlightTimeBreakdown> two = model.FlightTime(
      {{{0, 0, 0}, {30, 0, 0}}, {{30, 0, 0}, {30, 10, 0}, {40, 10, 0}}, {{40, 10, 0}, {0, 0, 0}}});
  ASSERT_TRUE(two.ok()) << two.status().ToString();
  EXPECT_EQ(two->num_views, 2);
  EXPECT_EQ(two->num_stops, 5);
  EXPECT_DOUBLE_EQ(two->hover_s, 4.0);
  EXPECT_DOUBLE_EQ(two->flying_s,
                   8.5 + 4.0 * std::sqrt(5.0) + RestToRestTime(std::hypot(40.0, 10.0), 5.0, 2.0));
}

TEST(FlightTimeModelTest, BadFlights) {
  const FlightTimeModel model = DefaultModel();
  {
    const StatusOr<FlightTimeBreakdown> time = model.FlightTime({});
    EXPECT_EQ(time.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(time.status().message(), HasSubstr("no legs"));
  }
  {
    const StatusOr<FlightTimeBreakdown> time = model.FlightTime({{{0, 0, 0}, {1, 0, 0}}, {}});
    EXPECT_EQ(time.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(time.status().message(), HasSubstr("leg 1 is empty"));
  }
  {
    const StatusOr<FlightTimeBreakdown> time =
        model.FlightTime({{{0, 0, 0}, {1, 0, std::nan("")}}});
    EXPECT_EQ(time.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(time.status().message(), HasSubstr("leg 0 point 1 is not finite"));
  }
  {
    const StatusOr<FlightTimeBreakdown> time =
        model.FlightTime({{{0, 0, 0}, {1, 0, 0}}, {{2, 0, 0}, {0, 0, 0}}});
    EXPECT_EQ(time.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(time.status().message(), HasSubstr("leg 1 starts 1 m from where leg 0 ended"));
  }
}

}  // namespace
}  // namespace scanplan
