#pragma once

// What a scan is started with (pipeline/scan_loop.h): the one source of the
// loop's options. The CLI binds its flags to these fields, the work folder
// records them in scan.json (ScanOptionsToJson) and the loop, the viewer
// and a resumed run read them back (ScanOptionsFromJson). The defaults are
// the presets: the simulator's 640 x 480 camera and an oblique survey.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "scanplan/eval/coverage.h"
#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/mission/survey.h"
#include "scanplan/recon/ray_free_space.h"
#include "scanplan/recon/reconstruct.h"
#include "scanplan/util/status.h"
#include "scanplan/viewpoints/camera_cones.h"
#include "scanplan/viewpoints/plan_views.h"

namespace scanplan {

// How views and flights are chosen.
enum class ScanMethod {
  kDefault,  // one global selection by gain per second; the flight planner's tour
  kThesis,   // the thesis's per-cluster random pairs and its flight planner
};
// "default", "thesis".
std::string_view ScanMethodName(ScanMethod method);
// The inverse of ScanMethodName; INVALID_ARGUMENT naming the text otherwise.
StatusOr<ScanMethod> ParseScanMethod(std::string_view text);

// Why the loop stopped.
enum class StopReason {
  kMaxIterations,    // ScanOptions::max_iterations ran
  kTargetCoverage,   // coverage reached ScanOptions::target_coverage
  kCoverageStalled,  // an iteration newly covered less than min_coverage_gain
  kNoViews,          // view planning found nothing left to photograph
};
// "max iterations", "target coverage met", "coverage stopped improving",
// "no views".
std::string_view StopReasonName(StopReason reason);
// The inverse of StopReasonName; INVALID_ARGUMENT naming the text otherwise.
StatusOr<StopReason> ParseStopReason(std::string_view text);

// The simulator's camera: PINHOLE 640 x 480, 60 degrees horizontal field of
// view (fx = fy = 554.26 px); small photos keep a scan's COLMAP minutes low.
Camera DefaultScanCamera();
// The first flight: 40 m over home, 75 % / 60 % overlap, a quarter
// footprint past the ROI (wider edge photos look past a scene's ground),
// and the four 45 degree oblique passes (points on walls and edges, which
// the first planned flights keep clear of).
SurveyOptions DefaultScanSurvey();

struct ScanOptions {
  // Ground-truth scene mesh (ENU metres) the simulator flies in.
  std::filesystem::path scene;
  // Where the drone may fly and what is scanned (x, y), and the take-off
  // point (on the ground, outside the scene).
  Polygon2d roi;
  Eigen::Vector3d home = Eigen::Vector3d::Zero();
  // The camera of every photo.
  Camera camera = DefaultScanCamera();
  // The first flight, before anything is known of the scene.
  SurveyOptions survey = DefaultScanSurvey();
  // Ground sample distance wanted on the model, metres per pixel, > 0.
  double target_gsd_m_per_px = 0.02;
  // r: the least distance of the drone from the model while planning,
  // metres, > 0.
  double clearance_m = 2.0;
  // The flights also keep r + point_margin_m (up to r + point_margin_m *
  // sqrt 3) from every point of the planning model: each point is an
  // octahedron of this inradius among the preview's triangles, metres, >= 0
  // (0: the preview mesh alone). The preview mesh lacks thin parts that the
  // sparse points hold (a wall's crest, eaves).
  double point_margin_m = 0.5;
  // And past the edges of the points (a wall's top row, a roof's last row:
  // analysis/point_edges.h), out to this far, metres, >= 0 (0: not past
  // them): the points stop short of a surface's edge.
  double edge_extension_m = 1.5;
  // And this far over the points that top their neighbours (a wall's top
  // row), metres, >= 0 (0: not over them): a wall's points stop below its
  // crest.
  double point_rise_m = 1.5;
  // Iterations after the survey, in [0, 100].
  int max_iterations = 3;
  ScanMethod method = ScanMethod::kDefault;
  // Also target the preview's small triangles the photos so far do not
  // cover (DeficiencyOptions::require_covered; the default method only):
  // its one selection pays for area, not for targets.
  bool uncovered_targets = true;
  // The views' largest angle from a target's normal, degrees, in (0, 90)
  // (CameraConeOptions::practical_angle_deg; the coverage allows 60).
  double practical_angle_deg = CameraConeOptions{}.practical_angle_deg;
  // A target with fewer than two flyable views inside the practical angle
  // takes those of this wider cone (PlanViewsOptions::wide_angle_deg; the
  // default method only). Degrees, in (0, 90); at or below the practical
  // angle: off.
  double wide_angle_deg = PlanViewsOptions{}.wide_angle_deg;
  // The least a view must add to be flown: a fraction of one photo's
  // footprint per service time (ViewSelectionOptions::
  // min_gain_footprint_fraction; the default method only), in [0, 1000].
  double min_view_gain = ViewSelectionOptions{}.min_gain_footprint_fraction;
  // The weight of each target sample's upright and level orientation
  // hypotheses (PlanViewsOptions::hypothesis_weight; the default method
  // only), in [0, 10]; 0 = off.
  double hypothesis_weight = PlanViewsOptions{}.hypothesis_weight;
  // Longest flight one battery allows, seconds, > 0.
  double max_flight_time_s = 1200.0;
  // Stop once this fraction of the coverable surface is covered, (0, 1].
  double target_coverage = 0.95;
  // Stop when an iteration newly covers less than this fraction of the
  // coverable surface, [0, 1).
  double min_coverage_gain = 0.005;
  // Spacing of the ground-truth samples of the coverage figure, metres, > 0.
  double coverage_spacing_m = 0.25;
  // Known free space below the survey altitude: lines of sight of the last
  // model's photos (recon/ray_free_space.h), eroded by 2 cells (1 m): lines
  // of sight graze walls that have no points of their own.
  RayFreeSpaceOptions free_space{.erosion_cells = 2};
  // COLMAP's settings for every reconstruction. scan.json records (and a
  // resumed run compares) the image size, feature count, mode, matching,
  // registered fraction and matcher; the rest are ReconOptions' defaults.
  ReconOptions recon;
  // After the loop, fly the QGroundControl-like baseline with as many
  // photos (the survey plus a Structure Scan, mission/structure_scan.h) in
  // baseline_qgc/, and sweep the strong baseline (baseline_pro/).
  bool baseline_qgc = false;
  // And reconstruct the QGroundControl-like one (its accuracy and
  // completeness; as long again as the loop's reconstructions).
  bool baseline_recon = false;
  // After the loop, run it again with the thesis method from the same
  // survey (thesis/, its own work folder; the survey's iteration copied in).
  bool compare_thesis = false;
  // Write report.md and its figures (pipeline/scan_report.h) at the end.
  bool write_report = true;
  uint64_t seed = 1;
  // Called after each step that ran (not after resumed ones) with the
  // iteration and the step's name; a non-OK status stops the run there and
  // is returned, as if the process had been killed (tests of resume). Not
  // in scan.json.
  std::function<Status(int iteration, std::string_view step)> after_step;

  // OK, or INVALID_ARGUMENT naming "ScanOptions::field = value".
  Status Check() const;
  // The views' cone for a target the practical angle leaves without two
  // flyable views: wide_angle_deg, or the practical angle (off) where the
  // wide cone does not apply (the thesis method, or not wider).
  double EffectiveWideAngleDeg() const {
    return method != ScanMethod::kThesis && wide_angle_deg > practical_angle_deg
               ? wide_angle_deg
               : practical_angle_deg;
  }
  // ENU z of the survey's flight lines.
  double SurveyHeightM() const;
  // Where the drone waits over home before and after each flight: the
  // clearance and 1 m over it.
  Eigen::Vector3d Hover() const;
};

// scan.json: every field but after_step ("format": "scanplan-scan",
// "version": 2), the scene as an absolute path with its size in bytes.
nlohmann::ordered_json ScanOptionsToJson(const ScanOptions& options);
// The inverse, for `source` (the file, in messages). Errors
// (INVALID_ARGUMENT naming the file and field): another format or version,
// a missing field, an unknown one, a value of the wrong type; and
// ScanOptions::Check's.
StatusOr<ScanOptions> ScanOptionsFromJson(const nlohmann::ordered_json& json,
                                          std::string_view source);
// Reads work_dir/scan.json (NOT_FOUND when absent, DATA_LOSS when not
// JSON, and ScanOptionsFromJson's).
StatusOr<ScanOptions> ReadScanOptions(const std::filesystem::path& work_dir);

// Whether a folder started with `started` may be resumed with `now`: OK
// when they differ at most in what only decides when to stop or what to
// compare (max_iterations, target_coverage, min_coverage_gain, the
// baselines, compare_thesis, write_report); FAILED_PRECONDITION naming
// `path`, the field and both values otherwise.
Status CheckResumable(const ScanOptions& started, const ScanOptions& now,
                      const std::filesystem::path& path);

// The coverage figure's options of a scan (target GSD, clearance, sample
// spacing and seed).
CoverageOptions ScanCoverageOptions(const ScanOptions& options);

}  // namespace scanplan
