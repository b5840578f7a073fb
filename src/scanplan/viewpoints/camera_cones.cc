#include "scanplan/viewpoints/camera_cones.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "scanplan/geometry/drone_pose.h"
#include "scanplan/geometry/fibonacci.h"

namespace scanplan {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
// Slack on the pitch range, so that exactly -90 (nadir) computed through
// atan2 and a degree conversion is not lost to rounding.
constexpr double kPitchSlackDeg = 1e-9;

// What one target produced; merged in target order afterwards.
struct TargetCones {
  std::vector<CandidateView> candidates;
  CameraConeStats stats;
};

int CapPointCount(const CameraConeOptions& options) {
  const double fraction = 0.5 * (1.0 - std::cos(options.practical_angle_deg * kDegToRad));
  const long count = std::lround(options.num_sphere_points * fraction);
  return static_cast<int>(std::max(1L, count));
}

Status CheckTarget(const ViewTarget& target, int index) {
  if (!target.look_at.allFinite()) {
    return InvalidArgumentError(
        fmt::format("target {}: look_at ({}, {}, {}) is not finite; hint: check the clustering "
                    "output",
                    index, target.look_at.x(), target.look_at.y(), target.look_at.z()));
  }
  const double norm = target.normal.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) {
    return InvalidArgumentError(fmt::format(
        "target {}: normal ({}, {}, {}) must be finite and non-zero (it is the cone's axis); "
        "hint: drop clusters whose normals cancel out",
        index, target.normal.x(), target.normal.y(), target.normal.z()));
  }
  return OkStatus();
}

// The candidates of one target, in cap order; counts what it rejects.
TargetCones ConesOfTarget(const ViewTarget& target, int target_index, double distance_m,
                          int cap_points, double practical_angle_rad, const RayCaster& mesh,
                          const Polygon2d& roi, const CameraConeOptions& options) {
  TargetCones out;
  const Eigen::Vector3d normal = target.normal.normalized();
  const std::vector<Eigen::Vector3d> directions =
      FibonacciCap(normal, practical_angle_rad, cap_points);
  out.stats.candidates_tried = static_cast<int>(directions.size());
  const bool limit_roi = !roi.vertices.empty();
  if (limit_roi && !Contains(roi, target.look_at.head<2>())) {
    out.stats.rejected_roi = static_cast<int>(directions.size());
    return out;
  }
  // The end of every line of sight: just off the surface, so the surface
  // the look-at lies on does not block its own view.
  const Eigen::Vector3d sight_end = target.look_at + mesh.surface_epsilon_m() * normal;
  for (const Eigen::Vector3d& direction : directions) {
    const Eigen::Vector3d position = target.look_at + distance_m * direction;
    if (limit_roi && !Contains(roi, position.head<2>())) {
      ++out.stats.rejected_roi;
      continue;
    }
    if (position.z() < options.min_height_m) {
      ++out.stats.rejected_height;
      continue;
    }
    const YawPitch yaw_pitch = YawPitchFromDirection(-direction);
    if (yaw_pitch.gimbal_pitch_deg < options.min_gimbal_pitch_deg - kPitchSlackDeg ||
        yaw_pitch.gimbal_pitch_deg > options.max_gimbal_pitch_deg + kPitchSlackDeg) {
      ++out.stats.rejected_pitch;
      continue;
    }
    if (options.clearance_m > 0.0) {
      const ClosestPointResult closest = mesh.ClosestPoint(position, options.clearance_m);
      if (closest.found && closest.distance < options.clearance_m) {
        ++out.stats.rejected_clearance;
        continue;
      }
    }
    if (!mesh.SegmentClear(position, sight_end, options.line_of_sight_tolerance_m)) {
      ++out.stats.rejected_line_of_sight;
      continue;
    }
    out.candidates.push_back(CandidateView{
        .position = position,
        .look_at = target.look_at,
        .target = target_index,
        .cam_from_world =
            CamFromWorldFromYawPitch(position, yaw_pitch.yaw_deg, yaw_pitch.gimbal_pitch_deg),
        .yaw_deg = yaw_pitch.yaw_deg,
        .gimbal_pitch_deg = yaw_pitch.gimbal_pitch_deg,
    });
  }
  return out;
}

}  // namespace

Status CameraConeOptions::Check() const {
  if (!(practical_angle_deg > 0.0 && practical_angle_deg < 90.0)) {
    return InvalidArgumentError(fmt::format(
        "CameraConeOptions::practical_angle_deg = {} must be in (0, 90) degrees; the thesis "
        "uses 30-45",
        practical_angle_deg));
  }
  if (num_sphere_points < 1 || num_sphere_points > 1'000'000) {
    return InvalidArgumentError(fmt::format(
        "CameraConeOptions::num_sphere_points = {} must be in [1, 1000000]", num_sphere_points));
  }
  if (!(target_gsd_m_per_px > 0.0) || !std::isfinite(target_gsd_m_per_px)) {
    return InvalidArgumentError(fmt::format(
        "CameraConeOptions::target_gsd_m_per_px = {} must be > 0 and finite", target_gsd_m_per_px));
  }
  if (!(clearance_m >= 0.0) || !std::isfinite(clearance_m)) {
    return InvalidArgumentError(
        fmt::format("CameraConeOptions::clearance_m = {} must be >= 0 and finite", clearance_m));
  }
  if (std::isnan(min_height_m) || min_height_m == std::numeric_limits<double>::infinity()) {
    return InvalidArgumentError(fmt::format(
        "CameraConeOptions::min_height_m = {} must be a number below +inf (-inf = no limit)",
        min_height_m));
  }
  if (!(min_gimbal_pitch_deg >= -90.0 && min_gimbal_pitch_deg <= max_gimbal_pitch_deg &&
        max_gimbal_pitch_deg <= 90.0)) {
    return InvalidArgumentError(fmt::format(
        "CameraConeOptions::min_gimbal_pitch_deg = {} and max_gimbal_pitch_deg = {} must "
        "satisfy -90 <= min <= max <= 90",
        min_gimbal_pitch_deg, max_gimbal_pitch_deg));
  }
  if (!(line_of_sight_tolerance_m >= 0.0) || !std::isfinite(line_of_sight_tolerance_m)) {
    return InvalidArgumentError(
        fmt::format("CameraConeOptions::line_of_sight_tolerance_m = {} must be >= 0 and finite",
                    line_of_sight_tolerance_m));
  }
  return OkStatus();
}

StatusOr<std::vector<CandidateView>> CameraCones(std::span<const ViewTarget> targets,
                                                 const Camera& camera, const RayCaster& mesh,
                                                 const Polygon2d& roi,
                                                 const CameraConeOptions& options,
                                                 CameraConeStats* stats) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(camera.Validate().WithContext("CameraCones: camera"));
  if (!roi.vertices.empty()) RETURN_IF_ERROR(ValidateRoi(roi).WithContext("CameraCones: roi"));
  const int num_targets = static_cast<int>(targets.size());
  for (int t = 0; t < num_targets; ++t) RETURN_IF_ERROR(CheckTarget(targets[t], t));

  const double distance_m = camera.DistanceForGsd(options.target_gsd_m_per_px);
  if (!(distance_m > 0.0) || !std::isfinite(distance_m)) {
    return InvalidArgumentError(fmt::format(
        "CameraCones: the camera gives a viewing distance of {} m for target_gsd_m_per_px = {}; "
        "hint: check the focal length",
        distance_m, options.target_gsd_m_per_px));
  }
  const int cap_points = CapPointCount(options);
  const double practical_angle_rad = options.practical_angle_deg * kDegToRad;

  // One work item per target; each writes only its own slot, so the merged
  // output is the same for any thread count.
  std::vector<TargetCones> per_target(targets.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (int t = 0; t < num_targets; ++t) {
    per_target[t] = ConesOfTarget(targets[t], t, distance_m, cap_points, practical_angle_rad, mesh,
                                  roi, options);
  }

  CameraConeStats total;
  total.candidates_per_target.reserve(targets.size());
  std::vector<CandidateView> candidates;
  for (int t = 0; t < num_targets; ++t) {
    TargetCones& cones = per_target[t];
    total.candidates_tried += cones.stats.candidates_tried;
    total.rejected_line_of_sight += cones.stats.rejected_line_of_sight;
    total.rejected_clearance += cones.stats.rejected_clearance;
    total.rejected_roi += cones.stats.rejected_roi;
    total.rejected_pitch += cones.stats.rejected_pitch;
    total.rejected_height += cones.stats.rejected_height;
    total.candidates_per_target.push_back(static_cast<int>(cones.candidates.size()));
    if (cones.candidates.empty()) total.targets_without_candidates.push_back(t);
    for (CandidateView& view : cones.candidates) candidates.push_back(std::move(view));
  }
  if (stats != nullptr) *stats = std::move(total);
  return candidates;
}

}  // namespace scanplan
