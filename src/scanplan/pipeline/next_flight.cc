#include "scanplan/pipeline/next_flight.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <system_error>
#include <tuple>

#include "scanplan/flight/flight_zone.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/geometry/transform.h"
#include "scanplan/io/image_io.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/io/mission.h"
#include "scanplan/mission/view_mission.h"
#include "scanplan/pipeline/planning_space.h"
#include "scanplan/util/file_util.h"
#include "scanplan/util/folder_lock.h"
#include "scanplan/util/log.h"
#include "scanplan/util/timer.h"
#include "scanplan/viewpoints/plan_views.h"
#include "scanplan/viewpoints/view_plan.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

// The photo the flight started with: the earliest taken (EXIF
// DateTimeOriginal sorts as text), then by name; its metadata.
StatusOr<std::pair<fs::path, ExifData>> FirstPhoto(const std::vector<fs::path>& photos) {
  std::optional<std::tuple<std::string, std::string, fs::path, ExifData>> first;
  for (const fs::path& photo : photos) {
    StatusOr<ExifData> exif = ReadExif(photo);
    if (!exif.ok()) continue;  // Reconstruct names a photo without EXIF
    const std::string time =
        exif->datetime_original.empty() ? std::string("~") : exif->datetime_original;
    const std::string name = photo.filename().string();
    if (!first || std::tie(time, name) < std::tie(std::get<0>(*first), std::get<1>(*first))) {
      first = std::make_tuple(time, name, photo, *exif);
    }
  }
  if (!first || !std::get<3>(*first).has_gps()) {
    return InvalidArgumentError(
        "no photo has a GPS position in its EXIF: the take-off point is not known (give --home "
        "LAT,LON)");
  }
  return std::make_pair(std::get<2>(*first), std::get<3>(*first));
}

// The ENU height of the model's surface below (x, y): the preview mesh hit
// from above; nullopt where nothing is below.
std::optional<double> GroundBelow(const RayCaster& caster, double top, const Eigen::Vector2d& xy) {
  const RayHit hit =
      caster.Intersect(Eigen::Vector3d(xy.x(), xy.y(), top), -Eigen::Vector3d::UnitZ());
  if (!hit.hit) return std::nullopt;
  return top - hit.distance;
}

Status ReplaceFolder(const fs::path& dir) {
  std::error_code error;
  fs::remove_all(dir, error);
  if (!error) fs::create_directories(dir, error);
  if (error)
    return InternalError(fmt::format("{}: cannot replace: {}", dir.string(), error.message()));
  return OkStatus();
}

// What the reconstruction of `o`'s photos runs with: structure from motion,
// georeferenced on the photos' GPS.
ReconOptions NextReconOptions(const NextFlightOptions& o) {
  ReconOptions recon{.pose_source = PoseSource::kGpsExif,
                     .mode = ReconMode::kSfm,
                     .max_image_size = o.max_image_size,
                     .max_num_features = o.max_num_features,
                     // EXIF intrinsics come without distortion: the mapper finds it.
                     .refine_distortion = true,
                     .gps_altitude_reference = o.altitude_reference};
  // Consumer GPS is good to a few metres.
  recon.alignment.inlier_threshold_m = 5.0;
  recon.colmap.num_threads = o.colmap_threads;
  return recon;
}

}  // namespace

Status NextFlightOptions::Check() const {
  if (photos_dir.empty()) return InvalidArgumentError("NextFlightOptions::photos_dir is empty");
  if (out_dir.empty()) return InvalidArgumentError("NextFlightOptions::out_dir is empty");
  if (!(target_gsd_m_per_px > 0.0) || !std::isfinite(target_gsd_m_per_px)) {
    return InvalidArgumentError(
        fmt::format("NextFlightOptions::target_gsd_m_per_px = {} must be > 0 (metres per pixel)",
                    target_gsd_m_per_px));
  }
  if (!(clearance_m > 0.0) || !std::isfinite(clearance_m)) {
    return InvalidArgumentError(
        fmt::format("NextFlightOptions::clearance_m = {} must be > 0 (metres)", clearance_m));
  }
  if (!(max_flight_time_s > 0.0) || !std::isfinite(max_flight_time_s)) {
    return InvalidArgumentError(fmt::format(
        "NextFlightOptions::max_flight_time_s = {} must be > 0 (seconds)", max_flight_time_s));
  }
  if (home_lat_lon &&
      !(std::abs(home_lat_lon->first) <= 90.0 && std::abs(home_lat_lon->second) <= 180.0)) {
    return InvalidArgumentError(fmt::format(
        "NextFlightOptions::home_lat_lon = ({}, {}) must be a latitude in [-90, 90] and a "
        "longitude in [-180, 180] degrees",
        home_lat_lon->first, home_lat_lon->second));
  }
  if (formats.empty()) return InvalidArgumentError("NextFlightOptions::formats is empty");
  if (roi) RETURN_IF_ERROR(ValidateRoi(*roi).WithContext("NextFlightOptions::roi"));
  RETURN_IF_ERROR(free_space.Check().WithContext("NextFlightOptions::free_space"));
  RETURN_IF_ERROR(NextReconOptions(*this).Check());
  return OkStatus();
}

StatusOr<NextFlightResult> PlanNextFlight(const NextFlightOptions& o,
                                          const ProgressCallback& progress) {
  RETURN_IF_ERROR(o.Check());
  NextFlightResult result;
  Timer timer;
  auto mark = [&](const char* step) {
    result.seconds.emplace_back(step, timer.ElapsedSeconds());
    timer.Restart();
  };
  ASSIGN_OR_RETURN(const std::vector<fs::path> photos, ListImageFiles(o.photos_dir));
  result.photos = static_cast<int>(photos.size());
  if (photos.size() < 2) {
    return InvalidArgumentError(fmt::format(
        "{}: holds {} photo{}; a model needs at least two overlapping photos of the site",
        o.photos_dir.string(), photos.size(), photos.size() == 1 ? "" : "s"));
  }
  ASSIGN_OR_RETURN(const auto first, FirstPhoto(photos));

  // ---- Recon: structure from motion, georeferenced on the photos' GPS.
  const ReconOptions recon = NextReconOptions(o);
  std::error_code error;
  fs::create_directories(o.out_dir, error);
  if (error) {
    return InternalError(fmt::format("{}: cannot create: {}", o.out_dir.string(), error.message()));
  }
  ASSIGN_OR_RETURN(const FolderLock lock, FolderLock::Acquire(o.out_dir));  // as RunScan
  ASSIGN_OR_RETURN(const ReconResult model,
                   Reconstruct(ReconInput{.images_dir = o.photos_dir,
                                          .database = o.out_dir / "database.db",
                                          .out_dir = o.out_dir / "recon"},
                               recon, progress));
  result.recon = model.report;
  mark("recon");
  if (!model.report.origin)
    return InternalError("recon gave no origin from the photos' GPS (a bug)");
  ASSIGN_OR_RETURN(const EnuFrame frame, EnuFrame::Create(*model.report.origin));
  ASSIGN_OR_RETURN(TriangleMesh preview, ReadMesh(o.out_dir / "recon" / "preview_mesh.ply",
                                                  MeshReadOptions{.skip_textures = true}));
  ASSIGN_OR_RETURN(const std::unique_ptr<RayCaster> surface, RayCaster::Build(preview));
  const double top = preview.BoundingBox().max().z() + 100.0;

  // ---- Where the flights start: the take-off point.
  const ExifData& exif = first.second;
  std::optional<double> takeoff_h;  // ellipsoidal
  if (exif.altitude_m && exif.relative_altitude_m) {
    ASSIGN_OR_RETURN(const double h,
                     EllipsoidalGpsAltitudeM(exif, o.altitude_reference, first.first.string()));
    takeoff_h = h - *exif.relative_altitude_m;
  }
  const double lat = o.home_lat_lon ? o.home_lat_lon->first : *exif.latitude_deg;
  const double lon = o.home_lat_lon ? o.home_lat_lon->second : *exif.longitude_deg;
  Eigen::Vector3d home = frame.EnuFromGeodetic(
      {.latitude_deg = lat, .longitude_deg = lon, .height_m = model.report.origin->height_m});
  const std::optional<double> ground = GroundBelow(*surface, top, home.head<2>());
  if (takeoff_h) {
    home.z() =
        frame.EnuFromGeodetic({.latitude_deg = lat, .longitude_deg = lon, .height_m = *takeoff_h})
            .z();
    result.home_from = fmt::format("{}'s GPS height minus DJI's RelativeAltitude ({:.1f} m)",
                                   first.first.filename().string(), *exif.relative_altitude_m);
  } else if (ground) {
    home.z() = *ground;
    result.home_from = fmt::format("the model's ground below {}", first.first.filename().string());
  } else {
    home.z() = preview.BoundingBox().min().z();
    result.home_from = "the model's lowest point (nothing below the first photo)";
  }
  if (o.home_lat_lon) result.home_from = "--home, at " + result.home_from;
  result.home = home;
  result.home_geodetic = frame.GeodeticFromEnu(home);
  // The drone waits the clearance and 1 m over home, or over the model's
  // ground there where GPS puts that higher (a few metres of vertical
  // error are usual).
  const Eigen::Vector3d hover(home.x(), home.y(),
                              std::max(home.z(), ground.value_or(home.z())) + o.clearance_m + 1.0);

  // ---- The ROI and the flight the photos came from.
  double survey_height = std::numeric_limits<double>::infinity();
  Eigen::AlignedBox2d flown;
  std::vector<ObservingCamera> observed;
  for (const auto& [id, image] : model.model.images) {
    const Eigen::Vector3d centre = CameraCenter(image.cam_from_world);
    survey_height = std::min(survey_height, centre.z());
    flown.extend(centre.head<2>());
    observed.push_back({.camera = *model.model.FindCamera(image.camera_id),
                        .cam_from_world = image.cam_from_world});
  }
  result.roi = o.roi ? *o.roi
                     : Polygon2d::Rectangle(flown.min().x(), flown.min().y(), flown.max().x(),
                                            flown.max().y());
  int inside = 0;
  for (const auto& [id, point] : model.model.points3d)
    inside += Contains(result.roi, point.xyz.head<2>());
  if (inside == 0) {
    return InvalidArgumentError(fmt::format(
        "--roi holds none of the model's {} points; the photos cover x [{:.1f}, {:.1f}], y "
        "[{:.1f}, {:.1f}] m of the model's frame",
        model.model.points3d.size(), flown.min().x(), flown.max().x(), flown.min().y(),
        flown.max().y()));
  }

  // ---- Views on the preview, only where a flight from home reaches.
  const Camera camera = *model.model.FindCamera(model.model.images.begin()->second.camera_id);
  ASSIGN_OR_RETURN(
      std::unique_ptr<PlanningSpace> space,
      PlanningSpace::Build(preview, model.model,
                           PlanningSpaceOptions{.roi = result.roi,
                                                .home = home,
                                                .hover = hover,
                                                .survey_height_m = survey_height,
                                                .clearance_m = o.clearance_m,
                                                .free_space = o.free_space,
                                                .free_above_surface = true,
                                                .max_flight_time_s = o.max_flight_time_s,
                                                .seed = o.seed}));
  mark("planning space");
  const FlightZone& zone = *space->zone;
  const PlanViewsOptions view_options{.target_gsd_m_per_px = o.target_gsd_m_per_px,
                                      .roi = result.roi,
                                      .view_region = space->mission_options.region.roi,
                                      .home = hover,
                                      .deficiency = {.require_covered = true},
                                      .cones = {.clearance_m = o.clearance_m},
                                      .selection = {.seed = o.seed}};
  ASSIGN_OR_RETURN(PlanViewsResult views,
                   PlanViews(space->preview, observed, camera, view_options, ReachableTest(zone)));
  const CoverageOptions coverage{.target_gsd_m_per_px = o.target_gsd_m_per_px,
                                 .sampling = {.density_per_m2 = 16.0, .seed = o.seed},
                                 .clearance_m = o.clearance_m};
  ASSIGN_OR_RETURN(views.plan.report["predicted"],
                   PredictedCoverage(space->preview, space->model, views.plan, result.roi, coverage,
                                     ReachableTest(zone)));
  const ordered_json& predicted = views.plan.report.at("predicted");
  result.predicted_covered_of_coverable = predicted.at("covered_of_coverable").is_number()
                                              ? predicted.at("covered_of_coverable").get<double>()
                                              : std::numeric_limits<double>::quiet_NaN();
  RETURN_IF_ERROR(WriteViewPlan(views.plan, o.out_dir / "views.json"));
  result.views = static_cast<int>(views.plan.views.size());
  mark("views");
  if (views.plan.views.empty()) {
    LogWarning("next: nothing left to photograph at {} m/px in the ROI", o.target_gsd_m_per_px);
  }

  // ---- The flights (none when nothing is left to photograph: no mission,
  // and no stale one of an earlier run).
  ViewMissionResult planned;
  if (!views.plan.views.empty()) {
    ASSIGN_OR_RETURN(planned, PlanViewMission(zone, views.plan, hover, space->mission_options));
  }
  if (planned.num_flown == 0 && !planned.beyond_battery.empty()) {
    return InvalidArgumentError(fmt::format(
        "home ({:.6f}, {:.6f}) is too far: none of the {} views can be flown and back on one "
        "battery of {:.0f} s; take off nearer the site (--home LAT,LON)",
        result.home_geodetic.latitude_deg, result.home_geodetic.longitude_deg,
        views.plan.views.size(), o.max_flight_time_s));
  }
  Mission& mission = planned.mission;
  mission.origin = frame.Origin();
  mission.takeoff_in_enu = home;
  if (mission.flights.empty()) {
    fs::remove(o.out_dir / "mission.json", error);
  } else {
    RETURN_IF_ERROR(WriteMission(mission, o.out_dir / "mission.json"));
  }
  result.photos_planned = planned.num_flown;
  result.flights = static_cast<int>(mission.flights.size());
  result.length_m = planned.length_m;
  result.time_s = planned.time_s;
  mark("plan");

  // ---- Export: the origin to mean sea level once, every format.
  const fs::path exports = o.out_dir / "export";
  RETURN_IF_ERROR(ReplaceFolder(exports));
  if (!mission.flights.empty()) {
    ASSIGN_OR_RETURN(const double origin_amsl,
                     AmslFromEllipsoidalM(frame.Origin().latitude_deg, frame.Origin().longitude_deg,
                                          frame.Origin().height_m));
    for (const ExportFormat format : o.formats) {
      ExportOptions options{
          .format = format,
          .firmware = format == ExportFormat::kWaypoints ? Firmware::kArduPilot : Firmware::kPx4,
          .origin = {.latitude_deg = frame.Origin().latitude_deg,
                     .longitude_deg = frame.Origin().longitude_deg,
                     .height_amsl_m = origin_amsl}};
      options.provenance = {{"generator", "scanplan next"}, {"photos", o.photos_dir.string()}};
      ASSIGN_OR_RETURN(const ExportResult files, ExportMission(mission, "next", options));
      for (const ExportedFile& file : files.files) {
        RETURN_IF_ERROR(WriteFileAtomically(exports / file.name, file.bytes));
        result.exported.push_back(exports / file.name);
      }
    }
  }
  mark("export");

  // ---- The report.
  ordered_json steps = ordered_json::object();
  for (const auto& [step, seconds] : result.seconds) steps[step] = seconds;
  ordered_json exported = ordered_json::array();
  for (const fs::path& file : result.exported) exported.push_back(file.filename().string());
  const ordered_json json = {
      {"format", "scanplan-next"},
      {"version", 1},
      {"photos", result.photos},
      {"registered", result.recon.num_registered},
      {"new_photos", result.recon.num_new_images},
      {"featureless", result.recon.featureless_photos},
      {"georeferencing_rmse_m",
       result.recon.alignment ? ordered_json(result.recon.alignment->rmse_m) : ordered_json()},
      {"home",
       {{"latitude_deg", result.home_geodetic.latitude_deg},
        {"longitude_deg", result.home_geodetic.longitude_deg},
        {"height_ellipsoidal_m", result.home_geodetic.height_m},
        {"enu", {home.x(), home.y(), home.z()}},
        {"from", result.home_from}}},
      {"views", result.views},
      {"photos_planned", result.photos_planned},
      {"flights", result.flights},
      {"length_m", result.length_m},
      {"time_s", result.time_s},
      {"predicted_covered_of_coverable", predicted.at("covered_of_coverable")},
      {"not_flown",
       {{"beyond_battery", planned.beyond_battery.size()},
        {"outside_zone", planned.outside_zone.size()},
        {"disconnected", planned.disconnected.size()}}},
      {"exported", exported},
      {"seconds", steps}};
  RETURN_IF_ERROR(WriteFileAtomically(o.out_dir / "next.json", JsonText(json, 2) + "\n"));
  std::string md = fmt::format(
      "# Next flight\n\n"
      "From {} photos ({} registered, {} new; georeferenced on their GPS to {} m).\n\n"
      "| what | |\n|---|---|\n"
      "| views planned | {} |\n| photos to take | {} |\n| flights (batteries) | {} |\n"
      "| flight time | {:.1f} min |\n| path | {:.0f} m |\n"
      "| the model's coverable surface covered after it (expected) | {} |\n"
      "| take-off | {:.6f}, {:.6f} ({}) |\n\n",
      result.photos, result.recon.num_registered, result.recon.num_new_images,
      result.recon.alignment ? fmt::format("{:.1f}", result.recon.alignment->rmse_m)
                             : std::string("?"),
      result.views, result.photos_planned, result.flights, result.time_s / 60.0, result.length_m,
      std::isnan(result.predicted_covered_of_coverable)
          ? std::string("-")
          : fmt::format("{:.1f} %", 100.0 * result.predicted_covered_of_coverable),
      result.home_geodetic.latitude_deg, result.home_geodetic.longitude_deg, result.home_from);
  if (!result.recon.featureless_photos.empty()) {
    md += "Photos without features, left out of the model:";
    for (const std::string& name : result.recon.featureless_photos) md += " " + name;
    md += "\n\n";
  }
  if (mission.flights.empty()) {
    md += fmt::format("Nothing left to photograph at {} m/px: no flight to export.\n",
                      o.target_gsd_m_per_px);
  }
  md += "Files for the flight apps (export/):";
  for (const ordered_json& name : exported) md += " " + name.get<std::string>();
  md += "\n";
  RETURN_IF_ERROR(WriteFileAtomically(o.out_dir / "next.md", md));
  return result;
}

}  // namespace scanplan
