#pragma once

// COLMAP camera models: intrinsics, projection and unprojection.
//
// Conventions are COLMAP's (src/base/camera_models.h in COLMAP 3.8): the
// camera looks along +z, x right, y down; pixel coordinates have (0, 0) at
// the top-left CORNER of the image, so the centre of the top-left pixel is
// (0.5, 0.5). Parameters are in COLMAP's order:
//   SIMPLE_PINHOLE  f, cx, cy
//   PINHOLE         fx, fy, cx, cy
//   SIMPLE_RADIAL   f, cx, cy, k
//   RADIAL          f, cx, cy, k1, k2
//   OPENCV          fx, fy, cx, cy, k1, k2, p1, p2
// Model ids equal COLMAP's, so they round-trip through cameras.bin.

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "scanplan/util/status.h"

namespace scanplan {

enum class CameraModelId {
  kInvalid = -1,
  kSimplePinhole = 0,
  kPinhole = 1,
  kSimpleRadial = 2,
  kRadial = 3,
  kOpenCv = 4,
};

// "SIMPLE_PINHOLE", ...; "INVALID" for other ids.
std::string_view CameraModelName(CameraModelId model);
// Inverse of CameraModelName; kInvalid for unknown names (COLMAP models
// scanplan does not support, such as FULL_OPENCV, are unknown).
CameraModelId CameraModelFromName(std::string_view name);
// Inverse of the numeric id; kInvalid for unsupported ids.
CameraModelId CameraModelFromId(int id);
// Number of parameters of the model; 0 for kInvalid.
int CameraModelNumParams(CameraModelId model);
// The parameter names in order, as COLMAP's CameraModelParamsInfo gives them
// ("fx, fy, cx, cy" for PINHOLE); "" for kInvalid.
std::string_view CameraModelParamsInfo(CameraModelId model);

struct Camera {
  CameraModelId model = CameraModelId::kInvalid;
  int width = 0;   // pixels
  int height = 0;  // pixels
  std::vector<double> params;

  // A camera whose parameters were checked: known model, right parameter
  // count, positive size and focal lengths, finite values. The error names
  // the model, the parameter and its value.
  static StatusOr<Camera> Create(CameraModelId model, int width, int height,
                                 std::vector<double> params);
  // Pinhole camera (PINHOLE) with a horizontal field of view, principal point
  // at the image centre, square pixels: f = width / (2 tan(fov / 2)).
  // Needs width, height > 0 and 0 < fov < pi; anything else is a bug
  // (CHECK-fails), so validate user input first.
  static Camera FromHorizontalFov(int width, int height, double horizontal_fov_rad);

  // OK, or INVALID_ARGUMENT naming the model and parameter: an unknown
  // model, a side outside 1..kMaxImageSidePx, a wrong parameter count, a
  // non-finite parameter, or a focal length whose field of view across the
  // wider side is outside [kMinFovDeg, kMaxFovDeg] (a fisheye or a
  // telescope is not a drone's mapping camera; a denormal focal length made
  // every projection inf).
  Status Validate() const;
  static constexpr int kMaxImageSidePx = 50000;  // a 150 MP sensor is 14204 px wide
  static constexpr double kMinFovDeg = 0.5;      // 600 mm lens on full frame: 3.4 degrees
  static constexpr double kMaxFovDeg = 170.0;

  double FocalLengthX() const;  // pixels
  double FocalLengthY() const;  // pixels
  double PrincipalPointX() const;
  double PrincipalPointY() const;

  // Pixel of a point in the camera frame. Points with z <= 0 are not in
  // front of the camera; the result is then meaningless, so check first
  // (InFront()). Applies the model's distortion.
  Eigen::Vector2d ImgFromCam(const Eigen::Vector3d& point_in_cam) const;
  // The ray through a pixel, as the point on the plane z = 1
  // (x, y, 1) in the camera frame; undistorts iteratively for the distorted
  // models (COLMAP's IterativeUndistortion).
  Eigen::Vector3d CamFromImg(const Eigen::Vector2d& pixel) const;
  // Normalised image coordinates (x/z, y/z) <-> distorted pixel.
  Eigen::Vector2d ImgFromNormalized(const Eigen::Vector2d& normalized) const;
  Eigen::Vector2d NormalizedFromImg(const Eigen::Vector2d& pixel) const;

  // True when the pixel lies inside [0, width) x [0, height).
  bool InImage(const Eigen::Vector2d& pixel) const {
    return pixel.x() >= 0.0 && pixel.y() >= 0.0 && pixel.x() < width && pixel.y() < height;
  }

  // Ground sample distance, metres per pixel, of a fronto-parallel surface
  // at `distance_m` (distance / focal length in pixels, using the mean of fx
  // and fy).
  double GsdAtDistance(double distance_m) const;
  // Distance that gives `gsd_m_per_px` (inverse of GsdAtDistance).
  double DistanceForGsd(double gsd_m_per_px) const;
  // Horizontal and vertical field of view of the undistorted pinhole, radians.
  double HorizontalFovRad() const;
  double VerticalFovRad() const;

  // "PINHOLE 640x480 fx=..., ..." for messages.
  std::string ToString() const;
};

}  // namespace scanplan
