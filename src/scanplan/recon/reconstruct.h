#pragma once
// The reconstruction step of the scan loop (DESIGN.md step 2): photos ->
// COLMAP features and matches -> camera poses and sparse points in the local
// ENU frame -> preview mesh and known free space.
//
//   images/ --feature_extractor--> database.db   (only photos not yet in it)
//           --matches_importer---> (only pairs not yet matched; pairs chosen
//                                   from the prior poses, or exhaustive)
//   known poses: point_triangulator on the given poses        -> sparse/
//   SfM:         mapper, then Umeyama + RANSAC onto the known
//                camera positions (truth or EXIF GPS in ENU)  -> sparse/
//   sparse/ --Delaunay + visibility graph cut--> preview_mesh.ply, free_space.ply
//
// The thesis used a proprietary SDK here (seed 3.1, 3.3); this is COLMAP 3.8's
// command line plus our own mesher.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/geodesy.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/exif.h"
#include "scanplan/recon/colmap_runner.h"
#include "scanplan/recon/guided_matching.h"
#include "scanplan/recon/pair_selection.h"
#include "scanplan/recon/preview_mesher.h"
#include "scanplan/recon/similarity.h"
#include "scanplan/util/progress.h"
#include "scanplan/util/status.h"

namespace scanplan {

// Where the camera positions come from.
enum class PoseSource {
  kColmapModel,  // a COLMAP model with a pose per photo (the simulator's truth, RTK)
  kGpsExif,      // each photo's EXIF GPS (positions only; orientation from DJI gimbal tags)
};

enum class ReconMode {
  kKnownPoses,  // poses held fixed; points triangulated (`point_triangulator`)
  kSfm,         // full structure from motion (`mapper`), then a similarity onto the positions
};

enum class MatchingMode {
  kAuto,        // pairs from prior poses, exhaustive when there are at most exhaustive_max_images
  kPairs,       // pairs from prior poses (PairSelectionOptions)
  kExhaustive,  // every pair
};

struct ReconOptions {
  PoseSource pose_source = PoseSource::kColmapModel;
  ReconMode mode = ReconMode::kKnownPoses;
  MatchingMode matching = MatchingMode::kAuto;
  // kAuto matches exhaustively up to this many photos (>= 2): 20 photos are
  // 190 pairs, about 25 s here.
  int exhaustive_max_images = 20;
  // Intrinsics of every photo. Empty: from the pose model (kColmapModel), or
  // for kGpsExif the SIMPLE_RADIAL camera COLMAP derives from the EXIF
  // (focal length in mm times its sensor-width database: 2285.7 px for the
  // Phantom 3's FC300S at 4000 px, within a few per cent).
  std::optional<Camera> camera;
  // Photos are downscaled to this longer side for feature extraction
  // (COLMAP's SiftExtraction.max_image_size), pixels, >= 100. Keypoints
  // are scaled back, so poses and intrinsics stay in full-size pixels.
  int max_image_size = 1600;
  // SIFT features per photo, >= 100 (2048: colmap.md measured 1024 to
  // double the pose error and 8192 to double matching time).
  int max_num_features = 2048;
  // At least this fraction of the photos must register, in (0, 1].
  double min_registered_fraction = 0.5;
  // kSfm: whether the mapper refines the focal length. Off by default: a
  // nadir survey of nearly flat ground barely constrains it, and a drifting
  // focal length scales every depth (on the Brighton Beach photos the mapper
  // moved COLMAP's EXIF prior of 2286 px to 2790 px and put the ground 10 m
  // too low, which no similarity onto the coplanar GPS positions can undo).
  bool refine_focal_length = false;
  // kSfm: whether the mapper refines the distortion parameters; suits
  // EXIF-derived intrinsics, whose distortion is unknown.
  bool refine_distortion = false;
  // kSfm: also run `colmap model_aligner` on the same reference positions
  // and report how far its camera centres are from ours.
  bool compare_model_aligner = true;
  // ENU origin for kGpsExif; empty = the first photo's position.
  std::optional<GeodeticPoint> origin;
  // kGpsExif: what the photos' GPS altitudes are measured from. Unset: the
  // camera's own (GpsAltitudeReferenceOf), and a photo of a camera not
  // known there is refused, naming its make; set: this, for every photo.
  // Heights become ellipsoidal (the ENU frame's) exactly once, here.
  std::optional<HeightReference> gps_altitude_reference;

  PairSelectionOptions pairs;
  // kKnownPoses from a pose model: match the chosen pairs with
  // recon/guided_matching.h (features near the epipolar line the known
  // poses predict; COLMAP's geometric verification after), not COLMAP's
  // brute-force matcher. The poses are held fixed anyway, so matching may
  // trust them. Off, or with GPS priors or kSfm: COLMAP's matcher.
  bool guided_matching = true;
  GuidedMatchingOptions guided;
  SimilarityRansacOptions alignment;
  PreviewMeshOptions mesh;
  // log_dir is set by Reconstruct. One thread by default: then the same
  // photos give the same model every run, and the same missions after it.
  // On several threads feature extraction numbers the photos in the order
  // they finish, and RANSAC and bundle adjustment take their samples and
  // sums in another order, so the model differs slightly each run (a few
  // points, the last digits of the rest); faster on many cores
  // (docs/experiments.md has what one thread costs).
  ColmapRunnerOptions colmap{.num_threads = 1};

  Status Check() const;
};

struct ReconInput {
  std::filesystem::path images_dir;   // the photos (not recursive)
  std::filesystem::path poses_model;  // kColmapModel: COLMAP model folder, image names = file names
  // The COLMAP database; empty = <out_dir>/database.db. Reusing one across
  // flights extracts and matches only what is new.
  std::filesystem::path database;
  std::filesystem::path out_dir;
  // Optional ground truth, for the report: a COLMAP model of the true poses
  // and a mesh of the true surface (any format io/mesh_io.h reads).
  std::filesystem::path truth_model;
  std::filesystem::path truth_mesh;
};

struct DistanceSummary {
  int count = 0;
  double mean = 0, median = 0, p90 = 0, max = 0;
};

struct ReconStepTime {
  std::string step;
  double seconds = 0;
};

struct ReconReport {
  std::string mode, pose_source, matching;
  std::string matching_used;       // what kAuto chose: "pairs" or "exhaustive"
  std::string matcher;             // "guided" (recon/guided_matching.h) or "colmap"
  int64_t num_guided_matches = 0;  // guided: matches handed to COLMAP's verification
  int num_images = 0, num_new_images = 0, num_registered = 0;
  // Photos COLMAP found no features in, left out of the model (by name).
  std::vector<std::string> featureless_photos;
  int num_pairs_selected = 0;  // pairs the matcher was asked for (all, old and new)
  int num_pairs_matched = 0;   // new pairs matched in this run
  int num_exhaustive_pairs = 0;
  int num_verified_pairs = 0;
  int num_points = 0;
  double mean_track_length = 0;
  double mean_reprojection_error_px = 0;
  // kSfm: the similarity world_from_model and its fit to the positions.
  std::optional<SimilarityEstimate> alignment;
  // kSfm with compare_model_aligner: centre distances ours vs COLMAP's.
  std::optional<DistanceSummary> model_aligner_difference_m;
  // With truth_model: camera centre error (m) and rotation error (deg).
  std::optional<DistanceSummary> camera_center_error_m;
  std::optional<DistanceSummary> camera_rotation_error_deg;
  // With truth_mesh: distance of the sparse points / preview-mesh surface
  // samples to the true surface, metres.
  std::optional<DistanceSummary> points_to_truth_m;
  std::optional<DistanceSummary> mesh_to_truth_m;
  int mesh_vertices = 0, mesh_triangles = 0;
  int num_tetrahedra = 0, num_free_tetrahedra = 0;
  double free_volume_m3 = 0;
  std::optional<GeodeticPoint> origin;  // kGpsExif: the ENU origin used
  std::vector<ReconStepTime> times;
  double total_seconds = 0;
};

// What Reconstruct leaves in out_dir (every file replaced only once the
// whole run succeeded; a failed run leaves the earlier results as they were
// and its logs in work-in-progress/logs):
//   sparse/            the model in ENU metres (COLMAP TXT)
//   preview_mesh.ply   the preview mesh
//   free_space.ply     the known free space (free_space.h)
//   report.json        ReconReport
//   database.db        when ReconInput::database is empty
//   work/              intermediate files and COLMAP logs of the last run
struct ReconResult {
  ColmapModel model;
  PreviewMeshResult preview;
  ReconReport report;
};

// Runs the whole step. Every input is checked before anything is written:
// INVALID_ARGUMENT / NOT_FOUND naming the file for no photos, an unreadable
// photo, photos of different sizes (one camera), a photo without a pose in
// the model (known poses) or without EXIF GPS (kGpsExif), a camera that does
// not match the photo size; UNAVAILABLE when COLMAP is missing or fails
// (naming its log); FAILED_PRECONDITION when fewer than
// min_registered_fraction of the photos register or no point is
// triangulated. `progress` sees one stage per step and can cancel.
StatusOr<ReconResult> Reconstruct(const ReconInput& input, const ReconOptions& options,
                                  const ProgressCallback& progress = nullptr);

// The report as JSON (what report.json holds).
std::string ReconReportJson(const ReconReport& report);

// Camera centre and rotation errors of `model`'s images against the images
// of the same name in `truth`; images missing from either are skipped.
std::pair<DistanceSummary, DistanceSummary> PoseErrors(const ColmapModel& model,
                                                       const ColmapModel& truth);

// mean / median / 90th percentile / max of `values` (all zero when empty).
DistanceSummary Summarize(std::vector<double> values);

}  // namespace scanplan
