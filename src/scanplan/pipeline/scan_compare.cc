#include "scanplan/pipeline/scan_compare.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <system_error>
#include <utility>
#include <vector>

#include "scanplan/flight/flight_time.h"
#include "scanplan/flight/flight_zone.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/io/mission.h"
#include "scanplan/mission/mission_time.h"
#include "scanplan/mission/structure_scan.h"
#include "scanplan/mission/survey.h"
#include "scanplan/pipeline/scan_loop.h"
#include "scanplan/sim/flight_check.h"
#include "scanplan/sim/fly.h"
#include "scanplan/util/file_util.h"
#include "scanplan/util/log.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

// What a pilot draws on the map from the survey's model (its preview
// mesh): the structure's footprint (mission/structure_scan.h) and the
// height of its top, ENU metres (home's height when nothing rises).
struct Outline {
  TriangleMesh preview;
  Polygon2d footprint;
  double top = 0.0;
};
StatusOr<Outline> SurveyOutline(const ScanSteps& steps) {
  const ScanOptions& options = steps.options();
  Outline outline;
  ASSIGN_OR_RETURN(outline.preview, ReadMesh(steps.Dir(0) / "recon" / "preview_mesh.ply",
                                             MeshReadOptions{.skip_textures = true}));
  const double ground = options.home.z();
  ASSIGN_OR_RETURN(outline.footprint,
                   StructureFootprint(outline.preview, options.roi, ground, 1.0));
  outline.top = ground;
  for (const Eigen::Vector3d& p : outline.preview.positions) {
    if (Contains(outline.footprint, p.head<2>()) || Contains(options.roi, p.head<2>())) {
      outline.top = std::max(outline.top, p.z());
    }
  }
  return outline;
}

// Its coverage with 1-4 times `budget` ring photos, from the planned poses
// (dir/sweep.json; ScanResult::baseline_qgc_sweep).
Status BaselineQgcSweep(ScanSteps& steps, const fs::path& dir, const ColmapModel& survey_poses,
                        int budget,
                        const std::function<StatusOr<Mission>(int photos)>& plan_rings) {
  const ScanOptions& options = steps.options();
  ScanResult& result = steps.result();
  const fs::path path = dir / "sweep.json";
  if (!fs::exists(path)) {
    ASSIGN_OR_RETURN(const std::vector<CoverageView> survey_views,
                     CoverageViewsFromModel(survey_poses));
    ordered_json points = ordered_json::array();
    for (const int factor : {1, 2, 3, 4}) {
      ASSIGN_OR_RETURN(const Mission rings, plan_rings(factor * budget));
      std::vector<CoverageView> views = survey_views;
      ASSIGN_OR_RETURN(const std::vector<CoverageView> ring_views,
                       CoverageViewsFromMission(rings, options.camera));
      views.insert(views.end(), ring_views.begin(), ring_views.end());
      ASSIGN_OR_RETURN(const CoverageResult coverage, steps.coverage().Measure(views));
      ASSIGN_OR_RETURN(const FlightCheckResult check,
                       CheckFlight(rings, steps.renderer().ray_caster(),
                                   FlightCheckOptions{.drone_radius_m = 0.5, .margin_m = 0.5}));
      points.push_back({{"ring_budget", factor * budget},
                        {"photos", views.size()},
                        {"covered_of_coverable", coverage.covered_of_coverable},
                        {"min_clearance_m", check.min_clearance_m}});
    }
    ordered_json json = {{"what",
                          "the QGroundControl-like capture planned for 1-4 times the rings' "
                          "photos, coverage of its planned poses (not flown, not reconstructed)"},
                         {"points", points}};
    RETURN_IF_ERROR(WriteFileAtomically(path, JsonText(json, 2) + "\n"));
  }
  ASSIGN_OR_RETURN(const ordered_json json, ReadStepJson(path, "baseline sweep"));
  if (!json.is_object() || !json.contains("points") || !json.at("points").is_array()) {
    return DataLossError(
        fmt::format("{}: must be an object with a \"points\" array; delete it to measure the "
                    "sweep again",
                    path.string()));
  }
  result.baseline_qgc_sweep.clear();
  const ordered_json& points = json.at("points");
  for (size_t i = 0; i < points.size(); ++i) {
    FieldReader reader(points[i], fmt::format("points[{}]", i), path.string());
    ScanResult::BaselinePoint point{.photos = reader.Int("photos", -1),
                                    .covered_of_coverable = reader.Number("covered_of_coverable"),
                                    .min_clearance_m = reader.Number("min_clearance_m")};
    RETURN_IF_ERROR(reader.status());
    result.baseline_qgc_sweep.push_back(point);
  }
  return OkStatus();
}

// The QGroundControl-like capture with as many photos (baseline_qgc/).
Status BaselineQgc(ScanSteps& steps) {
  const ScanOptions& options = steps.options();
  const Eigen::Vector3d hover = options.Hover();
  const double survey_height_m = options.SurveyHeightM();
  ScanResult& result = steps.result();
  // What a QGroundControl user would fly instead: the same survey, then a
  // Structure Scan (rings around the structure's footprint at the distance
  // of the target GSD, camera level, bottom to top) with the photos the loop
  // took after its survey.
  const fs::path dir = steps.work() / "baseline_qgc";
  const int survey_photos = result.per_iteration.front().total_photos;
  const int budget = result.photos - survey_photos;
  if (budget < 2) return OkStatus();  // the loop stopped after the survey: nothing to compare
  const fs::path mission_path = dir / "mission.json";
  if (fs::exists(mission_path)) {
    // Planned for another photo count (the loop ran further since): the
    // baseline is derived data, measured again from scratch.
    ASSIGN_OR_RETURN(const Mission old, ReadMission(mission_path));
    const ordered_json& o = old.metadata;
    const bool same = o.contains("options") && o.at("options").contains("target_photos") &&
                      o.at("options").at("target_photos") == budget;
    if (!same) {
      LogInfo("scan: baseline_qgc was planned for another photo count; planning it again");
      std::error_code removed;
      fs::remove_all(dir, removed);
      if (removed) {
        return InternalError(fmt::format("{}: cannot remove: {}", dir.string(), removed.message()));
      }
    }
  }
  // The footprint and heights from the survey's model, as a user would draw
  // them on the map; the rings for `photos` photos after the survey.
  ASSIGN_OR_RETURN(const Outline outline, SurveyOutline(steps));
  const Polygon2d& footprint = outline.footprint;
  const double top = outline.top;
  const double bottom = hover.z();
  auto plan_rings = [&](int photos) -> StatusOr<Mission> {
    const StructureScanOptions scan{.gsd_m_per_px = options.target_gsd_m_per_px,
                                    .bottom_height_m = bottom,
                                    .top_height_m = std::clamp(top, bottom, survey_height_m),
                                    .target_photos = photos,
                                    .transit_height_m = survey_height_m};
    ASSIGN_OR_RETURN(Mission mission, PlanStructureScan(footprint, options.camera, hover, scan));
    mission.takeoff_in_enu = options.home;
    return mission;
  };
  const bool planned = fs::exists(mission_path);
  if (!planned) {
    ASSIGN_OR_RETURN(const Mission mission, plan_rings(budget));
    RETURN_IF_ERROR(WriteMission(mission, mission_path));
  }
  RETURN_IF_ERROR(steps.Step(-1, "plan", planned));
  ASSIGN_OR_RETURN(const Mission mission, ReadMission(mission_path));
  const fs::path flight_dir = dir / "flight";
  const bool flown = FlightDone(flight_dir, mission);
  if (!flown) {
    FlyOptions fly_options;
    fly_options.check = FlightCheckOptions{.drone_radius_m = 0.5, .margin_m = 0.5};
    // The baseline is measured, not trusted: a ring too near something is
    // reported (min_clearance_m), not refused.
    fly_options.allow_collisions = true;
    fly_options.name_prefix = "qgc_";
    fly_options.scene_name = options.scene.string();
    fly_options.mission_name = mission_path.string();
    RETURN_IF_ERROR(FlyMission(mission, steps.renderer(), flight_dir, fly_options).status());
  }
  RETURN_IF_ERROR(steps.Step(-1, "fly", flown));
  // Its photos: the survey's and the rings'.
  ASSIGN_OR_RETURN(const ColmapModel survey_poses,
                   ReadColmapModel(steps.Dir(0) / "flight" / "sparse"));
  ASSIGN_OR_RETURN(const ColmapModel ring_poses, ReadColmapModel(flight_dir / "sparse"));
  RETURN_IF_ERROR(CollectPhotos(steps.Dir(0) / "flight", survey_poses, dir / "photos"));
  RETURN_IF_ERROR(CollectPhotos(flight_dir, ring_poses, dir / "photos"));
  ColmapModel poses;
  RETURN_IF_ERROR(AppendPoses(survey_poses, poses));
  RETURN_IF_ERROR(AppendPoses(ring_poses, poses));
  RETURN_IF_ERROR(steps.Evaluate(-1, dir, poses));
  RETURN_IF_ERROR(BaselineQgcSweep(steps, dir, survey_poses, budget, plan_rings));
  if (options.baseline_recon) {
    RETURN_IF_ERROR(steps.Recon(-1, dir, poses, dir / "photos", dir / "database.db"));
  }
  const bool reconstructed = fs::exists(dir / "recon" / "report.json");
  ASSIGN_OR_RETURN(
      ScanIteration report,
      steps.Report(-1, dir, poses, static_cast<int>(ring_poses.images.size()), reconstructed));
  result.baseline_qgc = std::move(report);
  return OkStatus();
}

Status BaselinePro(ScanSteps& steps) {
  const ScanOptions& options = steps.options();
  const Eigen::Vector3d hover = options.Hover();
  ScanResult& result = steps.result();
  const fs::path dir = steps.work() / "baseline_pro";
  const fs::path path = dir / "sweep.json";
  const ScanIteration& loop = result.per_iteration.back();
  if (result.per_iteration.size() < 2) return OkStatus();  // nothing planned to compare
  double loop_time_s = 0.0;
  for (const ScanIteration& it : result.per_iteration) loop_time_s += it.time_s;
  // A sweep made for another state of the loop (it ran further since) is
  // measured again.
  bool fresh = fs::exists(path);
  if (fresh) {
    ASSIGN_OR_RETURN(const ordered_json old, ReadStepJson(path, "strong baseline sweep"));
    fresh = old.is_object() && old.contains("loop_photos") &&
            old.at("loop_photos") == loop.total_photos;
  }
  if (!fresh) {
    // What a professional draws on the map from the survey: the structure's
    // footprint and its top.
    ASSIGN_OR_RETURN(const Outline outline, SurveyOutline(steps));
    const TriangleMesh& preview = outline.preview;
    const Polygon2d& footprint = outline.footprint;
    const double top = outline.top;
    const double ground = options.home.z();
    const double distance = options.camera.DistanceForGsd(options.target_gsd_m_per_px);
    // The grid follows the surface at the GSD's distance (DJI's terrain
    // follow over a DSM, here the survey's preview): each waypoint at
    // least that far over the highest surface within a footprint's quarter
    // of it, never below the survey's altitude floor. Legs between two
    // waypoints are checked against the truth like every flight.
    ASSIGN_OR_RETURN(const std::unique_ptr<RayCaster> dsm, RayCaster::Build(preview));
    const double reach =
        0.25 * std::min(options.camera.width, options.camera.height) * options.target_gsd_m_per_px;
    const double sky = preview.BoundingBox().max().z() + 100.0;
    auto surface_height = [&](const Eigen::Vector2d& xy) {
      double height = ground;
      for (const Eigen::Vector2d& offset :
           {Eigen::Vector2d(0, 0), Eigen::Vector2d(reach, 0), Eigen::Vector2d(-reach, 0),
            Eigen::Vector2d(0, reach), Eigen::Vector2d(0, -reach)}) {
        const Eigen::Vector2d at = xy + offset;
        const RayHit hit =
            dsm->Intersect(Eigen::Vector3d(at.x(), at.y(), sky), -Eigen::Vector3d::UnitZ());
        if (hit.hit) height = std::max(height, sky - hit.distance);
      }
      return height;
    };
    const double altitude = std::max(distance, options.survey.min_altitude_m);
    ASSIGN_OR_RETURN(
        const Mission base_rings,
        PlanStructureScan(
            footprint, options.camera, hover,
            StructureScanOptions{.gsd_m_per_px = options.target_gsd_m_per_px,
                                 .bottom_height_m = hover.z(),
                                 .top_height_m = std::clamp(top, hover.z(), top + distance),
                                 .transit_height_m = top + distance}));
    const int base_ring_photos = static_cast<int>(base_rings.NumCaptures());
    ASSIGN_OR_RETURN(const FlightTimeModel time_model, FlightTimeModel::Create());
    ordered_json points = ordered_json::array();
    for (const double density : {1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0}) {
      SurveyOptions grid = options.survey;
      grid.altitude_m = altitude;
      grid.gsd_m_per_px.reset();
      grid.ground_height_m = ground;
      grid.front_overlap = 1.0 - (1.0 - 0.7) / density;
      grid.side_overlap = 1.0 - (1.0 - 0.6) / density;
      grid.oblique = true;
      grid.orbit = false;
      ASSIGN_OR_RETURN(Mission mission, PlanSurvey(options.roi, options.camera, hover, grid));
      const double transit = std::clamp(top + distance, hover.z(), kFlightCeilingM);
      for (Flight& flight : mission.flights) {
        for (Waypoint& w : flight.waypoints) {
          if (w.kind == "transit") {
            // Over home: climb to clear everything before the first line.
            w.position_in_enu.z() = std::max(w.position_in_enu.z(), transit);
          } else {
            w.position_in_enu.z() = std::max(
                w.position_in_enu.z(), surface_height(w.position_in_enu.head<2>()) + distance);
          }
        }
      }
      ASSIGN_OR_RETURN(
          const Mission rings,
          PlanStructureScan(footprint, options.camera, hover,
                            StructureScanOptions{
                                .gsd_m_per_px = options.target_gsd_m_per_px,
                                .bottom_height_m = hover.z(),
                                .top_height_m = std::clamp(top, hover.z(), top + distance),
                                .target_photos = std::max(
                                    1, static_cast<int>(std::lround(density * base_ring_photos))),
                                .transit_height_m = top + distance}));
      for (const Flight& flight : rings.flights) mission.flights.push_back(flight);
      mission.takeoff_in_enu = options.home;
      ASSIGN_OR_RETURN(const std::vector<CoverageView> views,
                       CoverageViewsFromMission(mission, options.camera));
      ASSIGN_OR_RETURN(const CoverageResult coverage, steps.coverage().Measure(views));
      ASSIGN_OR_RETURN(const FlightCheckResult check,
                       CheckFlight(mission, steps.renderer().ray_caster(),
                                   FlightCheckOptions{.drone_radius_m = 0.5, .margin_m = 0.5}));
      const MissionTime time = EstimateMissionTime(mission, time_model);
      points.push_back({{"density", density},
                        {"front_overlap", grid.front_overlap},
                        {"side_overlap", grid.side_overlap},
                        {"photos", views.size()},
                        {"flights", mission.flights.size()},
                        {"time_s", time.total_s},
                        {"covered_of_coverable", coverage.covered_of_coverable},
                        {"min_clearance_m", check.min_clearance_m}});
      LogInfo("scan: strong baseline at density {:g}: {} photos, {:.1f} min, {:.1f} % covered",
              density, views.size(), time.total_s / 60.0, 100.0 * coverage.covered_of_coverable);
      if (coverage.covered_of_coverable >= loop.covered_of_coverable ||
          static_cast<int>(views.size()) > 4 * loop.total_photos) {
        break;
      }
    }
    const ordered_json json = {
        {"what",
         "a nadir grid and four 45 degree oblique passes following the surface at the target "
         "GSD's distance (terrain follow over the survey's model), and structure-scan rings at "
         "that distance from its footprint, the "
         "same camera; the overlaps' gaps divided by the density and the rings' photos times it, "
         "until it covers as much as the loop or takes 4 times its photos; coverage of its "
         "planned poses (not flown, not reconstructed)"},
        {"grid_altitude_m", altitude},
        {"loop_photos", loop.total_photos},
        {"loop_time_s", loop_time_s},
        {"loop_covered_of_coverable", loop.covered_of_coverable},
        {"points", points}};
    RETURN_IF_ERROR(WriteFileAtomically(path, JsonText(json, 2) + "\n"));
  }
  ASSIGN_OR_RETURN(const ordered_json json, ReadStepJson(path, "strong baseline sweep"));
  if (!json.is_object() || !json.contains("points") || !json.at("points").is_array()) {
    return DataLossError(
        fmt::format("{}: must be an object with a \"points\" array; delete it to measure again",
                    path.string()));
  }
  result.baseline_pro_sweep.clear();
  const ordered_json& points = json.at("points");
  for (size_t i = 0; i < points.size(); ++i) {
    FieldReader reader(points[i], fmt::format("points[{}]", i), path.string());
    ScanResult::ProPoint point{.density = reader.Number("density"),
                               .photos = reader.Int("photos", -1),
                               .flights = reader.Int("flights", -1),
                               .time_s = reader.Number("time_s"),
                               .covered_of_coverable = reader.Number("covered_of_coverable"),
                               .min_clearance_m = reader.Number("min_clearance_m")};
    RETURN_IF_ERROR(reader.status());
    result.baseline_pro_sweep.push_back(point);
  }
  return OkStatus();
}

}  // namespace

Status RunBaselines(ScanSteps& steps) {
  ScanResult& result = steps.result();
  // The baselines are comparisons: their failure is reported, not the
  // loop's.
  if (Status status = BaselineQgc(steps); !status.ok()) {
    if (status.code() == StatusCode::kCancelled) return status;
    LogWarning("scan: the QGroundControl-like baseline failed: {}", status.ToString());
    result.baseline_error = status;
  }
  if (Status status = BaselinePro(steps); !status.ok()) {
    if (status.code() == StatusCode::kCancelled) return status;
    LogWarning("scan: the strong baseline failed: {}", status.ToString());
    result.baseline_pro_error = status;
  }
  return OkStatus();
}

Status RunThesisComparison(ScanSteps& loop) {
  // The thesis's loop from the same survey: its own folder and COLMAP
  // database (photo names repeat across the two), iteration 0 copied.
  const fs::path sub = loop.work() / "thesis";
  std::error_code error;
  if (!fs::exists(sub / "iter_00" / "report.json")) {
    fs::remove_all(sub / "iter_00", error);
    fs::create_directories(sub / "photos", error);
    if (!error) fs::copy(loop.Dir(0), sub / "iter_00", fs::copy_options::recursive, error);
    if (!error) {
      fs::copy(loop.Dir(0) / "flight" / "images", sub / "photos",
               fs::copy_options::overwrite_existing, error);
    }
    if (error) {
      return InternalError(
          fmt::format("{}: cannot copy the survey in: {}", sub.string(), error.message()));
    }
  }
  ScanOptions thesis = loop.options();
  thesis.method = ScanMethod::kThesis;
  thesis.compare_thesis = false;
  thesis.uncovered_targets = false;  // the thesis targets large triangles only
  thesis.baseline_qgc = false;
  thesis.write_report = false;
  Status status = PrepareScanFolder(thesis, sub);
  std::optional<ScanSteps> steps;
  if (status.ok()) {
    // The same ground truth and coverage figure (the thesis changes only
    // how views and flights are chosen).
    steps.emplace(thesis, sub, loop.renderer(), loop.coverage());
    status = RunScanLoop(*steps);
  }
  if (status.ok()) status = WriteScanResult(steps->result(), sub);
  ScanResult& result = loop.result();
  if (status.ok()) {
    result.thesis = ScanResult::Comparison{.iterations = steps->result().iterations,
                                           .stopped = steps->result().stopped,
                                           .per_iteration = steps->result().per_iteration};
  } else if (status.code() == StatusCode::kCancelled) {
    return status;
  } else {
    // A comparison: its failure is reported, not the loop's.
    LogWarning("scan: the thesis method's loop failed: {}", status.ToString());
    result.thesis_error = status;
  }
  return OkStatus();
}

}  // namespace scanplan
