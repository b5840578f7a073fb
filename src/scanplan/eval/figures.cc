#include "scanplan/eval/figures.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "scanplan/geometry/drone_pose.h"
#include "scanplan/geometry/point_kd_tree.h"
#include "scanplan/util/check.h"

// stb_easy_font defines every function static; the ones not called here
// would trip -Wunused-function.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wunused-variable"
#include <stb/stb_easy_font.h>
#pragma GCC diagnostic pop

namespace scanplan {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr int kNumLabels = 4;

// ---------------------------------------------------------------------------
// Pixels

uint8_t ToByte(float c) {
  return static_cast<uint8_t>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f));
}

std::array<uint8_t, 3> ToBytes(const Eigen::Vector3f& color) {
  return {ToByte(color.x()), ToByte(color.y()), ToByte(color.z())};
}

// Blends `color` over pixel (x, y) with opacity `alpha` in [0, 1]; the
// pixel must be inside. Alpha channels become opaque where drawn.
void Blend(Image& image, int x, int y, const std::array<uint8_t, 3>& color, float alpha) {
  uint8_t* p = &image.pixels[(static_cast<size_t>(y) * image.width + x) * image.channels];
  if (alpha >= 1.0f) {
    p[0] = color[0];
    p[1] = color[1];
    p[2] = color[2];
  } else {
    for (int c = 0; c < 3; ++c) {
      const float mixed = alpha * color[c] + (1.0f - alpha) * p[c];
      p[c] = static_cast<uint8_t>(std::lround(std::clamp(mixed, 0.0f, 255.0f)));
    }
  }
  if (image.channels == 4) p[3] = 255;
}

// Fills the pixels [x0, x1) x [y0, y1), clipped to the image.
void FillRect(Image& image, int x0, int y0, int x1, int y1, const std::array<uint8_t, 3>& color,
              float alpha = 1.0f) {
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, image.width);
  y1 = std::min(y1, image.height);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) Blend(image, x, y, color, alpha);
  }
}

// A one-pixel frame just inside [x0, x1) x [y0, y1).
void FrameRect(Image& image, int x0, int y0, int x1, int y1, const std::array<uint8_t, 3>& color) {
  FillRect(image, x0, y0, x1, y0 + 1, color);
  FillRect(image, x0, y1 - 1, x1, y1, color);
  FillRect(image, x0, y0, x0 + 1, y1, color);
  FillRect(image, x1 - 1, y0, x1, y1, color);
}

// Anti-aliased strokes of one colour, accumulated as per-pixel coverage
// (the maximum over the strokes, so overlapping pieces and joints are not
// blended twice) and then composited over the image at once:
//
//      coverage = clamp(width / 2 + 0.5 - d, 0, 1)
//      d = distance from the pixel centre to the stroke's centre line
class StrokeMask {
 public:
  StrokeMask(int width, int height)
      : width_(width), height_(height), alpha_(static_cast<size_t>(width) * height, 0.0f) {}

  // The segment a-b (pixel coordinates, COLMAP's: pixel (x, y) has its
  // centre at (x + 0.5, y + 0.5)); a == b is a dot. `visible(x, y, t)` says
  // whether the stroke shows at pixel (x, y), t in [0, 1] the parameter of
  // the segment's point nearest the pixel centre.
  template <typename Visible>
  void AddSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double stroke_width,
                  const Visible& visible) {
    const double reach = 0.5 * stroke_width + 0.5;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min(a.x(), b.x()) - reach)));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min(a.y(), b.y()) - reach)));
    const int x1 =
        std::min(width_ - 1, static_cast<int>(std::floor(std::max(a.x(), b.x()) + reach)));
    const int y1 =
        std::min(height_ - 1, static_cast<int>(std::floor(std::max(a.y(), b.y()) + reach)));
    if (x0 > x1 || y0 > y1) return;
    const Eigen::Vector2d ab = b - a;
    const double length_squared = ab.squaredNorm();
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d p(x + 0.5, y + 0.5);
        const double t =
            length_squared > 0.0 ? std::clamp((p - a).dot(ab) / length_squared, 0.0, 1.0) : 0.0;
        const double d = (p - (a + t * ab)).norm();
        const float coverage = static_cast<float>(std::clamp(reach - d, 0.0, 1.0));
        if (coverage <= 0.0f) continue;
        float& alpha = alpha_[static_cast<size_t>(y) * width_ + x];
        if (coverage <= alpha || !visible(x, y, t)) continue;
        alpha = coverage;
        touched_x0_ = std::min(touched_x0_, x);
        touched_y0_ = std::min(touched_y0_, y);
        touched_x1_ = std::max(touched_x1_, x);
        touched_y1_ = std::max(touched_y1_, y);
      }
    }
  }

  void AddSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double stroke_width) {
    AddSegment(a, b, stroke_width, [](int, int, double) { return true; });
  }

  // Blends the accumulated strokes over `image` in `color` and clears them.
  void Composite(const Eigen::Vector3f& color, Image& image) {
    const std::array<uint8_t, 3> bytes = ToBytes(color);
    for (int y = touched_y0_; y <= touched_y1_; ++y) {
      for (int x = touched_x0_; x <= touched_x1_; ++x) {
        float& alpha = alpha_[static_cast<size_t>(y) * width_ + x];
        if (alpha > 0.0f) Blend(image, x, y, bytes, alpha);
        alpha = 0.0f;
      }
    }
    touched_x0_ = touched_y0_ = std::numeric_limits<int>::max();
    touched_x1_ = touched_y1_ = -1;
  }

 private:
  int width_;
  int height_;
  std::vector<float> alpha_;
  int touched_x0_ = std::numeric_limits<int>::max();
  int touched_y0_ = std::numeric_limits<int>::max();
  int touched_x1_ = -1;
  int touched_y1_ = -1;
};

// ---------------------------------------------------------------------------
// Text

// Printable ASCII only (stb_easy_font's table covers 32..126); others '?'.
std::string Printable(std::string_view text) {
  std::string out(text);
  for (char& c : out) {
    if (c != '\n' && (c < 32 || c > 126)) c = '?';
  }
  return out;
}

Eigen::Vector3f Gray(float v) { return Eigen::Vector3f(v, v, v); }

// Size of a legend box for `entries` at `scale` (see DrawLegend).
Eigen::Vector2i LegendSize(std::span<const LegendEntry> entries, int scale) {
  if (entries.empty()) return Eigen::Vector2i::Zero();
  const int pad = 4 * scale;
  const int swatch = 8 * scale;
  int text_width = 0;
  for (const LegendEntry& entry : entries) {
    text_width = std::max(text_width, TextSizePx(entry.label, scale).x());
  }
  const int n = static_cast<int>(entries.size());
  return Eigen::Vector2i(pad + swatch + pad + text_width + pad,
                         2 * pad + n * 12 * scale - 4 * scale);
}

// A text line in a white box (a caption over a rendered image); returns the
// box size.
Eigen::Vector2i DrawTextBox(std::string_view text, int x_px, int y_px, int scale, Image& image) {
  if (text.empty()) return Eigen::Vector2i::Zero();
  const int pad = 4 * scale;
  const Eigen::Vector2i size = TextSizePx(text, scale);
  const Eigen::Vector2i box(size.x() + 2 * pad, size.y() + 2 * pad - 4 * scale);
  FillRect(image, x_px, y_px, x_px + box.x(), y_px + box.y(), {255, 255, 255}, 0.85f);
  FrameRect(image, x_px, y_px, x_px + box.x(), y_px + box.y(), {128, 128, 128});
  DrawText(text, x_px + pad, y_px + pad, Gray(0.0f), scale, image);
  return box;
}

// ---------------------------------------------------------------------------
// Charts

// The 1-2-5 step of at most about `max_ticks` intervals over `range` > 0.
double NiceStep(double range, int max_ticks) {
  const double raw = range / std::max(max_ticks, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * magnitude >= raw * (1.0 - 1e-12)) return m * magnitude;
  }
  return 10.0 * magnitude;
}

// Decimals that print multiples of `step` exactly enough (0 for step >= 1).
int StepDecimals(double step) {
  return std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
}

// Tick values k * step inside [lo, hi].
std::vector<double> Ticks(double lo, double hi, double step) {
  std::vector<double> ticks;
  const double first = std::ceil(lo / step - 1e-9);
  const double last = std::floor(hi / step + 1e-9);
  for (double k = first; k <= last && ticks.size() < 1000; k += 1.0) {
    const double v = k * step;
    ticks.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return ticks;
}

std::string FormatTick(double value, int decimals) {
  return fmt::format("{:.{}f}", value, decimals);
}

Status CheckColor(const Eigen::Vector3f& color, std::string_view what) {
  if (!color.allFinite()) {
    return InvalidArgumentError(fmt::format("{}: colour ({}, {}, {}) is not finite", what,
                                            color.x(), color.y(), color.z()));
  }
  return OkStatus();
}

}  // namespace

// ---------------------------------------------------------------------------
// Coverage colours

Eigen::Vector3f CoverageLabelColor(CoverageLabel label) {
  switch (label) {
    case CoverageLabel::kUncoverable:
      return {0.62f, 0.62f, 0.62f};
    case CoverageLabel::kUnseen:
      return {0.86f, 0.16f, 0.13f};
    case CoverageLabel::kSeen:
      return {0.96f, 0.80f, 0.10f};
    case CoverageLabel::kCovered:
      return {0.18f, 0.70f, 0.25f};
  }
  return {0.0f, 0.0f, 0.0f};
}

StatusOr<TriangleMesh> ColorByCoverage(const TriangleMesh& mesh, const CoverageResult& coverage) {
  RETURN_IF_ERROR(mesh.Validate());
  if (mesh.triangles.empty()) {
    return InvalidArgumentError(
        "ColorByCoverage: mesh has no triangles; hint: colour the mesh "
        "the coverage was computed on");
  }
  if (coverage.labels.size() != coverage.samples.size()) {
    return InvalidArgumentError(
        fmt::format("ColorByCoverage: coverage has {} labels for {} samples; they must be equal",
                    coverage.labels.size(), coverage.samples.size()));
  }
  const size_t num_triangles = mesh.triangles.size();
  std::vector<std::array<int, kNumLabels>> counts(num_triangles, {0, 0, 0, 0});
  for (size_t i = 0; i < coverage.samples.size(); ++i) {
    const int t = coverage.samples[i].triangle;
    if (t < 0 || static_cast<size_t>(t) >= num_triangles) {
      return InvalidArgumentError(fmt::format(
          "ColorByCoverage: sample {}: triangle {} is not in the mesh ({} triangles); hint: was "
          "the coverage computed on this mesh?",
          i, t, num_triangles));
    }
    const int label = static_cast<int>(coverage.labels[i]);
    if (label < 0 || label >= kNumLabels) {
      return InvalidArgumentError(
          fmt::format("ColorByCoverage: sample {}: label {} is not a CoverageLabel", i, label));
    }
    ++counts[t][label];
  }

  // Majority per triangle; a tie keeps the first (worse) label. -1 = none.
  std::vector<int> triangle_label(num_triangles, -1);
  for (size_t t = 0; t < num_triangles; ++t) {
    int best = -1;
    int best_count = 0;
    for (int label = 0; label < kNumLabels; ++label) {
      if (counts[t][label] > best_count) {
        best = label;
        best_count = counts[t][label];
      }
    }
    triangle_label[t] = best;
  }

  // Triangles without samples: the nearest sample facing the same way.
  std::vector<Eigen::Vector3d> sample_positions;
  sample_positions.reserve(coverage.samples.size());
  for (const SurfaceSample& sample : coverage.samples) sample_positions.push_back(sample.position);
  const bool any_missing =
      std::find(triangle_label.begin(), triangle_label.end(), -1) != triangle_label.end();
  if (any_missing && !sample_positions.empty()) {
    const Vector3dCloud cloud{.points = &sample_positions};
    PointKdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kPointKdTreeLeafSize));
    constexpr size_t kNeighbours = 8;
    const double min_cos = std::cos(60.0 * kDegToRad);
    std::array<uint32_t, kNeighbours> indices{};
    std::array<double, kNeighbours> squared{};
    for (size_t t = 0; t < num_triangles; ++t) {
      if (triangle_label[t] != -1) continue;
      const Eigen::Vector3i& tri = mesh.triangles[t];
      const Eigen::Vector3d centroid =
          (mesh.positions[tri[0]] + mesh.positions[tri[1]] + mesh.positions[tri[2]]) / 3.0;
      const Eigen::Vector3d cross = mesh.TriangleCross(t);
      const double cross_norm = cross.norm();
      const size_t found =
          tree.knnSearch(centroid.data(), kNeighbours, indices.data(), squared.data());
      for (size_t k = 0; k < found; ++k) {
        const SurfaceSample& sample = coverage.samples[indices[k]];
        if (cross_norm > 0.0 && sample.normal.dot(cross) < min_cos * cross_norm) continue;
        triangle_label[t] = static_cast<int>(coverage.labels[indices[k]]);
        break;
      }
    }
  }

  TriangleMesh out;
  out.positions = mesh.positions;
  out.triangles = mesh.triangles;
  out.normals = mesh.normals;
  out.materials.reserve(kNumLabels);
  for (int label = 0; label < kNumLabels; ++label) {
    const CoverageLabel l = static_cast<CoverageLabel>(label);
    const Eigen::Vector3f display = CoverageLabelColor(l);
    out.materials.push_back(Material{
        .name = CoverageLabelName(l),
        .base_color = display.unaryExpr([](float c) { return std::pow(c, 2.2f); }),
    });
  }
  out.triangle_materials.resize(num_triangles);
  for (size_t t = 0; t < num_triangles; ++t) {
    out.triangle_materials[t] =
        triangle_label[t] == -1 ? static_cast<int>(CoverageLabel::kUncoverable) : triangle_label[t];
  }
  return out;
}

// ---------------------------------------------------------------------------
// Viewpoints

StatusOr<Rigid3d> FramingPose(const Eigen::AlignedBox3d& box, const Camera& camera,
                              double azimuth_deg, double elevation_deg, double fill_fraction) {
  if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite()) {
    return InvalidArgumentError(
        "FramingPose: the bounding box is empty or not finite; hint: frame a mesh with vertices");
  }
  RETURN_IF_ERROR(camera.Validate().WithContext("FramingPose"));
  if (!std::isfinite(azimuth_deg)) {
    return InvalidArgumentError(fmt::format("FramingPose: azimuth {} is not finite", azimuth_deg));
  }
  if (!(elevation_deg >= -90.0 && elevation_deg <= 90.0)) {
    return InvalidArgumentError(fmt::format(
        "FramingPose: elevation {} must be in [-90, 90] degrees above the horizon", elevation_deg));
  }
  if (!(fill_fraction > 0.0 && fill_fraction <= 1.0)) {
    return InvalidArgumentError(
        fmt::format("FramingPose: fill_fraction {} must be in (0, 1]", fill_fraction));
  }
  const double cx = camera.PrincipalPointX();
  const double cy = camera.PrincipalPointY();
  if (!(cx > 0.0 && cx < camera.width && cy > 0.0 && cy < camera.height)) {
    return InvalidArgumentError(
        fmt::format("FramingPose: the principal point ({}, {}) is not inside the {}x{} image", cx,
                    cy, camera.width, camera.height));
  }

  // The camera looks from the (azimuth, elevation) direction towards the
  // centre: heading = azimuth + 180, gimbal pitch = -elevation.
  const bool vertical = std::abs(elevation_deg) == 90.0;
  const double yaw_deg = vertical ? 0.0 : std::fmod(azimuth_deg + 180.0, 360.0);
  const Rigid3d rotation_only =
      CamFromWorldFromYawPitch(Eigen::Vector3d::Zero(), yaw_deg, -elevation_deg);
  const Eigen::Matrix3d cam_from_world = rotation_only.rotation.toRotationMatrix();
  const Eigen::Vector3d forward = cam_from_world.row(2).transpose();

  // A corner q (camera axes, relative to the centre) seen from distance d
  // along -forward sits at q + d e_z. It projects inside the allowed
  // half-width on its side when |q.x| fx / (q.z + d) <= fill * half, i.e.
  // d >= |q.x| fx / (fill * half) - q.z; likewise for y. The least d that
  // satisfies all 8 corners (and keeps them in front) is exact.
  const Eigen::Vector3d centre = box.center();
  const double fx = camera.FocalLengthX();
  const double fy = camera.FocalLengthY();
  const double left = fill_fraction * cx;
  const double right = fill_fraction * (camera.width - cx);
  const double top = fill_fraction * cy;
  const double bottom = fill_fraction * (camera.height - cy);
  constexpr double kMinDistance = 1e-3;
  double distance = kMinDistance;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i));
    const Eigen::Vector3d q = cam_from_world * (corner - centre);
    const double half_x = q.x() >= 0.0 ? right : left;
    const double half_y = q.y() >= 0.0 ? bottom : top;
    distance = std::max(distance, std::abs(q.x()) * fx / half_x - q.z());
    distance = std::max(distance, std::abs(q.y()) * fy / half_y - q.z());
    distance = std::max(distance, kMinDistance - q.z());
  }
  return CamFromWorldFromYawPitch(centre - distance * forward, yaw_deg, -elevation_deg);
}

// ---------------------------------------------------------------------------
// Drawing

Status DrawPolylinesOptions::Check() const {
  if (!(depth_tolerance_fraction >= 0.0) || !std::isfinite(depth_tolerance_fraction)) {
    return InvalidArgumentError(
        fmt::format("DrawPolylinesOptions::depth_tolerance_fraction = {} must be >= 0 and finite",
                    depth_tolerance_fraction));
  }
  if (!(depth_tolerance_m >= 0.0) || !std::isfinite(depth_tolerance_m)) {
    return InvalidArgumentError(
        fmt::format("DrawPolylinesOptions::depth_tolerance_m = {} must be >= 0 and finite (metres)",
                    depth_tolerance_m));
  }
  if (!(near_m > 0.0) || !std::isfinite(near_m)) {
    return InvalidArgumentError(
        fmt::format("DrawPolylinesOptions::near_m = {} must be > 0 and finite (metres)", near_m));
  }
  return OkStatus();
}

Status DrawPolylines(const Camera& camera, const Rigid3d& cam_from_world,
                     std::span<const float> depth_m, std::span<const Polyline3d> lines,
                     Image& image, const DrawPolylinesOptions& options) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(camera.Validate().WithContext("DrawPolylines"));
  if (!cam_from_world.rotation.coeffs().allFinite() || !cam_from_world.translation.allFinite() ||
      cam_from_world.rotation.norm() == 0.0) {
    return InvalidArgumentError("DrawPolylines: the pose (cam_from_world) is not finite");
  }
  if (image.width != camera.width || image.height != camera.height ||
      (image.channels != 3 && image.channels != 4) ||
      image.pixels.size() != static_cast<size_t>(image.width) * image.height * image.channels) {
    return InvalidArgumentError(fmt::format(
        "DrawPolylines: the image is {}x{}x{} but must be the camera's {}x{} with 3 or 4 channels; "
        "hint: draw on the camera's render",
        image.width, image.height, image.channels, camera.width, camera.height));
  }
  const size_t num_pixels = static_cast<size_t>(camera.width) * camera.height;
  if (!depth_m.empty() && depth_m.size() != num_pixels) {
    return InvalidArgumentError(fmt::format(
        "DrawPolylines: the depth map has {} values but the image {} pixels; hint: render with "
        "depth at the same camera",
        depth_m.size(), num_pixels));
  }
  for (size_t i = 0; i < lines.size(); ++i) {
    const Polyline3d& line = lines[i];
    for (size_t k = 0; k < line.points.size(); ++k) {
      if (!line.points[k].allFinite()) {
        return InvalidArgumentError(
            fmt::format("DrawPolylines: polyline {}: point {} is not finite", i, k));
      }
    }
    RETURN_IF_ERROR(CheckColor(line.color, fmt::format("DrawPolylines: polyline {}", i)));
    if (!(line.width_px > 0.0f) || !std::isfinite(line.width_px)) {
      return InvalidArgumentError(fmt::format(
          "DrawPolylines: polyline {}: width_px = {} must be > 0 and finite", i, line.width_px));
    }
  }

  const Eigen::Quaterniond rotation = cam_from_world.rotation.normalized();
  const Rigid3d pose{.rotation = rotation, .translation = cam_from_world.translation};

  // The frustum in normalised coordinates (x/z, y/z): the bounds of the
  // image border widened by the widest stroke, unprojected (exact for
  // pinholes; sampled along the border for distorted models), plus 2 %.
  float widest = 0.0f;
  for (const Polyline3d& line : lines) widest = std::max(widest, line.width_px);
  const double margin = 0.5 * widest + 2.0;
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  double y_lo = x_lo, y_hi = -x_lo;
  constexpr int kBorderSamples = 32;
  const double w = camera.width, h = camera.height;
  for (int k = 0; k <= kBorderSamples; ++k) {
    const double s = static_cast<double>(k) / kBorderSamples;
    const double px = -margin + s * (w + 2 * margin);
    const double py = -margin + s * (h + 2 * margin);
    for (const Eigen::Vector2d& pixel :
         {Eigen::Vector2d(px, -margin), Eigen::Vector2d(px, h + margin),
          Eigen::Vector2d(-margin, py), Eigen::Vector2d(w + margin, py)}) {
      const Eigen::Vector2d n = camera.NormalizedFromImg(pixel);
      x_lo = std::min(x_lo, n.x());
      x_hi = std::max(x_hi, n.x());
      y_lo = std::min(y_lo, n.y());
      y_hi = std::max(y_hi, n.y());
    }
  }
  const double x_pad = 0.02 * (x_hi - x_lo), y_pad = 0.02 * (y_hi - y_lo);
  x_lo -= x_pad;
  x_hi += x_pad;
  y_lo -= y_pad;
  y_hi += y_pad;

  // Liang-Barsky: clip p(t) = a + t (b - a), t in [0, 1], to the half-spaces
  // f(p) >= 0 of the near plane and the four frustum sides (all linear in p).
  auto clip = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double& t0, double& t1) {
    t0 = 0.0;
    t1 = 1.0;
    const auto planes = std::array<Eigen::Vector4d, 5>{
        Eigen::Vector4d(0, 0, 1, -options.near_m),  // z - near >= 0
        Eigen::Vector4d(1, 0, -x_lo, 0),            // x - x_lo z >= 0
        Eigen::Vector4d(-1, 0, x_hi, 0),            // x_hi z - x >= 0
        Eigen::Vector4d(0, 1, -y_lo, 0),            // y - y_lo z >= 0
        Eigen::Vector4d(0, -1, y_hi, 0),            // y_hi z - y >= 0
    };
    for (const Eigen::Vector4d& plane : planes) {
      const double fa = plane.head<3>().dot(a) + plane[3];
      const double fb = plane.head<3>().dot(b) + plane[3];
      if (fa < 0.0 && fb < 0.0) return false;
      if (fa < 0.0) t0 = std::max(t0, fa / (fa - fb));
      if (fb < 0.0) t1 = std::min(t1, fa / (fa - fb));
      if (t0 > t1) return false;
    }
    return true;
  };

  StrokeMask mask(camera.width, camera.height);
  const double frac = options.depth_tolerance_fraction;
  const double tolerance_m = options.depth_tolerance_m;
  for (const Polyline3d& line : lines) {
    if (line.points.empty()) continue;
    const size_t num_segments = line.points.size() == 1 ? 1 : line.points.size() - 1;
    for (size_t s = 0; s < num_segments; ++s) {
      const Eigen::Vector3d a = pose * line.points[s];
      const Eigen::Vector3d b = pose * line.points[std::min(s + 1, line.points.size() - 1)];
      double t0 = 0.0, t1 = 1.0;
      if (!clip(a, b, t0, t1)) continue;
      const Eigen::Vector3d ca = a + t0 * (b - a);
      const Eigen::Vector3d cb = a + t1 * (b - a);
      // Pieces about one pixel long on screen (bounded: the clipped segment
      // lies in the widened frustum).
      const double screen_length = (camera.ImgFromCam(cb) - camera.ImgFromCam(ca)).norm();
      const int pieces = std::clamp(static_cast<int>(std::ceil(screen_length)), 1, 1 << 15);
      Eigen::Vector3d prev = ca;
      Eigen::Vector2d prev_px = camera.ImgFromCam(ca);
      for (int k = 1; k <= pieces; ++k) {
        const Eigen::Vector3d next = ca + (static_cast<double>(k) / pieces) * (cb - ca);
        const Eigen::Vector2d next_px = camera.ImgFromCam(next);
        const double z0 = prev.z(), z1 = next.z();
        auto visible = [&](int x, int y, double t) {
          if (depth_m.empty()) return true;
          const double scene = depth_m[static_cast<size_t>(y) * camera.width + x];
          if (!(scene > 0.0)) return true;
          const double z = z0 + t * (z1 - z0);
          return z <= scene * (1.0 + frac) + tolerance_m;
        };
        mask.AddSegment(prev_px, next_px, line.width_px, visible);
        prev = next;
        prev_px = next_px;
      }
    }
    mask.Composite(line.color, image);
  }
  return OkStatus();
}

Eigen::Vector2i TextSizePx(std::string_view text, int scale) {
  SCANPLAN_CHECK(scale >= 1) << "scale " << scale;
  if (text.empty()) return Eigen::Vector2i::Zero();
  std::string printable = Printable(text);
  return Eigen::Vector2i(stb_easy_font_width(printable.data()) * scale,
                         stb_easy_font_height(printable.data()) * scale);
}

void DrawText(std::string_view text, int x_px, int y_px, const Eigen::Vector3f& color, int scale,
              Image& image, bool rotated) {
  SCANPLAN_CHECK(scale >= 1) << "scale " << scale;
  SCANPLAN_CHECK(image.channels == 3 || image.channels == 4) << "channels " << image.channels;
  if (text.empty()) return;
  std::string printable = Printable(text);
  // stb_easy_font writes 4 vertices of 16 bytes per quad; a glyph has at
  // most a few dozen quads. Floats keep the buffer aligned for its stores.
  const size_t max_quads = (printable.size() + 1) * 48;
  std::vector<float> buffer(max_quads * 16);
  const int num_quads = stb_easy_font_print(0.0f, 0.0f, printable.data(), nullptr, buffer.data(),
                                            static_cast<int>(buffer.size() * sizeof(float)));
  const std::array<uint8_t, 3> bytes = ToBytes(color);
  for (int q = 0; q < num_quads; ++q) {
    // Vertex 0 is the quad's top-left, vertex 2 its bottom-right (font units).
    const float* v = &buffer[static_cast<size_t>(q) * 16];
    const int qx0 = static_cast<int>(std::lround(v[0] * scale));
    const int qy0 = static_cast<int>(std::lround(v[1] * scale));
    const int qx1 = static_cast<int>(std::lround(v[8] * scale));
    const int qy1 = static_cast<int>(std::lround(v[9] * scale));
    if (!rotated) {
      FillRect(image, x_px + qx0, y_px + qy0, x_px + qx1, y_px + qy1, bytes);
    } else {
      // 90 degrees counter-clockwise: text x runs up, text y runs right.
      FillRect(image, x_px + qy0, y_px - qx1, x_px + qy1, y_px - qx0, bytes);
    }
  }
}

Eigen::Vector2i DrawLegend(std::span<const LegendEntry> entries, int x_px, int y_px, int scale,
                           Image& image) {
  SCANPLAN_CHECK(scale >= 1) << "scale " << scale;
  SCANPLAN_CHECK(image.channels == 3 || image.channels == 4) << "channels " << image.channels;
  const Eigen::Vector2i size = LegendSize(entries, scale);
  if (entries.empty()) return size;
  const int pad = 4 * scale;
  const int swatch = 8 * scale;
  FillRect(image, x_px, y_px, x_px + size.x(), y_px + size.y(), {255, 255, 255}, 0.85f);
  FrameRect(image, x_px, y_px, x_px + size.x(), y_px + size.y(), {128, 128, 128});
  for (size_t i = 0; i < entries.size(); ++i) {
    const int top = y_px + pad + static_cast<int>(i) * 12 * scale;
    FillRect(image, x_px + pad, top, x_px + pad + swatch, top + swatch - scale,
             ToBytes(entries[i].color));
    DrawText(entries[i].label, x_px + 2 * pad + swatch, top, Gray(0.0f), scale, image);
  }
  return size;
}

std::vector<LegendEntry> CoverageLegend(const CoverageResult& coverage) {
  std::array<int64_t, kNumLabels> counts{0, 0, 0, 0};
  for (const CoverageLabel label : coverage.labels) {
    const int l = static_cast<int>(label);
    if (l >= 0 && l < kNumLabels) ++counts[l];
  }
  const int64_t total = counts[0] + counts[1] + counts[2] + counts[3];
  const int64_t coverable = total - counts[0];
  auto percent = [](int64_t part, int64_t whole) {
    return whole > 0 ? 100.0 * static_cast<double>(part) / static_cast<double>(whole) : 0.0;
  };
  return {
      LegendEntry{
          .label = fmt::format("uncoverable {:.1f} % of surface", percent(counts[0], total)),
          .color = CoverageLabelColor(CoverageLabel::kUncoverable)},
      LegendEntry{.label = fmt::format("unseen {:.1f} %", percent(counts[1], coverable)),
                  .color = CoverageLabelColor(CoverageLabel::kUnseen)},
      LegendEntry{
          .label = fmt::format("seen once or no baseline {:.1f} %", percent(counts[2], coverable)),
          .color = CoverageLabelColor(CoverageLabel::kSeen)},
      LegendEntry{.label = fmt::format("covered {:.1f} %", percent(counts[3], coverable)),
                  .color = CoverageLabelColor(CoverageLabel::kCovered)},
  };
}

// ---------------------------------------------------------------------------
// Figure views

Status FigureViewOptions::Check() const {
  if (!std::isfinite(azimuth_deg)) {
    return InvalidArgumentError(
        fmt::format("FigureViewOptions::azimuth_deg = {} must be finite", azimuth_deg));
  }
  if (!(elevation_deg >= -90.0 && elevation_deg <= 90.0)) {
    return InvalidArgumentError(fmt::format(
        "FigureViewOptions::elevation_deg = {} must be in [-90, 90] degrees", elevation_deg));
  }
  if (width_px < 16 || width_px > 8192) {
    return InvalidArgumentError(
        fmt::format("FigureViewOptions::width_px = {} must be in [16, 8192]", width_px));
  }
  if (height_px < 16 || height_px > 8192) {
    return InvalidArgumentError(
        fmt::format("FigureViewOptions::height_px = {} must be in [16, 8192]", height_px));
  }
  if (!(horizontal_fov_deg > 1.0 && horizontal_fov_deg < 170.0)) {
    return InvalidArgumentError(
        fmt::format("FigureViewOptions::horizontal_fov_deg = {} must be in (1, 170) degrees",
                    horizontal_fov_deg));
  }
  if (!(fill_fraction > 0.0 && fill_fraction <= 1.0)) {
    return InvalidArgumentError(
        fmt::format("FigureViewOptions::fill_fraction = {} must be in (0, 1]", fill_fraction));
  }
  if (text_scale < 1 || text_scale > 8) {
    return InvalidArgumentError(
        fmt::format("FigureViewOptions::text_scale = {} must be in [1, 8]", text_scale));
  }
  return lines.Check();
}

StatusOr<Image> RenderFigureView(const Renderer& renderer, const Eigen::AlignedBox3d& box,
                                 std::span<const Polyline3d> lines, std::string_view caption,
                                 std::span<const LegendEntry> legend,
                                 const FigureViewOptions& options) {
  RETURN_IF_ERROR(options.Check());
  const Camera camera = Camera::FromHorizontalFov(options.width_px, options.height_px,
                                                  options.horizontal_fov_deg * kDegToRad);
  ASSIGN_OR_RETURN(
      const Rigid3d cam_from_world,
      FramingPose(box, camera, options.azimuth_deg, options.elevation_deg, options.fill_fraction));
  Renderer::Output render = renderer.Render(camera, cam_from_world, /*with_depth=*/true);
  RETURN_IF_ERROR(
      DrawPolylines(camera, cam_from_world, render.depth_m, lines, render.image, options.lines));
  const int scale = options.text_scale;
  const int gap = 4 * scale;
  int y = gap;
  const Eigen::Vector2i caption_box = DrawTextBox(caption, gap, y, scale, render.image);
  if (caption_box.y() > 0) y += caption_box.y() + gap;
  DrawLegend(legend, gap, y, scale, render.image);
  return std::move(render.image);
}

// ---------------------------------------------------------------------------
// Charts

Status LineChartOptions::Check() const {
  if (width_px < 200 || width_px > 8192) {
    return InvalidArgumentError(
        fmt::format("LineChartOptions::width_px = {} must be in [200, 8192]", width_px));
  }
  if (height_px < 150 || height_px > 8192) {
    return InvalidArgumentError(
        fmt::format("LineChartOptions::height_px = {} must be in [150, 8192]", height_px));
  }
  if (!std::isfinite(y_min) || !std::isfinite(y_max) || !(y_max > y_min)) {
    return InvalidArgumentError(
        fmt::format("LineChartOptions::y_min = {} and y_max = {} must be finite with y_max > y_min",
                    y_min, y_max));
  }
  return OkStatus();
}

StatusOr<Image> LineChart(std::span<const ChartSeries> series, const LineChartOptions& options) {
  RETURN_IF_ERROR(options.Check());
  if (series.empty()) {
    return InvalidArgumentError(fmt::format(
        "LineChart '{}': no series; hint: pass at least one series with points", options.title));
  }
  double x_min = std::numeric_limits<double>::infinity();
  double x_max = -x_min;
  bool all_integer = true;
  for (size_t i = 0; i < series.size(); ++i) {
    const ChartSeries& s = series[i];
    const std::string what = fmt::format("LineChart: series {} '{}'", i, s.name);
    if (s.x.empty()) return InvalidArgumentError(what + ": no points");
    if (s.x.size() != s.y.size()) {
      return InvalidArgumentError(
          fmt::format("{}: {} x values but {} y values", what, s.x.size(), s.y.size()));
    }
    RETURN_IF_ERROR(CheckColor(s.color, what));
    for (size_t k = 0; k < s.x.size(); ++k) {
      if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) {
        return InvalidArgumentError(
            fmt::format("{}: point {}: ({}, {}) is not finite", what, k, s.x[k], s.y[k]));
      }
      if (s.y[k] < options.y_min || s.y[k] > options.y_max) {
        return InvalidArgumentError(fmt::format(
            "{}: point {}: y = {} is outside [{}, {}]; hint: set LineChartOptions::y_min/y_max",
            what, k, s.y[k], options.y_min, options.y_max));
      }
      x_min = std::min(x_min, s.x[k]);
      x_max = std::max(x_max, s.x[k]);
      all_integer = all_integer && s.x[k] == std::round(s.x[k]);
    }
  }
  if (x_max == x_min) {
    x_min -= 1.0;
    x_max += 1.0;
  }

  const int w = options.width_px, h = options.height_px;
  const int scale = std::max(1, std::min(w / 400, h / 250));
  const int line_px = 12 * scale;
  Image image(w, h, 3, 255);

  // Ticks (their labels size the left margin).
  const double y_step = NiceStep(options.y_max - options.y_min, 10);
  const int y_decimals = StepDecimals(y_step);
  const std::vector<double> y_ticks = Ticks(options.y_min, options.y_max, y_step);
  int y_tick_width = 0;
  for (const double v : y_ticks) {
    y_tick_width = std::max(y_tick_width, TextSizePx(FormatTick(v, y_decimals), scale).x());
  }

  //   +--------------------------------------------+
  //   |                   title                    |
  //   |   100 +------------------------ [legend]   |
  //   | y      |  grid, series                     |
  //   | label  |                                   |
  //   |     0 +-----------------------------       |
  //   |        0     1     2     ...  x ticks      |
  //   |                 x label                    |
  //   +--------------------------------------------+
  const int left =
      8 * scale + (options.y_label.empty() ? 0 : line_px + 4 * scale) + y_tick_width + 6 * scale;
  const int right = w - 10 * scale;
  const int top = 6 * scale + (options.title.empty() ? 0 : 12 * (scale + 1) + 4 * scale);
  const int bottom =
      h - (6 * scale + line_px + (options.x_label.empty() ? 0 : line_px + 4 * scale) + 4 * scale);
  if (right - left < 40 || bottom - top < 40) {
    return InvalidArgumentError(fmt::format(
        "LineChart: {}x{} leaves no room for the plot after titles and labels; hint: raise "
        "LineChartOptions::width_px/height_px",
        w, h));
  }
  const int inset = 4 * scale;
  const double px0 = left + inset, px1 = right - inset;
  const double py0 = bottom - inset, py1 = top + inset;  // y_min at py0 (bottom)
  auto to_px = [&](double x, double y) {
    return Eigen::Vector2d(
        px0 + (x - x_min) / (x_max - x_min) * (px1 - px0),
        py0 + (y - options.y_min) / (options.y_max - options.y_min) * (py1 - py0));
  };

  double x_step = NiceStep(x_max - x_min, std::clamp((right - left) / (40 * scale), 2, 10));
  if (all_integer) x_step = std::max(x_step, 1.0);
  const int x_decimals = StepDecimals(x_step);
  const std::vector<double> x_ticks = Ticks(x_min, x_max, x_step);

  // Grid, frame, tick labels.
  const std::array<uint8_t, 3> grid{225, 225, 225}, frame{90, 90, 90};
  for (const double v : y_ticks) {
    const int y = static_cast<int>(std::floor(to_px(x_min, v).y()));
    FillRect(image, left + 1, y, right - 1, y + 1, grid);
    const std::string label = FormatTick(v, y_decimals);
    const Eigen::Vector2i size = TextSizePx(label, scale);
    DrawText(label, left - 3 * scale - size.x(), y - 4 * scale, Gray(0.15f), scale, image);
  }
  for (const double v : x_ticks) {
    const int x = static_cast<int>(std::floor(to_px(v, options.y_min).x()));
    FillRect(image, x, top + 1, x + 1, bottom - 1, grid);
    FillRect(image, x, bottom, x + 1, bottom + 2 * scale, frame);
    const std::string label = FormatTick(v, x_decimals);
    const Eigen::Vector2i size = TextSizePx(label, scale);
    DrawText(label, x - size.x() / 2, bottom + 3 * scale, Gray(0.15f), scale, image);
  }
  FrameRect(image, left, top, right, bottom, frame);

  // Series: lines, then markers, one colour at a time.
  StrokeMask mask(w, h);
  for (const ChartSeries& s : series) {
    for (size_t k = 0; k + 1 < s.x.size(); ++k) {
      mask.AddSegment(to_px(s.x[k], s.y[k]), to_px(s.x[k + 1], s.y[k + 1]), 1.25 * scale);
    }
    mask.Composite(s.color, image);
    for (size_t k = 0; k < s.x.size(); ++k) {
      const Eigen::Vector2d p = to_px(s.x[k], s.y[k]);
      mask.AddSegment(p, p, 5.0 * scale);
    }
    mask.Composite(s.color, image);
  }

  // Legend (named series), top-right inside the plot.
  std::vector<LegendEntry> entries;
  for (const ChartSeries& s : series) {
    if (!s.name.empty()) entries.push_back(LegendEntry{.label = s.name, .color = s.color});
  }
  const Eigen::Vector2i legend_size = LegendSize(entries, scale);
  DrawLegend(entries, right - 4 * scale - legend_size.x(), top + 4 * scale, scale, image);

  // Title, axis labels.
  if (!options.title.empty()) {
    const Eigen::Vector2i size = TextSizePx(options.title, scale + 1);
    DrawText(options.title, (w - size.x()) / 2, 6 * scale, Gray(0.0f), scale + 1, image);
  }
  if (!options.x_label.empty()) {
    const Eigen::Vector2i size = TextSizePx(options.x_label, scale);
    DrawText(options.x_label, (left + right - size.x()) / 2,
             bottom + 3 * scale + line_px + 4 * scale, Gray(0.0f), scale, image);
  }
  if (!options.y_label.empty()) {
    const Eigen::Vector2i size = TextSizePx(options.y_label, scale);
    DrawText(options.y_label, 8 * scale, (top + bottom + size.x()) / 2, Gray(0.0f), scale, image,
             /*rotated=*/true);
  }
  return image;
}

}  // namespace scanplan
