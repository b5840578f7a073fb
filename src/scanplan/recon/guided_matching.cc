#include "scanplan/recon/guided_matching.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "scanplan/recon/pair_selection.h"
#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

// One side of a pair, prepared: undistorted rays (x, y, 1) in the camera
// frame and the same rays in the world frame (depth 1 along them), the
// camera centre, and descriptor norms (0: the feature matches nothing).
struct Prepared {
  std::vector<Eigen::Vector3d> rays;
  std::vector<Eigen::Vector3d> world_rays;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  std::vector<float> norms;
};

// The photo's last rows, whose keypoints COLMAP 3.8 gives unset descriptors
// (docs/experiments.md, "one COLMAP thread": how many rows, and what it costs).
constexpr float kUnsetDescriptorRows = 6.0f;

Prepared Prepare(const GuidedImage& image) {
  const ColmapFeatures& f = *image.features;
  const Eigen::Matrix3d world_from_cam =
      image.cam_from_world.rotation.normalized().toRotationMatrix().transpose();
  Prepared p;
  p.center = -(world_from_cam * image.cam_from_world.translation);
  p.rays.resize(f.size());
  p.world_rays.resize(f.size());
  p.norms.resize(f.size());
  for (size_t i = 0; i < f.size(); ++i) {
    p.rays[i] = image.camera.CamFromImg(f.keypoints[i].cast<double>());
    p.world_rays[i] = world_from_cam * p.rays[i];
    const uint8_t* d = f.Descriptor(i);
    int sum = 0;
    int bins = 0;
    bool saturated = false;
    for (int k = 0; k < 128; ++k) {
      sum += static_cast<int>(d[k]) * d[k];
      bins += d[k] != 0 ? 1 : 0;
      saturated = saturated || d[k] == 255;
    }
    // An unset descriptor holds whatever the memory held, differently from
    // run to run: all zeros, 255 and zeros, or a hundred small bytes with or
    // without a 255. A keypoint in the last rows, a descriptor with fewer
    // than two non-zero bins, or one with a 255 bin (no real SIFT bin reaches
    // it: each is clipped at 0.2 of the unit vector before the scaling by
    // 512) is not matched, so the matches are the same every run.
    const bool last_rows = f.keypoints[i].y() >= image.camera.height - kUnsetDescriptorRows;
    p.norms[i] = bins < 2 || saturated || last_rows ? 0.0f : std::sqrt(static_cast<float>(sum));
  }
  return p;
}

int Dot(const uint8_t* a, const uint8_t* b) {
  int sum = 0;
  for (int k = 0; k < 128; ++k) sum += static_cast<int>(a[k]) * b[k];
  return sum;
}

// Whether the two rays (centre + depth * world ray) pass closest where both
// depths lie in (0, max_depth]: the match is in front of both cameras and
// not beyond the range a photo resolves. Near-parallel rays (their closest
// points are ill-defined) pass; verification and triangulation judge them.
bool DepthsPlausible(const Prepared& a, int i, const Prepared& b, int j, double max_depth) {
  const Eigen::Vector3d& u = a.world_rays[i];
  const Eigen::Vector3d& v = b.world_rays[j];
  const Eigen::Vector3d w = a.center - b.center;
  const double uu = u.dot(u), uv = u.dot(v), vv = v.dot(v), uw = u.dot(w), vw = v.dot(w);
  const double det = uu * vv - uv * uv;
  if (det <= 1e-12 * uu * vv) return true;
  const double s = (uv * vw - vv * uw) / det;  // depth in A (rays have z = 1 in their camera)
  const double t = (uu * vw - uv * uw) / det;  // depth in B
  return s > 0.0 && t > 0.0 && s <= max_depth && t <= max_depth;
}

// For every feature of `from`, its best feature of `to` among those within
// `tolerance` (normalised image units) of the epipolar line E * ray and at
// plausible depths, or -1 when none passes the distance and ratio tests.
std::vector<int> BestMatches(const ColmapFeatures& from, const Prepared& from_p,
                             const ColmapFeatures& to, const Prepared& to_p,
                             const Eigen::Matrix3d& essential, double tolerance,
                             const GuidedMatchingOptions& options) {
  std::vector<int> best(from.size(), -1);
  for (size_t i = 0; i < from.size(); ++i) {
    const Eigen::Vector3d line = essential * from_p.rays[i];
    const double scale = line.head<2>().norm();
    if (!(scale > 0.0) || from_p.norms[i] <= 0.0f) continue;
    const double limit = tolerance * scale;
    // The angle falls as the cosine rises: keep the two largest cosines
    // and take acos once.
    double best_cosine = -2.0;
    double second_cosine = -2.0;
    int best_j = -1;
    for (size_t j = 0; j < to.size(); ++j) {
      if (std::abs(line.dot(to_p.rays[j])) > limit || to_p.norms[j] <= 0.0f) continue;
      if (!DepthsPlausible(from_p, static_cast<int>(i), to_p, static_cast<int>(j),
                           options.max_depth_m)) {
        continue;
      }
      const double cosine = Dot(from.Descriptor(i), to.Descriptor(j)) /
                            (static_cast<double>(from_p.norms[i]) * to_p.norms[j]);
      if (cosine > best_cosine) {
        second_cosine = best_cosine;
        best_cosine = cosine;
        best_j = static_cast<int>(j);
      } else if (cosine > second_cosine) {
        second_cosine = cosine;
      }
    }
    if (best_j < 0) continue;
    const double best_angle = std::acos(std::clamp(best_cosine, -1.0, 1.0));
    // A lone candidate is held to max_distance as its "second best": it
    // must be a clearly good match, not merely the only one in the band.
    const double second_angle = second_cosine < -1.5
                                    ? options.max_distance
                                    : std::acos(std::clamp(second_cosine, -1.0, 1.0));
    if (best_angle > options.max_distance) continue;
    if (best_angle >= options.max_ratio * second_angle) continue;
    best[i] = best_j;
  }
  return best;
}

// [v]_x: the matrix of the cross product with v.
Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace

Status GuidedMatchingOptions::Check() const {
  if (!(max_epipolar_px > 0.0) || !std::isfinite(max_epipolar_px)) {
    return InvalidArgumentError(
        fmt::format("GuidedMatchingOptions::max_epipolar_px = {} must be > 0 and finite (pixels)",
                    max_epipolar_px));
  }
  if (!(max_depth_m > 0.0) || !std::isfinite(max_depth_m)) {
    return InvalidArgumentError(fmt::format(
        "GuidedMatchingOptions::max_depth_m = {} must be > 0 and finite (metres)", max_depth_m));
  }
  if (!(max_ratio > 0.0 && max_ratio <= 1.0)) {
    return InvalidArgumentError(
        fmt::format("GuidedMatchingOptions::max_ratio = {} must be in (0, 1]", max_ratio));
  }
  if (!(max_distance > 0.0 && max_distance <= std::numbers::pi)) {
    return InvalidArgumentError(fmt::format(
        "GuidedMatchingOptions::max_distance = {} must be in (0, pi] (radians)", max_distance));
  }
  return OkStatus();
}

std::vector<std::pair<int, int>> MatchGuided(const GuidedImage& a, const GuidedImage& b,
                                             const GuidedMatchingOptions& options) {
  std::vector<std::pair<int, int>> matches;
  if (a.features == nullptr || b.features == nullptr) return matches;
  // x_b = R x_a + t maps A's camera frame to B's; E = [t]_x R, and a
  // feature's ray r_a has its match r_b on the line E r_a: r_b . E r_a = 0.
  const Eigen::Matrix3d r_a = a.cam_from_world.rotation.normalized().toRotationMatrix();
  const Eigen::Matrix3d r_b = b.cam_from_world.rotation.normalized().toRotationMatrix();
  const Eigen::Matrix3d rotation = r_b * r_a.transpose();
  const Eigen::Vector3d translation =
      b.cam_from_world.translation - rotation * a.cam_from_world.translation;
  if (translation.norm() < 1e-9) return matches;  // same centre: no epipolar geometry
  const Eigen::Matrix3d essential = Skew(translation.normalized()) * rotation;
  // Rays lie on z = 1, so a distance on that plane times the focal length
  // is (near the image centre) pixels.
  const double focal_a = 0.5 * (a.camera.FocalLengthX() + a.camera.FocalLengthY());
  const double focal_b = 0.5 * (b.camera.FocalLengthX() + b.camera.FocalLengthY());
  const Prepared pa = Prepare(a);
  const Prepared pb = Prepare(b);
  const std::vector<int> a_to_b = BestMatches(*a.features, pa, *b.features, pb, essential,
                                              options.max_epipolar_px / focal_b, options);
  std::vector<int> b_to_a;
  if (options.cross_check) {
    b_to_a = BestMatches(*b.features, pb, *a.features, pa, essential.transpose(),
                         options.max_epipolar_px / focal_a, options);
  }
  for (size_t i = 0; i < a_to_b.size(); ++i) {
    const int j = a_to_b[i];
    if (j < 0) continue;
    if (options.cross_check && b_to_a[j] != static_cast<int>(i)) continue;
    matches.emplace_back(static_cast<int>(i), j);
  }
  return matches;
}

Status WriteMatchesText(const std::vector<PairMatches>& pairs, const std::filesystem::path& path) {
  std::string content;
  for (size_t k = 0; k < pairs.size(); ++k) {
    RETURN_IF_ERROR(CheckImagePairNames(pairs[k].name1, pairs[k].name2, path, k));
    content += fmt::format("{} {}\n", pairs[k].name1, pairs[k].name2);
    for (const auto& [i, j] : pairs[k].matches) content += fmt::format("{} {}\n", i, j);
    content += '\n';
  }
  return WriteFileAtomically(path, content);
}

}  // namespace scanplan
