#include "scanplan/pipeline/scan_steps.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <system_error>
#include <utility>
#include <vector>

#include "scanplan/eval/coverage.h"
#include "scanplan/eval/eval_json.h"
#include "scanplan/eval/recon_metrics.h"
#include "scanplan/flight/flight_time.h"
#include "scanplan/geometry/drone_pose.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/mission/mission_time.h"
#include "scanplan/mission/survey.h"
#include "scanplan/pipeline/planning_space.h"
#include "scanplan/recon/reconstruct.h"
#include "scanplan/sim/flight_check.h"
#include "scanplan/sim/fly.h"
#include "scanplan/util/file_util.h"
#include "scanplan/util/log.h"
#include "scanplan/viewpoints/plan_views.h"

namespace scanplan {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

fs::path ScanIterationDir(const fs::path& work, int iteration) {
  return work / fmt::format("iter_{:02d}", iteration);
}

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

// Whether `flight_dir` holds a finished flight of `mission`: its report and
// a readable model of true poses with one image per capture. FlyMission
// writes the report before rendering and the model last, file by file, so a
// kill in between leaves something this rejects (the flight is then flown
// again, overwriting it).
bool FlightDone(const fs::path& flight_dir, const Mission& mission) {
  if (!fs::exists(flight_dir / "flight_report.json")) return false;
  const StatusOr<ColmapModel> model = ReadColmapModel(flight_dir / "sparse");
  return model.ok() && model->images.size() == mission.NumCaptures();
}

// Reads a JSON file written by this loop.
StatusOr<ordered_json> ReadStepJson(const fs::path& path, std::string_view what) {
  ASSIGN_OR_RETURN(const std::string text, ReadTextFile(path, what));
  try {
    return ordered_json::parse(text);
  } catch (const ordered_json::exception& e) {
    return DataLossError(fmt::format("{}: not valid JSON: {}", path.string(), e.what()));
  }
}

namespace {

// The typed figures of an iteration's report.json.
StatusOr<ScanIteration> ParseIteration(ordered_json json, const fs::path& path) {
  ScanIteration it;
  const std::string source = path.string();
  {
    FieldReader r(json, "", source);
    static const ordered_json kEmpty = ordered_json::object();
    auto sub = [&](const char* key) -> const ordered_json& {
      return r.Has(key) ? r.Child(key) : kEmpty;
    };
    it.iteration = r.Int("iteration", -2);
    it.new_photos = r.Int("new_photos", -1);
    it.total_photos = r.Int("total_photos", -1);
    FieldReader flight(sub("flight"), r.Path("flight"), source);
    it.flights = flight.Int("flights", -1);
    it.length_m = flight.Number("length_m");
    it.time_s = flight.Number("time_s");
    // null: a mission without segments (no distance to report).
    it.min_clearance_m = flight.Number("min_clearance_m", std::numeric_limits<double>::quiet_NaN());
    FieldReader coverage(sub("coverage"), r.Path("coverage"), source);
    it.covered_of_coverable = coverage.Number("covered_of_coverable");
    it.covered_area_m2 = coverage.Number("covered_area_m2");
    it.coverable_area_m2 = coverage.Number("coverable_area_m2");
    it.single_view_of_coverable = coverage.Number("single_view_of_coverable");
    it.seen_of_coverable = coverage.Number("seen_of_coverable");
    // Absent or null: not planned by views (the survey, a baseline) or an
    // older file.
    it.predicted_covered_of_coverable = std::numeric_limits<double>::quiet_NaN();
    if (json.contains("predicted") && json.at("predicted").is_object()) {
      FieldReader predicted(r.Child("predicted"), r.Path("predicted"), source);
      it.predicted_covered_of_coverable =
          predicted.Number("covered_of_coverable", std::numeric_limits<double>::quiet_NaN());
      RETURN_IF_ERROR(predicted.status());
    }
    if (json.contains("unseen_targets") && json.at("unseen_targets").is_object()) {
      FieldReader unseen(r.Child("unseen_targets"), r.Path("unseen_targets"), source);
      it.unseen_targets = unseen.Int("targets", 0);
      it.unseen_area_m2 = unseen.Number("area_m2", 0.0);
      RETURN_IF_ERROR(unseen.status());
    }
    if (json.contains("efficiency") && json.at("efficiency").is_object()) {
      FieldReader efficiency(r.Child("efficiency"), r.Path("efficiency"), source);
      const double nan = std::numeric_limits<double>::quiet_NaN();
      it.efficiency = efficiency.Number("e", nan);
      it.efficiency_with_survey = efficiency.Number("e_with_survey", nan);
      it.flight_min_per_100m2 = efficiency.Number("flight_min_per_100m2", nan);
      it.colmap_s_per_photo = efficiency.Number("colmap_s_per_photo", nan);
      RETURN_IF_ERROR(efficiency.status());
    }
    // null: not reconstructed (ScanIteration::reconstructed).
    it.reconstructed = !(json.contains("model") && json.at("model").is_null());
    FieldReader model(it.reconstructed ? sub("model") : kEmpty, r.Path("model"), source);
    if (it.reconstructed) {
      const double points = model.Number("points");
      if (!(points >= 0.0 && points <= 1e15)) model.Fail(model.Path("points"), "must be a count");
      it.points = static_cast<int64_t>(points);
      it.accuracy_mean_m = model.Number("accuracy_mean_m");
      it.accuracy_median_m = model.Number("accuracy_median_m");
      it.completeness_5cm = model.Number("completeness_5cm");
      it.completeness_10cm = model.Number("completeness_10cm");
    }
    if (it.new_photos < 0 || it.total_photos < 0 || it.flights < 0) {
      r.Fail("photos and flights", "must be counts (>= 0)");
    }
    RETURN_IF_ERROR(r.status());
    RETURN_IF_ERROR(flight.status());
    RETURN_IF_ERROR(coverage.status());
    RETURN_IF_ERROR(model.status());
  }
  it.json = std::move(json);
  return it;
}

}  // namespace

ScanSteps::ScanSteps(const ScanOptions& options, fs::path work, const Renderer& renderer,
                     const ScanCoverage& coverage)
    : options_(options),
      work_(std::move(work)),
      renderer_(renderer),
      coverage_(coverage),
      thesis_(options.method == ScanMethod::kThesis),
      hover_(options.Hover()),
      survey_height_m_(options.SurveyHeightM()) {}

Status ScanSteps::LoadTimes() {
  // Step times persist in times.json, so a resumed run still reports the
  // seconds its earlier run spent.
  if (!step_times_.is_null()) return OkStatus();
  const fs::path path = work_ / "times.json";
  step_times_ = ordered_json::object();
  if (fs::exists(path)) {
    ASSIGN_OR_RETURN(step_times_, ReadStepJson(path, "step times"));
    if (!step_times_.is_object()) {
      return DataLossError(fmt::format(
          "{}: must be an object of \"NN/step\": seconds; delete it to start the times afresh",
          path.string()));
    }
  }
  return OkStatus();
}

Status ScanSteps::RecordStages(int it, const char* step, double setup_s,
                               const std::vector<std::pair<std::string, double>>& stages) {
  RETURN_IF_ERROR(LoadTimes());
  step_times_[fmt::format("{:02d}/{}/setup", it, step)] = setup_s;
  for (const auto& [stage, seconds] : stages) {
    step_times_[fmt::format("{:02d}/{}/{}", it, step, stage)] = seconds;
  }
  return OkStatus();
}

Status ScanSteps::Step(int it, const char* name, bool resumed) {
  const fs::path path = work_ / "times.json";
  RETURN_IF_ERROR(LoadTimes());
  const std::string key = fmt::format("{:02d}/{}", it, name);
  double seconds = timer_.ElapsedSeconds();
  if (resumed) {
    seconds = step_times_.contains(key) && step_times_.at(key).is_number()
                  ? step_times_.at(key).get<double>()
                  : 0.0;
  } else {
    step_times_[key] = seconds;
    RETURN_IF_ERROR(WriteFileAtomically(path, JsonText(step_times_, 2) + "\n"));
  }
  result_.times.push_back({.iteration = it, .step = name, .seconds = seconds, .resumed = resumed});
  if (!resumed && options_.after_step) RETURN_IF_ERROR(options_.after_step(it, name));
  timer_.Restart();
  return OkStatus();
}

Status ScanSteps::Survey() {
  const fs::path path = Dir(0) / "mission.json";
  const bool done = fs::exists(path);
  if (!done) {
    ASSIGN_OR_RETURN(Mission survey,
                     PlanSurvey(options_.roi, options_.camera, hover_, options_.survey));
    survey.takeoff_in_enu = options_.home;
    RETURN_IF_ERROR(WriteMission(survey, path));
  }
  return Step(0, "survey", done);
}

StatusOr<const PlanningSpace*> ScanSteps::PlanningFor(int it) {
  if (planning_iteration_ != it) {
    planning_.reset();
    const fs::path previous = Dir(it - 1) / "recon";
    ASSIGN_OR_RETURN(TriangleMesh preview, ReadMesh(previous / "preview_mesh.ply",
                                                    MeshReadOptions{.skip_textures = true}));
    ASSIGN_OR_RETURN(ColmapModel model, ReadColmapModel(previous / "sparse"));
    ASSIGN_OR_RETURN(
        planning_,
        PlanningSpace::Build(std::move(preview), std::move(model),
                             PlanningSpaceOptions{.roi = options_.roi,
                                                  .home = options_.home,
                                                  .hover = hover_,
                                                  .survey_height_m = survey_height_m_,
                                                  .clearance_m = options_.clearance_m,
                                                  .point_margin_m = options_.point_margin_m,
                                                  .edge_extension_m = options_.edge_extension_m,
                                                  .point_rise_m = options_.point_rise_m,
                                                  .free_space = options_.free_space,
                                                  .method = thesis_ ? FlightPlanMethod::kThesis
                                                                    : FlightPlanMethod::kDefault,
                                                  .max_flight_time_s = options_.max_flight_time_s,
                                                  .seed = options_.seed}));
    planning_iteration_ = it;
  }
  return planning_.get();
}

StatusOr<bool> ScanSteps::Views(int it) {
  const fs::path path = Dir(it) / "views.json";
  const bool done = fs::exists(path);
  std::optional<ViewPlan> planned;  // read back only on resume
  if (!done) {
    ASSIGN_OR_RETURN(const PlanningSpace* space, PlanningFor(it));
    std::vector<ObservingCamera> observed;
    for (const auto& [id, image] : space->model.images) {
      observed.push_back({.camera = *space->model.FindCamera(image.camera_id),
                          .cam_from_world = image.cam_from_world});
    }
    const PlanViewsOptions view_options{
        .target_gsd_m_per_px = options_.target_gsd_m_per_px,
        .roi = options_.roi,
        // Views may lie where the drone may fly, not only over the ROI: the
        // outer faces of the castle's towers and walls, 5 to 9 m inside its
        // ROI, are seen at the 2 cm distance (11 m) from outside it. On the
        // castle's iteration 3 this took coverage from 93.5 % to 95.7 %.
        .view_region = space->mission_options.region.roi,
        .home = hover_,
        .wide_angle_deg = options_.EffectiveWideAngleDeg(),
        .hypothesis_weight = thesis_ ? 0.0 : options_.hypothesis_weight,
        .deficiency = {.require_covered = options_.uncovered_targets && !thesis_},
        .cones = {.practical_angle_deg = options_.practical_angle_deg,
                  .clearance_m = options_.clearance_m},
        .selection = {
            .method = thesis_ ? ViewSelectionMethod::kThesis : ViewSelectionMethod::kCoverage,
            .min_gain_footprint_fraction = options_.min_view_gain,
            .seed = options_.seed + static_cast<uint64_t>(it)}};
    // The default method offers the selection only candidates the flight
    // planner will reach: the same flight zone as Plan's (same mesh,
    // region, free space and options), so a target whose best view lies in
    // unknown space gets its best reachable one instead of a view dropped
    // later. The thesis plans views on the mesh alone.
    const FlightZone* zone = thesis_ ? nullptr : &*space->zone;
    const PointPredicate flyable = zone ? PointPredicate([zone](const Eigen::Vector3d& p) {
      return zone->ReachableCellFor(p).has_value();
    })
                                        : PointPredicate();
    const double setup_s = timer_.ElapsedSeconds();
    ASSIGN_OR_RETURN(PlanViewsResult views,
                     PlanViews(space->preview, observed, options_.camera, view_options, flyable));
    std::string stages = fmt::format("planning space and zone {:.2f} s", setup_s);
    for (const auto& [stage, seconds] : views.seconds) {
      stages += fmt::format(", {} {:.2f} s", stage, seconds);
    }
    LogInfo("scan: iteration {} views: {} of {} candidates; {}", it, views.plan.views.size(),
            views.num_candidates, stages);
    RETURN_IF_ERROR(RecordStages(it, "views", setup_s, views.seconds));
    if (views.plan.views.empty() && views.rejected_not_flyable > 0) {
      // Say why the loop stops: every candidate lies where no flight goes.
      LogWarning(
          "scan: iteration {}: none of {} candidate views is where a flight from home reaches "
          "(the flight zone has {} reachable cells of {} m); the loop stops",
          it, views.rejected_not_flyable, zone ? zone->num_reachable_cells() : 0,
          space->mission_options.zone.resolution_m);
    }
    RETURN_IF_ERROR(WriteViewPlan(views.plan, path));
    planned = std::move(views.plan);
  }
  RETURN_IF_ERROR(Step(it, "views", done));
  if (!planned) {
    ASSIGN_OR_RETURN(planned, ReadViewPlan(path));
  }
  ViewPlan& plan = *planned;
  const bool any_views = !plan.views.empty();
  // What the plan expects: the coverage of the preview (in the ROI) by the
  // photos so far and the planned views, measured as the truth is (the
  // report puts it beside the measured figure). Its own step: it is an
  // evaluation, not planning.
  const bool predicted = plan.views.empty() || plan.report.contains("predicted");
  if (!predicted) {
    ASSIGN_OR_RETURN(const PlanningSpace* space, PlanningFor(it));
    const FlightZone* zone = thesis_ ? nullptr : &*space->zone;
    const PointPredicate reach = zone ? PointPredicate([zone](const Eigen::Vector3d& p) {
      return zone->ReachableCellFor(p).has_value();
    })
                                      : PointPredicate();
    ASSIGN_OR_RETURN(plan.report["predicted"],
                     PredictedCoverage(space->preview, space->model, plan, options_.roi,
                                       coverage_.options(), reach));
    RETURN_IF_ERROR(WriteViewPlan(plan, path));
  }
  RETURN_IF_ERROR(Step(it, "predict", predicted));
  views_ = {it, std::move(plan)};
  return any_views;
}

Status ScanSteps::Plan(int it) {
  const fs::path path = Dir(it) / "mission.json";
  const bool done = fs::exists(path);
  if (!done) {
    if (views_.first != it) {
      ASSIGN_OR_RETURN(ViewPlan read, ReadViewPlan(Dir(it) / "views.json"));
      views_ = {it, std::move(read)};
    }
    const ViewPlan& plan = views_.second;
    ASSIGN_OR_RETURN(const PlanningSpace* space, PlanningFor(it));
    const double setup_s = timer_.ElapsedSeconds();
    ASSIGN_OR_RETURN(ViewMissionResult planned,
                     PlanViewMission(*space->zone, plan, hover_, space->mission_options));
    std::string stages = fmt::format("planning space {:.2f} s", setup_s);
    for (const auto& [stage, seconds] : planned.seconds) {
      stages += fmt::format(", {} {:.2f} s", stage, seconds);
    }
    LogInfo("scan: iteration {} plan: {} views flown in {} flights; {}", it, planned.num_flown,
            planned.mission.flights.size(), stages);
    RETURN_IF_ERROR(RecordStages(it, "plan", setup_s, planned.seconds));
    planned.mission.takeoff_in_enu = options_.home;
    RETURN_IF_ERROR(WriteMission(planned.mission, path));
  }
  return Step(it, "plan", done);
}

Status ScanSteps::Fly(int it) {
  const fs::path mission_path = Dir(it) / "mission.json";
  ASSIGN_OR_RETURN(const Mission mission, ReadMission(mission_path));
  const fs::path flight_dir = Dir(it) / "flight";
  const bool done = FlightDone(flight_dir, mission);
  if (!done) {
    FlyOptions fly_options;
    fly_options.check = FlightCheckOptions{.drone_radius_m = 0.5, .margin_m = 0.5};
    fly_options.name_prefix = fmt::format("i{:02d}_", it);
    fly_options.scene_name = options_.scene.string();
    fly_options.mission_name = mission_path.string();
    ASSIGN_OR_RETURN(const FlyResult flown,
                     FlyMission(mission, renderer_, flight_dir, fly_options));
    RETURN_IF_ERROR(FlightViolationError(flown.check, flight_dir / "flight_report.json"));
  }
  RETURN_IF_ERROR(Step(it, "fly", done));
  ASSIGN_OR_RETURN(const ColmapModel flight_poses, ReadColmapModel(flight_dir / "sparse"));
  RETURN_IF_ERROR(CollectPhotos(flight_dir, flight_poses, work_ / "photos"));
  RETURN_IF_ERROR(AppendPoses(flight_poses, all_poses_));
  result_.photos = static_cast<int>(all_poses_.images.size());
  return OkStatus();
}

Status ScanSteps::Evaluate(int it, const fs::path& dir, const ColmapModel& poses) {
  const fs::path path = dir / "eval.json";
  const bool done = fs::exists(path);
  if (!done) {
    ASSIGN_OR_RETURN(const std::vector<CoverageView> views, CoverageViewsFromModel(poses));
    ASSIGN_OR_RETURN(const CoverageResult coverage, coverage_.Measure(views));
    ordered_json json = CoverageJson(coverage, coverage_.options());
    json["views"] = views.size();
    json["materials"] =
        MaterialCoverageJson(CoverageByMaterial(coverage, coverage_.truth_in_roi()));
    RETURN_IF_ERROR(WriteFileAtomically(path, JsonText(json, 2) + "\n"));
  }
  return Step(it, "eval", done);
}

Status ScanSteps::Recon(int it, const fs::path& dir, const ColmapModel& poses,
                        const fs::path& photos, const fs::path& database) {
  const fs::path poses_dir = dir / "poses";
  const fs::path recon_dir = dir / "recon";
  const bool done = fs::exists(recon_dir / "report.json");
  if (!done) {
    RETURN_IF_ERROR(WriteColmapModel(poses, poses_dir, ColmapFormat::kText));
    const ReconInput input{.images_dir = photos,
                           .poses_model = poses_dir,
                           .database = database,
                           .out_dir = recon_dir,
                           .truth_mesh = options_.scene};
    ASSIGN_OR_RETURN(const ReconResult recon, Reconstruct(input, options_.recon));
    LogInfo("scan: {}: {} photos, {} points", dir.filename().string(), poses.images.size(),
            recon.model.points3d.size());
  }
  return Step(it, "recon", done);
}

StatusOr<ScanIteration> ScanSteps::Report(int it, const fs::path& dir, const ColmapModel& poses,
                                          int new_photos, bool reconstructed) {
  const fs::path path = dir / "report.json";
  if (fs::exists(path)) {
    ASSIGN_OR_RETURN(ordered_json old, ReadStepJson(path, "iteration report"));
    ASSIGN_OR_RETURN(ScanIteration parsed, ParseIteration(std::move(old), path));
    if (parsed.reconstructed || !reconstructed) return parsed;
  }
  // Not written yet, or written before the model existed.
  ASSIGN_OR_RETURN(const Mission mission, ReadMission(dir / "mission.json"));
  ASSIGN_OR_RETURN(const FlightTimeModel time_model, FlightTimeModel::Create());
  const MissionTime time = EstimateMissionTime(mission, time_model);
  ASSIGN_OR_RETURN(const ordered_json flown,
                   ReadStepJson(dir / "flight" / "flight_report.json", "flight report"));
  ASSIGN_OR_RETURN(const ordered_json coverage, ReadStepJson(dir / "eval.json", "coverage"));
  const std::string flown_source = (dir / "flight" / "flight_report.json").string();
  const std::string coverage_source = (dir / "eval.json").string();
  FieldReader flown_reader(flown, "", flown_source);
  const bool has_min = flown_reader.Has("min_clearance_m");
  const ordered_json min_clearance =
      has_min ? ordered_json(flown_reader.Number("min_clearance_m")) : ordered_json(nullptr);
  const double required_clearance = flown_reader.Number("required_clearance_m");
  FieldReader coverage_reader(coverage, "", coverage_source);
  for (const char* key :
       {"covered_of_coverable", "single_view_of_coverable", "seen_of_coverable"}) {
    coverage_reader.Number(key);
  }
  RETURN_IF_ERROR(flown_reader.status());
  RETURN_IF_ERROR(coverage_reader.status());
  // The model against the ground truth: the sparse points' accuracy (to
  // the whole scene) and the preview mesh's completeness (of the part in
  // the ROI), on samples every 0.2 m.
  ordered_json model_json = nullptr;
  if (reconstructed) {
    const ReconMetricsOptions metrics_options{
        .thresholds_m = {0.05, 0.1, 0.2},
        .sampling = {.density_per_m2 = 25.0, .seed = options_.seed}};
    ASSIGN_OR_RETURN(const ColmapModel model, ReadColmapModel(dir / "recon" / "sparse"));
    ASSIGN_OR_RETURN(
        const ReconMetrics points,
        EvaluatePoints(renderer_.scene(), ModelPointPositions(model), metrics_options));
    ASSIGN_OR_RETURN(const TriangleMesh preview, ReadMesh(dir / "recon" / "preview_mesh.ply",
                                                          MeshReadOptions{.skip_textures = true}));
    ASSIGN_OR_RETURN(const ReconMetrics surface,
                     EvaluateMesh(coverage_.truth_in_roi(), preview, metrics_options));
    model_json = {{"points", points.num_reconstruction_points},
                  {"accuracy_mean_m", points.accuracy_m.mean},
                  {"accuracy_median_m", points.accuracy_m.median},
                  {"accuracy_p90_m", points.accuracy_m.p90},
                  {"accuracy_stddev_m", points.accuracy_m.stddev},
                  {"completeness_5cm", surface.completeness[0]},
                  {"completeness_10cm", surface.completeness[1]},
                  {"completeness_20cm", surface.completeness[2]},
                  {"points_metrics", ReconMetricsJson(points)},
                  {"preview_mesh_metrics", ReconMetricsJson(surface)}};
  }
  // What the views expected (views.json's "predicted"), beside the measured.
  ordered_json predicted = nullptr;
  ordered_json unseen = nullptr;  // the targets no candidate saw
  if (fs::exists(dir / "views.json")) {
    ASSIGN_OR_RETURN(const ordered_json views, ReadStepJson(dir / "views.json", "views"));
    if (views.is_object() && views.contains("predicted")) predicted = views.at("predicted");
    if (views.is_object() && views.contains("unseen_targets") &&
        views.at("unseen_targets").is_array()) {
      double area = 0.0;
      for (const ordered_json& t : views.at("unseen_targets")) {
        if (t.is_object() && t.contains("area_m2") && t.at("area_m2").is_number()) {
          area += t.at("area_m2").get<double>();
        }
      }
      unseen = {{"targets", views.at("unseen_targets").size()}, {"area_m2", area}};
    }
  }
  // Capture efficiency (DESIGN.md): the photos after the survey against two
  // footprints per covered square metre, flight minutes (survey included)
  // per 100 m^2 covered, and COLMAP's seconds per new photo.
  const double footprint_m2 = static_cast<double>(options_.camera.width) * options_.camera.height *
                              options_.target_gsd_m_per_px * options_.target_gsd_m_per_px;
  const int survey_photos =
      it == 0 ? static_cast<int>(poses.images.size()) : result_.per_iteration.front().total_photos;
  const int planned_photos = static_cast<int>(poses.images.size()) - survey_photos;
  double flight_time_s = time.total_s;
  if (it == -1) {
    flight_time_s += result_.per_iteration.front().time_s;
  } else {
    for (const ScanIteration& before : result_.per_iteration) {
      if (before.iteration < it) flight_time_s += before.time_s;
    }
  }
  const double covered_m2 = coverage_reader.Number("covered_area_m2");
  RETURN_IF_ERROR(coverage_reader.status());
  const std::string recon_key = fmt::format("{:02d}/recon", it);
  const double recon_s = step_times_.is_object() && step_times_.contains(recon_key) &&
                                 step_times_.at(recon_key).is_number()
                             ? step_times_.at(recon_key).get<double>()
                             : 0.0;
  auto number_or_null = [](bool ok, double value) {
    return ok ? ordered_json(value) : ordered_json(nullptr);
  };
  const ordered_json efficiency = {
      {"footprint_m2", footprint_m2},
      {"planned_photos", planned_photos},
      {"e", number_or_null(it != 0 && covered_m2 > 0.0,
                           planned_photos * footprint_m2 / (2.0 * covered_m2))},
      {"e_with_survey",
       number_or_null(covered_m2 > 0.0, poses.images.size() * footprint_m2 / (2.0 * covered_m2))},
      {"flight_min_per_100m2",
       number_or_null(covered_m2 > 0.0, flight_time_s / 60.0 / (covered_m2 / 100.0))},
      {"colmap_s_per_photo",
       number_or_null(reconstructed && recon_s > 0.0 && new_photos > 0, recon_s / new_photos)}};
  const ordered_json json = {
      {"format", "scanplan-scan-iteration"},
      {"version", 1},
      {"iteration", it},
      {"new_photos", new_photos},
      {"total_photos", poses.images.size()},
      {"predicted", predicted},
      {"unseen_targets", unseen},
      {"efficiency", efficiency},
      {"flight",
       {{"flights", mission.flights.size()},
        {"waypoints", mission.NumWaypoints()},
        {"length_m", time.length_m},
        {"time_s", time.total_s},
        {"min_clearance_m", min_clearance},
        {"required_clearance_m", required_clearance}}},
      {"coverage", coverage},
      {"model", model_json},
  };
  RETURN_IF_ERROR(WriteFileAtomically(path, JsonText(json, 2) + "\n"));
  return ParseIteration(json, path);
}

}  // namespace scanplan
