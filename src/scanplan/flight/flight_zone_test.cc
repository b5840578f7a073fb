#include "scanplan/flight/flight_zone.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <memory>

#include "scanplan/geometry/primitives.h"

namespace scanplan {
namespace {

using ::testing::HasSubstr;

std::unique_ptr<RayCaster> Caster(const TriangleMesh& mesh) {
  StatusOr<std::unique_ptr<RayCaster>> caster = RayCaster::Build(mesh);
  SCANPLAN_CHECK_OK(caster.status());
  return *std::move(caster);
}

TriangleMesh Merge(const std::vector<TriangleMesh>& parts) {
  TriangleMesh mesh;
  for (const TriangleMesh& part : parts) {
    const int base = static_cast<int>(mesh.positions.size());
    mesh.positions.insert(mesh.positions.end(), part.positions.begin(), part.positions.end());
    for (const Eigen::Vector3i& t : part.triangles) {
      mesh.triangles.push_back(t + Eigen::Vector3i::Constant(base));
    }
  }
  return mesh;
}

// ROI 20 m x 10 m, heights 0-10 m.
const FlightRegion kRegion{.roi = Polygon2d::Rectangle(0, 0, 20, 10), .z_min_m = 0, .z_max_m = 10};
const FlightZoneOptions kOptions{.resolution_m = 0.5, .clearance_m = 1.0};

// Every segment keeps the clearance, measured independently of the test
// the planner used.
void ExpectClearance(const RayCaster& caster, const Leg& leg, double r) {
  ASSERT_TRUE(leg.found());
  for (size_t i = 1; i < leg.points.size(); ++i) {
    const SegmentDistanceResult d = caster.ClosestPointToSegment(leg.points[i - 1], leg.points[i]);
    EXPECT_GE(d.distance, r) << "segment " << i;
  }
}

TEST(FlightZoneTest, OptionsDefaultsAreValid) { EXPECT_TRUE(FlightZoneOptions{}.Check().ok()); }

TEST(FlightZoneTest, OptionsErrors) {
  Status status = FlightZoneOptions{.clearance_m = 0}.Check();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("FlightZoneOptions::clearance_m = 0"));
  status = FlightZoneOptions{.resolution_m = -1}.Check();
  EXPECT_THAT(status.message(), HasSubstr("FlightZoneOptions::resolution_m = -1"));
  // 2 r / sqrt 3 = 2.309 for r = 2.
  status = FlightZoneOptions{.resolution_m = 2.5, .clearance_m = 2}.Check();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("must be < 2 clearance_m / sqrt 3 = 2.3094"));
  status = FlightZoneOptions{.max_cells = 0}.Check();
  EXPECT_THAT(status.message(), HasSubstr("FlightZoneOptions::max_cells = 0"));
}

TEST(FlightZoneTest, BoxBetweenViews) {
  // A box 4 x 4 x 8 m in the middle; a and b on either side of it.
  const auto caster = Caster(MakeBox({8, 3, 0}, {12, 7, 8}));
  StatusOr<FlightZone> zone = FlightZone::Build(*caster, kRegion, {1, 1, 1}, kOptions);
  ASSERT_TRUE(zone.ok()) << zone.status().ToString();
  EXPECT_EQ(zone->grid().dims(), Eigen::Vector3i(40, 20, 20));
  EXPECT_GT(zone->num_reachable_cells(), 0);
  // Cut off: only the box's inside, 1 m from its walls: centres 9.25..10.75
  // in x and y (4 each), 1.25..6.75 in z (12).
  EXPECT_EQ(zone->num_safe_cells() - zone->num_reachable_cells(), 4 * 4 * 12);
  const Eigen::Vector3d a(2, 5, 4);
  const Eigen::Vector3d b(18, 5, 4);
  const Leg astar = zone->PlanLeg(a, b, SearchMethod::kAStar);
  const Leg theta = zone->PlanLeg(a, b, SearchMethod::kLazyThetaStar);
  ExpectClearance(*caster, astar, 1.0);
  ExpectClearance(*caster, theta, 1.0);
  for (const Leg* leg : {&astar, &theta}) {
    EXPECT_EQ(leg->points.front(), a);
    EXPECT_EQ(leg->points.back(), b);
    // Around the box (|y - 5| >= 3 at x = 10) or over it (z >= 9): longer
    // than the straight 16 m, and at least the way round the corners of the
    // box grown by r.
    EXPECT_GT(leg->length_m, 16.0);
    EXPECT_GE(leg->length_m, 2 * std::hypot(6.0, 3.0) + 4.0 - 1e-6);
  }
  EXPECT_LE(theta.length_m, astar.length_m + 1e-9);
}

TEST(FlightZoneTest, WallWithAGap) {
  // A wall at x = 9..11 across the ROI, with a 4 m gap at y = 3..7.
  const auto caster =
      Caster(Merge({MakeBox({9, -1, -1}, {11, 3, 11}), MakeBox({9, 7, -1}, {11, 11, 11})}));
  StatusOr<FlightZone> zone = FlightZone::Build(*caster, kRegion, {1, 1, 1}, kOptions);
  ASSERT_TRUE(zone.ok()) << zone.status().ToString();
  for (SearchMethod method : {SearchMethod::kAStar, SearchMethod::kLazyThetaStar}) {
    const Leg leg = zone->PlanLeg({2, 1, 5}, {18, 1, 5}, method);
    ExpectClearance(*caster, leg, 1.0);
    // The leg crosses x = 10 inside the gap, 4 <= y <= 6.
    bool crossed = false;
    for (size_t i = 1; i < leg.points.size(); ++i) {
      const Eigen::Vector3d& p = leg.points[i - 1];
      const Eigen::Vector3d& q = leg.points[i];
      if ((p.x() - 10) * (q.x() - 10) > 0) continue;
      const double t = (10 - p.x()) / (q.x() - p.x());
      const double y = p.y() + t * (q.y() - p.y());
      EXPECT_GE(y, 4.0 - 1e-9);
      EXPECT_LE(y, 6.0 + 1e-9);
      crossed = true;
    }
    EXPECT_TRUE(crossed);
  }
}

TEST(FlightZoneTest, ClosedGapCutsOffTheFarSide) {
  const auto caster = Caster(MakeBox({9, -1, -1}, {11, 11, 11}));
  StatusOr<FlightZone> zone = FlightZone::Build(*caster, kRegion, {1, 1, 1}, kOptions);
  ASSERT_TRUE(zone.ok()) << zone.status().ToString();
  EXPECT_LT(zone->num_reachable_cells(), zone->num_safe_cells());
  EXPECT_FALSE(zone->ReachableCellFor({18, 5, 5}).has_value());
  EXPECT_EQ(zone->PlanLeg({2, 5, 5}, {18, 5, 5}).outcome, LegOutcome::kGoalUnreachable);
  EXPECT_EQ(zone->PlanLeg({18, 5, 5}, {2, 5, 5}).outcome, LegOutcome::kStartUnreachable);
}

TEST(FlightZoneTest, PocketInsideABoxIsUnreachable) {
  // A hollow box: its inside (3 m from the walls) is safe but cut off.
  const auto caster = Caster(MakeBox({4, 1, 1}, {16, 9, 9}));
  StatusOr<FlightZone> zone = FlightZone::Build(
      *caster, {.roi = Polygon2d::Rectangle(0, -2, 20, 12), .z_min_m = 0, .z_max_m = 12}, {1, 1, 1},
      kOptions);
  ASSERT_TRUE(zone.ok()) << zone.status().ToString();
  const Eigen::Vector3i inside = zone->grid().CellContaining({10, 5, 5});
  EXPECT_EQ(zone->grid().label(inside), static_cast<uint8_t>(ZoneCell::kSafeUnreachable));
  EXPECT_FALSE(zone->ReachableCellFor({10, 5, 5}).has_value());
  EXPECT_EQ(zone->PlanLeg({1, 1, 1}, {10, 5, 5}).outcome, LegOutcome::kGoalUnreachable);
  // Outside the region: no cell.
  EXPECT_FALSE(zone->ReachableCellFor({30, 5, 5}).has_value());
  EXPECT_FALSE(zone->ReachableCellFor({NAN, 5, 5}).has_value());
}

TEST(FlightZoneTest, ViewConnectsToANeighbourCell) {
  // r = 0.9: a view 0.95 m from the face x = 8 is safe, its cell's centre
  // (x = 7.25, 0.75 m away) is not; the neighbour at x = 6.75 takes it.
  const auto caster = Caster(MakeBox({8, 3, 0}, {12, 7, 8}));
  StatusOr<FlightZone> zone =
      FlightZone::Build(*caster, kRegion, {1, 1, 1}, {.resolution_m = 0.5, .clearance_m = 0.9});
  ASSERT_TRUE(zone.ok()) << zone.status().ToString();
  EXPECT_EQ(zone->grid().label(Eigen::Vector3i(14, 10, 6)),
            static_cast<uint8_t>(ZoneCell::kUnsafe));
  const std::optional<Eigen::Vector3i> cell = zone->ReachableCellFor({7.05, 5.25, 3.25});
  ASSERT_TRUE(cell.has_value());
  EXPECT_EQ(*cell, Eigen::Vector3i(13, 10, 6));
  // Its own reachable cell for a point at a centre.
  EXPECT_EQ(zone->ReachableCellFor({1.25, 1.25, 1.25}), Eigen::Vector3i(2, 2, 2));
}

TEST(FlightZoneTest, OpenSpaceLegIsStraight) {
  const auto caster = Caster(MakeBox({18, 8, 0}, {19, 9, 1}));
  StatusOr<FlightZone> zone = FlightZone::Build(*caster, kRegion, {1, 1, 1}, kOptions);
  ASSERT_TRUE(zone.ok()) << zone.status().ToString();
  const Eigen::Vector3d a(1.1, 1.3, 2.2);
  const Eigen::Vector3d b(13.7, 6.4, 7.9);
  for (SearchMethod method : {SearchMethod::kAStar, SearchMethod::kLazyThetaStar}) {
    const Leg leg = zone->PlanLeg(a, b, method);
    ASSERT_TRUE(leg.found());
    EXPECT_EQ(leg.points, (std::vector<Eigen::Vector3d>{a, b}));
    EXPECT_NEAR(leg.length_m, (b - a).norm(), 1e-12);
    EXPECT_FALSE(leg.repaired);
  }
  const Leg same = zone->PlanLeg(a, a);
  ASSERT_TRUE(same.found());
  EXPECT_EQ(same.points.size(), 1u);
  EXPECT_EQ(same.length_m, 0.0);
}

TEST(FlightZoneTest, KnownFreePredicateLimitsTheZone) {
  const auto caster = Caster(MakeBox({18, 8, 0}, {19, 9, 1}));
  const PointPredicate west = [](const Eigen::Vector3d& p) { return p.x() < 12; };
  StatusOr<FlightZone> zone = FlightZone::Build(*caster, kRegion, {1, 1, 1}, kOptions, west);
  ASSERT_TRUE(zone.ok()) << zone.status().ToString();
  EXPECT_EQ(zone->num_safe_cells(), 24 * 20 * 20);  // x < 12: 24 columns of cells
  EXPECT_FALSE(zone->ReachableCellFor({14, 5, 5}).has_value());
  EXPECT_TRUE(zone->PlanLeg({2, 2, 2}, {11, 8, 8}).found());
  const Status home = FlightZone::Build(*caster, kRegion, {15, 1, 1}, kOptions, west).status();
  EXPECT_EQ(home.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(home.message(), HasSubstr("not in the known free space"));
}

TEST(FlightZoneTest, BadHome) {
  const auto caster = Caster(MakeBox({8, 3, 0}, {12, 7, 8}));
  Status status = FlightZone::Build(*caster, kRegion, {10, 5, 4}, kOptions).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("is inside the model"));
  status = FlightZone::Build(*caster, kRegion, {7.5, 5, 4}, kOptions).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("0.500 m from the model, closer than"));
  status = FlightZone::Build(*caster, kRegion, {25, 5, 4}, kOptions).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("outside the ROI"));
  status = FlightZone::Build(*caster, kRegion, {1, 1, 11}, kOptions).status();
  EXPECT_THAT(status.message(), HasSubstr("outside the ROI or its height range"));
}

TEST(FlightZoneTest, BadRegion) {
  const auto caster = Caster(MakeBox({8, 3, 0}, {12, 7, 8}));
  Status status = FlightZone::Build(*caster, {.roi = kRegion.roi, .z_min_m = 5, .z_max_m = 5},
                                    {1, 1, 5}, kOptions)
                      .status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("z_min_m < z_max_m"));
  status = FlightZone::Build(*caster, {.roi = {}, .z_min_m = 0, .z_max_m = 5}, {1, 1, 1}, kOptions)
               .status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("FlightZone: ROI"));
  status = FlightZone::Build(*caster, kRegion, {1, 1, 1},
                             {.resolution_m = 0.5, .clearance_m = 1.0, .max_cells = 1000})
               .status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("40 x 20 x 20 = 16000 cells, more than"));
}

TEST(FlightZoneTest, SameZoneForAnyThreadCount) {
  const auto caster = Caster(MakeBox({8, 3, 0}, {12, 7, 8}));
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  StatusOr<FlightZone> one = FlightZone::Build(*caster, kRegion, {1, 1, 1}, kOptions);
  omp_set_num_threads(std::max(2, threads));
  StatusOr<FlightZone> many = FlightZone::Build(*caster, kRegion, {1, 1, 1}, kOptions);
  omp_set_num_threads(threads);
  ASSERT_TRUE(one.ok() && many.ok());
  EXPECT_TRUE(std::equal(one->grid().labels().begin(), one->grid().labels().end(),
                         many->grid().labels().begin(), many->grid().labels().end()));
}

}  // namespace
}  // namespace scanplan
