#pragma once

// Camera cones: every camera position from which a drone can photograph a
// cluster of surface that needs more detail (thesis section 2.3.3, "Camera
// cone"; Feldsam 2019).
//
// For each target (a cluster's centroid, the "look-at position", and its unit
// mean normal) the candidate positions are the points of a Fibonacci sphere
// (geometry/fibonacci.h) around the look-at, at the distance that gives the
// target ground sample distance, restricted to the cap within the practical
// angle of the normal (Mikolajczyk et al.: features survive up to about
// 30-45 degrees off the surface normal):
//
//                    . candidate (kept: clear line of sight)
//          normal  .'
//       look_at +------------------>  cone axis
//               |  '.   practical angle
//      surface  |    x candidate (rejected: the wall blocks it)
//               |   ||
//
// Where the thesis rasterised line of sight into a bitmap by growing the
// sphere from the look-at, scanplan tests each candidate's segment to the
// look-at exactly with the ray caster; it also keeps the clearance from the
// mesh, the region of interest and the gimbal's pitch range, which the thesis
// left to its flight-zone step.
//
// Frames and units: local ENU, metres, z up (DESIGN.md); cameras follow
// COLMAP (x right, y down, z forward); yaw and gimbal pitch as in
// geometry/drone_pose.h (yaw clockwise from north, pitch from the horizon,
// -90 = nadir).

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/geometry/transform.h"
#include "scanplan/util/status.h"

namespace scanplan {

// One cluster of surface that needs photos, as clustering produces it.
struct ViewTarget {
  // The cluster's centroid (thesis eq. 2.2): the point every candidate of
  // this target looks at. ENU metres, finite.
  Eigen::Vector3d look_at = Eigen::Vector3d::Zero();
  // The cluster's mean normal, the cone's axis, pointing out of the surface
  // towards free space. Need not be unit (it is normalised) but must be
  // finite and non-zero.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  // The cluster's surface samples, for coverage scoring in SelectViews
  // (view_selection.h); may be empty. ENU metres.
  std::vector<Eigen::Vector3d> sample_positions;
  // Outward normal of each sample (same size as sample_positions; need not
  // be unit, must be non-zero).
  std::vector<Eigen::Vector3d> sample_normals;
  // Surface area each sample stands for, m^2, >= 0 (same size).
  std::vector<double> sample_areas;
  // Per sample: 1 when it is an orientation hypothesis of another sample
  // (the same point with another normal the surface may truly have,
  // plan_views.h), 0 for a sample of the surface itself. Empty = all 0;
  // otherwise the same size. Hypotheses are scored like any sample but
  // left out of the coverage figures.
  std::vector<uint8_t> sample_is_hypothesis;
};

struct CameraConeOptions {
  // Largest angle between a candidate's direction from the look-at and the
  // target normal (thesis "practical angle", 30-45 degrees after
  // Mikolajczyk). Degrees, in (0, 90).
  double practical_angle_deg = 40.0;
  // Resolution of the Fibonacci sphere the candidates are taken from: the
  // number of points the WHOLE sphere would have. The cap within the
  // practical angle gets max(1, round(n (1 - cos angle) / 2)) of them (18
  // for the defaults, about 16 degrees apart). The global selection draws
  // on the cones of every neighbouring target, so a coarse cone loses
  // nothing there and halves the visibility rays (docs/experiments.md).
  // >= 1, <= 1,000,000.
  int num_sphere_points = 150;
  // Ground sample distance wanted on the target, metres per pixel: the
  // candidates lie at camera.DistanceForGsd(target_gsd_m_per_px) from the
  // look-at. > 0, finite.
  double target_gsd_m_per_px = 0.01;
  // Least distance from a candidate to the mesh (the thesis's safety radius
  // r), metres; measured with RayCaster::ClosestPoint. >= 0, finite.
  double clearance_m = 2.0;
  // Lowest allowed candidate height (ENU z), metres. The default (-inf)
  // sets no limit: when the ground is part of the mesh, clearance_m already
  // keeps candidates above it; set it when the mesh has no ground (a lone
  // building). Not NaN.
  double min_height_m = -std::numeric_limits<double>::infinity();
  // The gimbal's pitch range, degrees from the horizon (-90 = nadir); a
  // candidate that would have to look at its target with a pitch outside it
  // is rejected. -90 <= min_gimbal_pitch_deg <= max_gimbal_pitch_deg <= 90.
  double min_gimbal_pitch_deg = -90.0;
  double max_gimbal_pitch_deg = 30.0;
  // Line of sight ignores the last this-many metres before the look-at. 0
  // (default) tests the whole segment to the look-at lifted by the ray
  // caster's surface_epsilon_m() along the normal; a centroid of a curved
  // cluster lies below the surface by the cluster's sagitta, so raise this
  // to about that for such clusters. >= 0, finite.
  double line_of_sight_tolerance_m = 0.0;

  // OK, or INVALID_ARGUMENT naming "CameraConeOptions::field = value" and
  // the rule it breaks.
  Status Check() const;
};

// A feasible camera pose for one target.
struct CandidateView {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // camera centre, ENU metres
  Eigen::Vector3d look_at = Eigen::Vector3d::Zero();   // the target's look-at, ENU metres
  int target = -1;                                     // index into the targets
  // Pose that puts look_at at the principal point, roll 0
  // (CamFromWorldFromYawPitch(position, yaw_deg, gimbal_pitch_deg)).
  Rigid3d cam_from_world;
  double yaw_deg = 0.0;           // [0, 360), clockwise from north
  double gimbal_pitch_deg = 0.0;  // [-90, 90], from the horizon
};

// What CameraCones tried and why it rejected candidates. Each rejected
// candidate counts once, under the first test it failed, in the order
// roi, height, pitch, clearance, line of sight (cheapest first).
struct CameraConeStats {
  int candidates_tried = 0;  // cap points over all targets
  int rejected_line_of_sight = 0;
  int rejected_clearance = 0;
  // Candidate xy outside the ROI, or the target's look-at outside it (then
  // all of that target's candidates).
  int rejected_roi = 0;
  int rejected_pitch = 0;
  int rejected_height = 0;  // below CameraConeOptions::min_height_m
  // Kept candidates of each target (size = number of targets).
  std::vector<int> candidates_per_target;
  // Indices of the targets with no feasible candidate, ascending.
  std::vector<int> targets_without_candidates;
};

// The feasible candidates of every target: the cap points of
// options.num_sphere_points around the target normal within the practical
// angle, at camera.DistanceForGsd(options.target_gsd_m_per_px) from the
// look-at, kept when
//   (c) the candidate's xy lies inside `roi` (an empty polygon: no limit),
//   (d) the look-at's xy lies inside `roi` (no views out of the ROI),
//   (f) the candidate's z >= options.min_height_m,
//   (e) the gimbal pitch towards the look-at is within
//       [min_gimbal_pitch_deg, max_gimbal_pitch_deg] (1e-9 deg slack),
//   (b) the mesh is at least options.clearance_m away (ClosestPoint), and
//   (a) the segment to look_at + surface_epsilon * normal misses the mesh
//       (RayCaster::SegmentClear, end margin line_of_sight_tolerance_m).
// Output order: by target, then by cap point (nearest the axis first), so
// the result does not depend on the thread count. Work is split over
// targets with OpenMP; `mesh` is only read.
// A target without feasible candidates is an ordinary outcome: it gets none
// and is listed in stats->targets_without_candidates. No targets give an
// empty result.
// Errors (INVALID_ARGUMENT): options.Check(); an invalid camera; a
// non-empty roi that fails ValidateRoi; a target with a non-finite look-at
// or a zero or non-finite normal ("target 3: ..."). Sample fields are not
// read here (SelectViews checks them).
StatusOr<std::vector<CandidateView>> CameraCones(std::span<const ViewTarget> targets,
                                                 const Camera& camera, const RayCaster& mesh,
                                                 const Polygon2d& roi,
                                                 const CameraConeOptions& options,
                                                 CameraConeStats* stats = nullptr);

}  // namespace scanplan
