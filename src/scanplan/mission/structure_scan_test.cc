#include "scanplan/mission/structure_scan.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "scanplan/geometry/primitives.h"

namespace scanplan {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;

// PINHOLE 1000 x 800, f = 1000 px: a level photo of a wall d metres away
// covers d x 0.8 d metres, and the GSD is d / 1000 m/px.
Camera TestCamera() {
  return Camera::Create(CameraModelId::kPinhole, 1000, 800, {1000.0, 1000.0, 500.0, 400.0}).value();
}

// The 10 m square [0, 10]^2 scanned from 5 m: photo footprint 5 m x 4 m;
// overlaps 0.5 give at most 2.5 m between photos and 2 m between rings.
// Ring length 40 + 2 pi 5 = 71.416 m -> ceil(71.416 / 2.5) = 29 photos per
// ring; heights 2 to 10 -> 8 / 2 = 4 gaps, 5 rings at 2, 4, 6, 8, 10.
Polygon2d Square() { return Polygon2d::Rectangle(0.0, 0.0, 10.0, 10.0); }
StructureScanOptions SquareOptions() {
  return StructureScanOptions{.distance_m = 5.0,
                              .bottom_height_m = 2.0,
                              .top_height_m = 10.0,
                              .front_overlap = 0.5,
                              .side_overlap = 0.5,
                              .transit_height_m = 30.0};
}
// Home due south of the square's middle: the ring starts at (5, -5).
Eigen::Vector3d Home() { return {5.0, -20.0, 0.0}; }

std::vector<Waypoint> Captures(const Mission& mission) {
  std::vector<Waypoint> captures;
  for (const Waypoint& w : mission.flights.at(0).waypoints) {
    if (w.capture) captures.push_back(w);
  }
  return captures;
}

// Closest and farthest the flown ring segments (consecutive "structure"
// waypoints at one height) come to `hull`, sampled every ~1 cm.
std::pair<double, double> RingDistanceRange(const Mission& mission, const Polygon2d& hull) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  const std::vector<Waypoint>& w = mission.flights.at(0).waypoints;
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    if (w[i].kind != "structure" || w[i + 1].kind != "structure") continue;
    const Eigen::Vector3d a = w[i].position_in_enu, b = w[i + 1].position_in_enu;
    if (a.z() != b.z()) continue;  // the vertical move to the next ring
    const int n = std::max(2, static_cast<int>((b - a).norm() / 0.01));
    for (int k = 0; k <= n; ++k) {
      const double d = DistanceToPolygon(hull, (a + (b - a) * (double(k) / n)).head<2>());
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
  }
  return {lo, hi};
}

TEST(StructureScanOptionsTest, DefaultsAreValid) {
  // The defaults plus the one required choice, distance or GSD.
  EXPECT_TRUE(StructureScanOptions{.distance_m = 5.0}.Check().ok());
  EXPECT_TRUE(StructureScanOptions{.gsd_m_per_px = 0.005}.Check().ok());
  EXPECT_TRUE(SquareOptions().Check().ok());
}

TEST(StructureScanOptionsTest, CheckNamesTheBadField) {
  struct Case {
    StructureScanOptions options;
    std::string message;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Case> cases = {
      {StructureScanOptions{},
       "exactly one of distance_m and gsd_m_per_px must be set, but neither"},
      {StructureScanOptions{.distance_m = 5, .gsd_m_per_px = 0.005},
       "but both are (distance_m = 5, gsd_m_per_px = 0.005)"},
      {StructureScanOptions{.distance_m = 0}, "StructureScanOptions::distance_m = 0 must be > 0"},
      {StructureScanOptions{.gsd_m_per_px = -1}, "StructureScanOptions::gsd_m_per_px = -1 must"},
      {StructureScanOptions{.distance_m = 5, .bottom_height_m = nan},
       "StructureScanOptions::bottom_height_m = nan must be finite"},
      {StructureScanOptions{.distance_m = 5, .bottom_height_m = 8, .top_height_m = 4},
       "StructureScanOptions::top_height_m = 4 must be >= bottom_height_m = 8"},
      {StructureScanOptions{.distance_m = 5, .front_overlap = 1.0},
       "StructureScanOptions::front_overlap = 1 must be in (0, 1)"},
      {StructureScanOptions{.distance_m = 5, .side_overlap = 0.0},
       "StructureScanOptions::side_overlap = 0 must be in (0, 1)"},
      {StructureScanOptions{.distance_m = 5, .target_photos = 0},
       "StructureScanOptions::target_photos = 0 must be >= 2"},
      {StructureScanOptions{
           .distance_m = 5, .bottom_height_m = 4, .top_height_m = 4, .target_photos = 0},
       "StructureScanOptions::target_photos = 0 must be >= 1"},
      {StructureScanOptions{.distance_m = 5, .target_photos = 1}, "target_photos = 1 must be >= 2"},
      {StructureScanOptions{.distance_m = 5, .target_photos = 200, .max_photos = 100},
       "StructureScanOptions::target_photos = 200 must be <= max_photos = 100"},
      {StructureScanOptions{.distance_m = 5, .top_height_m = 40, .transit_height_m = 30},
       "StructureScanOptions::transit_height_m = 30 must be >= top_height_m = 40"},
      {StructureScanOptions{.distance_m = 5, .speed_mps = 0},
       "StructureScanOptions::speed_mps = 0 must be > 0"},
      {StructureScanOptions{.distance_m = 5, .min_distance_m = -1},
       "StructureScanOptions::min_distance_m = -1 must be >= 0"},
      {StructureScanOptions{.distance_m = 5, .max_photos = 0},
       "StructureScanOptions::max_photos = 0 must be >= 1"},
  };
  for (const Case& c : cases) {
    const Status status = c.options.Check();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << c.message;
    EXPECT_THAT(status.message(), HasSubstr(c.message));
    // PlanStructureScan checks the options first.
    const StatusOr<Mission> mission = PlanStructureScan(Square(), TestCamera(), Home(), c.options);
    EXPECT_EQ(mission.status().code(), StatusCode::kInvalidArgument) << c.message;
  }
}

TEST(PlanStructureScanTest, SquareRingsHaveTheDerivedCounts) {
  const StatusOr<Mission> mission =
      PlanStructureScan(Square(), TestCamera(), Home(), SquareOptions());
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  ASSERT_EQ(mission->flights.size(), 1u);
  const nlohmann::ordered_json& scan = mission->metadata.at("structure_scan");
  EXPECT_NEAR(scan.at("ring_length_m").get<double>(), 40.0 + 2.0 * kPi * 5.0, 1e-9);
  EXPECT_EQ(scan.at("photos_per_ring").get<int>(), 29);
  EXPECT_EQ(scan.at("num_rings").get<int>(), 5);
  EXPECT_EQ(scan.at("ring_heights_m").get<std::vector<double>>(),
            (std::vector<double>{2.0, 4.0, 6.0, 8.0, 10.0}));
  EXPECT_NEAR(scan.at("photo_spacing_m").get<double>(), (40.0 + 10.0 * kPi) / 29.0, 1e-9);
  EXPECT_NEAR(scan.at("gsd_m_per_px").get<double>(), 0.005, 1e-12);
  EXPECT_EQ(Captures(*mission).size(), 5u * 29u);
  EXPECT_EQ(mission->NumCaptures(), 145u);
  EXPECT_EQ(mission->metadata.at("generator"), "structure_scan");
  EXPECT_EQ(mission->metadata.at("options").at("distance_m").get<double>(), 5.0);
  EXPECT_EQ(mission->metadata.at("footprint").size(), 4u);
  EXPECT_GE(scan.at("min_ring_distance_m").get<double>(), 0.995 * 5.0 - 1e-9);
  EXPECT_LE(scan.at("min_ring_distance_m").get<double>(), 5.0 + 1e-9);

  // Every ring has its 29 photos, the same positions at each height.
  const std::vector<Waypoint> captures = Captures(*mission);
  for (int ring = 0; ring < 5; ++ring) {
    for (int k = 0; k < 29; ++k) {
      const Waypoint& w = captures[ring * 29 + k];
      EXPECT_DOUBLE_EQ(w.position_in_enu.z(), 2.0 + 2.0 * ring);
      EXPECT_EQ(w.position_in_enu.head<2>(), captures[k].position_in_enu.head<2>());
    }
  }
}

TEST(PlanStructureScanTest, CapturesLookHorizontallyAtTheFootprintFromDistanceD) {
  const StatusOr<Mission> mission =
      PlanStructureScan(Square(), TestCamera(), Home(), SquareOptions());
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  int south = 0, east = 0;
  for (const Waypoint& w : Captures(*mission)) {
    ASSERT_TRUE(w.look_at_in_enu.has_value());
    const Eigen::Vector3d look = *w.look_at_in_enu - w.position_in_enu;
    EXPECT_NEAR(look.z(), 0.0, 1e-12);
    EXPECT_NEAR(look.head<2>().norm(), 5.0, 1e-9);
    // The photo is exactly d from the hull, and its look-at on the hull.
    EXPECT_NEAR(DistanceToPolygon(Square(), w.position_in_enu.head<2>()), 5.0, 1e-9);
    EXPECT_NEAR(DistanceToPolygon(Polygon2d::Rectangle(-1e-9, -1e-9, 10 + 1e-9, 10 + 1e-9),
                                  w.look_at_in_enu->head<2>()),
                0.0, 1e-9);
    // Yaw points along the look direction; the camera is level.
    const double yaw = w.yaw_deg * kPi / 180.0;
    EXPECT_NEAR(std::sin(yaw), look.x() / 5.0, 1e-9);
    EXPECT_NEAR(std::cos(yaw), look.y() / 5.0, 1e-9);
    EXPECT_EQ(w.gimbal_pitch_deg, 0.0);
    EXPECT_EQ(w.kind, "structure");
    const Eigen::Vector2d p = w.position_in_enu.head<2>();
    if (p.y() < 0.0 && p.x() > 0.0 && p.x() < 10.0) {  // south side: looking north
      ++south;
      EXPECT_NEAR(p.y(), -5.0, 1e-9);
      EXPECT_NEAR(w.yaw_deg, 0.0, 1e-9);
    }
    if (p.x() > 10.0 && p.y() > 0.0 && p.y() < 10.0) {  // east side: looking west
      ++east;
      EXPECT_NEAR(w.yaw_deg, 270.0, 1e-9);
    }
  }
  // 10 m of edge at 71.416 / 29 = 2.46 m spacing: 4 photos per side per ring.
  EXPECT_GE(south, 5 * 4);
  EXPECT_GE(east, 5 * 4);
}

TEST(PlanStructureScanTest, FlownRingNeverCutsCloserThanNinetyNinePercentOfD) {
  for (const double d : {1.0, 5.0, 30.0}) {
    StructureScanOptions options = SquareOptions();
    options.distance_m = d;
    const StatusOr<Mission> mission = PlanStructureScan(Square(), TestCamera(), Home(), options);
    ASSERT_TRUE(mission.ok()) << mission.status().ToString();
    const auto [lo, hi] = RingDistanceRange(*mission, Square());
    EXPECT_GE(lo, 0.99 * d) << "d = " << d;
    EXPECT_LE(hi, d + 1e-9) << "d = " << d;  // chords lie inside the offset curve
  }
}

TEST(PlanStructureScanTest, FlightClimbsTransitsDescendsAndRingsGoUpCounterClockwise) {
  const StatusOr<Mission> mission =
      PlanStructureScan(Square(), TestCamera(), Home(), SquareOptions());
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  const std::vector<Waypoint>& w = mission->flights[0].waypoints;
  ASSERT_GE(w.size(), 6u);
  // Over home at transit height, then over the ring start (the ring point
  // nearest home, due south), then down to the first photo.
  EXPECT_EQ(w[0].kind, "transit");
  EXPECT_EQ(w[0].position_in_enu, Eigen::Vector3d(5.0, -20.0, 30.0));
  EXPECT_EQ(w[1].kind, "transit");
  EXPECT_NEAR((w[1].position_in_enu - Eigen::Vector3d(5.0, -5.0, 30.0)).norm(), 0.0, 1e-9);
  EXPECT_TRUE(w[2].capture);
  EXPECT_NEAR((w[2].position_in_enu - Eigen::Vector3d(5.0, -5.0, 2.0)).norm(), 0.0, 1e-9);
  // At the end: climb over the ring start, back over home.
  const size_t n = w.size();
  EXPECT_EQ(w[n - 1].kind, "transit");
  EXPECT_EQ(w[n - 1].position_in_enu, Eigen::Vector3d(5.0, -20.0, 30.0));
  EXPECT_EQ(w[n - 2].kind, "transit");
  EXPECT_NEAR((w[n - 2].position_in_enu - Eigen::Vector3d(5.0, -5.0, 30.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((w[n - 3].position_in_enu - Eigen::Vector3d(5.0, -5.0, 10.0)).norm(), 0.0, 1e-9);
  for (const Waypoint& waypoint : w) {
    if (waypoint.kind == "transit") {
      EXPECT_FALSE(waypoint.capture);
    }
  }

  // Heights never go down between the two transits; a height change is a
  // vertical move at the ring start; each ring is a closed counter-
  // clockwise loop (positive shoelace area).
  double area = 0.0;
  int closed_rings = 0;
  for (size_t i = 2; i + 3 < n; ++i) {
    const Eigen::Vector3d a = w[i].position_in_enu, b = w[i + 1].position_in_enu;
    EXPECT_GE(b.z(), a.z());
    if (b.z() != a.z()) {
      EXPECT_NEAR((a.head<2>() - b.head<2>()).norm(), 0.0, 1e-9);
      EXPECT_NEAR((a.head<2>() - Eigen::Vector2d(5.0, -5.0)).norm(), 0.0, 1e-9);
      EXPECT_GT(area, 0.0);
      area = 0.0;
      ++closed_rings;
      continue;
    }
    area += 0.5 * (a.x() * b.y() - b.x() * a.y());
  }
  EXPECT_EQ(closed_rings, 4);
  // The last ring's shoelace area approximates the offset region's area,
  // 100 + 4 * 10 * 5 + pi 5^2 = 378.5 m^2 (chords cut a little).
  EXPECT_NEAR(area, 300.0 + 25.0 * kPi, 2.0);
}

TEST(PlanStructureScanTest, TargetPhotosGivesTheClosestCountNotAbove) {
  // Spacings c * (5, 4): R rings and P = floor(60 / R) photos per ring need
  // c = max(8 / (4 (R - 1)), 71.416 / (5 P)). R = 4, P = 15: c = 0.952,
  // 71.416 / 4.761 = 15 photos, 8 / 3.809 -> 3 gaps, 4 rings: exactly 60.
  StructureScanOptions options = SquareOptions();
  options.target_photos = 60;
  const StatusOr<Mission> mission = PlanStructureScan(Square(), TestCamera(), Home(), options);
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  EXPECT_LE(mission->NumCaptures(), 60u);
  EXPECT_GE(mission->NumCaptures(), 50u);
  EXPECT_EQ(mission->NumCaptures(), 60u);
  EXPECT_EQ(mission->metadata["structure_scan"]["num_rings"].get<int>(), 4);
  EXPECT_EQ(mission->metadata["structure_scan"]["photos_per_ring"].get<int>(), 15);

  for (const int target : {2, 3, 7, 29, 61, 144, 500}) {
    options.target_photos = target;
    const StatusOr<Mission> other = PlanStructureScan(Square(), TestCamera(), Home(), options);
    ASSERT_TRUE(other.ok()) << other.status().ToString();
    EXPECT_LE(other->NumCaptures(), static_cast<size_t>(target));
    EXPECT_GE(other->NumCaptures(), static_cast<size_t>(0.6 * target)) << target;
  }

  // One ring (bottom == top): exactly the target.
  options.bottom_height_m = options.top_height_m = 6.0;
  options.target_photos = 10;
  const StatusOr<Mission> one = PlanStructureScan(Square(), TestCamera(), Home(), options);
  ASSERT_TRUE(one.ok()) << one.status().ToString();
  EXPECT_EQ(one->NumCaptures(), 10u);
  EXPECT_EQ(one->metadata["structure_scan"]["num_rings"].get<int>(), 1);
}

TEST(PlanStructureScanTest, GsdSetsTheDistance) {
  StructureScanOptions options = SquareOptions();
  const StatusOr<Mission> by_distance = PlanStructureScan(Square(), TestCamera(), Home(), options);
  options.distance_m.reset();
  options.gsd_m_per_px = 0.005;  // 0.005 * 1000 px = 5 m
  const StatusOr<Mission> by_gsd = PlanStructureScan(Square(), TestCamera(), Home(), options);
  ASSERT_TRUE(by_distance.ok() && by_gsd.ok());
  EXPECT_NEAR(by_gsd->metadata["structure_scan"]["distance_m"].get<double>(), 5.0, 1e-12);
  EXPECT_EQ(by_gsd->NumCaptures(), by_distance->NumCaptures());
}

TEST(PlanStructureScanTest, PointAndSegmentFootprintsGiveCircleAndStadium) {
  StructureScanOptions options = SquareOptions();
  options.bottom_height_m = options.top_height_m = 5.0;
  // A mast: a circle of radius 5, length 10 pi = 31.4 m -> 13 photos.
  const Polygon2d mast{.vertices = {{3.0, 4.0}, {3.0, 4.0}}};
  const StatusOr<Mission> circle = PlanStructureScan(mast, TestCamera(), Home(), options);
  ASSERT_TRUE(circle.ok()) << circle.status().ToString();
  EXPECT_NEAR(circle->metadata["structure_scan"]["ring_length_m"].get<double>(), 10.0 * kPi, 1e-9);
  EXPECT_EQ(circle->NumCaptures(), 13u);
  for (const Waypoint& w : Captures(*circle)) {
    EXPECT_NEAR((w.position_in_enu.head<2>() - Eigen::Vector2d(3.0, 4.0)).norm(), 5.0, 1e-9);
  }
  EXPECT_GE(RingDistanceRange(*circle, Polygon2d{.vertices = {{3.0, 4.0}}}).first, 0.99 * 5.0);

  // A wall edge-on (three collinear points): a stadium, 2 * 20 + 10 pi.
  const Polygon2d wall{.vertices = {{0.0, 0.0}, {10.0, 0.0}, {20.0, 0.0}}};
  const StatusOr<Mission> stadium = PlanStructureScan(wall, TestCamera(), Home(), options);
  ASSERT_TRUE(stadium.ok()) << stadium.status().ToString();
  EXPECT_NEAR(stadium->metadata["structure_scan"]["ring_length_m"].get<double>(), 40.0 + 10.0 * kPi,
              1e-9);
  EXPECT_EQ(stadium->metadata["footprint"].size(), 2u);
}

TEST(PlanStructureScanTest, ConcaveFootprintUsesItsHull) {
  const Polygon2d l_shape{.vertices = {{0, 0}, {10, 0}, {10, 3}, {3, 3}, {3, 10}, {0, 10}}};
  const Polygon2d hull{.vertices = {{0, 0}, {10, 0}, {10, 3}, {3, 10}, {0, 10}}};
  const StatusOr<Mission> a = PlanStructureScan(l_shape, TestCamera(), Home(), SquareOptions());
  const StatusOr<Mission> b = PlanStructureScan(hull, TestCamera(), Home(), SquareOptions());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(MissionToJson(*a).dump(), MissionToJson(*b).dump());
}

TEST(PlanStructureScanTest, Deterministic) {
  const Polygon2d footprint{.vertices = {{0.3, 0.1}, {12.7, 2.2}, {9.1, 11.4}, {-2.5, 7.7}}};
  StructureScanOptions options = SquareOptions();
  options.distance_m = 6.3;
  const StatusOr<Mission> a = PlanStructureScan(footprint, TestCamera(), Home(), options);
  const StatusOr<Mission> b = PlanStructureScan(footprint, TestCamera(), Home(), options);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(MissionToJson(*a).dump(), MissionToJson(*b).dump());
  EXPECT_GE(RingDistanceRange(*a, ConvexHull(footprint)).first, 0.99 * 6.3);
}

TEST(PlanStructureScanTest, HomeAtTransitHeightNeedsNoClimbOverHome) {
  const StatusOr<Mission> mission =
      PlanStructureScan(Square(), TestCamera(), Eigen::Vector3d(5.0, -20.0, 30.0), SquareOptions());
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  const std::vector<Waypoint>& w = mission->flights[0].waypoints;
  EXPECT_NEAR((w.front().position_in_enu - Eigen::Vector3d(5.0, -5.0, 30.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((w.back().position_in_enu - Eigen::Vector3d(5.0, -5.0, 30.0)).norm(), 0.0, 1e-9);
}

TEST(PlanStructureScanTest, BadInputsAreNamed) {
  const Camera camera = TestCamera();
  const StructureScanOptions options = SquareOptions();
  struct Case {
    StatusOr<Mission> result;
    std::string message;
  };
  StructureScanOptions close = options;
  close.distance_m.reset();
  close.gsd_m_per_px = 0.0005;  // 0.5 m
  StructureScanOptions crowded = options;
  crowded.max_photos = 100;  // 145 needed
  Camera bad_camera = camera;
  bad_camera.params[0] = -1.0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Case> cases = {
      {PlanStructureScan(Polygon2d{}, camera, Home(), options), "the footprint has no vertices"},
      {PlanStructureScan(Polygon2d{.vertices = {{0, 0}, {nan, 1}, {1, 1}}}, camera, Home(),
                         options),
       "footprint vertex 1 (nan, 1) is not finite"},
      {PlanStructureScan(Square(), bad_camera, Home(), options), "structure scan camera"},
      {PlanStructureScan(Square(), camera, Eigen::Vector3d(0, nan, 0), options),
       "structure scan home (0, nan, 0) is not finite"},
      {PlanStructureScan(Square(), camera, Eigen::Vector3d(0, 0, 40), options),
       "StructureScanOptions::transit_height_m = 30 is below home (z = 40)"},
      {PlanStructureScan(Square(), camera, Home(), close),
       "gsd_m_per_px = 0.0005 needs a scan distance of 0.500 m with this camera, which is below "
       "StructureScanOptions::min_distance_m = 1"},
      {PlanStructureScan(Square(), camera, Home(), crowded),
       "5 rings x 29 photos = 145 photos, more than StructureScanOptions::max_photos = 100"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(c.result.status().code(), StatusCode::kInvalidArgument) << c.message;
    EXPECT_THAT(c.result.status().message(), HasSubstr(c.message));
  }
}

// A box [2, 6] x [3, 8] x [0, 10] standing on a 100 m ground square at z = 0.
TriangleMesh BoxOnGround() {
  TriangleMesh mesh = MakeBox({2.0, 3.0, 0.0}, {6.0, 8.0, 10.0});
  TriangleMesh ground;
  ground.positions = {{-50, -50, 0}, {50, -50, 0}, {50, 50, 0}, {-50, 50, 0}};
  ground.triangles = {{0, 1, 2}, {0, 2, 3}};
  mesh.Append(ground);
  return mesh;
}

TEST(StructureFootprintTest, BoxOnGroundGivesItsRectangle) {
  const StatusOr<Polygon2d> footprint =
      StructureFootprint(BoxOnGround(), Polygon2d::Rectangle(-20, -20, 20, 20), 0.0, 0.5);
  ASSERT_TRUE(footprint.ok()) << footprint.status().ToString();
  // Counter-clockwise from the lowest x, then lowest y (ConvexHull).
  const std::vector<Eigen::Vector2d> expected = {{2, 3}, {6, 3}, {6, 8}, {2, 8}};
  EXPECT_EQ(footprint->vertices, expected);
}

TEST(StructureFootprintTest, BadInputsAreNamed) {
  const TriangleMesh mesh = BoxOnGround();
  const Polygon2d roi = Polygon2d::Rectangle(-20, -20, 20, 20);
  struct Case {
    StatusOr<Polygon2d> result;
    std::string message;
  };
  const std::vector<Case> cases = {
      {StructureFootprint(mesh, Polygon2d::Rectangle(20, 20, 30, 30), 0.0, 0.5),
       "none of the mesh's 12 vertices inside the ROI (0 of them)"},
      {StructureFootprint(mesh, roi, 0.0, 20.0),
       "(8 of them) is higher than ground_height_m + min_height_above_ground_m = 20 (highest: z = "
       "10)"},
      {StructureFootprint(mesh, roi, 0.0, -1.0), "min_height_above_ground_m = -1 must be >= 0"},
      {StructureFootprint(mesh, roi, std::numeric_limits<double>::infinity(), 0.5),
       "ground_height_m = inf must be finite"},
      {StructureFootprint(mesh, Polygon2d{.vertices = {{0, 0}, {1, 1}}}, 0.0, 0.5),
       "structure footprint ROI"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(c.result.status().code(), StatusCode::kInvalidArgument) << c.message;
    EXPECT_THAT(c.result.status().message(), HasSubstr(c.message));
  }
}

}  // namespace
}  // namespace scanplan
