#pragma once

// The automatic scan loop (thesis abstract and chapter 4): survey, fly,
// reconstruct, plan views, plan the flight, fly again, until nothing is left
// to photograph or the iterations run out. In the simulator every flight is
// checked against the ground truth and its photos rendered from it.
//
// The work folder, one sub-folder per iteration (00 is the survey):
//   scan.json                 the options and scene it was started with
//   photos/                   every photo so far (what COLMAP reads)
//   database.db               COLMAP's, reused so only new photos are matched
//   iter_NN/views.json        (NN >= 1) views planned on iteration NN-1's model, only
//                             where its flight zone reaches (default method)
//   iter_NN/mission.json      the survey (00) or the flight through the views
//   iter_NN/flight/           flight_report.json, images/, sparse/ (true poses)
//   iter_NN/poses/            true poses of every photo so far (COLMAP TXT)
//   iter_NN/recon/            sparse/, preview_mesh.ply, free_space.ply, report.json
//   iter_NN/eval.json         coverage of the ground truth by every photo so far
//   iter_NN/report.json       the iteration's figures (flight, coverage, model)
//   times.json                seconds of every completed step
//   report.json               every iteration, and the table of times
//   baseline_qgc/             with baseline_qgc: the survey's photos plus a
//                             QGroundControl-like Structure Scan with as many
//                             photos as the loop took; same layout and figures;
//                             sweep.json: its coverage with 1-4 times the rings
//   thesis/                   with compare_thesis: the loop again with the
//                             thesis's choices, from a copy of iter_00
//   report.md, figures/       the report: tables and rendered figures
//
// Stopping. After each iteration's reconstruction the loop stops when the
// simulator's coverage of the ground truth (eval/coverage.h, at the target
// GSD) reaches target_coverage, when the iteration newly covered less than
// min_coverage_gain of the coverable surface, when view planning finds
// nothing left to photograph, or after max_iterations. The coverage tests
// use the ground truth, which only the simulator has; on a real site the
// last two rules remain.
// Every file is written atomically and each step is skipped when its output
// exists, so a run killed at any point resumes from the last completed step
// with the same command. A folder started with other options or another
// scene is refused, never mixed.

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scanplan/eval/coverage.h"
#include "scanplan/flight/flight_zone.h"
#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/mesh.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/mission/survey.h"
#include "scanplan/recon/ray_free_space.h"
#include "scanplan/recon/reconstruct.h"
#include "scanplan/util/status.h"
#include "scanplan/viewpoints/camera_cones.h"
#include "scanplan/viewpoints/plan_views.h"

namespace scanplan {

struct ScanOptions {
  // Ground-truth scene mesh (ENU metres) the simulator flies in.
  std::filesystem::path scene;
  // Where the drone may fly and what is scanned (x, y), and the take-off
  // point (on the ground, outside the scene).
  Polygon2d roi;
  Eigen::Vector3d home = Eigen::Vector3d::Zero();
  // The camera of every photo.
  Camera camera;
  // The initial survey (altitude or GSD, overlaps). `scanplan scan` adds the
  // four oblique passes by default (--survey): they give the first model
  // points on walls and edges, which iteration 1's flights keep clear of
  // (the temple's roof edges: 130 points within 0.5 m, not 45; the boat's
  // mast: 2 points, and its iteration 1 kept 2.16 m from it, not 1.64 m).
  SurveyOptions survey;
  // Ground sample distance wanted on the model, metres per pixel, > 0.
  double target_gsd_m_per_px = 0.02;
  // r: the least distance of the drone from the model while planning, m.
  double clearance_m = 2.0;
  // The flights also keep r + point_margin_m (up to r + point_margin_m *
  // sqrt 3) from every point of the planning model: each point is an
  // octahedron of this inradius among the preview's triangles, metres, >= 0
  // (0: the preview mesh alone). The preview mesh lacks thin parts that the
  // sparse points hold (a wall's crest, the keep's eaves): without it
  // flights passed 1.76 m (the castle's iteration 2) and 1.88 m from the
  // truth with r = 2, each 2.1 to 2.5 m from the nearest point; with it
  // every flight of a fresh castle run kept 2.10 m (95.2 % after
  // iteration 2), and of the temple's 2.38 m.
  double point_margin_m = 0.5;
  // And past the edges of the points (a wall's top row, a roof's last row:
  // analysis/point_edges.h), out to this far, metres, >= 0 (0: not past
  // them; PlanningObstacleOptions::edge_extension_m). The points stop short
  // of a surface's edge: with the margin alone a flight passed 1.76 m from
  // the temple's roof edge (nearest point 2.89 m; nadir survey) and one
  // 1.76 m from the castle's parapet (2.72 m; oblique survey).
  double edge_extension_m = 1.5;
  // And this far over the points that top their neighbours (a wall's top
  // row, a parapet's last points: PlanningObstacleOptions::rise_m), metres,
  // >= 0 (0: not over them). With the edges alone a flight of the castle
  // passed 1.89 m from the parapet's inner crest, 1.33 m over its nearest
  // point (that point's neighbours lie on the wall walk, so its plane is
  // level and the parapet's rise no edge).
  double point_rise_m = 1.5;
  // Iterations after the survey, >= 0.
  int max_iterations = 3;
  // "default" or "thesis" (the thesis's choices for views and flights).
  std::string method = "default";
  // Also target the preview's small triangles the photos so far do not
  // cover (DeficiencyOptions::require_covered): the default method's one
  // selection over all targets pays for the area, not for the targets, so
  // every surface not yet covered is one. The thesis method ignores it (it
  // targets large triangles only).
  bool uncovered_targets = true;
  // The views' largest angle from a target's normal, degrees, in (0, 90)
  // (CameraConeOptions::practical_angle_deg; the coverage allows 60).
  // Measured on the temple (--targets uncovered, its iteration 3 replanned
  // from the same iteration 2): 40 gave 97 views and 94.26 %, 50 gave 144
  // views and 94.97 %, the rooms seen through the arch at a slant.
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
  // Longest flight one battery allows, s.
  double max_flight_time_s = 1200.0;
  // Stop once this fraction of the coverable surface is covered, (0, 1].
  double target_coverage = 0.95;
  // Stop when an iteration newly covers less than this fraction of the
  // coverable surface, [0, 1).
  double min_coverage_gain = 0.005;
  // Spacing of the ground-truth samples of the coverage figure, metres, > 0
  // (0.25: the castle's 45,000 m^2 are 724,000 samples, 2-3 s).
  double coverage_spacing_m = 0.25;
  // Known free space below the survey altitude: lines of sight of the last
  // model's photos (recon/ray_free_space.h). Eroded by 2 cells (1 m), not
  // RayFreeSpaceOptions' 1: on the castle's iteration 2 (1,477 photos, their
  // lines of sight grazing walls that have no points of their own) erosion 1
  // let a view 0.85 m from a wall the preview lacked (the simulator refused
  // the flight); erosion 2 kept every flight >= 1.18 m from the truth with
  // 778 of 784 views flown.
  RayFreeSpaceOptions free_space{.erosion_cells = 2};
  // COLMAP's settings for every reconstruction (feature count, image size).
  ReconOptions recon;
  // After the loop, fly the QGroundControl-like baseline with as many
  // photos (the survey plus a Structure Scan, mission/structure_scan.h) in
  // baseline_qgc/, and measure it the same way.
  bool baseline_qgc = false;
  // And reconstruct it (its accuracy and completeness in the report). Off:
  // its coverage, photos and flights only, from its photos' true poses
  // (COLMAP of as many photos again as the loop's doubles a run's time). A
  // reconstruction already in baseline_qgc/ is reported either way.
  bool baseline_recon = false;
  // After the loop, run it again with method "thesis" from the same survey
  // (thesis/, its own work folder; the survey's iteration copied in).
  bool compare_thesis = false;
  // Write report.md and its figures (pipeline/scan_report.h) at the end.
  bool write_report = true;
  uint64_t seed = 1;
  // Called after each step that ran (not after resumed ones) with the
  // iteration and the step's name; a non-OK status stops the run there and
  // is returned, as if the process had been killed (tests of resume). Not
  // part of the work folder's fingerprint.
  std::function<Status(int iteration, std::string_view step)> after_step;

  // OK, or INVALID_ARGUMENT naming "ScanOptions::field = value".
  Status Check() const;
  // The views' cone for a target the practical angle leaves without two
  // flyable views: wide_angle_deg, or the practical angle (off) where the
  // wide cone does not apply (the thesis method, or not wider).
  double EffectiveWideAngleDeg() const {
    return method != "thesis" && wide_angle_deg > practical_angle_deg ? wide_angle_deg
                                                                      : practical_angle_deg;
  }
};

struct ScanStepTime {
  int iteration = 0;
  std::string step;      // survey, views, plan, fly, recon
  double seconds = 0.0;  // as measured when the step ran (times.json)
  bool resumed = false;  // done by an earlier run
};

// One iteration's figures (iter_NN/report.json).
struct ScanIteration {
  int iteration = 0;
  int new_photos = 0;     // this iteration's flight
  int total_photos = 0;   // every photo so far
  int flights = 0;        // batteries of this iteration's mission
  double length_m = 0.0;  // this iteration's path, home to home
  double time_s = 0.0;    // its estimated time (mission/mission_time.h)
  // Least distance of this iteration's path from the ground truth, m.
  double min_clearance_m = 0.0;
  // Coverage of the ground truth by every photo so far (eval/coverage.h).
  double covered_of_coverable = 0.0;
  double single_view_of_coverable = 0.0;
  double seen_of_coverable = 0.0;
  double covered_area_m2 = 0.0;
  double coverable_area_m2 = 0.0;
  // The reconstruction of every photo so far against the ground truth:
  // sparse points' accuracy, preview mesh's completeness at 5 and 10 cm.
  // Not reconstructed (a baseline with ScanOptions::baseline_recon off):
  // "model" is null in report.json and these are 0.
  bool reconstructed = true;
  int64_t points = 0;
  double accuracy_mean_m = 0.0;
  double accuracy_median_m = 0.0;
  double completeness_5cm = 0.0;
  double completeness_10cm = 0.0;
  // The coverage its views expected of the preview (views.json's
  // "predicted"), beside covered_of_coverable; NaN for the survey, a
  // baseline or a plan without views.
  double predicted_covered_of_coverable = 0.0;
  // Targets of its views no candidate could see (views.json's
  // "unseen_targets"), and their area, m^2; 0 when none or not planned.
  int unseen_targets = 0;
  double unseen_area_m2 = 0.0;
  // Capture efficiency (DESIGN.md): E = the photos after the survey x the
  // footprint at the target GSD / (2 x covered area) (NaN for the survey);
  // the same with the survey's photos; flight minutes of every flight so
  // far, survey included, per 100 m^2 covered; COLMAP's seconds per new
  // photo (NaN when not reconstructed). NaN also when nothing is covered.
  double efficiency = 0.0;
  double efficiency_with_survey = 0.0;
  double flight_min_per_100m2 = 0.0;
  double colmap_s_per_photo = 0.0;
  nlohmann::ordered_json json;  // the whole file
};

struct ScanResult {
  int iterations = 0;  // after the survey
  int photos = 0;
  std::vector<ScanStepTime> times;
  std::vector<ScanIteration> per_iteration;  // 0 = the survey
  // The QGroundControl-like capture (iteration -1), when flown.
  std::optional<ScanIteration> baseline_qgc;
  std::string baseline_error;  // why the baseline failed, when it did
  // The same capture planned for more photos (1, 2, 3 and 4 times the
  // rings' budget), measured on its planned poses only: no rendering, no
  // reconstruction (baseline_qgc/sweep.json). How many photos a
  // QGroundControl user needs for the loop's coverage.
  struct BaselinePoint {
    int photos = 0;  // survey + rings
    double covered_of_coverable = 0.0;
    double min_clearance_m = 0.0;  // rings' least distance from the ground truth
  };
  std::vector<BaselinePoint> baseline_qgc_sweep;
  // The strong baseline: what a professional flies without scanplan at the
  // target GSD, the same camera (baseline_pro/sweep.json): a nadir grid and
  // four 45 degree oblique passes (DJI Smart Oblique, Pix4D's double grid)
  // following the surface at the target GSD's distance (terrain follow
  // over the survey's model), and the structure-scan rings at that
  // distance from its footprint, swept in density until it covers as much
  // as the loop or takes 4 times the loop's photos. Measured on its planned
  // poses (the simulator flies a waypoint's pose exactly): no rendering,
  // no reconstruction.
  struct ProPoint {
    double density = 1.0;  // overlaps' gaps divided by this; ring photos times it
    int photos = 0;
    int flights = 0;
    double time_s = 0.0;  // the flight-time estimate of all its flights
    double covered_of_coverable = 0.0;
    double min_clearance_m = 0.0;  // least distance of its flights from the ground truth
  };
  std::vector<ProPoint> baseline_pro_sweep;
  std::string baseline_pro_error;  // why it failed, when it did
  // The thesis method's loop from the same survey, when compared.
  struct Comparison {
    int iterations = 0;
    std::string stopped;
    std::vector<ScanIteration> per_iteration;
  };
  std::optional<Comparison> thesis;
  std::string thesis_error;  // why the thesis method's loop failed, when it did
  // Why the loop stopped: "target coverage met", "coverage stopped
  // improving", "no views", "max iterations".
  std::string stopped;
};

// The folder of iteration `iteration` in a work folder: iter_NN.
std::filesystem::path ScanIterationDir(const std::filesystem::path& work_dir, int iteration);

// Which of a model's points the flights keep clear of, and how far.
struct PlanningObstacleOptions {
  // The octahedra's inradius, metres; 0: no points.
  double point_margin_m = 0.5;
  // Points seen in fewer photos are left out: COLMAP's two-view points are
  // its least certain (0.2 % of the castle's iteration-1 model, and among
  // them a point floating 7 m over home).
  int min_track_length = 3;
  // Octahedra reaching over this point's height closer than
  // column_radius_m to its vertical are left out: the take-off column,
  // which the scene setup checked clear.
  std::optional<Eigen::Vector3d> clear_column;
  double column_radius_m = 0.0;
  // Past the edges of the kept points (analysis/point_edges.h: a wall's top
  // row, a roof's last row), more octahedra out to this distance, one every
  // point_margin_m (at most 8) along the way the surface goes on, metres; 0:
  // none. The
  // true surface was measured 1.2-1.4 m past the last points.
  double edge_extension_m = 1.5;
  // The octahedra of the tops (analysis/point_edges.h: points whose
  // neighbours lie below them) stretched this far upward
  // (MakeRisingOctahedra), metres; 0: not stretched. A wall's points stop
  // below its crest.
  double rise_m = 1.5;
};

// What the loop's flights keep r from (ScanOptions::point_margin_m): the
// preview's triangles (positions and triangles only), an octahedron of
// inradius point_margin_m around each of the model's points that `options`
// keeps (risen by rise_m over the tops), and past the edge points among
// them octahedra at point_margin_m, 2 point_margin_m, ... up to
// edge_extension_m outward (at most 8, evenly spaced) (none of these when the margin is 0). Edges
// and tops are judged among the points seen often enough, before the take-off column is cleared.
// Deterministic: the points in the model's id order.
TriangleMesh ScanPlanningObstacles(const TriangleMesh& preview, const ColmapModel& model,
                                   const PlanningObstacleOptions& options);

// The coverage figure's options of a scan (target GSD, clearance, sample
// spacing and seed): the loop's eval.json and the report's figures use
// these, so the two agree.
CoverageOptions ScanCoverageOptions(const ScanOptions& options);

// Where a viewpoint counts for the coverable test (ComputeCoverage's
// `allowed`): the flight zone on the ground truth (the whole scene and its
// caster, which must outlive the zone; the
// loop's flight region and clearance, from the hover point over home), so
// a surface only unreachable positions could see (the temple's rooms
// behind a 3 m arch, with 2 m clearance) is not coverable. Errors:
// FlightZone::Build's.
StatusOr<FlightZone> ScanTruthZone(const ScanOptions& options, const TriangleMesh& scene,
                                   const RayCaster& caster);
// The zone's test: a view there connects to home (ReachableCellFor). The
// zone must outlive the test.
CandidatePositionTest ScanReachableTest(const FlightZone& zone);

// The part of the ground truth that is scanned: the triangles whose centroid
// (x, y) lies inside options.roi (all vertices kept). Coverage and
// completeness are of this part; occlusion and accuracy use the whole scene.
// A scene's ground usually reaches far past the ROI (the castle's 120 m
// square around a 64 m ROI), and no view is planned there.
TriangleMesh ScanTruthInRoi(const TriangleMesh& scene, const Polygon2d& roi);

// Runs (or resumes) the loop in `work_dir`. Errors: options.Check(); a
// scene that does not load; an ROI with none of the scene's structure in it
// or a home under or inside geometry (INVALID_ARGUMENT; both checked before
// anything is written); a work folder started with other options
// (FAILED_PRECONDITION naming scan.json; nothing in it is touched); any
// step's own error (a flight that violates the clearance against the ground
// truth is FAILED_PRECONDITION naming its report).
StatusOr<ScanResult> RunScan(const ScanOptions& options, const std::filesystem::path& work_dir);

}  // namespace scanplan
