// scanplan recon --images DIR (--poses COLMAP_MODEL | --gps-exif) --out DIR:
// COLMAP reconstruction of a flight's photos in the local ENU frame
// (recon/reconstruct.h): the sparse model, the preview mesh, the known free
// space and report.json, with the time of every step.

#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "cli_parse.h"
#include "command.h"
#include "flag_names.h"
#include "scanplan/recon/reconstruct.h"
#include "scanplan/util/folder_lock.h"
#include "scanplan/util/progress.h"

namespace scanplan::cli {
namespace {

struct ReconArgs {
  std::string images;
  std::string poses;
  bool gps_exif = false;
  bool sfm = false;
  std::string database;
  std::string out;
  std::string truth;
  std::string truth_mesh;
  std::string camera;
  std::string matching = "auto";
  std::string origin;
  std::string altitude_ref;
  int max_image_size = ReconOptions{}.max_image_size;
  int max_num_features = ReconOptions{}.max_num_features;
  bool colmap_matcher = false;
  double alignment_threshold_m = -1;  // < 0: by pose source
  double time_limit_s = ColmapRunnerOptions{}.time_limit_s;
  int colmap_threads = ReconOptions{}.colmap.num_threads;
  bool no_model_aligner = false;
  bool refine_focal_length = false;
};

std::string Summary(const ReconReport& r) {
  std::string text = fmt::format(
      "recon: {} of {} photos registered ({} new), {} points, {:.2f} px mean reprojection error, "
      "{} pairs matched ({} selected of {}), preview mesh {} triangles, free space {:.0f} m^3",
      r.num_registered, r.num_images, r.num_new_images, r.num_points, r.mean_reprojection_error_px,
      r.num_pairs_matched, r.num_pairs_selected, r.num_exhaustive_pairs, r.mesh_triangles,
      r.free_volume_m3);
  if (r.alignment) {
    text += fmt::format(", georeferenced on {} cameras (rmse {:.3f} m, scale {:.4f})",
                        r.alignment->num_inliers, r.alignment->rmse_m,
                        r.alignment->world_from_model.scale);
  }
  if (r.camera_center_error_m) {
    text += fmt::format(", camera centre error median {:.3f} m max {:.3f} m",
                        r.camera_center_error_m->median, r.camera_center_error_m->max);
  }
  if (r.points_to_truth_m) {
    text += fmt::format(", points to truth median {:.3f} m", r.points_to_truth_m->median);
  }
  return text + fmt::format(", {:.1f} s", r.total_seconds);
}

Status Run(const ReconArgs& args) {
  if (args.poses.empty() == !args.gps_exif) {
    return InvalidArgumentError(
        "give exactly one of --poses COLMAP_MODEL (known poses) and --gps-exif (positions from "
        "the photos' EXIF GPS)");
  }
  ReconOptions options{
      .pose_source = args.gps_exif ? PoseSource::kGpsExif : PoseSource::kColmapModel,
      .mode = args.sfm || args.gps_exif ? ReconMode::kSfm : ReconMode::kKnownPoses,
      .max_image_size = args.max_image_size,
      .max_num_features = args.max_num_features,
      // EXIF-derived intrinsics come without distortion: let the mapper find it.
      .refine_focal_length = args.refine_focal_length,
      .refine_distortion = args.gps_exif && args.camera.empty(),
      .compare_model_aligner = !args.no_model_aligner,
  };
  options.guided_matching = !args.colmap_matcher;
  options.matching = args.matching == "pairs"        ? MatchingMode::kPairs
                     : args.matching == "exhaustive" ? MatchingMode::kExhaustive
                                                     : MatchingMode::kAuto;
  if (!args.camera.empty()) {
    ASSIGN_OR_RETURN(Camera camera, ParseCamera(args.camera, "--camera"));
    options.camera = camera;
  }
  if (!args.origin.empty()) {
    // Stated above mean sea level, as export's --origin: the frame is
    // ellipsoidal, so converted once here.
    ASSIGN_OR_RETURN(const GeodeticPoint origin, ParseOriginAmsl(args.origin, "--origin"));
    options.origin = origin;
  }
  if (!args.altitude_ref.empty()) {
    StatusOr<HeightReference> reference = ParseHeightReference(args.altitude_ref);
    if (!reference.ok()) return reference.status().WithContext("--altitude-ref");
    options.gps_altitude_reference = *reference;
  }
  // Consumer GPS is good to a few metres; simulated or RTK poses to centimetres.
  options.alignment.inlier_threshold_m =
      args.alignment_threshold_m > 0 ? args.alignment_threshold_m : (args.gps_exif ? 5.0 : 0.5);
  options.colmap.time_limit_s = args.time_limit_s;
  options.colmap.num_threads = args.colmap_threads;
  const ReconInput input{
      .images_dir = args.images,
      .poses_model = args.poses,
      .database = args.database,
      .out_dir = args.out,
      .truth_model = args.truth.empty() && !args.gps_exif && args.sfm ? args.poses : args.truth,
      .truth_mesh = args.truth_mesh};
  // One run per database, and none while an orphaned COLMAP of a killed run
  // still writes it. A folder that does not exist yet has no such run (and
  // bad input must leave none behind).
  const std::filesystem::path database_folder =
      args.database.empty() ? std::filesystem::path(args.out)
                            : std::filesystem::absolute(args.database).parent_path();
  std::optional<FolderLock> lock;
  if (std::filesystem::is_directory(database_folder)) {
    ASSIGN_OR_RETURN(lock, FolderLock::Acquire(database_folder));
  }
  ProgressBar bar;
  ASSIGN_OR_RETURN(const ReconResult result, Reconstruct(input, options, bar.AsCallback()));
  std::printf("%s\n", Summary(result.report).c_str());
  return OkStatus();
}

FlagNames ReconFlagNames() {
  // What the library's messages call this command's flags (flag_names.h).
  return {{"inlier_threshold_m", "--alignment-threshold"},
          {"time_limit_s", "--time-limit"},
          {"num_threads", "--colmap-threads"}};
}

}  // namespace

Command RegisterRecon(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "recon",
      "Reconstruct a flight's photos with COLMAP in the local ENU frame: sparse model, preview "
      "mesh (Delaunay + visibility graph cut), known free space, report");
  auto args = std::make_shared<ReconArgs>();
  sub->add_option("--images", args->images, "Folder of the photos")->required();
  sub->add_option("--poses", args->poses,
                  "COLMAP model with the photos' poses in ENU metres (e.g. scanplan fly's "
                  "sparse/): known-poses mode, or the positions SfM is aligned to with --sfm");
  sub->add_flag("--gps-exif", args->gps_exif,
                "Take the positions from the photos' EXIF GPS (SfM, then a similarity onto them)");
  sub->add_flag("--sfm", args->sfm,
                "With --poses: full SfM (colmap mapper) instead of fixed poses, aligned to the "
                "poses' centres (their poses are then the truth the report compares with)");
  sub->add_option("--database", args->database,
                  "COLMAP database to extend (default OUT/database.db); reuse it across flights "
                  "to extract and match only the new photos");
  sub->add_option("--out", args->out,
                  "Output folder: sparse/, preview_mesh.ply, free_space.ply, report.json, work/")
      ->required();
  sub->add_option("--truth", args->truth, "COLMAP model of the true poses, for the report");
  sub->add_option("--truth-mesh", args->truth_mesh,
                  "Ground-truth surface mesh, for the report's point and mesh distances");
  sub->add_option("--camera", args->camera,
                  "Intrinsics MODEL,W,H,params... or a preset (" + CameraPresetNames() +
                      "); default: from --poses, or from EXIF");
  sub->add_option("--matching", args->matching,
                  "Pairs to match: auto (exhaustive for small sets), pairs (from prior poses), "
                  "exhaustive")
      ->check(CLI::IsMember({"auto", "pairs", "exhaustive"}))
      ->capture_default_str();
  sub->add_option("--origin", args->origin,
                  "ENU origin LAT,LON,H_AMSL (degrees, metres above mean sea level, EGM96) for "
                  "--gps-exif; default: the first photo");
  sub->add_option("--altitude-ref", args->altitude_ref,
                  "What the photos' GPS altitudes are measured from: ellipsoid (WGS84) or egm96 "
                  "(mean sea level); default: the camera's own (DJI: egm96, Phantom 3: "
                  "ellipsoid), refused for a camera not known");
  sub->add_option("--max-image-size", args->max_image_size,
                  "Longer side photos are downscaled to for features, pixels")
      ->capture_default_str();
  sub->add_option("--max-features", args->max_num_features, "SIFT features per photo")
      ->capture_default_str();
  sub->add_flag("--colmap-matcher", args->colmap_matcher,
                "Known poses: match with COLMAP's brute-force matcher, not the pose-guided one "
                "(features near the epipolar line the poses predict)");
  sub->add_option("--alignment-threshold", args->alignment_threshold_m,
                  "RANSAC inlier distance of the georeferencing, metres (default 0.5, 5 with "
                  "--gps-exif)");
  AddColmapThreadsOption(sub, &args->colmap_threads);
  sub->add_option("--time-limit", args->time_limit_s, "Time limit of each COLMAP command, s")
      ->capture_default_str();
  sub->add_flag("--refine-focal-length", args->refine_focal_length,
                "SfM: let the mapper refine the focal length (off: nadir surveys of flat ground "
                "constrain it badly)");
  sub->add_flag("--no-model-aligner", args->no_model_aligner,
                "Skip the comparison with colmap model_aligner in SfM mode");
  return {.name = "recon",
          .app = sub,
          .run = NamingFlags([args] { return Run(*args); }, ReconFlagNames())};
}

}  // namespace scanplan::cli
