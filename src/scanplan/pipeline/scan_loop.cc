#include "scanplan/pipeline/scan_loop.h"

#include <fmt/format.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <system_error>

#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/file_util.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/io/mission.h"
#include "scanplan/mission/view_mission.h"
#include "scanplan/recon/reconstruct.h"
#include "scanplan/sim/fly.h"
#include "scanplan/sim/renderer.h"
#include "scanplan/util/log.h"
#include "scanplan/util/timer.h"
#include "scanplan/viewpoints/plan_views.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr std::string_view kScanFormat = "scanplan-scan";

fs::path IterationDir(const fs::path& work, int iteration) {
  return work / fmt::format("iter_{:02d}", iteration);
}

// What a work folder was started with: a folder is resumed only with the
// same (max_iterations may grow).
ordered_json Fingerprint(const ScanOptions& options) {
  std::error_code error;
  const uintmax_t scene_bytes = fs::file_size(options.scene, error);
  ordered_json roi = ordered_json::array();
  for (const Eigen::Vector2d& v : options.roi.vertices) roi.push_back({v.x(), v.y()});
  return ordered_json{
      {"format", kScanFormat},
      {"version", 1},
      {"scene", fs::absolute(options.scene).lexically_normal().string()},
      {"scene_bytes", error ? 0 : scene_bytes},
      {"roi", roi},
      {"home", Vec3Json(options.home)},
      {"camera", CameraToJson(options.camera)},
      {"survey",
       {{"altitude_m", options.survey.altitude_m ? ordered_json(*options.survey.altitude_m)
                                                 : ordered_json(nullptr)},
        {"gsd_m_per_px", options.survey.gsd_m_per_px ? ordered_json(*options.survey.gsd_m_per_px)
                                                     : ordered_json(nullptr)},
        {"front_overlap", options.survey.front_overlap},
        {"side_overlap", options.survey.side_overlap}}},
      {"target_gsd_m_per_px", options.target_gsd_m_per_px},
      {"clearance_m", options.clearance_m},
      {"method", options.method},
      {"max_flight_time_s", options.max_flight_time_s},
      {"seed", options.seed},
  };
}

Status CheckOrWriteFingerprint(const ScanOptions& options, const fs::path& work) {
  const fs::path path = work / "scan.json";
  const ordered_json mine = Fingerprint(options);
  if (fs::exists(path)) {
    ASSIGN_OR_RETURN(const std::string text, ReadTextFile(path, "scan state"));
    ordered_json theirs;
    try {
      theirs = ordered_json::parse(text);
    } catch (const ordered_json::parse_error& e) {
      return DataLossError(fmt::format("{}: not valid JSON: {}", path.string(), e.what()));
    }
    for (const auto& [key, value] : mine.items()) {
      if (!theirs.contains(key) || theirs.at(key) != value) {
        return FailedPreconditionError(fmt::format(
            "{}: this work folder was started with {} = {}, not {}; refusing to mix two scans "
            "(use another --out, or the same options)",
            path.string(), key, theirs.contains(key) ? theirs.at(key).dump() : "nothing",
            value.dump()));
      }
    }
    return OkStatus();
  }
  return WriteFileAtomically(path, mine.dump(2) + "\n");
}

// Copies the flight's photos into the shared photo folder (skipping those
// already there: a resumed copy).
Status CollectPhotos(const fs::path& flight_dir, const ColmapModel& flight_poses,
                     const fs::path& photos_dir) {
  std::error_code error;
  fs::create_directories(photos_dir, error);
  if (error) {
    return InternalError(
        fmt::format("{}: cannot create: {}", photos_dir.string(), error.message()));
  }
  for (const auto& [id, image] : flight_poses.images) {
    const fs::path to = photos_dir / image.name;
    if (fs::exists(to)) continue;
    const fs::path tmp = photos_dir / (image.name + ".part");
    fs::copy_file(flight_dir / "images" / image.name, tmp, fs::copy_options::overwrite_existing,
                  error);
    if (!error) fs::rename(tmp, to, error);
    if (error) {
      return InternalError(fmt::format("copying {} to {}: {}",
                                       (flight_dir / "images" / image.name).string(), to.string(),
                                       error.message()));
    }
  }
  return OkStatus();
}

// Appends `flight`'s images (with their cameras) to `all`, renumbered.
Status AppendPoses(const ColmapModel& flight, ColmapModel& all) {
  for (const auto& [camera_id, camera] : flight.cameras) {
    uint32_t id = 0;
    for (const auto& [existing_id, existing] : all.cameras) {
      if (existing.model == camera.model && existing.width == camera.width &&
          existing.height == camera.height && existing.params == camera.params) {
        id = existing_id;
      }
    }
    if (id == 0) {
      id = static_cast<uint32_t>(all.cameras.size() + 1);
      RETURN_IF_ERROR(all.AddCamera(id, camera));
    }
    for (const auto& [image_id, image] : flight.images) {
      if (image.camera_id != camera_id) continue;
      ColmapImage copy = image;
      copy.image_id = static_cast<uint32_t>(all.images.size() + 1);
      copy.camera_id = id;
      copy.points2d.clear();
      RETURN_IF_ERROR(all.AddImage(std::move(copy)));
    }
  }
  return OkStatus();
}

// The flight region: the ROI's bounding rectangle grown to hold home, plus a
// margin for legs around the scene's edge.
Polygon2d FlightRoi(const Polygon2d& roi, const Eigen::Vector3d& home, double margin_m) {
  Eigen::AlignedBox2d box;
  for (const Eigen::Vector2d& v : roi.vertices) box.extend(v);
  box.extend(home.head<2>());
  return Polygon2d::Rectangle(box.min().x() - margin_m, box.min().y() - margin_m,
                              box.max().x() + margin_m, box.max().y() + margin_m);
}

}  // namespace

Status ScanOptions::Check() const {
  if (scene.empty()) return InvalidArgumentError("ScanOptions::scene is empty: name a scene mesh");
  RETURN_IF_ERROR(camera.Validate().WithContext("ScanOptions::camera"));
  RETURN_IF_ERROR(survey.Check());
  if (!(target_gsd_m_per_px > 0.0)) {
    return InvalidArgumentError(
        fmt::format("ScanOptions::target_gsd_m_per_px = {} must be > 0 (metres per pixel)",
                    target_gsd_m_per_px));
  }
  if (!(clearance_m > 0.0)) {
    return InvalidArgumentError(
        fmt::format("ScanOptions::clearance_m = {} must be > 0 (metres)", clearance_m));
  }
  if (max_iterations < 0 || max_iterations > 100) {
    return InvalidArgumentError(
        fmt::format("ScanOptions::max_iterations = {} must be in [0, 100]", max_iterations));
  }
  if (method != "default" && method != "thesis") {
    return InvalidArgumentError(
        fmt::format("ScanOptions::method = \"{}\" must be \"default\" or \"thesis\"", method));
  }
  if (!(max_flight_time_s > 0.0)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::max_flight_time_s = {} must be > 0 (seconds)", max_flight_time_s));
  }
  return OkStatus();
}

StatusOr<ScanResult> RunScan(const ScanOptions& options, const fs::path& work) {
  RETURN_IF_ERROR(options.Check());
  ASSIGN_OR_RETURN(TriangleMesh scene_mesh, ReadMesh(options.scene));
  std::error_code error;
  fs::create_directories(work, error);
  if (error)
    return InternalError(fmt::format("{}: cannot create: {}", work.string(), error.message()));
  RETURN_IF_ERROR(CheckOrWriteFingerprint(options, work));
  ASSIGN_OR_RETURN(const std::unique_ptr<Renderer> renderer,
                   Renderer::Create(std::move(scene_mesh), RenderOptions{}));
  const bool thesis = options.method == "thesis";
  // The drone takes off from home and climbs to a hover above it: plans and
  // flights start there.
  const Eigen::Vector3d hover = options.home + Eigen::Vector3d(0, 0, options.clearance_m + 1.0);
  const fs::path photos = work / "photos";

  ScanResult result;
  ColmapModel all_poses;
  Timer timer;
  auto step = [&](int iteration, const char* name, bool resumed) {
    result.times.push_back({.iteration = iteration,
                            .step = name,
                            .seconds = resumed ? 0.0 : timer.ElapsedSeconds(),
                            .resumed = resumed});
    timer.Restart();
  };
  result.stopped = "max iterations";
  for (int it = 0; it <= options.max_iterations; ++it) {
    const fs::path dir = IterationDir(work, it);
    const fs::path mission_path = dir / "mission.json";
    timer.Restart();
    // ---- The mission: the survey, or views on the last model and the flight through them.
    if (it == 0) {
      const bool done = fs::exists(mission_path);
      if (!done) {
        ASSIGN_OR_RETURN(Mission survey,
                         PlanSurvey(options.roi, options.camera, hover, options.survey));
        RETURN_IF_ERROR(WriteMission(survey, mission_path));
      }
      step(it, "survey", done);
    } else {
      const fs::path previous = IterationDir(work, it - 1) / "recon";
      const fs::path views_path = dir / "views.json";
      bool done = fs::exists(views_path);
      if (!done) {
        ASSIGN_OR_RETURN(auto preview,
                         ReadMeshOrPointCloud(previous / "preview_mesh.ply",
                                              MeshReadOptions{.skip_textures = true}));
        ASSIGN_OR_RETURN(const ColmapModel model, ReadColmapModel(previous / "sparse"));
        std::vector<ObservingCamera> observed;
        for (const auto& [id, image] : model.images) {
          observed.push_back({.camera = *model.FindCamera(image.camera_id),
                              .cam_from_world = image.cam_from_world});
        }
        PlanViewsOptions view_options{
            .target_gsd_m_per_px = options.target_gsd_m_per_px,
            .roi = options.roi,
            .home = hover,
            .cones = {.clearance_m = options.clearance_m},
            .selection = {
                .method = thesis ? ViewSelectionMethod::kThesis : ViewSelectionMethod::kCoverage,
                .seed = options.seed + static_cast<uint64_t>(it)}};
        ASSIGN_OR_RETURN(PlanViewsResult views,
                         PlanViews(preview, observed, options.camera, view_options));
        RETURN_IF_ERROR(WriteViewPlan(views.plan, views_path));
      }
      step(it, "views", done);
      ASSIGN_OR_RETURN(const ViewPlan plan, ReadViewPlan(views_path));
      if (plan.views.empty()) {
        result.stopped = "no views";
        break;
      }
      done = fs::exists(mission_path);
      if (!done) {
        ASSIGN_OR_RETURN(
            const TriangleMesh preview,
            ReadMesh(previous / "preview_mesh.ply", MeshReadOptions{.skip_textures = true}));
        ASSIGN_OR_RETURN(const std::unique_ptr<RayCaster> caster, RayCaster::Build(preview));
        ViewMissionOptions mission_options;
        mission_options.method = thesis ? FlightPlanMethod::kThesis : FlightPlanMethod::kDefault;
        mission_options.zone.clearance_m = options.clearance_m;
        mission_options.region =
            FlightRegion{.roi = FlightRoi(options.roi, hover, 2.0 * options.clearance_m + 5.0),
                         // Planning knows only the preview, not the ground truth.
                         .z_min_m = std::min(preview.BoundingBox().min().z(), options.home.z()),
                         .z_max_m = 120.0};
        mission_options.tour.seed = options.seed;
        mission_options.tour.time_limit_s = 10.0;  // a cap: the round limit decides
        mission_options.max_flight_time_s = options.max_flight_time_s;
        ASSIGN_OR_RETURN(ViewMissionResult planned,
                         PlanViewMission(*caster, plan, hover, mission_options));
        RETURN_IF_ERROR(WriteMission(planned.mission, mission_path));
      }
      step(it, "plan", done);
    }

    // ---- Fly it in the simulator against the ground truth.
    ASSIGN_OR_RETURN(const Mission mission, ReadMission(mission_path));
    const fs::path flight_dir = dir / "flight";
    bool done = fs::exists(flight_dir / "sparse") && fs::exists(flight_dir / "flight_report.json");
    if (!done) {
      FlyOptions fly_options;
      fly_options.check = FlightCheckOptions{.drone_radius_m = 0.5, .margin_m = 0.5};
      fly_options.name_prefix = fmt::format("i{:02d}_", it);
      fly_options.scene_name = options.scene.string();
      fly_options.mission_name = mission_path.string();
      ASSIGN_OR_RETURN(const FlyResult flown,
                       FlyMission(mission, *renderer, flight_dir, fly_options));
      RETURN_IF_ERROR(FlightViolationError(flown.check, flight_dir / "flight_report.json"));
    }
    step(it, "fly", done);
    ASSIGN_OR_RETURN(const ColmapModel flight_poses, ReadColmapModel(flight_dir / "sparse"));
    RETURN_IF_ERROR(CollectPhotos(flight_dir, flight_poses, photos));
    RETURN_IF_ERROR(AppendPoses(flight_poses, all_poses));
    result.photos = static_cast<int>(all_poses.images.size());

    // ---- Reconstruct every photo so far.
    const fs::path poses_dir = dir / "poses";
    const fs::path recon_dir = dir / "recon";
    done = fs::exists(recon_dir / "report.json");
    if (!done) {
      RETURN_IF_ERROR(WriteColmapModel(all_poses, poses_dir, ColmapFormat::kText));
      const ReconInput input{.images_dir = photos,
                             .poses_model = poses_dir,
                             .database = work / "database.db",
                             .out_dir = recon_dir,
                             .truth_mesh = options.scene};
      ASSIGN_OR_RETURN(const ReconResult recon, Reconstruct(input, ReconOptions{}));
      LogInfo("scan: iteration {}: {} photos, {} points", it, all_poses.images.size(),
              recon.model.points3d.size());
    }
    step(it, "recon", done);
    result.iterations = it;
  }

  ordered_json times = ordered_json::array();
  for (const ScanStepTime& t : result.times) {
    times.push_back({{"iteration", t.iteration},
                     {"step", t.step},
                     {"seconds", t.seconds},
                     {"resumed", t.resumed}});
  }
  const ordered_json report = {{"format", "scanplan-scan-report"}, {"version", 1},
                               {"iterations", result.iterations},  {"photos", result.photos},
                               {"stopped", result.stopped},        {"times", times}};
  RETURN_IF_ERROR(WriteFileAtomically(work / "report.json", report.dump(2) + "\n"));
  return result;
}

}  // namespace scanplan
