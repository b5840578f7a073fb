#include "scanplan/recon/reconstruct.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "scanplan/geometry/drone_pose.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/geometry/sampling.h"
#include "scanplan/io/exif.h"
#include "scanplan/io/image_io.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/recon/colmap_database.h"
#include "scanplan/recon/free_space.h"
#include "scanplan/util/file_util.h"
#include "scanplan/util/log.h"
#include "scanplan/util/timer.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

std::string_view PoseSourceName(PoseSource source) {
  return source == PoseSource::kColmapModel ? "colmap-model" : "gps-exif";
}
std::string_view ReconModeName(ReconMode mode) {
  return mode == ReconMode::kKnownPoses ? "known-poses" : "sfm";
}
std::string_view MatchingModeName(MatchingMode mode) {
  switch (mode) {
    case MatchingMode::kAuto:
      return "auto";
    case MatchingMode::kPairs:
      return "pairs";
    case MatchingMode::kExhaustive:
      return "exhaustive";
  }
  return "?";
}

// One photo and what is known of its pose before reconstruction.
struct Photo {
  std::string name;  // file name = COLMAP image name
  fs::path path;
  int width = 0, height = 0;
  std::optional<Rigid3d> prior_cam_from_world;      // full prior pose
  std::optional<Eigen::Vector3d> reference_center;  // known position (ENU)
};

struct Inputs {
  std::vector<Photo> photos;
  // The intrinsics; when camera_from_exif, a stand-in of the right size
  // until COLMAP has read the EXIF (replaced by the database's camera).
  Camera camera;
  bool camera_from_exif = false;
  std::optional<GeodeticPoint> origin;
};

// The guided matches of `pairs` (image names), written for `colmap
// matches_importer --match_type raw` at `path`; returns how many. Poses are
// the photos' priors (the known poses), features read from the database.
StatusOr<int64_t> MatchGuidedPairs(const std::vector<std::pair<std::string, std::string>>& pairs,
                                   const Inputs& inputs, const ColmapDatabaseContents& db,
                                   const Camera& camera, const fs::path& database,
                                   const GuidedMatchingOptions& options, const fs::path& path) {
  std::map<std::string, const Photo*> photo_by_name;
  for (const Photo& photo : inputs.photos) photo_by_name[photo.name] = &photo;
  std::map<std::string, size_t> slot;
  std::vector<uint32_t> ids;
  for (const auto& pair : pairs) {
    for (const std::string* name : {&pair.first, &pair.second}) {
      if (slot.count(*name) != 0) continue;
      slot[*name] = ids.size();
      ids.push_back(db.FindImage(*name)->image_id);
    }
  }
  ASSIGN_OR_RETURN(const std::vector<ColmapFeatures> features, ReadColmapFeatures(database, ids));
  std::vector<PairMatches> matched(pairs.size());
  const int64_t n = static_cast<int64_t>(pairs.size());
#pragma omp parallel for schedule(dynamic, 4)
  for (int64_t k = 0; k < n; ++k) {
    const auto& [first, second] = pairs[k];
    const GuidedImage a{.features = &features[slot.at(first)],
                        .camera = camera,
                        .cam_from_world = *photo_by_name.at(first)->prior_cam_from_world};
    const GuidedImage b{.features = &features[slot.at(second)],
                        .camera = camera,
                        .cam_from_world = *photo_by_name.at(second)->prior_cam_from_world};
    matched[k] = {.name1 = first, .name2 = second, .matches = MatchGuided(a, b, options)};
  }
  int64_t total = 0;
  for (const PairMatches& m : matched) total += static_cast<int64_t>(m.matches.size());
  RETURN_IF_ERROR(WriteMatchesText(matched, path));
  return total;
}

bool SameCamera(const Camera& a, const Camera& b) {
  if (a.model != b.model || a.width != b.width || a.height != b.height ||
      a.params.size() != b.params.size()) {
    return false;
  }
  for (size_t i = 0; i < a.params.size(); ++i) {
    if (std::abs(a.params[i] - b.params[i]) > 1e-9 * std::max(1.0, std::abs(a.params[i]))) {
      return false;
    }
  }
  return true;
}

// A stand-in SIMPLE_RADIAL camera from EXIF, used until COLMAP has read the
// photos (it knows sensor widths; scanplan does not): the 35 mm-equivalent
// focal length is defined by the diagonal (43.27 mm for a 36 x 24 mm frame),
// so f_px = f35 / 43.27 * diagonal_px; without it COLMAP's default guess,
// 1.2 * the longer side.
Camera CameraFromExif(const ExifData& exif, int width, int height) {
  const double diagonal_px = std::hypot(width, height);
  double focal_px = 1.2 * std::max(width, height);
  if (exif.focal_length_35mm_mm && *exif.focal_length_35mm_mm > 0) {
    focal_px = *exif.focal_length_35mm_mm / std::hypot(36.0, 24.0) * diagonal_px;
  }
  StatusOr<Camera> camera = Camera::Create(CameraModelId::kSimpleRadial, width, height,
                                           {focal_px, width / 2.0, height / 2.0, 0.0});
  SCANPLAN_CHECK(camera.ok()) << camera.status().message();
  return *std::move(camera);
}

StatusOr<Inputs> LoadInputs(const ReconInput& input, const ReconOptions& options) {
  ASSIGN_OR_RETURN(const std::vector<fs::path> files, ListImageFiles(input.images_dir));
  if (files.empty()) {
    return InvalidArgumentError(fmt::format(
        "{}: holds no photos (.jpg, .jpeg, .png, .tif, .tiff); name the folder of the flight's "
        "photos",
        input.images_dir.string()));
  }
  Inputs inputs;
  for (const fs::path& file : files) {
    StatusOr<std::pair<int, int>> size = ReadImageSize(file);
    if (!size.ok()) return size.status();
    inputs.photos.push_back({.name = file.filename().string(),
                             .path = file,
                             .width = size->first,
                             .height = size->second});
  }
  const Photo& first = inputs.photos.front();
  for (const Photo& photo : inputs.photos) {
    if (photo.width != first.width || photo.height != first.height) {
      return InvalidArgumentError(fmt::format(
          "{}: is {} x {} px but {} is {} x {} px; all photos of one reconstruction share one "
          "camera and must have one size",
          photo.path.string(), photo.width, photo.height, first.name, first.width, first.height));
    }
  }

  if (options.pose_source == PoseSource::kColmapModel) {
    ASSIGN_OR_RETURN(const ColmapModel poses, ReadColmapModel(input.poses_model));
    std::map<std::string, const ColmapImage*> by_name;
    for (const auto& [id, image] : poses.images) by_name[image.name] = &image;
    std::optional<Camera> model_camera;
    for (Photo& photo : inputs.photos) {
      const auto it = by_name.find(photo.name);
      if (it == by_name.end()) {
        if (options.mode == ReconMode::kKnownPoses) {
          return InvalidArgumentError(fmt::format(
              "{}: has no pose in {}; known-poses mode needs a pose for every photo (remove the "
              "photo or use --sfm)",
              photo.path.string(), input.poses_model.string()));
        }
        continue;
      }
      photo.prior_cam_from_world = it->second->cam_from_world;
      photo.reference_center = CameraCenter(it->second->cam_from_world);
      const Camera& camera = *poses.FindCamera(it->second->camera_id);
      if (!model_camera) {
        model_camera = camera;
      } else if (!SameCamera(*model_camera, camera) && !options.camera) {
        return InvalidArgumentError(fmt::format(
            "{}: photo {} has camera {} whose intrinsics differ from the first photo's; scanplan "
            "reconstructs one camera per run",
            input.poses_model.string(), photo.name, it->second->camera_id));
      }
    }
    if (!model_camera) {
      return InvalidArgumentError(fmt::format("{}: none of the {} photos in {} has a pose in it",
                                              input.poses_model.string(), inputs.photos.size(),
                                              input.images_dir.string()));
    }
    inputs.camera = options.camera ? *options.camera : *model_camera;
  } else {
    std::optional<EnuFrame> frame;
    if (options.origin) {
      ASSIGN_OR_RETURN(EnuFrame created, EnuFrame::Create(*options.origin));
      frame = created;
    }
    std::optional<ExifData> first_exif;
    fs::path first_exif_photo;
    for (Photo& photo : inputs.photos) {
      StatusOr<ExifData> read = ReadExif(photo.path);
      if (!read.ok()) {
        if (read.status().code() != StatusCode::kInvalidArgument) return read.status();
        return InvalidArgumentError(fmt::format(
            "{}, so no GPS position; --gps-exif needs every photo geotagged (or give the poses "
            "as a COLMAP model with --poses)",
            read.status().message()));
      }
      const ExifData& exif = *read;
      if (!exif.has_gps() || !exif.altitude_m) {
        return InvalidArgumentError(fmt::format(
            "{}: has no GPS position (latitude, longitude and altitude) in its EXIF; --gps-exif "
            "needs every photo geotagged (or give the poses as a COLMAP model with --poses)",
            photo.path.string()));
      }
      ASSIGN_OR_RETURN(
          const double height_m,
          EllipsoidalGpsAltitudeM(exif, options.gps_altitude_reference, photo.path.string()));
      const GeodeticPoint position{.latitude_deg = *exif.latitude_deg,
                                   .longitude_deg = *exif.longitude_deg,
                                   .height_m = height_m};
      RETURN_IF_ERROR(CheckGeodeticPoint(position, photo.path.string()));
      if (!frame) {
        ASSIGN_OR_RETURN(EnuFrame created, EnuFrame::Create(position));
        frame = created;
      }
      photo.reference_center = frame->EnuFromGeodetic(position);
      // DJI's gimbal yaw/pitch give a prior orientation for pair selection.
      if (exif.gimbal_yaw_deg && exif.gimbal_pitch_deg) {
        photo.prior_cam_from_world = CamFromWorldFromYawPitch(
            *photo.reference_center, *exif.gimbal_yaw_deg, *exif.gimbal_pitch_deg);
      }
      if (!first_exif) {
        first_exif = exif;
        first_exif_photo = photo.path;
      } else if (!options.camera &&
                 (exif.make != first_exif->make || exif.model != first_exif->model ||
                  exif.focal_length_mm != first_exif->focal_length_mm)) {
        // One camera per run: the intrinsics come from the first photo's EXIF.
        return InvalidArgumentError(fmt::format(
            "{}: taken with {} {} at {} mm, but {} with {} {} at {} mm; scanplan reconstructs "
            "one camera per run (put each camera's photos in a folder of its own)",
            photo.path.string(), exif.make, exif.model,
            exif.focal_length_mm ? fmt::format("{:g}", *exif.focal_length_mm) : "?",
            first_exif_photo.filename().string(), first_exif->make, first_exif->model,
            first_exif->focal_length_mm ? fmt::format("{:g}", *first_exif->focal_length_mm) : "?"));
      }
    }
    inputs.origin = frame->Origin();
    inputs.camera =
        options.camera ? *options.camera : CameraFromExif(*first_exif, first.width, first.height);
    inputs.camera_from_exif = !options.camera.has_value();
  }
  if (inputs.camera.width != first.width || inputs.camera.height != first.height) {
    return InvalidArgumentError(fmt::format(
        "the camera is {} x {} px but the photos ({}, ...) are {} x {} px; give intrinsics for "
        "the photos' size",
        inputs.camera.width, inputs.camera.height, first.name, first.width, first.height));
  }
  return inputs;
}

// Removes `path` (file or folder) if present; errors name it.
Status RemoveAll(const fs::path& path) {
  std::error_code error;
  fs::remove_all(path, error);
  if (error) {
    return FailedPreconditionError(
        fmt::format("cannot remove {}: {}", path.string(), error.message()));
  }
  return OkStatus();
}

// Moves `from` onto `to`, replacing what was there.
Status Replace(const fs::path& from, const fs::path& to) {
  std::error_code error;
  if (fs::is_directory(to, error)) RETURN_IF_ERROR(RemoveAll(to));
  fs::rename(from, to, error);
  if (error) {
    return FailedPreconditionError(
        fmt::format("cannot move {} to {}: {}", from.string(), to.string(), error.message()));
  }
  return OkStatus();
}

Status WriteLines(const fs::path& path, const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return WriteFileAtomically(path, text);
}

// The model of a mapper run with the most registered images (the first
// such folder in name order on a tie), and its folder.
struct MapperModel {
  ColmapModel model;
  fs::path dir;
};
StatusOr<MapperModel> LargestMapperModel(const fs::path& mapper_dir, const fs::path& log_path) {
  std::optional<MapperModel> best;
  std::error_code error;
  std::vector<fs::path> dirs;
  for (const auto& entry : fs::directory_iterator(mapper_dir, error)) {
    if (entry.is_directory() && IsColmapModelDir(entry.path())) dirs.push_back(entry.path());
  }
  std::sort(dirs.begin(), dirs.end());
  for (const fs::path& dir : dirs) {
    ASSIGN_OR_RETURN(ColmapModel model, ReadColmapModel(dir));
    if (!best || model.images.size() > best->model.images.size()) {
      best = MapperModel{.model = std::move(model), .dir = dir};
    }
  }
  if (!best) {
    return FailedPreconditionError(fmt::format(
        "colmap mapper registered no images (no model in {}): the photos overlap too little or "
        "lack texture; its log is {}",
        mapper_dir.string(), log_path.string()));
  }
  return *std::move(best);
}

std::vector<double> ClosestDistances(const RayCaster& truth,
                                     std::span<const Eigen::Vector3d> points) {
  std::vector<double> distances;
  distances.reserve(points.size());
  for (const ClosestPointResult& hit : truth.ClosestPointBatch(points)) {
    distances.push_back(hit.distance);
  }
  return distances;
}

ordered_json SummaryJson(const std::optional<DistanceSummary>& s) {
  if (!s) return nullptr;
  return ordered_json{{"count", s->count},
                      {"mean", s->mean},
                      {"median", s->median},
                      {"p90", s->p90},
                      {"max", s->max}};
}

// Runs one pipeline step, recording its time.
class StepTimer {
 public:
  explicit StepTimer(ReconReport& report) : report_(report) {}
  void Start(std::string step) {
    Stop();
    step_ = std::move(step);
    timer_ = Timer();
  }
  void Stop() {
    if (!step_.empty()) report_.times.push_back({step_, timer_.ElapsedSeconds()});
    step_.clear();
  }

 private:
  ReconReport& report_;
  std::string step_;
  Timer timer_;
};

}  // namespace

Status ReconOptions::Check() const {
  if (pose_source == PoseSource::kGpsExif && mode == ReconMode::kKnownPoses) {
    return InvalidArgumentError(
        "ReconOptions::mode = known-poses needs full poses, but pose_source = gps-exif gives "
        "positions only: use SfM mode with GPS");
  }
  if (exhaustive_max_images < 2) {
    return InvalidArgumentError(fmt::format("ReconOptions::exhaustive_max_images = {} must be >= 2",
                                            exhaustive_max_images));
  }
  if (max_image_size < 100) {
    return InvalidArgumentError(
        fmt::format("ReconOptions::max_image_size = {} must be >= 100 px", max_image_size));
  }
  if (max_num_features < 100) {
    return InvalidArgumentError(
        fmt::format("ReconOptions::max_num_features = {} must be >= 100", max_num_features));
  }
  if (!(min_registered_fraction > 0.0 && min_registered_fraction <= 1.0)) {
    return InvalidArgumentError(fmt::format(
        "ReconOptions::min_registered_fraction = {} must be in (0, 1]", min_registered_fraction));
  }
  if (camera) RETURN_IF_ERROR(camera->Validate());
  if (origin) RETURN_IF_ERROR(CheckGeodeticPoint(*origin, "ReconOptions::origin"));
  RETURN_IF_ERROR(pairs.Check());
  RETURN_IF_ERROR(guided.Check());
  RETURN_IF_ERROR(alignment.Check());
  RETURN_IF_ERROR(mesh.Check());
  ColmapRunnerOptions runner = colmap;
  if (runner.log_dir.empty()) runner.log_dir = "logs";
  return runner.Check();
}

DistanceSummary Summarize(std::vector<double> values) {
  DistanceSummary s;
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  s.count = static_cast<int>(values.size());
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / values.size();
  const auto quantile = [&](double q) {
    const double position = q * (values.size() - 1);
    const size_t low = static_cast<size_t>(std::floor(position));
    const size_t high = std::min(low + 1, values.size() - 1);
    return values[low] + (position - low) * (values[high] - values[low]);
  };
  s.median = quantile(0.5);
  s.p90 = quantile(0.9);
  s.max = values.back();
  return s;
}

std::pair<DistanceSummary, DistanceSummary> PoseErrors(const ColmapModel& model,
                                                       const ColmapModel& truth) {
  std::map<std::string, const ColmapImage*> truth_by_name;
  for (const auto& [id, image] : truth.images) truth_by_name[image.name] = &image;
  std::vector<double> center_errors, rotation_errors;
  for (const auto& [id, image] : model.images) {
    const auto it = truth_by_name.find(image.name);
    if (it == truth_by_name.end()) continue;
    center_errors.push_back(
        (CameraCenter(image.cam_from_world) - CameraCenter(it->second->cam_from_world)).norm());
    rotation_errors.push_back(
        image.cam_from_world.rotation.angularDistance(it->second->cam_from_world.rotation) * 180.0 /
        M_PI);
  }
  return {Summarize(std::move(center_errors)), Summarize(std::move(rotation_errors))};
}

StatusOr<ReconResult> Reconstruct(const ReconInput& input, const ReconOptions& options,
                                  const ProgressCallback& progress) {
  RETURN_IF_ERROR(options.Check());
  if (input.out_dir.empty()) return InvalidArgumentError("ReconInput::out_dir is empty");
  if (options.pose_source == PoseSource::kColmapModel && input.poses_model.empty()) {
    return InvalidArgumentError("pose source colmap-model needs a poses model (--poses)");
  }
  Timer total_timer;
  ReconResult result;
  ReconReport& report = result.report;
  report.mode = ReconModeName(options.mode);
  report.pose_source = PoseSourceName(options.pose_source);
  report.matching = MatchingModeName(options.matching);
  StepTimer step(report);

  // ---- 1. Inputs, all checked before anything is written.
  step.Start("inputs");
  ASSIGN_OR_RETURN(Inputs inputs, LoadInputs(input, options));
  std::optional<ColmapModel> truth;
  if (!input.truth_model.empty()) {
    ASSIGN_OR_RETURN(ColmapModel model, ReadColmapModel(input.truth_model));
    truth = std::move(model);
  }
  std::unique_ptr<RayCaster> truth_mesh;
  if (!input.truth_mesh.empty()) {
    ASSIGN_OR_RETURN(const TriangleMesh mesh, ReadMesh(input.truth_mesh));
    ASSIGN_OR_RETURN(truth_mesh, RayCaster::Build(mesh));
  }
  report.num_images = static_cast<int>(inputs.photos.size());
  report.origin = inputs.origin;
  const fs::path database = input.database.empty() ? input.out_dir / "database.db" : input.database;
  ASSIGN_OR_RETURN(ColmapDatabaseContents db_before, ReadColmapDatabase(database));
  std::set<std::string> photo_names;
  for (const Photo& photo : inputs.photos) photo_names.insert(photo.name);
  for (const ColmapDatabaseImage& image : db_before.images) {
    if (photo_names.count(image.name) == 0) {
      return InvalidArgumentError(fmt::format(
          "{}: holds photo {}, which is not in {}; a database belongs to one folder of photos "
          "(give the folder with all flights' photos, or a new --database)",
          database.string(), image.name, input.images_dir.string()));
    }
  }

  // ---- 2. Work folder: a failed run leaves earlier results untouched.
  std::error_code error;
  fs::create_directories(input.out_dir, error);
  if (error) {
    return FailedPreconditionError(fmt::format("cannot create the output folder {}: {}",
                                               input.out_dir.string(), error.message()));
  }
  const fs::path work = input.out_dir / "work-in-progress";
  RETURN_IF_ERROR(RemoveAll(work));
  fs::create_directories(work / "logs", error);
  ColmapRunnerOptions runner_options = options.colmap;
  runner_options.log_dir = work / "logs";
  ASSIGN_OR_RETURN(ColmapRunner colmap, ColmapRunner::Create(runner_options));
  const auto colmap_progress = [&](const Progress& p) { return !progress || progress(p); };
  const std::string threads = std::to_string(options.colmap.num_threads);

  // ---- 3. Features of the photos not yet in the database.
  step.Start("features");
  std::vector<std::string> new_photos;
  for (const Photo& photo : inputs.photos) {
    const ColmapDatabaseImage* in_db = db_before.FindImage(photo.name);
    if (in_db == nullptr || in_db->num_keypoints == 0) new_photos.push_back(photo.name);
  }
  report.num_new_images = static_cast<int>(new_photos.size());
  if (!new_photos.empty()) {
    RETURN_IF_ERROR(WriteLines(work / "new_images.txt", new_photos));
    const auto [model_name, params] = ColmapCameraArgs(inputs.camera);
    ColmapArgs args = {
        {"--database_path", database.string()},
        {"--image_path", input.images_dir.string()},
        {"--image_list_path", (work / "new_images.txt").string()},
        {"--ImageReader.camera_model", model_name},
        {"--ImageReader.single_camera", "1"},
        {"--SiftExtraction.use_gpu", "0"},
        {"--SiftExtraction.num_threads", threads},
        {"--SiftExtraction.max_image_size", std::to_string(options.max_image_size)},
        {"--SiftExtraction.max_num_features", std::to_string(options.max_num_features)}};
    if (!inputs.camera_from_exif) args.push_back({"--ImageReader.camera_params", params});
    for (const ColmapDatabaseCamera& camera : db_before.cameras) {
      const bool same = inputs.camera_from_exif ? camera.camera.model == inputs.camera.model &&
                                                      camera.camera.width == inputs.camera.width &&
                                                      camera.camera.height == inputs.camera.height
                                                : SameCamera(camera.camera, inputs.camera);
      if (same) {
        args.push_back({"--ImageReader.existing_camera_id", std::to_string(camera.camera_id)});
        break;
      }
    }
    RETURN_IF_ERROR(colmap.Run("feature_extractor", args, colmap_progress).status());
  }
  ASSIGN_OR_RETURN(ColmapDatabaseContents db, ReadColmapDatabase(database));
  Camera camera = inputs.camera;
  if (inputs.camera_from_exif) {
    const ColmapDatabaseImage* first = db.FindImage(inputs.photos.front().name);
    for (const ColmapDatabaseCamera& in_db : db.cameras) {
      if (first != nullptr && in_db.camera_id == first->camera_id) camera = in_db.camera;
    }
  }
  std::map<std::string, uint32_t> image_id_by_name;
  for (const ColmapDatabaseImage& image : db.images) image_id_by_name[image.name] = image.image_id;
  // A photo COLMAP finds no features in (sky, water, a blank wall: a real
  // drone takes them too) is reported and left out of the model.
  std::erase_if(inputs.photos, [&](const Photo& photo) {
    const ColmapDatabaseImage* in_db = db.FindImage(photo.name);
    if (in_db != nullptr && in_db->num_keypoints > 0) return false;
    LogWarning("recon: colmap feature_extractor found no features in {}; left out of the model",
               photo.path.string());
    report.featureless_photos.push_back(photo.name);
    return true;
  });
  if (inputs.photos.size() < 2) {
    return FailedPreconditionError(fmt::format(
        "colmap feature_extractor found features in {} of the {} photos in {}; a model needs two "
        "(see {})",
        inputs.photos.size(), report.num_images, input.images_dir.string(),
        (work / "logs").string()));
  }

  // ---- 4. Matching: only pairs not matched before.
  step.Start("matching");
  const int n = static_cast<int>(inputs.photos.size());
  report.num_exhaustive_pairs = n * (n - 1) / 2;
  bool all_have_priors = true;
  for (const Photo& photo : inputs.photos)
    all_have_priors &= photo.prior_cam_from_world.has_value();
  bool exhaustive = options.matching == MatchingMode::kExhaustive ||
                    (options.matching == MatchingMode::kAuto &&
                     (n <= options.exhaustive_max_images || !all_have_priors));
  if (options.matching == MatchingMode::kPairs && !all_have_priors) {
    return InvalidArgumentError(
        "matching = pairs needs a prior pose for every photo; these photos lack one (no pose in "
        "the model, or no DJI gimbal angles in EXIF): use exhaustive or auto matching");
  }
  report.matching_used = exhaustive ? "exhaustive" : "pairs";
  std::vector<std::pair<int, int>> pairs;
  if (exhaustive) {
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) pairs.emplace_back(i, j);
    }
  } else {
    std::vector<PairView> views;
    for (const Photo& photo : inputs.photos) {
      views.push_back({.camera = camera, .cam_from_world = *photo.prior_cam_from_world});
    }
    ASSIGN_OR_RETURN(pairs, SelectImagePairs(views, options.pairs));
  }
  report.num_pairs_selected = static_cast<int>(pairs.size());
  std::vector<std::pair<std::string, std::string>> new_pairs;
  for (const auto& [i, j] : pairs) {
    const uint32_t a = image_id_by_name.at(inputs.photos[i].name);
    const uint32_t b = image_id_by_name.at(inputs.photos[j].name);
    if (db.matched_pairs.count({std::min(a, b), std::max(a, b)}) != 0) continue;
    new_pairs.emplace_back(inputs.photos[i].name, inputs.photos[j].name);
  }
  report.num_pairs_matched = static_cast<int>(new_pairs.size());
  const bool guided = options.guided_matching && options.mode == ReconMode::kKnownPoses &&
                      options.pose_source == PoseSource::kColmapModel;
  report.matcher = guided ? "guided" : "colmap";
  if (!new_pairs.empty()) {
    // Guided: our matches, verified by COLMAP ("raw"); else COLMAP matches
    // and verifies the listed pairs ("pairs").
    const fs::path list = work / (guided ? "matches.txt" : "pairs.txt");
    if (guided) {
      ASSIGN_OR_RETURN(report.num_guided_matches, MatchGuidedPairs(new_pairs, inputs, db, camera,
                                                                   database, options.guided, list));
    } else {
      RETURN_IF_ERROR(WriteImagePairs(new_pairs, list));
    }
    RETURN_IF_ERROR(colmap
                        .Run("matches_importer",
                             {{"--database_path", database.string()},
                              {"--match_list_path", list.string()},
                              {"--match_type", guided ? "raw" : "pairs"},
                              {"--SiftMatching.use_gpu", "0"},
                              {"--SiftMatching.num_threads", threads}},
                             colmap_progress)
                        .status());
  }
  ASSIGN_OR_RETURN(db, ReadColmapDatabase(database));
  report.num_verified_pairs = static_cast<int>(db.verified_pairs.size());

  // ---- 5. Poses and points.
  ColmapModel model;
  if (options.mode == ReconMode::kKnownPoses) {
    step.Start("triangulation");
    // The known poses under the database's image and camera ids (they are
    // not in file order), with no points: point_triangulator fills them in.
    ColmapModel known;
    std::set<uint32_t> camera_ids;
    for (const Photo& photo : inputs.photos) {
      const ColmapDatabaseImage* in_db = db.FindImage(photo.name);
      camera_ids.insert(in_db->camera_id);
      RETURN_IF_ERROR(known.AddImage({.image_id = in_db->image_id,
                                      .name = photo.name,
                                      .camera_id = in_db->camera_id,
                                      .cam_from_world = *photo.prior_cam_from_world}));
    }
    for (const ColmapDatabaseCamera& camera : db.cameras) {
      if (camera_ids.count(camera.camera_id) != 0) {
        RETURN_IF_ERROR(known.AddCamera(camera.camera_id, camera.camera));
      }
    }
    const fs::path known_dir = work / "known_poses";
    const fs::path triangulated_dir = work / "triangulated";
    fs::create_directories(known_dir, error);
    fs::create_directories(triangulated_dir, error);
    RETURN_IF_ERROR(WriteColmapModel(known, known_dir, ColmapFormat::kText));
    RETURN_IF_ERROR(colmap
                        .Run("point_triangulator",
                             {{"--database_path", database.string()},
                              {"--image_path", input.images_dir.string()},
                              {"--input_path", known_dir.string()},
                              {"--output_path", triangulated_dir.string()},
                              {"--Mapper.num_threads", threads},
                              {"--Mapper.ba_refine_focal_length", "0"},
                              {"--Mapper.ba_refine_principal_point", "0"},
                              {"--Mapper.ba_refine_extra_params", "0"}},
                             colmap_progress)
                        .status());
    ASSIGN_OR_RETURN(model, ReadColmapModel(triangulated_dir));
  } else {
    step.Start("mapping");
    const fs::path mapper_dir = work / "mapper";
    fs::create_directories(mapper_dir, error);

    const StatusOr<ColmapRun> mapper_run =
        colmap.Run("mapper",
                   {{"--database_path", database.string()},
                    {"--image_path", input.images_dir.string()},
                    {"--output_path", mapper_dir.string()},
                    {"--Mapper.num_threads", threads},
                    // COLMAP drops models of under 10 photos by default; a
                    // small flight is still a model.
                    {"--Mapper.min_model_size", "3"},
                    {"--Mapper.ba_refine_focal_length", options.refine_focal_length ? "1" : "0"},
                    {"--Mapper.ba_refine_extra_params", options.refine_distortion ? "1" : "0"},
                    {"--Mapper.ba_refine_principal_point", "0"}},
                   colmap_progress);
    // The mapper exits 1 when it cannot start a model: an outcome of the
    // photos (too little overlap or texture), not a broken COLMAP.
    if (!mapper_run.ok() && mapper_run.status().code() == StatusCode::kUnavailable &&
        mapper_run.status().message().find("failed to create sparse model") != std::string::npos) {
      return FailedPreconditionError(fmt::format(
          "colmap mapper registered no images: the photos overlap too little or lack texture "
          "({} of {} matched pairs verified); {}",
          db.verified_pairs.size(), db.matched_pairs.size(), mapper_run.status().message()));
    }
    if (!mapper_run.ok()) return mapper_run.status();
    ASSIGN_OR_RETURN(MapperModel mapped, LargestMapperModel(mapper_dir, mapper_run->log_path));
    model = std::move(mapped.model);

    step.Start("alignment");
    std::map<std::string, Eigen::Vector3d> reference;
    for (const Photo& photo : inputs.photos) {
      if (photo.reference_center) reference[photo.name] = *photo.reference_center;
    }
    std::vector<Eigen::Vector3d> source, target;
    std::vector<std::string> reference_lines;
    for (const auto& [id, image] : model.images) {
      const auto it = reference.find(image.name);
      if (it == reference.end()) continue;
      source.push_back(CameraCenter(image.cam_from_world));
      target.push_back(it->second);
      reference_lines.push_back(fmt::format("{} {:.17g} {:.17g} {:.17g}", image.name,
                                            it->second.x(), it->second.y(), it->second.z()));
    }
    StatusOr<SimilarityEstimate> estimate =
        EstimateSimilarityRansac(source, target, options.alignment);
    if (!estimate.ok()) {
      return FailedPreconditionError(fmt::format(
          "cannot georeference the SfM model ({} registered photos with a known position): {}",
          source.size(), estimate.status().message()));
    }
    TransformModel(estimate->world_from_model, model);
    report.alignment = *estimate;

    if (options.compare_model_aligner) {
      step.Start("model_aligner");
      const fs::path aligned_dir = work / "model_aligner";
      fs::create_directories(aligned_dir, error);
      RETURN_IF_ERROR(WriteLines(work / "reference_positions.txt", reference_lines));
      const StatusOr<ColmapRun> aligned =
          colmap.Run("model_aligner",
                     {{"--input_path", mapped.dir.string()},
                      {"--output_path", aligned_dir.string()},
                      {"--ref_images_path", (work / "reference_positions.txt").string()},
                      {"--ref_is_gps", "0"},
                      {"--alignment_type", "custom"},
                      {"--robust_alignment", "1"},
                      {"--robust_alignment_max_error",
                       fmt::format("{}", options.alignment.inlier_threshold_m)}},
                     colmap_progress);
      if (aligned.ok() && IsColmapModelDir(aligned_dir)) {
        ASSIGN_OR_RETURN(const ColmapModel theirs, ReadColmapModel(aligned_dir));
        report.model_aligner_difference_m = PoseErrors(model, theirs).first;
      } else {
        LogWarning("colmap model_aligner gave no model to compare with: {}",
                   aligned.ok() ? "no output" : aligned.status().message());
      }
    }
  }
  report.num_registered = static_cast<int>(model.images.size());
  report.num_points = static_cast<int>(model.points3d.size());
  report.mean_track_length = model.MeanTrackLength();
  report.mean_reprojection_error_px = model.MeanReprojectionError();
  if (report.num_registered <
      options.min_registered_fraction * (report.num_images - report.featureless_photos.size())) {
    return FailedPreconditionError(fmt::format(
        "too few photos registered: {} of {} (at least {:.0f} % needed); the photos overlap too "
        "little or lack texture; COLMAP's logs are in {}",
        report.num_registered, report.num_images, 100 * options.min_registered_fraction,
        (work / "logs").string()));
  }
  if (report.num_points == 0) {
    return FailedPreconditionError(
        fmt::format("COLMAP triangulated no points from {} registered photos; logs in {}",
                    report.num_registered, (work / "logs").string()));
  }
  if (truth) {
    const auto [centers, rotations] = PoseErrors(model, *truth);
    report.camera_center_error_m = centers;
    report.camera_rotation_error_deg = rotations;
  }

  // ---- 6. Preview mesh and known free space.
  step.Start("preview_mesh");
  ASSIGN_OR_RETURN(result.preview,
                   BuildPreviewMesh(PreviewMeshInputFromModel(model), options.mesh, progress));
  report.mesh_vertices = static_cast<int>(result.preview.mesh.positions.size());
  report.mesh_triangles = static_cast<int>(result.preview.mesh.triangles.size());
  report.num_tetrahedra = result.preview.num_tetrahedra;
  report.num_free_tetrahedra = result.preview.num_free_tetrahedra;
  report.free_volume_m3 = result.preview.free_space.FreeVolumeM3();
  if (truth_mesh) {
    std::vector<Eigen::Vector3d> points;
    for (const auto& [id, point] : model.points3d) points.push_back(point.xyz);
    report.points_to_truth_m = Summarize(ClosestDistances(*truth_mesh, points));
    if (!result.preview.mesh.triangles.empty()) {
      std::vector<Eigen::Vector3d> samples;
      for (const SurfaceSample& sample :
           SampleSurface(result.preview.mesh, SurfaceSamplingOptions{.count = 20000})) {
        samples.push_back(sample.position);
      }
      report.mesh_to_truth_m = Summarize(ClosestDistances(*truth_mesh, samples));
    }
  }

  // ---- 7. Results into place.
  step.Start("write");
  const fs::path sparse_new = work / "sparse";
  fs::create_directories(sparse_new, error);
  RETURN_IF_ERROR(WriteColmapModel(model, sparse_new, ColmapFormat::kText));
  RETURN_IF_ERROR(WritePly(result.preview.mesh, work / "preview_mesh.ply"));
  RETURN_IF_ERROR(WriteFreeSpace(result.preview.free_space, work / "free_space.ply"));
  RETURN_IF_ERROR(Replace(sparse_new, input.out_dir / "sparse"));
  RETURN_IF_ERROR(Replace(work / "preview_mesh.ply", input.out_dir / "preview_mesh.ply"));
  RETURN_IF_ERROR(Replace(work / "free_space.ply", input.out_dir / "free_space.ply"));
  step.Stop();
  report.total_seconds = total_timer.ElapsedSeconds();
  RETURN_IF_ERROR(WriteFileAtomically(input.out_dir / "report.json", ReconReportJson(report)));
  RETURN_IF_ERROR(Replace(work, input.out_dir / "work"));
  result.model = std::move(model);
  return result;
}

std::string ReconReportJson(const ReconReport& report) {
  ordered_json json;
  json["format"] = "scanplan-recon-report";
  json["version"] = 1;
  json["mode"] = report.mode;
  json["pose_source"] = report.pose_source;
  json["matching"] = report.matching;
  json["matching_used"] = report.matching_used;
  json["matcher"] = report.matcher;
  if (report.matcher == "guided") json["guided_matches"] = report.num_guided_matches;
  json["images"] = {{"total", report.num_images},
                    {"new", report.num_new_images},
                    {"registered", report.num_registered},
                    {"featureless", report.featureless_photos}};
  json["pairs"] = {{"selected", report.num_pairs_selected},
                   {"matched_now", report.num_pairs_matched},
                   {"exhaustive", report.num_exhaustive_pairs},
                   {"verified", report.num_verified_pairs}};
  json["points"] = {{"count", report.num_points},
                    {"mean_track_length", report.mean_track_length},
                    {"mean_reprojection_error_px", report.mean_reprojection_error_px}};
  if (report.alignment) {
    const Sim3d& t = report.alignment->world_from_model;
    json["alignment"] = {
        {"scale", t.scale},
        {"rotation_wxyz", {t.rotation.w(), t.rotation.x(), t.rotation.y(), t.rotation.z()}},
        {"translation", {t.translation.x(), t.translation.y(), t.translation.z()}},
        {"inliers", report.alignment->num_inliers},
        {"rmse_m", report.alignment->rmse_m},
        {"max_error_m", report.alignment->max_error_m}};
  }
  if (report.origin) {
    json["origin"] = {{"latitude_deg", report.origin->latitude_deg},
                      {"longitude_deg", report.origin->longitude_deg},
                      {"height_m", report.origin->height_m}};
  }
  json["model_aligner_difference_m"] = SummaryJson(report.model_aligner_difference_m);
  json["camera_center_error_m"] = SummaryJson(report.camera_center_error_m);
  json["camera_rotation_error_deg"] = SummaryJson(report.camera_rotation_error_deg);
  json["points_to_truth_m"] = SummaryJson(report.points_to_truth_m);
  json["mesh_to_truth_m"] = SummaryJson(report.mesh_to_truth_m);
  json["preview_mesh"] = {{"vertices", report.mesh_vertices},
                          {"triangles", report.mesh_triangles},
                          {"tetrahedra", report.num_tetrahedra},
                          {"free_tetrahedra", report.num_free_tetrahedra},
                          {"free_volume_m3", report.free_volume_m3}};
  ordered_json times = ordered_json::object();
  for (const ReconStepTime& t : report.times) times[t.step] = t.seconds;
  json["seconds"] = times;
  json["total_seconds"] = report.total_seconds;
  return JsonText(json, 2) + "\n";
}

}  // namespace scanplan
