#include "scanplan/mission/survey.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "scanplan/geometry/drone_pose.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// PINHOLE 1000 x 800, f = 1000 px: a nadir photo from h metres covers
// h x 0.8 h metres, and the GSD is h / 1000 m/px.
Camera TestCamera() {
  return Camera::Create(CameraModelId::kPinhole, 1000, 800, {1000.0, 1000.0, 500.0, 400.0}).value();
}

// 20 m up (GSD 0.02): footprint 20 m across x 16 m along; overlaps 0.5 give
// 10 m between lines and 8 m between photos.
SurveyOptions HalfOverlapOptions() {
  return SurveyOptions{
      .gsd_m_per_px = 0.02, .front_overlap = 0.5, .side_overlap = 0.5, .margin_footprints = 0.0};
}

std::vector<Waypoint> Captures(const Mission& mission, size_t flight = 0) {
  std::vector<Waypoint> captures;
  for (const Waypoint& w : mission.flights.at(flight).waypoints) {
    if (w.capture) captures.push_back(w);
  }
  return captures;
}

// The ground footprint of a photo: the image corners projected through the
// waypoint's camera pose onto the plane z = ground.
std::array<Eigen::Vector2d, 4> Footprint(const Waypoint& w, const Camera& camera,
                                         double ground = 0.0) {
  const Rigid3d cam_from_world = w.CamFromWorld();
  const Eigen::Vector3d center = CameraCenter(cam_from_world);
  const std::array<Eigen::Vector2d, 4> pixels = {
      Eigen::Vector2d(0, 0), Eigen::Vector2d(camera.width, 0),
      Eigen::Vector2d(camera.width, camera.height), Eigen::Vector2d(0, camera.height)};
  std::array<Eigen::Vector2d, 4> corners;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d ray = cam_from_world.rotation.conjugate() * camera.CamFromImg(pixels[i]);
    const double t = (ground - center.z()) / ray.z();
    corners[i] = (center + t * ray).head<2>();
  }
  return corners;
}

Eigen::AlignedBox2d Box(const std::array<Eigen::Vector2d, 4>& corners) {
  Eigen::AlignedBox2d box;
  for (const Eigen::Vector2d& c : corners) box.extend(c);
  return box;
}

double OverlapFraction(const Eigen::AlignedBox2d& a, const Eigen::AlignedBox2d& b) {
  const Eigen::AlignedBox2d both = a.intersection(b);
  return both.isEmpty() ? 0.0 : both.volume() / a.volume();
}

// Inside the convex quadrilateral (either orientation), boundary included
// with a small tolerance.
bool InQuad(const std::array<Eigen::Vector2d, 4>& quad, const Eigen::Vector2d& p) {
  int positive = 0, negative = 0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d e = quad[(i + 1) % 4] - quad[i];
    const Eigen::Vector2d d = p - quad[i];
    const double cross = e.x() * d.y() - e.y() * d.x();
    if (cross > 1e-7) ++positive;
    if (cross < -1e-7) ++negative;
  }
  return positive == 0 || negative == 0;
}

// Points of the ROI: a grid inside it plus points along every edge.
std::vector<Eigen::Vector2d> RoiSamples(const Polygon2d& roi, double step) {
  std::vector<Eigen::Vector2d> samples;
  const Eigen::AlignedBox2d box = BoundingBox(roi);
  for (double x = box.min().x(); x <= box.max().x(); x += step) {
    for (double y = box.min().y(); y <= box.max().y(); y += step) {
      if (Contains(roi, {x, y})) samples.emplace_back(x, y);
    }
  }
  for (size_t i = 0; i < roi.size(); ++i) {
    const Eigen::Vector2d& a = roi.vertices[i];
    const Eigen::Vector2d& b = roi.vertices[(i + 1) % roi.size()];
    const int n = static_cast<int>(std::ceil((b - a).norm() / step));
    for (int k = 0; k <= n; ++k) samples.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  return samples;
}

void ExpectCovered(const Mission& mission, const Polygon2d& roi, const Camera& camera) {
  std::vector<std::array<Eigen::Vector2d, 4>> footprints;
  for (const Waypoint& w : Captures(mission)) footprints.push_back(Footprint(w, camera));
  int uncovered = 0;
  for (const Eigen::Vector2d& p : RoiSamples(roi, 1.0)) {
    const bool covered = std::any_of(footprints.begin(), footprints.end(),
                                     [&](const auto& quad) { return InQuad(quad, p); });
    if (!covered && ++uncovered <= 5) ADD_FAILURE() << "ROI point " << p.transpose() << " unseen";
  }
  EXPECT_EQ(uncovered, 0);
}

// An L with 30 m wide arms in a 100 m square.
Polygon2d LShape() {
  return Polygon2d{.vertices = {{0, 0}, {100, 0}, {100, 30}, {30, 30}, {30, 100}, {0, 100}}};
}

TEST(SurveyOptionsTest, DefaultsAreValid) {
  // The defaults plus the one required choice, altitude or GSD.
  EXPECT_TRUE(SurveyOptions{.altitude_m = 30.0}.Check().ok());
  EXPECT_TRUE(SurveyOptions{.gsd_m_per_px = 0.01}.Check().ok());
  EXPECT_TRUE(HalfOverlapOptions().Check().ok());
}

TEST(SurveyOptionsTest, CheckNamesTheBadField) {
  struct Case {
    SurveyOptions options;
    std::string message;
  };
  const std::vector<Case> cases = {
      {SurveyOptions{}, "exactly one of altitude_m and gsd_m_per_px must be set, but neither is"},
      {SurveyOptions{.altitude_m = 30, .gsd_m_per_px = 0.01},
       "but both are (altitude_m = 30, gsd_m_per_px = 0.01)"},
      {SurveyOptions{.altitude_m = 0}, "SurveyOptions::altitude_m = 0 must be > 0"},
      {SurveyOptions{.altitude_m = -5}, "SurveyOptions::altitude_m = -5 must be > 0"},
      {SurveyOptions{.gsd_m_per_px = 0}, "SurveyOptions::gsd_m_per_px = 0 must be > 0"},
      {SurveyOptions{.gsd_m_per_px = -0.01}, "SurveyOptions::gsd_m_per_px = -0.01 must be > 0"},
      {SurveyOptions{.altitude_m = 30, .front_overlap = 0},
       "SurveyOptions::front_overlap = 0 must be in (0, 1)"},
      {SurveyOptions{.altitude_m = 30, .front_overlap = 1},
       "SurveyOptions::front_overlap = 1 must be in (0, 1)"},
      {SurveyOptions{.altitude_m = 30, .front_overlap = 1.2},
       "SurveyOptions::front_overlap = 1.2 must be in (0, 1)"},
      {SurveyOptions{.altitude_m = 30, .side_overlap = 0},
       "SurveyOptions::side_overlap = 0 must be in (0, 1)"},
      {SurveyOptions{.altitude_m = 30, .side_overlap = 1.2},
       "SurveyOptions::side_overlap = 1.2 must be in (0, 1)"},
      {SurveyOptions{.altitude_m = 30, .speed_mps = 0}, "SurveyOptions::speed_mps = 0 must be > 0"},
      {SurveyOptions{.altitude_m = 30, .margin_footprints = -1},
       "SurveyOptions::margin_footprints = -1 must be in [0, 2]"},
      {SurveyOptions{.altitude_m = 30, .oblique_pitch_deg = 0},
       "SurveyOptions::oblique_pitch_deg = 0 must be in [-90, -10]"},
      {SurveyOptions{.altitude_m = 30, .orbit_radius_m = 0},
       "SurveyOptions::orbit_radius_m = 0 must be > 0"},
      {SurveyOptions{.altitude_m = 30, .orbit_pitch_deg = 10},
       "SurveyOptions::orbit_pitch_deg = 10 must be in [-90, 0]"},
      {SurveyOptions{.altitude_m = 30, .min_altitude_m = 50, .max_altitude_m = 40},
       "SurveyOptions::max_altitude_m = 40 must be finite and > min_altitude_m = 50"},
      {SurveyOptions{.altitude_m = 30, .max_photos = 0}, "SurveyOptions::max_photos = 0 must be"},
  };
  for (const Case& c : cases) {
    const Status status = c.options.Check();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << c.message;
    EXPECT_THAT(status.message(), HasSubstr(c.message));
    // PlanSurvey checks the options before anything else.
    const auto mission = PlanSurvey(Polygon2d::Rectangle(0, 0, 10, 10), TestCamera(),
                                    Eigen::Vector3d::Zero(), c.options);
    EXPECT_EQ(mission.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(mission.status().message(), HasSubstr(c.message));
  }
}

TEST(SurveyTest, AltitudeFromGsd) {
  // GSD = distance / focal_px: 0.02 m/px x 1000 px = 20 m; footprint
  // 20 m x 1000 / 1000 across, 20 m x 800 / 1000 = 16 m along.
  const auto mission =
      PlanSurvey(Polygon2d::Rectangle(0, 0, 96, 60), TestCamera(), Eigen::Vector3d::Zero(),
                 SurveyOptions{.gsd_m_per_px = 0.02, .ground_height_m = 3.0});
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  const auto& survey = mission->metadata["survey"];
  EXPECT_DOUBLE_EQ(survey["altitude_m"].get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(survey["flight_height_m"].get<double>(), 23.0);
  EXPECT_DOUBLE_EQ(survey["gsd_m_per_px"].get<double>(), 0.02);
  EXPECT_DOUBLE_EQ(survey["footprint_across_m"].get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(survey["footprint_along_m"].get<double>(), 16.0);
  EXPECT_NEAR(survey["line_spacing_m"].get<double>(), 20.0 * 0.3, 1e-12);
  EXPECT_NEAR(survey["photo_spacing_m"].get<double>(), 16.0 * 0.2, 1e-12);

  // The DJI Phantom 3 of the Brighton photos: fx = 3.61 / 6.17 x 4000 =
  // 2340.36 px, so 1.71 cm/px needs 0.0171 x 2340.36 = 40.02 m.
  const double fx = 3.61 / 6.17 * 4000.0;
  const Camera phantom =
      Camera::Create(CameraModelId::kPinhole, 4000, 2250, {fx, fx, 2000, 1125}).value();
  const auto brighton = PlanSurvey(Polygon2d::Rectangle(0, 0, 100, 100), phantom,
                                   Eigen::Vector3d::Zero(), SurveyOptions{.gsd_m_per_px = 0.0171});
  ASSERT_TRUE(brighton.ok()) << brighton.status().ToString();
  EXPECT_NEAR(brighton->metadata["survey"]["altitude_m"].get<double>(), 40.020, 1e-3);
}

TEST(SurveyTest, RectangleCaptureCountMatchesHandCount) {
  // 96 x 60 m, lines along x (the narrow direction is y): 60 / 10 = 6 lines
  // at y = 5, 15, ..., 55; 96 / 8 = 12 gaps -> 13 photos at x = 0, 8, ..., 96
  // per line; 78 photos.
  const Polygon2d roi = Polygon2d::Rectangle(0, 0, 96, 60);
  const auto mission = PlanSurvey(roi, TestCamera(), Eigen::Vector3d::Zero(), HalfOverlapOptions());
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  ASSERT_EQ(mission->flights.size(), 1u);
  EXPECT_EQ(mission->NumCaptures(), 78u);
  EXPECT_EQ(mission->metadata["survey"]["num_lines"].get<int>(), 6);
  EXPECT_EQ(mission->metadata["survey"]["num_photos"].get<int>(), 78);
  EXPECT_DOUBLE_EQ(mission->metadata["survey"]["sweep_heading_deg"].get<double>(), 90.0);
  const std::vector<Waypoint> captures = Captures(*mission);
  for (size_t i = 0; i < captures.size(); ++i) {
    const size_t line = i / 13, k = i % 13;
    const bool east = line % 2 == 0;  // starts at the corner nearest home (0, 0), eastwards
    EXPECT_NEAR(captures[i].position_in_enu.x(), east ? 8.0 * k : 96.0 - 8.0 * k, 1e-9) << i;
    EXPECT_NEAR(captures[i].position_in_enu.y(), 5.0 + 10.0 * line, 1e-9) << i;
    EXPECT_DOUBLE_EQ(captures[i].position_in_enu.z(), 20.0);
    EXPECT_DOUBLE_EQ(captures[i].yaw_deg, east ? 90.0 : 270.0) << i;
    EXPECT_DOUBLE_EQ(captures[i].gimbal_pitch_deg, -90.0);
    EXPECT_EQ(captures[i].kind, "survey");
  }
  // Climb over home first, back over home at the end.
  const std::vector<Waypoint>& all = mission->flights[0].waypoints;
  ASSERT_EQ(all.size(), 80u);
  EXPECT_EQ(all.front().kind, "transit");
  EXPECT_FALSE(all.front().capture);
  EXPECT_EQ(all.front().position_in_enu, Eigen::Vector3d(0, 0, 20));
  EXPECT_EQ(all.back().position_in_enu, Eigen::Vector3d(0, 0, 20));
  // Path: up 20, to (0, 5), 6 lines of 96 joined by 5 steps of 10; the
  // sixth line runs west and ends at (0, 55): 55 back over home, 20 down.
  EXPECT_NEAR(mission->PathLengthM(), 20 + 5 + 6 * 96 + 5 * 10 + 55 + 20, 1e-9);
}

TEST(SurveyTest, StartsAtTheCornerNearestHome) {
  const auto mission = PlanSurvey(Polygon2d::Rectangle(0, 0, 96, 60), TestCamera(),
                                  Eigen::Vector3d(100, 70, 2), HalfOverlapOptions());
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  const std::vector<Waypoint> captures = Captures(*mission);
  EXPECT_NEAR((captures.front().position_in_enu - Eigen::Vector3d(96, 55, 20)).norm(), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(captures.front().yaw_deg, 270.0);
  EXPECT_EQ(mission->flights[0].waypoints.front().position_in_enu, Eigen::Vector3d(100, 70, 20));
}

TEST(SurveyTest, NeighbouringFootprintsOverlapAsRequested) {
  const Camera camera = TestCamera();
  const SurveyOptions options{.altitude_m = 20.0, .front_overlap = 0.8, .side_overlap = 0.7};
  const auto mission =
      PlanSurvey(Polygon2d::Rectangle(0, 0, 96, 60), camera, Eigen::Vector3d::Zero(), options);
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  const std::vector<Waypoint> captures = Captures(*mission);
  // Footprints are axis-aligned (lines along x): 20 m across (y), 16 m along (x).
  const Eigen::AlignedBox2d first = Box(Footprint(captures[0], camera));
  EXPECT_NEAR(first.sizes().x(), 16.0, 1e-9);
  EXPECT_NEAR(first.sizes().y(), 20.0, 1e-9);
  // Along track: consecutive photos of one line.
  int along_pairs = 0;
  for (size_t i = 0; i + 1 < captures.size(); ++i) {
    if (captures[i].yaw_deg != captures[i + 1].yaw_deg) continue;  // a turn
    EXPECT_NEAR(OverlapFraction(Box(Footprint(captures[i], camera)),
                                Box(Footprint(captures[i + 1], camera))),
                0.8, 0.01)
        << i;
    ++along_pairs;
  }
  EXPECT_GT(along_pairs, 100);
  // Across track: the photo of the next line at the same x.
  int across_pairs = 0;
  for (size_t i = 0; i < captures.size(); ++i) {
    for (size_t j = i + 1; j < captures.size(); ++j) {
      const Eigen::Vector3d d = captures[j].position_in_enu - captures[i].position_in_enu;
      if (std::abs(d.x()) > 1e-6 || std::abs(std::abs(d.y()) - 6.0) > 1e-6) continue;
      EXPECT_NEAR(
          OverlapFraction(Box(Footprint(captures[i], camera)), Box(Footprint(captures[j], camera))),
          0.7, 0.01);
      ++across_pairs;
    }
  }
  EXPECT_GT(across_pairs, 100);
}

TEST(SurveyTest, EveryRoiPointIsInsideANadirFootprint) {
  const Camera camera = TestCamera();
  // Rectangle without margin, the L with its default heading and at skewed
  // headings, two triangles.
  const Polygon2d triangle{.vertices = {{0, 0}, {80, 10}, {20, 70}}};
  const Polygon2d sliver{.vertices = {{0, 0}, {200, 20}, {0, 40}}};
  const std::vector<std::pair<Polygon2d, SurveyOptions>> cases = {
      {Polygon2d::Rectangle(0, 0, 96, 60), HalfOverlapOptions()},
      {LShape(), SurveyOptions{.altitude_m = 20.0, .margin_footprints = 0.0}},
      {LShape(),
       SurveyOptions{.altitude_m = 20.0, .sweep_heading_deg = 30.0, .margin_footprints = 0.0}},
      {LShape(), SurveyOptions{.altitude_m = 20.0, .sweep_heading_deg = 135.0}},
      {triangle, SurveyOptions{.altitude_m = 15.0, .side_overlap = 0.3, .margin_footprints = 0.0}},
      // Edges at 1:10 to the lines: a line's strip reaches 5 line spacings
      // further along than the line itself does, far beyond half a
      // footprint, so clipping only the centre line would leave gaps.
      {sliver, SurveyOptions{.altitude_m = 15.0,
                             .side_overlap = 0.3,
                             .sweep_heading_deg = 90.0,
                             .margin_footprints = 0.0}},
  };
  for (const auto& [roi, options] : cases) {
    const auto mission = PlanSurvey(roi, camera, Eigen::Vector3d::Zero(), options);
    ASSERT_TRUE(mission.ok()) << mission.status().ToString();
    ExpectCovered(*mission, roi, camera);
  }
}

TEST(SurveyTest, ConcaveRoiGivesLinesInPieces) {
  // Lines at heading 135 (south-east) cross the L's upper arm, the notch and
  // the right arm: those lines are flown in two pieces, with no photos over
  // the notch.
  const Camera camera = TestCamera();
  const SurveyOptions options{
      .altitude_m = 20.0, .sweep_heading_deg = 135.0, .margin_footprints = 0.0};
  const auto mission = PlanSurvey(LShape(), camera, Eigen::Vector3d::Zero(), options);
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  const double d = mission->metadata["survey"]["photo_spacing_m"].get<double>();
  const double s = mission->metadata["survey"]["line_spacing_m"].get<double>();
  const std::vector<Waypoint> captures = Captures(*mission);
  int piece_breaks = 0;
  for (size_t i = 0; i + 1 < captures.size(); ++i) {
    if (captures[i].yaw_deg != captures[i + 1].yaw_deg) continue;
    const double gap = (captures[i + 1].position_in_enu - captures[i].position_in_enu).norm();
    if (gap > 1.5 * d) ++piece_breaks;
  }
  EXPECT_GE(piece_breaks, 3);
  // No photo far from the ROI: at most half a photo spacing beyond a piece's
  // end and half a line spacing beside the ROI.
  for (const Waypoint& w : captures) {
    EXPECT_LE(DistanceToPolygon(LShape(), w.position_in_enu.head<2>()), std::hypot(d, s) / 2 + 1e-9)
        << w.position_in_enu.transpose();
  }
  // Photo count is well below the convex hull's: the notch is skipped.
  const auto hull = PlanSurvey(ConvexHull(LShape()), camera, Eigen::Vector3d::Zero(), options);
  ASSERT_TRUE(hull.ok());
  EXPECT_LT(mission->NumCaptures(), hull->NumCaptures());
}

TEST(SurveyTest, DefaultHeadingIsTheMinimumWidthDirection) {
  EXPECT_DOUBLE_EQ(MinimumWidthHeadingDeg(Polygon2d::Rectangle(0, 0, 96, 60)), 90.0);
  EXPECT_DOUBLE_EQ(MinimumWidthHeadingDeg(Polygon2d::Rectangle(0, 0, 10, 50)), 0.0);
  // A 100 x 20 rectangle whose long side points 30 degrees east of north.
  const double a = 30.0 * std::numbers::pi / 180.0;
  const Eigen::Vector2d along(std::sin(a), std::cos(a)), across(std::cos(a), -std::sin(a));
  const Polygon2d rotated{
      .vertices = {Eigen::Vector2d::Zero(), 20 * across, 20 * across + 100 * along, 100 * along}};
  EXPECT_NEAR(MinimumWidthHeadingDeg(rotated), 30.0, 1e-9);
  EXPECT_DOUBLE_EQ(MinimumWidthHeadingDeg(Polygon2d{}), 0.0);
}

TEST(SurveyTest, ObliquePassesLookNorthEastSouthWest) {
  const Camera camera = TestCamera();
  const Polygon2d roi = Polygon2d::Rectangle(0, 0, 60, 40);
  const auto mission = PlanSurvey(roi, camera, Eigen::Vector3d::Zero(),
                                  SurveyOptions{.altitude_m = 20.0, .oblique = true});
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  ASSERT_EQ(mission->flights.size(), 5u);
  const std::array<double, 4> yaws = {0, 90, 180, 270};
  size_t oblique_photos = 0;
  for (int pass = 0; pass < 4; ++pass) {
    const std::vector<Waypoint> captures = Captures(*mission, pass + 1);
    ASSERT_FALSE(captures.empty());
    oblique_photos += captures.size();
    Eigen::Vector2d mean_target = Eigen::Vector2d::Zero();
    for (const Waypoint& w : captures) {
      EXPECT_EQ(w.kind, "oblique");
      EXPECT_DOUBLE_EQ(w.yaw_deg, yaws[pass]);
      EXPECT_DOUBLE_EQ(w.gimbal_pitch_deg, -45.0);
      EXPECT_DOUBLE_EQ(w.position_in_enu.z(), 20.0);
      // The centre ray meets the ground at look_at, 20 m ahead (pitch -45).
      ASSERT_TRUE(w.look_at_in_enu.has_value());
      const Eigen::Vector3d view = ViewDirection(w.CamFromWorld());
      const Eigen::Vector3d hit = w.position_in_enu + view * (-w.position_in_enu.z() / view.z());
      EXPECT_NEAR((hit - *w.look_at_in_enu).norm(), 0.0, 1e-9);
      EXPECT_NEAR((w.look_at_in_enu->head<2>() - w.position_in_enu.head<2>()).norm(), 20.0, 1e-9);
      mean_target += w.look_at_in_enu->head<2>();
    }
    // The aimed-at points are centred on the ROI (30, 20).
    mean_target /= static_cast<double>(captures.size());
    EXPECT_NEAR((mean_target - Eigen::Vector2d(30, 20)).norm(), 0.0, 1e-6) << pass;
  }
  EXPECT_EQ(mission->metadata["survey"]["num_oblique_photos"].get<size_t>(), oblique_photos);
}

TEST(SurveyTest, OrbitAimsAtTheCentroid) {
  const Camera camera = TestCamera();
  // 40 x 30 rectangle: centroid (20, 15), default radius 25 (half diagonal).
  const auto mission =
      PlanSurvey(Polygon2d::Rectangle(0, 0, 40, 30), camera, Eigen::Vector3d(60, 15, 0),
                 SurveyOptions{.altitude_m = 25.0, .orbit = true});
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  ASSERT_EQ(mission->flights.size(), 2u);
  const std::vector<Waypoint> orbit = Captures(*mission, 1);
  // Horizontal FOV 2 atan(0.5) = 53.13 deg; x (1 - 0.8) = 10.63 deg per
  // photo; 360 / 10.63 = 33.9 -> 34 photos.
  ASSERT_EQ(orbit.size(), 34u);
  // Starts at the point nearest home, due east of the centroid.
  EXPECT_NEAR((orbit.front().position_in_enu - Eigen::Vector3d(45, 15, 25)).norm(), 0.0, 1e-9);
  // Default pitch aims at the centroid on the ground: -atan(25 / 25) = -45.
  for (const Waypoint& w : orbit) {
    EXPECT_NEAR((w.position_in_enu.head<2>() - Eigen::Vector2d(20, 15)).norm(), 25.0, 1e-9);
    EXPECT_NEAR(w.gimbal_pitch_deg, -45.0, 1e-9);
    const Eigen::Vector3d view = ViewDirection(w.CamFromWorld());
    const Eigen::Vector3d hit = w.position_in_enu + view * (-w.position_in_enu.z() / view.z());
    EXPECT_NEAR((hit - Eigen::Vector3d(20, 15, 0)).norm(), 0.0, 1e-6);
    ASSERT_TRUE(w.look_at_in_enu.has_value());
    EXPECT_NEAR((*w.look_at_in_enu - Eigen::Vector3d(20, 15, 0)).norm(), 0.0, 1e-9);
  }
  // Counter-clockwise: the second photo is north of the first.
  EXPECT_GT(orbit[1].position_in_enu.y(), orbit[0].position_in_enu.y());
}

TEST(SurveyTest, EveryLegIsAtTheSurveyHeightExceptOverHome) {
  const auto mission = PlanSurvey(
      LShape(), TestCamera(), Eigen::Vector3d(-10, -10, 1),
      SurveyOptions{.altitude_m = 30.0, .ground_height_m = 2.0, .oblique = true, .orbit = true});
  ASSERT_TRUE(mission.ok()) << mission.status().ToString();
  EXPECT_EQ(mission->flights.size(), 6u);
  for (const Flight& flight : mission->flights) {
    for (const Waypoint& w : flight.waypoints) EXPECT_DOUBLE_EQ(w.position_in_enu.z(), 32.0);
    EXPECT_EQ(flight.waypoints.front().position_in_enu.head<2>(), Eigen::Vector2d(-10, -10));
    EXPECT_EQ(flight.waypoints.back().position_in_enu.head<2>(), Eigen::Vector2d(-10, -10));
  }
  EXPECT_TRUE(mission->Validate().ok());
}

TEST(SurveyTest, BadInputIsRejected) {
  const Camera camera = TestCamera();
  const SurveyOptions options{.altitude_m = 20.0};
  struct Case {
    Polygon2d roi;
    SurveyOptions options;
    std::string message;
  };
  const std::vector<Case> cases = {
      {Polygon2d{.vertices = {{0, 0}, {10, 0}}}, options, "ROI has 2 vertices"},
      {Polygon2d{.vertices = {{0, 0}, {10, 10}, {10, 0}, {0, 10}}}, options,
       "ROI edges 0 (vertex 0 -> 1) and 2 (vertex 2 -> 3) intersect"},
      // 0.001 m/px x 1000 px = 1 m, below the 5 m minimum.
      {Polygon2d::Rectangle(0, 0, 10, 10), SurveyOptions{.gsd_m_per_px = 0.001},
       "SurveyOptions::gsd_m_per_px = 0.001 needs an altitude of 1.000 m with this camera, "
       "outside [min_altitude_m, max_altitude_m] = [5, 120]; ask for a coarser GSD"},
      {Polygon2d::Rectangle(0, 0, 10, 10), SurveyOptions{.altitude_m = 200},
       "SurveyOptions::altitude_m = 200, outside [min_altitude_m, max_altitude_m] = [5, 120]"},
      {Polygon2d::Rectangle(0, 0, 10000, 10000), SurveyOptions{.altitude_m = 10},
       "more than SurveyOptions::max_photos = 20000"},
      {Polygon2d::Rectangle(0, 0, 100, 100),
       SurveyOptions{.altitude_m = 10, .oblique = true, .max_photos = 500}, "max_photos = 500"},
  };
  for (const Case& c : cases) {
    const auto mission = PlanSurvey(c.roi, camera, Eigen::Vector3d::Zero(), c.options);
    EXPECT_EQ(mission.status().code(), StatusCode::kInvalidArgument) << c.message;
    EXPECT_THAT(mission.status().message(), HasSubstr(c.message));
  }
  const auto bad_camera =
      PlanSurvey(Polygon2d::Rectangle(0, 0, 10, 10), Camera{}, Eigen::Vector3d::Zero(), options);
  EXPECT_EQ(bad_camera.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(bad_camera.status().message(), HasSubstr("survey camera"));
  const auto bad_home =
      PlanSurvey(Polygon2d::Rectangle(0, 0, 10, 10), camera,
                 Eigen::Vector3d(0, std::numeric_limits<double>::quiet_NaN(), 0), options);
  EXPECT_THAT(bad_home.status().message(), HasSubstr("survey home (0, nan, 0) is not finite"));
}

TEST(SurveyTest, MissionFileReadsBackAndIsDeterministic) {
  const fs::path dir =
      fs::temp_directory_path() / ("scanplan_survey_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const SurveyOptions options{
      .gsd_m_per_px = 0.015, .sweep_heading_deg = 30.0, .oblique = true, .orbit = true};
  const auto first = PlanSurvey(LShape(), TestCamera(), Eigen::Vector3d(1, 2, 0), options);
  const auto second = PlanSurvey(LShape(), TestCamera(), Eigen::Vector3d(1, 2, 0), options);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  ASSERT_TRUE(second.ok());
  ASSERT_TRUE(WriteMission(*first, dir / "a.json").ok());
  ASSERT_TRUE(WriteMission(*second, dir / "b.json").ok());
  auto read = [](const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream buffer;
    buffer << in.rdbuf();
    return buffer.str();
  };
  const std::string bytes = read(dir / "a.json");
  EXPECT_FALSE(bytes.empty());
  EXPECT_EQ(bytes, read(dir / "b.json"));
  const auto back = ReadMission(dir / "a.json");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->NumCaptures(), first->NumCaptures());
  EXPECT_EQ(MissionToJson(*back).dump(), MissionToJson(*first).dump());
  EXPECT_EQ(back->metadata["generator"], "scanplan survey");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace scanplan
