#include "scanplan/geometry/camera.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace scanplan {
namespace {

using ::testing::HasSubstr;

Camera MustCreate(CameraModelId model, int width, int height, std::vector<double> params) {
  StatusOr<Camera> camera = Camera::Create(model, width, height, std::move(params));
  SCANPLAN_CHECK_OK(camera.status());
  return *camera;
}

// One camera of each model with a realistic (drone camera like) distortion.
std::vector<Camera> AllModels() {
  return {
      MustCreate(CameraModelId::kSimplePinhole, 1600, 1200, {1000, 800, 600}),
      MustCreate(CameraModelId::kPinhole, 1600, 1200, {1000, 1010, 805, 597}),
      MustCreate(CameraModelId::kSimpleRadial, 1600, 1200, {1000, 800, 600, -0.08}),
      MustCreate(CameraModelId::kRadial, 1600, 1200, {1000, 800, 600, -0.12, 0.05}),
      MustCreate(CameraModelId::kOpenCv, 1600, 1200,
                 {1000, 1005, 803, 598, -0.11, 0.04, 1.2e-3, -6e-4}),
  };
}

TEST(CameraModelTest, NamesAndIdsRoundTrip) {
  for (int id = 0; id <= 4; ++id) {
    const CameraModelId model = CameraModelFromId(id);
    ASSERT_NE(model, CameraModelId::kInvalid) << id;
    EXPECT_EQ(static_cast<int>(model), id);
    EXPECT_EQ(CameraModelFromName(CameraModelName(model)), model);
  }
  EXPECT_EQ(CameraModelName(CameraModelId::kOpenCv), "OPENCV");
  EXPECT_EQ(CameraModelName(CameraModelId::kSimplePinhole), "SIMPLE_PINHOLE");
  EXPECT_EQ(CameraModelName(CameraModelId::kInvalid), "INVALID");
  EXPECT_EQ(CameraModelFromName("FULL_OPENCV"), CameraModelId::kInvalid);
  EXPECT_EQ(CameraModelFromName("pinhole"), CameraModelId::kInvalid);
  EXPECT_EQ(CameraModelFromId(5), CameraModelId::kInvalid);
  EXPECT_EQ(CameraModelFromId(-1), CameraModelId::kInvalid);
}

TEST(CameraModelTest, NumParamsMatchColmap) {
  EXPECT_EQ(CameraModelNumParams(CameraModelId::kSimplePinhole), 3);
  EXPECT_EQ(CameraModelNumParams(CameraModelId::kPinhole), 4);
  EXPECT_EQ(CameraModelNumParams(CameraModelId::kSimpleRadial), 4);
  EXPECT_EQ(CameraModelNumParams(CameraModelId::kRadial), 5);
  EXPECT_EQ(CameraModelNumParams(CameraModelId::kOpenCv), 8);
  EXPECT_EQ(CameraModelNumParams(CameraModelId::kInvalid), 0);
  EXPECT_EQ(CameraModelParamsInfo(CameraModelId::kOpenCv), "fx, fy, cx, cy, k1, k2, p1, p2");
  EXPECT_EQ(CameraModelParamsInfo(CameraModelId::kInvalid), "");
}

TEST(CameraTest, AccessorsFollowParameterOrder) {
  const Camera simple = MustCreate(CameraModelId::kSimpleRadial, 640, 480, {500, 320, 240, 0.1});
  EXPECT_EQ(simple.FocalLengthX(), 500);
  EXPECT_EQ(simple.FocalLengthY(), 500);
  EXPECT_EQ(simple.PrincipalPointX(), 320);
  EXPECT_EQ(simple.PrincipalPointY(), 240);
  const Camera opencv =
      MustCreate(CameraModelId::kOpenCv, 640, 480, {500, 510, 321, 239, 0, 0, 0, 0});
  EXPECT_EQ(opencv.FocalLengthX(), 500);
  EXPECT_EQ(opencv.FocalLengthY(), 510);
  EXPECT_EQ(opencv.PrincipalPointX(), 321);
  EXPECT_EQ(opencv.PrincipalPointY(), 239);
}

TEST(CameraTest, PinholeProjectionByHand) {
  const Camera camera = MustCreate(CameraModelId::kPinhole, 640, 480, {500, 400, 320, 240});
  // (1, 2, 4) -> normalised (0.25, 0.5) -> (500 * 0.25 + 320, 400 * 0.5 + 240).
  const Eigen::Vector2d pixel = camera.ImgFromCam(Eigen::Vector3d(1, 2, 4));
  EXPECT_DOUBLE_EQ(pixel.x(), 445.0);
  EXPECT_DOUBLE_EQ(pixel.y(), 440.0);
  const Eigen::Vector3d ray = camera.CamFromImg(Eigen::Vector2d(445, 440));
  EXPECT_DOUBLE_EQ(ray.x(), 0.25);
  EXPECT_DOUBLE_EQ(ray.y(), 0.5);
  EXPECT_DOUBLE_EQ(ray.z(), 1.0);
  // The principal point is the optical axis.
  EXPECT_TRUE(camera.CamFromImg(Eigen::Vector2d(320, 240)).isApprox(Eigen::Vector3d(0, 0, 1)));
}

TEST(CameraTest, SimplePinholeProjectionByHand) {
  const Camera camera = MustCreate(CameraModelId::kSimplePinhole, 100, 100, {100, 50, 50});
  const Eigen::Vector2d pixel = camera.ImgFromCam(Eigen::Vector3d(-1, 1, 2));
  EXPECT_DOUBLE_EQ(pixel.x(), 0.0);    // 100 * -0.5 + 50
  EXPECT_DOUBLE_EQ(pixel.y(), 100.0);  // 100 * 0.5 + 50
}

TEST(CameraTest, RadialDistortionByHand) {
  // Normalised (1, 0): r2 = 1. SIMPLE_RADIAL k = 0.1 scales by 1 + 0.1.
  const Camera simple = MustCreate(CameraModelId::kSimpleRadial, 100, 100, {100, 50, 50, 0.1});
  Eigen::Vector2d pixel = simple.ImgFromCam(Eigen::Vector3d(2, 0, 2));
  EXPECT_NEAR(pixel.x(), 100 * 1.1 + 50, 1e-12);
  EXPECT_NEAR(pixel.y(), 50.0, 1e-12);
  // RADIAL k1 = 0.1, k2 = 0.01 at normalised (0.5, 0.5): r2 = 0.5,
  // radial = 0.05 + 0.0025 = 0.0525, so u' = v' = 0.5 * 1.0525 = 0.52625.
  const Camera radial = MustCreate(CameraModelId::kRadial, 100, 100, {100, 50, 50, 0.1, 0.01});
  pixel = radial.ImgFromNormalized(Eigen::Vector2d(0.5, 0.5));
  EXPECT_NEAR(pixel.x(), 100 * 0.52625 + 50, 1e-12);
  EXPECT_NEAR(pixel.y(), 100 * 0.52625 + 50, 1e-12);
}

TEST(CameraTest, OpenCvTangentialDistortionByHand) {
  // u = 0.5, v = 0.25, k1 = k2 = 0, p1 = 0.01, p2 = 0.02:
  //   uv = 0.125, r2 = 0.3125
  //   du = 2 p1 uv + p2 (r2 + 2 u^2) = 0.0025 + 0.02 * 0.8125 = 0.01875
  //   dv = 2 p2 uv + p1 (r2 + 2 v^2) = 0.005 + 0.01 * 0.4375 = 0.009375
  const Camera camera =
      MustCreate(CameraModelId::kOpenCv, 100, 100, {100, 200, 10, 20, 0, 0, 0.01, 0.02});
  const Eigen::Vector2d pixel = camera.ImgFromNormalized(Eigen::Vector2d(0.5, 0.25));
  EXPECT_NEAR(pixel.x(), 100 * (0.5 + 0.01875) + 10, 1e-12);
  EXPECT_NEAR(pixel.y(), 200 * (0.25 + 0.009375) + 20, 1e-12);
  // With k1 = 0.1 as well: radial = 0.03125 adds u * radial, v * radial.
  const Camera with_k1 =
      MustCreate(CameraModelId::kOpenCv, 100, 100, {100, 200, 10, 20, 0.1, 0, 0.01, 0.02});
  const Eigen::Vector2d pixel_k1 = with_k1.ImgFromNormalized(Eigen::Vector2d(0.5, 0.25));
  EXPECT_NEAR(pixel_k1.x(), 100 * (0.5 + 0.5 * 0.03125 + 0.01875) + 10, 1e-12);
  EXPECT_NEAR(pixel_k1.y(), 200 * (0.25 + 0.25 * 0.03125 + 0.009375) + 20, 1e-12);
}

TEST(CameraTest, UnprojectThenProjectRoundTripsForEveryModel) {
  for (const Camera& camera : AllModels()) {
    SCOPED_TRACE(camera.ToString());
    double max_pixel_error = 0.0;
    // Every 20 px over the whole image and a little beyond it, corners included.
    for (int y = -40; y <= camera.height + 40; y += 20) {
      for (int x = -40; x <= camera.width + 40; x += 20) {
        const Eigen::Vector2d pixel(x + 0.5, y + 0.5);
        const Eigen::Vector3d ray = camera.CamFromImg(pixel);
        EXPECT_EQ(ray.z(), 1.0);
        const Eigen::Vector2d back = camera.ImgFromCam(3.7 * ray);
        max_pixel_error = std::max(max_pixel_error, (back - pixel).norm());
      }
    }
    EXPECT_LT(max_pixel_error, 1e-9);
  }
}

TEST(CameraTest, ProjectThenUnprojectRoundTripsForEveryModel) {
  for (const Camera& camera : AllModels()) {
    SCOPED_TRACE(camera.ToString());
    double max_error = 0.0;
    // Normalised coordinates up to the image corners (|u| <= 0.8, |v| <= 0.6).
    for (double v = -0.6; v <= 0.6001; v += 0.05) {
      for (double u = -0.8; u <= 0.8001; u += 0.05) {
        const Eigen::Vector2d normalized(u, v);
        const Eigen::Vector2d back = camera.NormalizedFromImg(camera.ImgFromNormalized(normalized));
        max_error = std::max(max_error, (back - normalized).norm());
      }
    }
    EXPECT_LT(max_error, 1e-10);
  }
}

TEST(CameraTest, DistortedModelsReallyDistort) {
  // Guards the round trip tests against a distortion that is silently ignored.
  const Camera radial = AllModels()[3];
  const Eigen::Vector2d corner_ray(0.8, 0.6);  // r2 = 1
  const Eigen::Vector2d undistorted_pixel(1000 * 0.8 + 800, 1000 * 0.6 + 600);
  // radial = -0.12 + 0.05 = -0.07: the corner moves 7 % towards the centre.
  const Eigen::Vector2d pixel = radial.ImgFromNormalized(corner_ray);
  EXPECT_NEAR((pixel - undistorted_pixel).norm(), 0.07 * 1000, 1e-9);
}

TEST(CameraTest, CreateAcceptsValidCameras) {
  for (const Camera& camera : AllModels()) EXPECT_TRUE(camera.Validate().ok());
}

TEST(CameraTest, CreateRejectsWrongParameterCount) {
  StatusOr<Camera> camera = Camera::Create(CameraModelId::kPinhole, 640, 480, {500, 320, 240});
  ASSERT_FALSE(camera.ok());
  EXPECT_EQ(camera.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(camera.status().message(), HasSubstr("PINHOLE"));
  EXPECT_THAT(camera.status().message(), HasSubstr("takes 4 parameters"));
  EXPECT_THAT(camera.status().message(), HasSubstr("got 3"));

  camera = Camera::Create(CameraModelId::kOpenCv, 640, 480, {500, 500, 320, 240});
  ASSERT_FALSE(camera.ok());
  EXPECT_THAT(camera.status().message(), HasSubstr("OPENCV takes 8 parameters"));
  EXPECT_THAT(camera.status().message(), HasSubstr("got 4"));
}

TEST(CameraTest, CreateRejectsNonPositiveFocalLength) {
  StatusOr<Camera> camera = Camera::Create(CameraModelId::kSimplePinhole, 640, 480, {0, 320, 240});
  ASSERT_FALSE(camera.ok());
  EXPECT_EQ(camera.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(camera.status().message(), HasSubstr("SIMPLE_PINHOLE"));
  EXPECT_THAT(camera.status().message(), HasSubstr("f = 0 must be > 0"));

  camera = Camera::Create(CameraModelId::kPinhole, 640, 480, {500, -2, 320, 240});
  ASSERT_FALSE(camera.ok());
  EXPECT_THAT(camera.status().message(), HasSubstr("fy = -2 must be > 0"));
}

// A denormal focal length passed Validate and made survey's waypoints inf
// ("a bug"): a field of view outside 0.5-170 degrees is refused, and so is an
// image side beyond 50,000 pixels.
TEST(CameraTest, CreateRejectsAFieldOfViewNoDroneCameraHas) {
  StatusOr<Camera> camera =
      Camera::Create(CameraModelId::kPinhole, 640, 480, {1e-320, 1e-320, 320, 240});
  ASSERT_FALSE(camera.ok());
  EXPECT_THAT(camera.status().message(),
              HasSubstr("pixels gives a 180 degree field of view across 640 pixels"));
  EXPECT_THAT(camera.status().message(), HasSubstr("must be 0.5 to 170 degrees"));
  // 640 / 2 / tan(85 deg) = 28.0 px and 640 / 2 / tan(0.25 deg) = 73,339 px are the limits.
  EXPECT_THAT(camera.status().message(), HasSubstr("(focal length 28 to 7.334e+04 pixels)"));
  EXPECT_TRUE(Camera::Create(CameraModelId::kPinhole, 640, 480, {28.1, 28.1, 320, 240}).ok());
  EXPECT_FALSE(Camera::Create(CameraModelId::kPinhole, 640, 480, {27.9, 27.9, 320, 240}).ok());
  EXPECT_TRUE(Camera::Create(CameraModelId::kPinhole, 640, 480, {73000, 73000, 320, 240}).ok());
  camera = Camera::Create(CameraModelId::kPinhole, 640, 480, {500, 1e6, 320, 240});
  ASSERT_FALSE(camera.ok());
  EXPECT_THAT(camera.status().message(), HasSubstr("fy = 1e+06 pixels"));
  camera = Camera::Create(CameraModelId::kPinhole, 50001, 480, {5e4, 5e4, 320, 240});
  ASSERT_FALSE(camera.ok());
  EXPECT_THAT(camera.status().message(), HasSubstr("50001x480 must be in 1..50000 pixels a side"));
}

TEST(CameraTest, CreateRejectsNonFiniteValues) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  StatusOr<Camera> camera =
      Camera::Create(CameraModelId::kRadial, 640, 480, {500, 320, 240, 0.1, nan});
  ASSERT_FALSE(camera.ok());
  EXPECT_EQ(camera.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(camera.status().message(), HasSubstr("RADIAL"));
  EXPECT_THAT(camera.status().message(), HasSubstr("k2 = nan is not finite"));

  camera = Camera::Create(CameraModelId::kPinhole, 640, 480, {inf, 500, 320, 240});
  ASSERT_FALSE(camera.ok());
  EXPECT_THAT(camera.status().message(), HasSubstr("fx = inf is not finite"));
}

TEST(CameraTest, CreateRejectsZeroSize) {
  StatusOr<Camera> camera = Camera::Create(CameraModelId::kPinhole, 0, 480, {500, 500, 320, 240});
  ASSERT_FALSE(camera.ok());
  EXPECT_EQ(camera.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(camera.status().message(),
              HasSubstr("image size 0x480 must be in 1..50000 pixels a side"));

  camera = Camera::Create(CameraModelId::kPinhole, 640, -1, {500, 500, 320, 240});
  ASSERT_FALSE(camera.ok());
  EXPECT_THAT(camera.status().message(), HasSubstr("640x-1"));
}

TEST(CameraTest, CreateRejectsUnsupportedModel) {
  StatusOr<Camera> camera = Camera::Create(CameraModelId::kInvalid, 640, 480, {500, 320, 240});
  ASSERT_FALSE(camera.ok());
  EXPECT_EQ(camera.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(camera.status().message(), HasSubstr("unsupported camera model id -1"));
}

TEST(CameraTest, GsdIsDistanceOverFocalLength) {
  const Camera camera = MustCreate(CameraModelId::kSimplePinhole, 4000, 3000, {2000, 2000, 1500});
  EXPECT_DOUBLE_EQ(camera.GsdAtDistance(50.0), 0.025);  // 50 m / 2000 px
  EXPECT_DOUBLE_EQ(camera.DistanceForGsd(0.01), 20.0);
  // Mean of fx and fy for non-square pixels.
  const Camera pinhole = MustCreate(CameraModelId::kPinhole, 4000, 3000, {1900, 2100, 2000, 1500});
  EXPECT_DOUBLE_EQ(pinhole.GsdAtDistance(50.0), 0.025);
  EXPECT_DOUBLE_EQ(pinhole.DistanceForGsd(pinhole.GsdAtDistance(37.5)), 37.5);
}

TEST(CameraTest, FromHorizontalFov) {
  // 90 degrees over 1000 px: f = 500 / tan(45 deg) = 500.
  const Camera camera = Camera::FromHorizontalFov(1000, 800, std::numbers::pi / 2);
  EXPECT_EQ(camera.model, CameraModelId::kPinhole);
  EXPECT_TRUE(camera.Validate().ok());
  EXPECT_NEAR(camera.FocalLengthX(), 500.0, 1e-9);
  EXPECT_NEAR(camera.FocalLengthY(), 500.0, 1e-9);
  EXPECT_EQ(camera.PrincipalPointX(), 500.0);
  EXPECT_EQ(camera.PrincipalPointY(), 400.0);
  EXPECT_NEAR(camera.HorizontalFovRad(), std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(camera.VerticalFovRad(), 2 * std::atan(400.0 / 500.0), 1e-12);
  // The image's left edge is 45 degrees off the axis.
  const Eigen::Vector3d left = camera.CamFromImg(Eigen::Vector2d(0, 400));
  EXPECT_NEAR(left.x(), -1.0, 1e-12);
}

TEST(CameraTest, FieldOfViewWithOffCentrePrincipalPoint) {
  const Camera camera = MustCreate(CameraModelId::kPinhole, 300, 100, {100, 100, 100, 50});
  EXPECT_NEAR(camera.HorizontalFovRad(), std::atan(1.0) + std::atan(2.0), 1e-12);
  EXPECT_NEAR(camera.VerticalFovRad(), 2 * std::atan(0.5), 1e-12);
}

TEST(CameraTest, InImageUsesHalfOpenBounds) {
  const Camera camera = Camera::FromHorizontalFov(640, 480, 1.0);
  EXPECT_TRUE(camera.InImage(Eigen::Vector2d(0, 0)));
  EXPECT_TRUE(camera.InImage(Eigen::Vector2d(639.999, 479.999)));
  EXPECT_FALSE(camera.InImage(Eigen::Vector2d(640, 10)));
  EXPECT_FALSE(camera.InImage(Eigen::Vector2d(10, 480)));
  EXPECT_FALSE(camera.InImage(Eigen::Vector2d(-0.001, 10)));
}

TEST(CameraTest, ToStringNamesModelSizeAndParameters) {
  const Camera camera = MustCreate(CameraModelId::kPinhole, 640, 480, {500, 501.5, 320, 240});
  EXPECT_EQ(camera.ToString(), "PINHOLE 640x480 fx=500, fy=501.5, cx=320, cy=240");
  const Camera radial = MustCreate(CameraModelId::kSimpleRadial, 64, 48, {50, 32, 24, -0.25});
  EXPECT_EQ(radial.ToString(), "SIMPLE_RADIAL 64x48 f=50, cx=32, cy=24, k=-0.25");
}

}  // namespace
}  // namespace scanplan
