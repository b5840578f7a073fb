#pragma once

// Coverage of a ground-truth mesh by a set of photos: the multi-view figure
// that says whether a surface can be reconstructed, the single-view figure
// others publish beside it, and the part of the surface any allowed
// viewpoint could see at all (DESIGN.md, "What is measured").
//
// The surface is sampled by area (geometry/sampling.h, stratified), and each
// sample is classified:
//
//   SEEN by view v      in front of v's camera and projecting inside its
//                       image; the sample's normal within max_incidence_deg
//                       of the direction to the camera centre; the ground
//                       sample distance there, camera.GsdAtDistance(range),
//                       at most target_gsd_m_per_px * gsd_tolerance; and the
//                       segment from the camera centre to the sample lifted
//                       by the ray caster's surface_epsilon_m() along its
//                       normal misses the mesh (RayCaster::SegmentClear).
//   COVERED             seen by >= 2 views of which some pair has a
//                       triangulation angle (the angle at the sample between
//                       the directions to the two camera centres) of at
//                       least min_triangulation_angle_deg.
//   SINGLE-VIEW         (FC-Planner's count, Feng et al. 2024) in front of
//                       some view's camera, projecting inside its image and
//                       within its GSD range (GsdAtDistance(range) <=
//                       target * tolerance). Neither occlusion nor incidence
//                       is tested: this is "inside the frustum and range".
//   COVERABLE           some allowed viewpoint could see it: of a fixed set
//                       of num_coverable_directions directions (a Fibonacci
//                       cap within max_incidence_deg of the sample's normal,
//                       geometry/fibonacci.h), one whose camera position at
//                       the target-GSD distance (camera.DistanceForGsd)
//                       keeps clearance_m from the mesh (ClosestPoint), is
//                       at or above the allowed height, has a clear line
//                       of sight to the lifted sample, and passes the
//                       caller's `allowed` test when given (the scan loop:
//                       a flight from home reaches it). A sample that a given
//                       view SEES is coverable too (that view proves it), so
//                       covered and seen samples are always coverable.
//
//            camera .       . camera            cap of candidate
//                    \  a  /                    directions within
//                     \   /                     max_incidence of n
//                 n ^  \ /
//        -----------+---*--------  surface       a: triangulation angle
//
// Fractions are of sample counts (each stratified sample stands for the same
// area, total area / samples): the headline is covered / coverable; beside
// it covered / all, single-view / coverable (single-view samples that are
// coverable), seen / coverable.
//
// The allowed height: cameras never go below the lowest vertex of the mesh
// (the ground of a scene, or the underside of a lone object: drones fly
// above), nor below min_height_m when that is higher. So the bottom face of
// a box resting on the ground, or standing alone, is uncoverable.
//
// Frames and units: the mesh and the views share one frame (local ENU
// metres, z up); views follow COLMAP (cam_from_world, x right, y down,
// z forward). Deterministic: the same mesh, views and options give the same
// result bit for bit, for any number of OpenMP threads (each sample is
// classified on its own; counts are summed afterwards in sample order).
// Thread safety: the functions only read their arguments.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/mesh.h"
#include "scanplan/geometry/point_predicate.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/geometry/sampling.h"
#include "scanplan/geometry/transform.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/mission.h"
#include "scanplan/util/status.h"

namespace scanplan {

// One photo: its camera and its pose.
struct CoverageView {
  Camera camera;
  Rigid3d cam_from_world;  // world (ENU) -> camera; the rotation is normalised before use
};

struct CoverageOptions {
  // Ground sample distance the photos should reach, metres per pixel (the
  // CLI's --gsd). > 0, finite.
  double target_gsd_m_per_px = 0.01;
  // A sample counts as seen up to target_gsd_m_per_px * gsd_tolerance (view
  // planning puts the look-at at exactly the target GSD; the rest of the
  // image is farther; the same 1.5 as ViewSelectionOptions). >= 1, finite.
  double gsd_tolerance = 1.5;
  // Largest angle between a sample's normal and its direction to a camera,
  // degrees, in (0, 90]. Also the half-angle of the coverable test's cap.
  double max_incidence_deg = 60.0;
  // Least triangulation angle of the best pair of views for COVERED,
  // degrees, in [0, 90]. 5 degrees: the depth error of a triangulated point
  // is about (matching error in px) * GSD / angle (in radians), so 0.5 px
  // gives ~6 GSD at 5 degrees and ~19 GSD at the 1.5 degrees below which
  // COLMAP drops points (its min_tri_angle); a nadir survey at 75 % front
  // overlap has ~12 degrees between neighbours, view planning aims at 10-30.
  double min_triangulation_angle_deg = 5.0;
  // The surface samples (count or density; 16 per m^2 = 0.25 m spacing by
  // default). Its Check() rules apply.
  SurfaceSamplingOptions sampling = {.density_per_m2 = 16.0};
  // COVERABLE: least distance from a candidate camera position to the mesh
  // (the flight planner's safety radius r), metres. >= 0, finite.
  double clearance_m = 2.0;
  // COVERABLE: lowest allowed candidate height (ENU z), metres; the mesh's
  // lowest vertex is the floor in any case (see the file comment).
  // -inf = no limit beyond that floor. Not NaN or +inf.
  double min_height_m = -std::numeric_limits<double>::infinity();
  // COVERABLE: number of candidate directions per sample (the Fibonacci
  // cap; the first is nearest the normal, tested first). [1, 10000].
  int num_coverable_directions = 32;
  // COVERABLE: distance of the candidate positions from the sample, metres.
  // 0 = the distance that gives target_gsd_m_per_px with the first view's
  // camera (Camera::DistanceForGsd). >= 0, finite.
  double coverable_distance_m = 0.0;
  // OK, or INVALID_ARGUMENT naming "CoverageOptions::field = value" and the
  // rule it breaks.
  Status Check() const;
};

// What a sample is, for figures. The four classes partition the samples.
enum class CoverageLabel : uint8_t {
  kUncoverable = 0,  // no allowed viewpoint can see it (and no view does)
  kUnseen = 1,       // coverable, seen by no view
  kSeen = 2,         // seen by >= 1 view but not covered (one view, or no pair far enough apart)
  kCovered = 3,      // seen by >= 2 views with the triangulation angle
};

// "uncoverable", "unseen", "seen", "covered".
const char* CoverageLabelName(CoverageLabel label);

struct CoverageResult {
  // The samples (SampleSurface's order) and, per sample, its class, the
  // number of views that SEE it, and whether it is single-view (FC-Planner).
  std::vector<SurfaceSample> samples;
  std::vector<CoverageLabel> labels;
  std::vector<int> views_seeing;
  std::vector<uint8_t> single_view;  // 1 or 0

  int64_t num_samples = 0;
  int64_t num_coverable = 0;  // labels other than kUncoverable
  int64_t num_seen = 0;       // kSeen + kCovered
  int64_t num_covered = 0;
  int64_t num_single_view = 0;              // single-view, all samples
  int64_t num_single_view_coverable = 0;    // single-view and coverable
  int64_t num_coverable_only_by_views = 0;  // failed the coverable test, but a view sees them

  double total_area_m2 = 0.0;         // mesh.SurfaceArea()
  double sample_area_m2 = 0.0;        // total_area_m2 / num_samples (0 without samples)
  double coverable_area_m2 = 0.0;     // num_coverable * sample_area_m2
  double covered_area_m2 = 0.0;       // num_covered * sample_area_m2
  double coverable_distance_m = 0.0;  // the candidate distance the coverable test used

  // The figures, each 0 when its denominator is 0.
  double covered_of_coverable = 0.0;      // the headline: num_covered / num_coverable
  double covered_of_total = 0.0;          // num_covered / num_samples
  double single_view_of_coverable = 0.0;  // num_single_view_coverable / num_coverable
  double seen_of_coverable = 0.0;         // num_seen / num_coverable
};

// The views of a COLMAP model, in the model's image order, each with its
// image's camera. An empty model gives an empty vector. Errors:
// INVALID_ARGUMENT "image <id> (<name>): camera <id> is not in the model"
// (cannot happen for a model that passed ColmapModel::Validate()).
StatusOr<std::vector<CoverageView>> CoverageViewsFromModel(const ColmapModel& model);

// The photos a mission plans: one view per capture waypoint, flight by
// flight in order, posed as Waypoint::CamFromWorld() with `camera` (the
// simulator flies a waypoint's pose exactly, so these are its photos'
// poses). A mission without captures gives an empty vector. Errors
// (INVALID_ARGUMENT): an invalid camera.
StatusOr<std::vector<CoverageView>> CoverageViewsFromMission(const Mission& mission,
                                                             const Camera& camera);

// Classifies the area samples of `mesh` against `views` (see the file
// comment). `caster` must be built from `mesh`, or from a scene `mesh` is
// part of (its triangles in a region; then that part is measured, occluded
// by the whole scene) (it answers the occlusion and
// clearance queries). Parallel over samples (OpenMP); view candidates per
// sample come from a KD-tree over the camera centres (radius: the largest
// GSD range), so the cost is about samples x (views in range) x one ray,
// plus the coverable test (a ray and a bounded closest-point query per
// candidate direction, stopping at the first that passes). Measured on the
// castle scene (55k triangles, 45,244 m^2, 723,897 samples at 0.25 m) with
// the 78 survey photos, 2 shared cores: 2.5 s at the survey's 7.2 cm GSD,
// 1.5 s at 1 cm.
// Errors (INVALID_ARGUMENT): options.Check(); a mesh without triangles or
// area ("mesh has no surface to sample"); no views ("no views"); a view with
// an invalid camera or a non-finite pose ("view 3: ...").
//
// `allowed`, when given, is a further COVERABLE test of a candidate
// position, tested last. The scan loop passes "a flight from home reaches
// it" (FlightZone::ReachableCellFor on the ground truth, keeping the
// clearance): a surface that only positions no safe flight gets to could
// see (the temple's rooms behind a 3 m arch, with 2 m clearance) is not
// coverable. Thread-safe and deterministic (geometry/point_predicate.h).
StatusOr<CoverageResult> ComputeCoverage(const TriangleMesh& mesh, const RayCaster& caster,
                                         std::span<const CoverageView> views,
                                         const CoverageOptions& options,
                                         const PointPredicate& allowed = {});

// As above, building the ray caster from `mesh` first (its errors are
// returned as they are).
StatusOr<CoverageResult> ComputeCoverage(const TriangleMesh& mesh,
                                         std::span<const CoverageView> views,
                                         const CoverageOptions& options);

// The counts of a CoverageResult for the samples of one material: which
// parts of a scene were missed (the castle's ground against its walls).
struct MaterialCoverage {
  std::string material;  // Material::name, or "material <index>" when unnamed
  int64_t num_samples = 0;
  int64_t num_coverable = 0;
  int64_t num_covered = 0;
  double coverable_area_m2 = 0.0;     // num_coverable * sample_area_m2
  double covered_area_m2 = 0.0;       // num_covered * sample_area_m2
  double covered_of_coverable = 0.0;  // 0 when nothing is coverable
};

// `result` (computed on `mesh`) per material of `mesh`, in material index
// order, materials without samples left out. A mesh without
// triangle_materials is all material 0; one without materials names it
// "material 0". Rows are per material, not per name: a scene's texture
// atlases of one style ("stone_0", "stone_1") are rows of their own.
std::vector<MaterialCoverage> CoverageByMaterial(const CoverageResult& result,
                                                 const TriangleMesh& mesh);

}  // namespace scanplan
