#include "scanplan/eval/figures.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "scanplan/geometry/primitives.h"
#include "scanplan/geometry/sampling.h"

namespace scanplan {
namespace {

using ::testing::HasSubstr;

constexpr double kDegToRad = std::numbers::pi / 180.0;

// 64 x 48 px, 90 degrees across: f = 32 px, principal point (32, 24).
Camera WideCamera() { return Camera::FromHorizontalFov(64, 48, 90.0 * kDegToRad); }

SurfaceSample Sample(int triangle, const Eigen::Vector3d& position,
                     const Eigen::Vector3d& normal = Eigen::Vector3d::UnitZ()) {
  return SurfaceSample{.position = position, .normal = normal, .triangle = triangle};
}

// Unit square at z = 0 as two triangles (normal +z): 0 = (0,0)-(1,0)-(1,1),
// 1 = (0,0)-(1,1)-(0,1); then triangle 2 beside it at x in [1, 2] (normal
// +z) and triangle 3 over the same spot facing down (normal -z).
TriangleMesh FourTriangles() {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {2, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 4}};
  mesh.uvs.assign(6, Eigen::Vector2f(0.5f, 0.5f));
  mesh.colors.assign(6, Eigen::Vector3f(1.0f, 0.0f, 0.0f));
  mesh.materials = {Material{.name = "textured", .texture = 0}};
  mesh.textures = {Image(2, 2, 3, 128)};
  return mesh;
}

CoverageResult HandLabels() {
  CoverageResult coverage;
  // Triangle 0: covered twice, seen once -> covered. Triangle 1: unseen and
  // seen once each -> the tie goes to the worse, unseen. Triangles 2 and 3:
  // no samples.
  coverage.samples = {Sample(0, {0.8, 0.2, 0}), Sample(0, {0.9, 0.5, 0}), Sample(0, {0.6, 0.3, 0}),
                      Sample(1, {0.2, 0.8, 0}), Sample(1, {0.1, 0.5, 0})};
  coverage.labels = {CoverageLabel::kCovered, CoverageLabel::kCovered, CoverageLabel::kSeen,
                     CoverageLabel::kUnseen, CoverageLabel::kSeen};
  return coverage;
}

TEST(ColorByCoverageTest, MajorityWithTiesToTheWorseLabel) {
  StatusOr<TriangleMesh> colored = ColorByCoverage(FourTriangles(), HandLabels());
  ASSERT_TRUE(colored.ok()) << colored.status().ToString();
  ASSERT_EQ(colored->triangle_materials.size(), 4u);
  EXPECT_EQ(colored->triangle_materials[0], static_cast<int>(CoverageLabel::kCovered));
  EXPECT_EQ(colored->triangle_materials[1], static_cast<int>(CoverageLabel::kUnseen));
  // Triangle 2 (centroid (1.67, 0.33)) has no samples: the nearest facing
  // the same way is (0.9, 0.5), covered.
  EXPECT_EQ(colored->triangle_materials[2], static_cast<int>(CoverageLabel::kCovered));
  // Triangle 3 faces down: no sample within 60 degrees -> uncoverable.
  EXPECT_EQ(colored->triangle_materials[3], static_cast<int>(CoverageLabel::kUncoverable));

  ASSERT_EQ(colored->materials.size(), 4u);
  EXPECT_EQ(colored->materials[3].name, "covered");
  EXPECT_EQ(colored->materials[0].name, "uncoverable");
  for (int label = 0; label < 4; ++label) {
    EXPECT_EQ(colored->materials[label].texture, -1);
    const Eigen::Vector3f display = CoverageLabelColor(static_cast<CoverageLabel>(label));
    EXPECT_NEAR(colored->materials[label].base_color.y(), std::pow(display.y(), 2.2f), 1e-6);
  }
  EXPECT_TRUE(colored->textures.empty());
  EXPECT_TRUE(colored->colors.empty());
  EXPECT_TRUE(colored->uvs.empty());
  EXPECT_EQ(colored->positions.size(), 6u);
  EXPECT_TRUE(colored->Validate().ok());
}

TEST(ColorByCoverageTest, NoSamplesAtAllIsUncoverable) {
  StatusOr<TriangleMesh> colored = ColorByCoverage(FourTriangles(), CoverageResult{});
  ASSERT_TRUE(colored.ok()) << colored.status().ToString();
  for (const int m : colored->triangle_materials) {
    EXPECT_EQ(m, static_cast<int>(CoverageLabel::kUncoverable));
  }
}

TEST(ColorByCoverageTest, RejectsMismatchedCoverage) {
  CoverageResult wrong_triangle = HandLabels();
  wrong_triangle.samples[2].triangle = 7;
  StatusOr<TriangleMesh> a = ColorByCoverage(FourTriangles(), wrong_triangle);
  EXPECT_EQ(a.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(a.status().message(), HasSubstr("sample 2: triangle 7 is not in the mesh"));

  CoverageResult short_labels = HandLabels();
  short_labels.labels.pop_back();
  StatusOr<TriangleMesh> b = ColorByCoverage(FourTriangles(), short_labels);
  EXPECT_EQ(b.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(b.status().message(), HasSubstr("4 labels for 5 samples"));

  StatusOr<TriangleMesh> c = ColorByCoverage(TriangleMesh{}, HandLabels());
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(c.status().message(), HasSubstr("no triangles"));

  TriangleMesh bad_index = FourTriangles();
  bad_index.triangles[0] = {0, 1, 99};
  EXPECT_EQ(ColorByCoverage(bad_index, HandLabels()).status().code(), StatusCode::kInvalidArgument);
}

TEST(CoverageLegendTest, SharesOfSurfaceAndOfCoverable) {
  CoverageResult coverage;
  coverage.labels = {CoverageLabel::kUncoverable, CoverageLabel::kUnseen, CoverageLabel::kSeen,
                     CoverageLabel::kCovered, CoverageLabel::kCovered};
  const std::vector<LegendEntry> legend = CoverageLegend(coverage);
  ASSERT_EQ(legend.size(), 4u);
  EXPECT_EQ(legend[0].label, "uncoverable 20.0 % of surface");  // 1 of 5
  EXPECT_EQ(legend[1].label, "unseen 25.0 %");                  // 1 of 4 coverable
  EXPECT_EQ(legend[2].label, "seen once or no baseline 25.0 %");
  EXPECT_EQ(legend[3].label, "covered 50.0 %");
  EXPECT_EQ(legend[3].color, CoverageLabelColor(CoverageLabel::kCovered));
  EXPECT_EQ(CoverageLegend(CoverageResult{})[3].label, "covered 0.0 %");
}

// ---------------------------------------------------------------------------

void ExpectFramed(const Eigen::AlignedBox3d& box, const Camera& camera, double azimuth,
                  double elevation) {
  SCOPED_TRACE(testing::Message() << "azimuth " << azimuth << " elevation " << elevation);
  StatusOr<Rigid3d> pose = FramingPose(box, camera, azimuth, elevation, 0.9);
  ASSERT_TRUE(pose.ok()) << pose.status().ToString();
  const Eigen::Vector3d centre_in_cam = *pose * box.center();
  ASSERT_GT(centre_in_cam.z(), 0.0);
  const Eigen::Vector2d centre_px = camera.ImgFromCam(centre_in_cam);
  EXPECT_NEAR(centre_px.x(), 32.0, 1e-9);
  EXPECT_NEAR(centre_px.y(), 24.0, 1e-9);
  // Every corner inside the image; the tightest at 90 % of a half-size.
  double tightest = 0.0;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner_in_cam =
        *pose * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i));
    ASSERT_GT(corner_in_cam.z(), 0.0);
    const Eigen::Vector2d px = camera.ImgFromCam(corner_in_cam);
    EXPECT_TRUE(camera.InImage(px)) << px.transpose();
    tightest = std::max({tightest, std::abs(px.x() - 32.0) / 32.0, std::abs(px.y() - 24.0) / 24.0});
  }
  EXPECT_NEAR(tightest, 0.9, 1e-9);
}

TEST(FramingPoseTest, CentreAtImageCentreAndCornersInside) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 6, 4));
  const Camera camera = WideCamera();
  for (const double azimuth : {0.0, 45.0, 135.0, 270.0}) {
    for (const double elevation : {-30.0, 0.0, 35.0, 60.0, 90.0}) {
      ExpectFramed(box, camera, azimuth, elevation);
    }
  }
}

TEST(FramingPoseTest, DirectionsFollowAzimuthAndElevation) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1));
  const Camera camera = WideCamera();
  // Azimuth 0, level: the camera is due north of the box, at its height.
  const Eigen::Vector3d north = CameraCenter(*FramingPose(box, camera, 0.0, 0.0));
  EXPECT_NEAR(north.x(), 0.0, 1e-9);
  EXPECT_GT(north.y(), 1.0);
  EXPECT_NEAR(north.z(), 0.0, 1e-9);
  // Azimuth 90: due east.
  const Eigen::Vector3d east = CameraCenter(*FramingPose(box, camera, 90.0, 0.0));
  EXPECT_GT(east.x(), 1.0);
  EXPECT_NEAR(east.y(), 0.0, 1e-9);
  // Straight down: above the box, and the image's top is north (a point
  // north of the centre has a smaller row), whatever the azimuth.
  for (const double azimuth : {0.0, 200.0}) {
    const Rigid3d down = *FramingPose(box, camera, azimuth, 90.0);
    EXPECT_GT(CameraCenter(down).z(), 1.0);
    const Eigen::Vector2d north_px = camera.ImgFromCam(down * Eigen::Vector3d(0, 1, 0));
    const Eigen::Vector2d east_px = camera.ImgFromCam(down * Eigen::Vector3d(1, 0, 0));
    EXPECT_LT(north_px.y(), 24.0 - 1.0);
    EXPECT_NEAR(north_px.x(), 32.0, 1e-9);
    EXPECT_GT(east_px.x(), 32.0 + 1.0);
  }
  // A one-point box: 1 mm away, the point in the centre.
  const Eigen::AlignedBox3d point(Eigen::Vector3d(3, 4, 5), Eigen::Vector3d(3, 4, 5));
  const Rigid3d close = *FramingPose(point, camera, 10.0, 20.0);
  EXPECT_NEAR((CameraCenter(close) - Eigen::Vector3d(3, 4, 5)).norm(), 1e-3, 1e-12);
}

TEST(FramingPoseTest, RejectsBadInput) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1));
  const Camera camera = WideCamera();
  StatusOr<Rigid3d> empty = FramingPose(Eigen::AlignedBox3d(), camera, 0.0, 30.0);
  EXPECT_EQ(empty.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(empty.status().message(), HasSubstr("bounding box is empty"));
  StatusOr<Rigid3d> steep = FramingPose(box, camera, 0.0, 91.0);
  EXPECT_EQ(steep.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(steep.status().message(), HasSubstr("elevation 91 must be in [-90, 90]"));
  StatusOr<Rigid3d> azimuth = FramingPose(box, camera, std::nan(""), 30.0);
  EXPECT_THAT(azimuth.status().message(), HasSubstr("azimuth nan is not finite"));
  StatusOr<Rigid3d> fill = FramingPose(box, camera, 0.0, 30.0, 0.0);
  EXPECT_EQ(fill.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(fill.status().message(), HasSubstr("fill_fraction 0 must be in (0, 1]"));
  StatusOr<Rigid3d> no_camera = FramingPose(box, Camera{}, 0.0, 30.0);
  EXPECT_EQ(no_camera.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(no_camera.status().message(), HasSubstr("FramingPose"));
  StatusOr<Camera> off_centre =
      Camera::Create(CameraModelId::kPinhole, 64, 48, {32.0, 32.0, 70.0, 24.0});
  ASSERT_TRUE(off_centre.ok());
  StatusOr<Rigid3d> outside = FramingPose(box, *off_centre, 0.0, 30.0);
  EXPECT_EQ(outside.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(outside.status().message(), HasSubstr("principal point (70, 24) is not inside"));
}

// ---------------------------------------------------------------------------

const Eigen::Vector3f kMagenta(1.0f, 0.0f, 1.0f);

bool IsMagenta(const Image& image, int x, int y) {
  return image.at(x, y, 0) == 255 && image.at(x, y, 1) == 0 && image.at(x, y, 2) == 255;
}
bool IsUntouched(const Image& image, int x, int y) {
  return image.at(x, y, 0) == 100 && image.at(x, y, 1) == 100 && image.at(x, y, 2) == 100;
}

// The camera at the world origin looking along +z (identity pose), so world
// = camera frame. A line at z = 10 along x through y = 0 projects onto the
// row boundary y = 24: pixel rows 23 and 24 have their centres 0.5 px from
// it (coverage clamp(1 + 0.5 - 0.5) = 1: full colour), rows 22 and 25 are
// 1.5 px away (coverage 0: untouched).
TEST(DrawPolylinesTest, LineAcrossSkyColoursTwoRows) {
  const Camera camera = WideCamera();
  Image image(64, 48, 3, 100);
  const std::vector<float> sky(64 * 48, 0.0f);
  const std::vector<Polyline3d> lines = {
      Polyline3d{.points = {{-100, 0, 10}, {100, 0, 10}}, .color = kMagenta, .width_px = 2}};
  ASSERT_TRUE(DrawPolylines(camera, Rigid3d{}, sky, lines, image).ok());
  for (int x = 0; x < 64; ++x) {
    for (int y = 0; y < 48; ++y) {
      if (y == 23 || y == 24) {
        EXPECT_TRUE(IsMagenta(image, x, y)) << x << ", " << y;
      } else {
        EXPECT_TRUE(IsUntouched(image, x, y)) << x << ", " << y;
      }
    }
  }
}

TEST(DrawPolylinesTest, HiddenBehindANearerWall) {
  const Camera camera = WideCamera();
  const std::vector<Polyline3d> lines = {
      Polyline3d{.points = {{-100, 0, 10}, {100, 0, 10}}, .color = kMagenta}};
  // A wall at 5 m hides the line at 10 m.
  Image hidden(64, 48, 3, 100);
  ASSERT_TRUE(
      DrawPolylines(camera, Rigid3d{}, std::vector<float>(64 * 48, 5.0f), lines, hidden).ok());
  EXPECT_EQ(hidden.pixels, Image(64, 48, 3, 100).pixels);
  // A wall at 20 m is behind it; a surface at exactly 10 m (the line lies on
  // it) is within the tolerance.
  for (const float wall : {20.0f, 10.0f}) {
    Image shown(64, 48, 3, 100);
    ASSERT_TRUE(
        DrawPolylines(camera, Rigid3d{}, std::vector<float>(64 * 48, wall), lines, shown).ok());
    EXPECT_TRUE(IsMagenta(shown, 10, 23));
    EXPECT_TRUE(IsMagenta(shown, 50, 24));
  }
  // No depth map: nothing hides.
  Image no_depth(64, 48, 3, 100);
  ASSERT_TRUE(DrawPolylines(camera, Rigid3d{}, {}, lines, no_depth).ok());
  EXPECT_TRUE(IsMagenta(no_depth, 10, 23));
}

// A segment from (2, 0, -10) (behind the camera) to (2, 0, 10): its front
// part projects to column 32 + 32 * 2 / z, from 38.4 at z = 10 out to the
// right border; unclipped, the part behind would land at columns 25-32.
TEST(DrawPolylinesTest, ClippedBehindTheCamera) {
  const Camera camera = WideCamera();
  Image image(64, 48, 3, 100);
  const std::vector<Polyline3d> lines = {
      Polyline3d{.points = {{2, 0, -10}, {2, 0, 10}}, .color = kMagenta}};
  ASSERT_TRUE(DrawPolylines(camera, Rigid3d{}, {}, lines, image).ok());
  for (int x = 0; x < 37; ++x) {
    EXPECT_TRUE(IsUntouched(image, x, 23)) << x;
    EXPECT_TRUE(IsUntouched(image, x, 24)) << x;
  }
  for (int x = 40; x < 64; ++x) {
    EXPECT_TRUE(IsMagenta(image, x, 23)) << x;
    EXPECT_TRUE(IsMagenta(image, x, 24)) << x;
  }
  // Wholly behind: nothing.
  Image behind(64, 48, 3, 100);
  const std::vector<Polyline3d> back = {
      Polyline3d{.points = {{-5, 0, -10}, {5, 0, -10}}, .color = kMagenta}};
  ASSERT_TRUE(DrawPolylines(camera, Rigid3d{}, {}, back, behind).ok());
  EXPECT_EQ(behind.pixels, Image(64, 48, 3, 100).pixels);
}

TEST(DrawPolylinesTest, OnePointIsADotAndEmptyIsSkipped) {
  const Camera camera = WideCamera();
  Image image(64, 48, 3, 100);
  const std::vector<Polyline3d> lines = {
      Polyline3d{}, Polyline3d{.points = {{0, 0, 10}}, .color = kMagenta, .width_px = 4}};
  ASSERT_TRUE(DrawPolylines(camera, Rigid3d{}, {}, lines, image).ok());
  // Pixel centres 0.71 px from the dot's centre (32, 24): inside radius 2.
  EXPECT_TRUE(IsMagenta(image, 31, 23));
  EXPECT_TRUE(IsMagenta(image, 32, 24));
  EXPECT_TRUE(IsUntouched(image, 20, 24));
  EXPECT_TRUE(IsUntouched(image, 32, 10));
}

TEST(DrawPolylinesTest, RejectsBadInput) {
  const Camera camera = WideCamera();
  const std::vector<Polyline3d> lines = {Polyline3d{.points = {{0, 0, 10}, {1, 0, 10}}}};
  Image image(64, 48, 3, 100);
  Status depth = DrawPolylines(camera, Rigid3d{}, std::vector<float>(10, 0.0f), lines, image);
  EXPECT_EQ(depth.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(depth.message(), HasSubstr("depth map has 10 values but the image 3072 pixels"));

  Image small(32, 24, 3);
  Status size = DrawPolylines(camera, Rigid3d{}, {}, lines, small);
  EXPECT_EQ(size.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(size.message(), HasSubstr("the image is 32x24x3 but must be the camera's 64x48"));

  std::vector<Polyline3d> thin = lines;
  thin[0].width_px = 0.0f;
  Status width = DrawPolylines(camera, Rigid3d{}, {}, thin, image);
  EXPECT_EQ(width.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(width.message(), HasSubstr("polyline 0: width_px = 0 must be > 0"));

  std::vector<Polyline3d> nan_point = lines;
  nan_point[0].points[1].x() = std::nan("");
  Status point = DrawPolylines(camera, Rigid3d{}, {}, nan_point, image);
  EXPECT_EQ(point.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(point.message(), HasSubstr("polyline 0: point 1 is not finite"));

  Status near = DrawPolylines(camera, Rigid3d{}, {}, lines, image, {.near_m = 0.0});
  EXPECT_EQ(near.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(near.message(), HasSubstr("DrawPolylinesOptions::near_m = 0"));
  EXPECT_EQ(image.pixels, Image(64, 48, 3, 100).pixels);
}

TEST(DrawPolylinesOptionsTest, DefaultsAreValid) {
  EXPECT_TRUE(DrawPolylinesOptions{}.Check().ok());
}

// ---------------------------------------------------------------------------

TEST(TextTest, SizeAndPixelsStayInsideIt) {
  EXPECT_EQ(TextSizePx(""), Eigen::Vector2i(0, 0));
  EXPECT_EQ(TextSizePx("ab\ncd", 2).y(), 48);  // two lines of 12 font units
  const Eigen::Vector2i one = TextSizePx("covered 93.2 %");
  EXPECT_EQ(TextSizePx("covered 93.2 %", 3), Eigen::Vector2i(3 * one.x(), 3 * one.y()));

  Image image(100, 40, 3, 255);
  DrawText("Hi 42 %", 10, 5, Eigen::Vector3f(0, 0, 0), 2, image);
  const Eigen::Vector2i size = TextSizePx("Hi 42 %", 2);
  int dark = 0;
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 100; ++x) {
      if (image.at(x, y, 0) == 255) continue;
      ++dark;
      EXPECT_TRUE(x >= 10 && x < 10 + size.x() && y >= 5 && y < 5 + size.y()) << x << ", " << y;
    }
  }
  EXPECT_GT(dark, 50);
  // Non-ASCII bytes draw as '?', and text off the border is clipped.
  DrawText("\xc3\xa9\x7f", 90, 30, Eigen::Vector3f(0, 0, 0), 4, image);
  DrawText("left", -20, -5, Eigen::Vector3f(0, 0, 0), 1, image, /*rotated=*/true);
}

TEST(TextTest, LegendBox) {
  Image image(200, 100, 3, 0);
  const std::vector<LegendEntry> entries = {
      LegendEntry{.label = "covered", .color = Eigen::Vector3f(0, 1, 0)},
      LegendEntry{.label = "unseen", .color = Eigen::Vector3f(1, 0, 0)}};
  const Eigen::Vector2i size = DrawLegend(entries, 5, 5, 1, image);
  // pad 4 + swatch 8 + pad 4 + text + pad 4; 2 pads + 2 lines of 12 - 4.
  EXPECT_EQ(size.x(), 20 + TextSizePx("covered").x());
  EXPECT_EQ(size.y(), 28);
  // First swatch at (9, 9): pure green.
  EXPECT_EQ(image.at(10, 10, 1), 255);
  EXPECT_EQ(image.at(10, 10, 0), 0);
  EXPECT_EQ(image.at(3, 3, 0), 0);  // outside the box
  EXPECT_EQ(DrawLegend({}, 5, 5, 1, image), Eigen::Vector2i(0, 0));
}

// ---------------------------------------------------------------------------

std::vector<ChartSeries> TwoSeries() {
  return {ChartSeries{.name = "covered",
                      .x = {0, 1, 2, 3},
                      .y = {20, 55, 80, 93.2},
                      .color = Eigen::Vector3f(0.0f, 0.6f, 0.0f)},
          ChartSeries{.name = "single view",
                      .x = {0, 1, 2, 3},
                      .y = {60, 90, 98, 100},
                      .color = Eigen::Vector3f(0.0f, 0.0f, 0.8f)}};
}

TEST(LineChartTest, SizeContentAndDeterministicBytes) {
  const LineChartOptions options{.title = "Coverage per iteration",
                                 .x_label = "iteration",
                                 .y_label = "% of coverable surface",
                                 .width_px = 400,
                                 .height_px = 250};
  StatusOr<Image> chart = LineChart(TwoSeries(), options);
  ASSERT_TRUE(chart.ok()) << chart.status().ToString();
  EXPECT_EQ(chart->width, 400);
  EXPECT_EQ(chart->height, 250);
  EXPECT_EQ(chart->channels, 3);
  int green = 0, blue = 0, non_white = 0;
  for (int y = 0; y < 250; ++y) {
    for (int x = 0; x < 400; ++x) {
      const int r = chart->at(x, y, 0), g = chart->at(x, y, 1), b = chart->at(x, y, 2);
      if (r != 255 || g != 255 || b != 255) ++non_white;
      if (r == 0 && g == 153 && b == 0) ++green;
      if (r == 0 && g == 0 && b == 204) ++blue;
    }
  }
  EXPECT_GT(green, 100);
  EXPECT_GT(blue, 100);
  EXPECT_GT(non_white, 2000);
  EXPECT_LT(non_white, 400 * 250 / 2);
  StatusOr<Image> again = LineChart(TwoSeries(), options);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(chart->pixels, again->pixels);
  // One point, no labels: still a chart.
  StatusOr<Image> single =
      LineChart(std::vector<ChartSeries>{ChartSeries{.x = {1}, .y = {50}}}, LineChartOptions{});
  ASSERT_TRUE(single.ok()) << single.status().ToString();
  EXPECT_EQ(single->width, 800);
}

TEST(LineChartTest, RejectsBadInput) {
  StatusOr<Image> none = LineChart({}, LineChartOptions{.title = "t"});
  EXPECT_EQ(none.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(none.status().message(), HasSubstr("no series"));

  std::vector<ChartSeries> series = TwoSeries();
  series[1].y[3] = 120;
  StatusOr<Image> high = LineChart(series, LineChartOptions{});
  EXPECT_EQ(high.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(high.status().message(),
              HasSubstr("series 1 'single view': point 3: y = 120 is outside [0, 100]"));

  series = TwoSeries();
  series[0].y.pop_back();
  EXPECT_THAT(LineChart(series, LineChartOptions{}).status().message(),
              HasSubstr("4 x values but 3 y values"));
  series = TwoSeries();
  series[0].x.clear();
  series[0].y.clear();
  EXPECT_THAT(LineChart(series, LineChartOptions{}).status().message(), HasSubstr("no points"));
  series = TwoSeries();
  series[0].x[1] = std::nan("");
  EXPECT_THAT(LineChart(series, LineChartOptions{}).status().message(),
              HasSubstr("point 1: (nan, 55) is not finite"));

  StatusOr<Image> narrow = LineChart(TwoSeries(), LineChartOptions{.width_px = 10});
  EXPECT_EQ(narrow.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(narrow.status().message(), HasSubstr("LineChartOptions::width_px = 10"));
  EXPECT_THAT(LineChart(TwoSeries(), LineChartOptions{.y_min = 5, .y_max = 5}).status().message(),
              HasSubstr("LineChartOptions::y_min = 5 and y_max = 5"));
}

TEST(LineChartOptionsTest, DefaultsAreValid) { EXPECT_TRUE(LineChartOptions{}.Check().ok()); }

// ---------------------------------------------------------------------------

TEST(FigureViewOptionsTest, DefaultsAreValid) { EXPECT_TRUE(FigureViewOptions{}.Check().ok()); }

TEST(FigureViewOptionsTest, RejectsBadValues) {
  Status elevation = FigureViewOptions{.elevation_deg = 100.0}.Check();
  EXPECT_EQ(elevation.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(elevation.message(), HasSubstr("FigureViewOptions::elevation_deg = 100"));
  EXPECT_THAT(FigureViewOptions{.width_px = 8}.Check().message(),
              HasSubstr("FigureViewOptions::width_px = 8"));
  EXPECT_THAT(FigureViewOptions{.horizontal_fov_deg = 180}.Check().message(),
              HasSubstr("FigureViewOptions::horizontal_fov_deg = 180"));
  EXPECT_THAT(FigureViewOptions{.text_scale = 0}.Check().message(),
              HasSubstr("FigureViewOptions::text_scale = 0"));
  EXPECT_THAT(FigureViewOptions{.lines = {.depth_tolerance_m = -1}}.Check().message(),
              HasSubstr("DrawPolylinesOptions::depth_tolerance_m = -1"));
}

// A 2 m box, every sample covered: rendered from the south-east, the image
// centre (the box centre) shows the lit green material.
TEST(RenderFigureViewTest, FullyCoveredBoxIsGreen) {
  const TriangleMesh box = MakeBox(Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(1, 1, 2));
  CoverageResult coverage;
  coverage.samples = SampleSurface(box, SurfaceSamplingOptions{.count = 600});
  coverage.labels.assign(coverage.samples.size(), CoverageLabel::kCovered);
  StatusOr<TriangleMesh> colored = ColorByCoverage(box, coverage);
  ASSERT_TRUE(colored.ok()) << colored.status().ToString();
  StatusOr<std::unique_ptr<Renderer>> renderer =
      Renderer::Create(*colored, RenderOptions{.samples_per_axis = 1});
  ASSERT_TRUE(renderer.ok()) << renderer.status().ToString();

  const FigureViewOptions options{.width_px = 64, .height_px = 48, .text_scale = 1};
  // A path over the box's top, drawn in magenta, and a caption.
  const std::vector<Polyline3d> path = {
      Polyline3d{.points = {{-1, 0, 3}, {1, 0, 3}}, .color = kMagenta}};
  StatusOr<Image> figure = RenderFigureView(**renderer, box.BoundingBox(), {}, "", {}, options);
  ASSERT_TRUE(figure.ok()) << figure.status().ToString();
  ASSERT_EQ(figure->width, 64);
  ASSERT_EQ(figure->height, 48);
  const int r = figure->at(32, 24, 0), g = figure->at(32, 24, 1), b = figure->at(32, 24, 2);
  EXPECT_GT(g, r + 30) << r << " " << g << " " << b;
  EXPECT_GT(g, b + 30) << r << " " << g << " " << b;

  const std::vector<LegendEntry> legend = CoverageLegend(coverage);
  StatusOr<Image> annotated =
      RenderFigureView(**renderer, box.BoundingBox(), path, "iteration 1", legend, options);
  ASSERT_TRUE(annotated.ok()) << annotated.status().ToString();
  EXPECT_NE(annotated->pixels, figure->pixels);
  StatusOr<Image> again =
      RenderFigureView(**renderer, box.BoundingBox(), path, "iteration 1", legend, options);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(annotated->pixels, again->pixels);

  StatusOr<Image> bad = RenderFigureView(**renderer, Eigen::AlignedBox3d(), {}, "", {}, options);
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), HasSubstr("bounding box is empty"));
}

}  // namespace
}  // namespace scanplan
