#include "scanplan/geometry/camera.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace scanplan {
namespace {

// One row per supported model, indexed by the numeric id.
struct ModelInfo {
  CameraModelId id;
  std::string_view name;
  int num_params;
  std::string_view params_info;  // COLMAP's parameter order
};

constexpr std::array<ModelInfo, 5> kModels = {{
    {CameraModelId::kSimplePinhole, "SIMPLE_PINHOLE", 3, "f, cx, cy"},
    {CameraModelId::kPinhole, "PINHOLE", 4, "fx, fy, cx, cy"},
    {CameraModelId::kSimpleRadial, "SIMPLE_RADIAL", 4, "f, cx, cy, k"},
    {CameraModelId::kRadial, "RADIAL", 5, "f, cx, cy, k1, k2"},
    {CameraModelId::kOpenCv, "OPENCV", 8, "fx, fy, cx, cy, k1, k2, p1, p2"},
}};

const ModelInfo* FindModel(CameraModelId model) {
  const int id = static_cast<int>(model);
  if (id < 0 || id >= static_cast<int>(kModels.size())) return nullptr;
  return &kModels[id];
}

// Names of the parameters of a model, in order ("fx", "fy", ...).
std::vector<std::string_view> ParamNames(const ModelInfo& info) {
  std::vector<std::string_view> names;
  std::string_view rest = info.params_info;
  while (!rest.empty()) {
    const size_t comma = rest.find(',');
    names.push_back(rest.substr(0, comma));
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 2);  // skip ", "
  }
  return names;
}

// Indices of the focal lengths in the parameter vector (fy == fx for the
// single-focal models).
int FocalYIndex(CameraModelId model) {
  return model == CameraModelId::kPinhole || model == CameraModelId::kOpenCv ? 1 : 0;
}
int PrincipalPointIndex(CameraModelId model) {
  return model == CameraModelId::kPinhole || model == CameraModelId::kOpenCv ? 2 : 1;
}

// Distortion coefficients in the OpenCV form, which contains all of the
// supported models: SIMPLE_RADIAL is k1 = k, RADIAL adds k2, OPENCV adds
// the tangential p1, p2; the pinholes have all zero.
struct Distortion {
  double k1 = 0.0;
  double k2 = 0.0;
  double p1 = 0.0;
  double p2 = 0.0;

  bool IsZero() const { return k1 == 0.0 && k2 == 0.0 && p1 == 0.0 && p2 == 0.0; }
};

Distortion DistortionOf(const Camera& camera) {
  const std::vector<double>& p = camera.params;
  switch (camera.model) {
    case CameraModelId::kSimpleRadial:
      return Distortion{.k1 = p[3]};
    case CameraModelId::kRadial:
      return Distortion{.k1 = p[3], .k2 = p[4]};
    case CameraModelId::kOpenCv:
      return Distortion{.k1 = p[4], .k2 = p[5], .p1 = p[6], .p2 = p[7]};
    default:
      return Distortion{};
  }
}

// Distorted normalised coordinates of undistorted ones, as COLMAP's
// Distortion() adds them (with r2 = u^2 + v^2, radial = k1 r2 + k2 r2^2):
//   u' = u + u radial + 2 p1 u v + p2 (r2 + 2 u^2)
//   v' = v + v radial + 2 p2 u v + p1 (r2 + 2 v^2)
// and, when `jacobian` is given, d(u', v') / d(u, v).
Eigen::Vector2d Distort(const Distortion& d, const Eigen::Vector2d& uv,
                        Eigen::Matrix2d* jacobian = nullptr) {
  const double u = uv.x();
  const double v = uv.y();
  const double u2 = u * u;
  const double v2 = v * v;
  const double uv_product = u * v;
  const double r2 = u2 + v2;
  const double radial = d.k1 * r2 + d.k2 * r2 * r2;
  const double du = u * radial + 2.0 * d.p1 * uv_product + d.p2 * (r2 + 2.0 * u2);
  const double dv = v * radial + 2.0 * d.p2 * uv_product + d.p1 * (r2 + 2.0 * v2);
  if (jacobian != nullptr) {
    const double dradial_dr2 = d.k1 + 2.0 * d.k2 * r2;  // d radial / d r2; d r2 / du = 2u
    const double dradial_du = 2.0 * u * dradial_dr2;
    const double dradial_dv = 2.0 * v * dradial_dr2;
    (*jacobian)(0, 0) = 1.0 + radial + u * dradial_du + 2.0 * d.p1 * v + 6.0 * d.p2 * u;
    (*jacobian)(0, 1) = u * dradial_dv + 2.0 * d.p1 * u + 2.0 * d.p2 * v;
    (*jacobian)(1, 0) = v * dradial_du + 2.0 * d.p2 * v + 2.0 * d.p1 * u;
    (*jacobian)(1, 1) = 1.0 + radial + v * dradial_dv + 2.0 * d.p2 * u + 6.0 * d.p1 * v;
  }
  return Eigen::Vector2d(u + du, v + dv);
}

// Solves Distort(x) = distorted for x by Newton's method, as COLMAP's
// IterativeUndistortion does, but with the analytic Jacobian: quadratic
// convergence reaches ~1e-15 in a handful of steps for realistic
// distortions. Starts at the distorted point (the undistorted one is close).
// Where the Jacobian becomes singular (distortion folding the image over,
// far outside a real lens's range) it stops with the best point so far.
Eigen::Vector2d Undistort(const Distortion& d, const Eigen::Vector2d& distorted) {
  constexpr int kMaxIterations = 100;
  constexpr double kStepTolerance = 1e-15;
  Eigen::Vector2d x = distorted;
  for (int i = 0; i < kMaxIterations; ++i) {
    Eigen::Matrix2d jacobian;
    const Eigen::Vector2d residual = Distort(d, x, &jacobian) - distorted;
    const double determinant = jacobian.determinant();
    if (!std::isfinite(determinant) || std::abs(determinant) < 1e-300) break;
    const Eigen::Vector2d step = jacobian.inverse() * residual;
    if (!step.allFinite()) break;
    x -= step;
    if (step.norm() <= kStepTolerance * (1.0 + x.norm())) break;
  }
  return x;
}

}  // namespace

std::string_view CameraModelName(CameraModelId model) {
  const ModelInfo* info = FindModel(model);
  return info == nullptr ? "INVALID" : info->name;
}

CameraModelId CameraModelFromName(std::string_view name) {
  for (const ModelInfo& info : kModels) {
    if (info.name == name) return info.id;
  }
  return CameraModelId::kInvalid;
}

CameraModelId CameraModelFromId(int id) {
  if (id < 0 || id >= static_cast<int>(kModels.size())) return CameraModelId::kInvalid;
  return kModels[id].id;
}

int CameraModelNumParams(CameraModelId model) {
  const ModelInfo* info = FindModel(model);
  return info == nullptr ? 0 : info->num_params;
}

std::string_view CameraModelParamsInfo(CameraModelId model) {
  const ModelInfo* info = FindModel(model);
  return info == nullptr ? "" : info->params_info;
}

StatusOr<Camera> Camera::Create(CameraModelId model, int width, int height,
                                std::vector<double> params) {
  Camera camera{.model = model, .width = width, .height = height, .params = std::move(params)};
  RETURN_IF_ERROR(camera.Validate());
  return camera;
}

Camera Camera::FromHorizontalFov(int width, int height, double horizontal_fov_rad) {
  SCANPLAN_CHECK(width > 0 && height > 0) << "image size " << width << "x" << height;
  SCANPLAN_CHECK(horizontal_fov_rad > 0.0 && horizontal_fov_rad < std::numbers::pi)
      << "horizontal field of view " << horizontal_fov_rad << " rad is not in (0, pi)";
  const double focal_px = 0.5 * width / std::tan(0.5 * horizontal_fov_rad);
  return Camera{.model = CameraModelId::kPinhole,
                .width = width,
                .height = height,
                .params = {focal_px, focal_px, 0.5 * width, 0.5 * height}};
}

namespace {
double FocalForFov(int side_px, double fov_deg) {
  return 0.5 * side_px / std::tan(0.5 * fov_deg * std::numbers::pi / 180.0);
}
}  // namespace

Status Camera::Validate() const {
  const ModelInfo* info = FindModel(model);
  if (info == nullptr) {
    return InvalidArgumentError(fmt::format(
        "unsupported camera model id {}; scanplan supports SIMPLE_PINHOLE (0), PINHOLE (1), "
        "SIMPLE_RADIAL (2), RADIAL (3) and OPENCV (4)",
        static_cast<int>(model)));
  }
  if (width <= 0 || height <= 0 || width > kMaxImageSidePx || height > kMaxImageSidePx) {
    return InvalidArgumentError(
        fmt::format("camera {}: image size {}x{} must be in 1..{} pixels a side", info->name, width,
                    height, kMaxImageSidePx));
  }
  if (static_cast<int>(params.size()) != info->num_params) {
    return InvalidArgumentError(fmt::format("camera model {} takes {} parameters ({}), got {}",
                                            info->name, info->num_params, info->params_info,
                                            params.size()));
  }
  const std::vector<std::string_view> names = ParamNames(*info);
  for (size_t i = 0; i < params.size(); ++i) {
    if (!std::isfinite(params[i])) {
      return InvalidArgumentError(fmt::format("camera {}: parameter {} = {} is not finite",
                                              info->name, names[i], params[i]));
    }
  }
  for (const int i : {0, FocalYIndex(model)}) {
    // The field of view across the image's wider side, from kMinFovDeg to
    // kMaxFovDeg: outside it no perspective drone camera exists, and a
    // denormal focal length turns every projection into inf.
    if (params[i] <= 0.0) {
      return InvalidArgumentError(fmt::format(
          "camera {}: focal length {} = {} must be > 0 (pixels)", info->name, names[i], params[i]));
    }
    const int side = std::max(width, height);
    const double fov_deg = 2.0 * std::atan(0.5 * side / params[i]) * 180.0 / std::numbers::pi;
    if (!(fov_deg >= kMinFovDeg && fov_deg <= kMaxFovDeg)) {
      return InvalidArgumentError(fmt::format(
          "camera {}: focal length {} = {:g} pixels gives a {:.4g} degree field of view across "
          "{} pixels; it must be {} to {} degrees (focal length {:.4g} to {:.4g} pixels)",
          info->name, names[i], params[i], fov_deg, side, kMinFovDeg, kMaxFovDeg,
          FocalForFov(side, kMaxFovDeg), FocalForFov(side, kMinFovDeg)));
    }
  }
  return OkStatus();
}

double Camera::FocalLengthX() const { return params[0]; }
double Camera::FocalLengthY() const { return params[FocalYIndex(model)]; }
double Camera::PrincipalPointX() const { return params[PrincipalPointIndex(model)]; }
double Camera::PrincipalPointY() const { return params[PrincipalPointIndex(model) + 1]; }

Eigen::Vector2d Camera::ImgFromCam(const Eigen::Vector3d& point_in_cam) const {
  return ImgFromNormalized(point_in_cam.hnormalized());
}

Eigen::Vector3d Camera::CamFromImg(const Eigen::Vector2d& pixel) const {
  return NormalizedFromImg(pixel).homogeneous();
}

Eigen::Vector2d Camera::ImgFromNormalized(const Eigen::Vector2d& normalized) const {
  const Eigen::Vector2d distorted = Distort(DistortionOf(*this), normalized);
  return Eigen::Vector2d(FocalLengthX() * distorted.x() + PrincipalPointX(),
                         FocalLengthY() * distorted.y() + PrincipalPointY());
}

Eigen::Vector2d Camera::NormalizedFromImg(const Eigen::Vector2d& pixel) const {
  Eigen::Vector2d distorted((pixel.x() - PrincipalPointX()) / FocalLengthX(),
                            (pixel.y() - PrincipalPointY()) / FocalLengthY());
  const Distortion distortion = DistortionOf(*this);
  if (distortion.IsZero()) return distorted;
  return Undistort(distortion, distorted);
}

double Camera::GsdAtDistance(double distance_m) const {
  return distance_m / (0.5 * (FocalLengthX() + FocalLengthY()));
}

double Camera::DistanceForGsd(double gsd_m_per_px) const {
  return gsd_m_per_px * 0.5 * (FocalLengthX() + FocalLengthY());
}

double Camera::HorizontalFovRad() const {
  // The two halves separately, so an off-centre principal point counts.
  const double cx = PrincipalPointX();
  return std::atan(cx / FocalLengthX()) + std::atan((width - cx) / FocalLengthX());
}

double Camera::VerticalFovRad() const {
  const double cy = PrincipalPointY();
  return std::atan(cy / FocalLengthY()) + std::atan((height - cy) / FocalLengthY());
}

std::string Camera::ToString() const {
  const ModelInfo* info = FindModel(model);
  std::string text = fmt::format("{} {}x{}", CameraModelName(model), width, height);
  if (info == nullptr) return text;
  const std::vector<std::string_view> names = ParamNames(*info);
  for (size_t i = 0; i < params.size(); ++i) {
    const std::string_view name = i < names.size() ? names[i] : "extra";
    text += fmt::format("{}{}={}", i == 0 ? " " : ", ", name, params[i]);
  }
  return text;
}

}  // namespace scanplan
