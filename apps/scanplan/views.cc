// scanplan views --mesh MESH [--model COLMAP_MODEL] --gsd G --out views.json:
// view planning (thesis 2.3): the surface with too little detail
// (analysis/deficiency.h), clustered (clustering/dbscan.h), camera cones
// with a clear line of sight (viewpoints/camera_cones.h) and the views
// chosen from them (viewpoints/view_selection.h). Writes views.json, and
// views.ply (targets coloured by cluster, chosen cameras white) to look at.

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "cli_parse.h"
#include "command.h"
#include "flag_names.h"
#include "flight_space.h"
#include "scanplan/analysis/deficiency.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/util/file_util.h"
#include "scanplan/util/timer.h"
#include "scanplan/viewpoints/plan_views.h"

namespace scanplan::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

struct ViewsArgs {
  std::string mesh;
  std::string model;
  std::string roi;
  std::string home;
  std::string camera;
  double gsd_m_per_px = 0.01;
  double clearance_m = CameraConeOptions{}.clearance_m;
  std::string method = "coverage";
  std::string target;  // default: uncovered with --model, deficient without
  double max_edge_m = DeficiencyOptions{}.max_edge_length_m;
  double practical_angle_deg = CameraConeOptions{}.practical_angle_deg;
  double wide_angle_deg = PlanViewsOptions{}.wide_angle_deg;
  int sphere_points = CameraConeOptions{}.num_sphere_points;
  int max_samples = ViewSelectionOptions{}.max_samples_per_target;
  double min_gain = ViewSelectionOptions{}.min_gain_footprint_fraction;
  std::string gimbal_range;  // MIN,MAX degrees
  double hypothesis_weight = PlanViewsOptions{}.hypothesis_weight;
  std::vector<double> distance_factors = PlanViewsOptions{}.distance_factors;
  double max_incidence_deg = ViewSelectionOptions{}.max_incidence_deg;
  double gsd_tolerance = ViewSelectionOptions{}.gsd_tolerance;
  double image_margin = ViewSelectionOptions{}.image_margin;
  double epsilon_m = DbscanOptions{}.epsilon_m;
  int min_points = DbscanOptions{}.min_points;
  int max_points = DbscanOptions{}.max_points;
  double max_angle_deg = DbscanOptions{}.max_angle_deg;
  uint64_t seed = 1;
  // Where the drone may fly (plan's --roi); with --home the views are only
  // those the flight zone there reaches.
  std::string flight_roi;
  FlightSpaceArgs space;
  std::string out;
};

Status Run(const ViewsArgs& args) {
  // Without photos nothing can be judged covered: the preview's large
  // triangles are what needs photos.
  const std::string target =
      !args.target.empty() ? args.target : (args.model.empty() ? "deficient" : "uncovered");
  const bool target_all = target == "all";

  // ---- Inputs.
  std::optional<ColmapModel> model;
  if (!args.model.empty()) {
    StatusOr<ColmapModel> read_or = ReadColmapModel(args.model);
    if (!read_or.ok()) return read_or.status().WithContext("--model");
    ColmapModel read = *std::move(read_or);
    model = std::move(read);
  }
  std::optional<Camera> camera;
  if (!args.camera.empty()) {
    ASSIGN_OR_RETURN(Camera parsed, ParseCamera(args.camera, "--camera"));
    camera = parsed;
  } else if (model && !model->cameras.empty()) {
    camera = model->cameras.at(0).second;
  } else {
    return InvalidArgumentError("--camera is needed (MODEL,W,H,params or a preset: " +
                                CameraPresetNames() + ") unless --model gives the camera");
  }
  Polygon2d roi;
  if (!args.roi.empty()) {
    ASSIGN_OR_RETURN(roi, ParseRoi(args.roi, "--roi"));
  }
  std::optional<Eigen::Vector3d> home;
  if (!args.home.empty()) {
    ASSIGN_OR_RETURN(Eigen::Vector3d parsed, ParseVector3(args.home, "--home"));
    home = parsed;
  }
  if (!(args.gsd_m_per_px > 0)) {
    return InvalidArgumentError(
        fmt::format("--gsd = {} must be > 0 (metres per pixel)", args.gsd_m_per_px));
  }
  RETURN_IF_ERROR(CheckGsdKeepsClearance(*camera, args.gsd_m_per_px, args.clearance_m));
  std::pair<double, double> gimbal = {CameraConeOptions{}.min_gimbal_pitch_deg,
                                      CameraConeOptions{}.max_gimbal_pitch_deg};
  if (!args.gimbal_range.empty()) {
    ASSIGN_OR_RETURN(gimbal, ParseRange(args.gimbal_range, "--gimbal-range"));
  }
  if (args.space.min_height_m && !std::isfinite(*args.space.min_height_m)) {
    return InvalidArgumentError(
        fmt::format("--min-height = {} must be a finite height, metres", *args.space.min_height_m));
  }
  Polygon2d flight_roi;
  if (!args.flight_roi.empty()) {
    ASSIGN_OR_RETURN(flight_roi, ParseRoi(args.flight_roi, "--flight-roi"));
  }
  PlanViewsOptions options{
      .target_gsd_m_per_px = args.gsd_m_per_px,
      .target_all = target_all,
      .roi = roi,
      .view_region = flight_roi,
      .home = home,
      .wide_angle_deg = args.wide_angle_deg,
      .distance_factors = args.distance_factors,
      .hypothesis_weight = args.hypothesis_weight,
      .deficiency = {.max_edge_length_m = args.max_edge_m,
                     .require_covered = target == "uncovered"},
      .dbscan = {.epsilon_m = args.epsilon_m,
                 .min_points = args.min_points,
                 .max_points = args.max_points,
                 .max_angle_deg = args.max_angle_deg},
      .cones = {.practical_angle_deg = args.practical_angle_deg,
                .num_sphere_points = args.sphere_points,
                .clearance_m = args.clearance_m,
                .min_height_m = args.space.min_height_m.value_or(CameraConeOptions{}.min_height_m),
                .min_gimbal_pitch_deg = gimbal.first,
                .max_gimbal_pitch_deg = gimbal.second},
      .selection = {.method = args.method == "thesis" ? ViewSelectionMethod::kThesis
                                                      : ViewSelectionMethod::kCoverage,
                    .max_incidence_deg = args.max_incidence_deg,
                    .gsd_tolerance = args.gsd_tolerance,
                    .image_margin = args.image_margin,
                    .min_gain_footprint_fraction = args.min_gain,
                    .seed = args.seed,
                    .max_samples_per_target = args.max_samples}};
  RETURN_IF_ERROR(options.Check());

  // Planning never looks at colour: the textures are not decoded.
  Timer read_timer;
  ASSIGN_OR_RETURN(const auto surface,
                   ReadMeshOrPointCloud(args.mesh, MeshReadOptions{.skip_textures = true}));
  if (const auto* cloud = std::get_if<PointCloud>(&surface); cloud && !target_all) {
    return InvalidArgumentError(fmt::format(
        "{}: is a point cloud ({} points, no triangles); the triangle-size test needs a mesh: "
        "pass --target all to plan full coverage of the points",
        args.mesh, cloud->size()));
  }
  const double read_s = read_timer.ElapsedSeconds();
  std::vector<ObservingCamera> observed;
  if (model) {
    for (const auto& [id, image] : model->images) {
      observed.push_back(
          {.camera = *model->FindCamera(image.camera_id), .cam_from_world = image.cam_from_world});
    }
  }
  // With a take-off point, only the positions the flight zone reaches
  // (plan's zone: the same region, heights, clearance and free space).
  std::unique_ptr<FlightSpace> space;
  std::optional<FlightZone> zone;
  PointPredicate flyable;
  if (home) {
    if (flight_roi.vertices.empty() && roi.vertices.empty()) {
      return InvalidArgumentError(
          "--home needs --roi or --flight-roi: the flight zone the views must lie in is built "
          "over it");
    }
    // By default the scan loop's region: the ROI and home, grown by two
    // clearances and 5 m.
    const Polygon2d region = !flight_roi.vertices.empty()
                                 ? flight_roi
                                 : FlightRegionAround(roi, *home, 2.0 * args.clearance_m + 5.0);
    options.view_region = region;
    ASSIGN_OR_RETURN(const TriangleMesh obstacles, ObstaclesOf(surface, args.space.cloud_margin_m));
    ASSIGN_OR_RETURN(space,
                     MakeFlightSpace(obstacles, region, args.clearance_m, *home, args.space));
    StatusOr<FlightZone> built = FlightZone::Build(*space->caster, space->region, *home,
                                                   space->zone_options, space->known_free);
    if (!built.ok()) return built.status().WithContext("views: the flight zone (--home)");
    zone.emplace(std::move(built).value());
    flyable = [&zone](const Eigen::Vector3d& p) { return zone->ReachableCellFor(p).has_value(); };
  }
  ASSIGN_OR_RETURN(PlanViewsResult result, PlanViews(surface, observed, *camera, options, flyable));

  // views.json: the mesh first, then the planning report. No timings in it:
  // the same inputs give the same file.
  ordered_json report = {{"mesh", args.mesh}};
  for (const auto& [key, value] : result.plan.report.items()) report[key] = value;
  result.plan.report = std::move(report);
  const fs::path out = args.out;
  // views.ply first: a failure leaves no views.json beside an old views.ply
  // (or none), and a failing views.json takes the new views.ply with it.
  fs::path ply_path = out;
  ply_path.replace_extension(".ply");
  if (out.has_parent_path()) {
    std::error_code error;
    fs::create_directories(out.parent_path(), error);
    if (error) {
      return FailedPreconditionError(
          fmt::format("--out {}: cannot create its folder: {}", out.string(), error.message()));
    }
  }
  if (!result.inspection.positions.empty()) {
    RETURN_IF_ERROR(WritePly(result.inspection, ply_path));
  }
  if (Status status = WriteViewPlan(result.plan, out); !status.ok()) {
    std::error_code ignored;
    fs::remove(ply_path, ignored);
    return status;
  }

  const auto& deficient = result.totals[static_cast<int>(SurfaceClass::kDeficient)];
  const auto& textureless = result.totals[static_cast<int>(SurfaceClass::kTextureless)];
  if (result.num_targets == 0) {
    std::printf(
        "views: no surface needs new photos (%d triangles, %.1f m^2 textureless; %.1f m^2 "
        "deficient outside the ROI); no views -> %s\n",
        textureless.triangles, textureless.area_m2, result.outside_roi_area_m2, out.c_str());
    return OkStatus();
  }
  std::string stages = fmt::format(" read {:.2f}s", read_s);
  double total_s = read_s;
  for (const auto& [stage, s] : result.seconds) {
    stages += fmt::format(" {} {:.2f}s", stage, s);
    if (stage.find('/') == std::string::npos) total_s += s;  // parts are not added twice
  }
  const ViewSelectionResult& selection = result.selection;
  std::printf(
      "%s\n",
      fmt::format(
          "views: {} deficient triangles ({:.1f} m^2, {:.1f} m^2 of them not covered by the "
          "photos; {:.1f} m^2 outside the ROI), {} textureless "
          "({:.1f} m^2), {} clusters ({} noise points), {} candidates, {} views chosen ({:.0f} % "
          "of {:.1f} m^2 seen twice) -> {} |{} | total {:.2f}s",
          deficient.triangles, deficient.area_m2, result.uncovered.area_m2,
          result.outside_roi_area_m2, textureless.triangles, textureless.area_m2,
          result.num_clusters, result.num_noise, result.num_candidates, selection.chosen.size(),
          selection.total_area_m2 > 0 ? 100.0 * selection.covered_area_m2 / selection.total_area_m2
                                      : 0.0,
          selection.total_area_m2, out.string(), stages, total_s)
          .c_str());
  return OkStatus();
}

FlagNames ViewsFlagNames() {
  // What the library's messages call this command's flags (flag_names.h).
  return {{"distance_factors", "--distance-factors"},
          {"gsd_tolerance", "--gsd-tolerance"},
          {"epsilon_m", "--epsilon"},
          {"min_gimbal_pitch_deg", "--gimbal-range min"},
          {"max_gimbal_pitch_deg", "--gimbal-range max"},
          {"hypothesis_weight", "--hypotheses"},
          {"image_margin", "--image-margin"},
          {"max_angle_deg", "--max-angle"},
          {"max_edge_length_m", "--max-edge"},
          {"max_incidence_deg", "--max-incidence"},
          {"max_points", "--max-points"},
          {"min_points", "--min-points"},
          {"max_samples_per_target", "--max-samples"},
          {"min_gain_footprint_fraction", "--min-gain"},
          {"practical_angle_deg", "--practical-angle"},
          {"num_sphere_points", "--sphere-points"},
          {"wide_angle_deg", "--wide-angle"},
          {"target_gsd_m_per_px", "--gsd"},
          {"clearance_m", "--clearance"},
          {"resolution_m", "--resolution"},
          {"z_min_m", "--min-height"},
          {"z_max_m", "--max-height"},
          {"min_height_m", "--min-height"},
          {"max_height_m", "--max-height"}};
}

}  // namespace

Command RegisterViews(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "views",
      "Plan the next photos: find the surface with too little detail, cluster it, and choose "
      "views with a clear line of sight at the target GSD (thesis 2.3)");
  auto args = std::make_shared<ViewsArgs>();
  sub->add_option("--mesh", args->mesh, "Preview mesh (or model) in ENU metres")->required();
  sub->add_option("--model", args->model,
                  "COLMAP model of the photos taken so far (textureless test; its camera is the "
                  "default --camera)");
  sub->add_option("--roi", args->roi, "Region of interest: x1,y1;x2,y2;... | rect:... | @file");
  sub->add_option("--home", args->home,
                  "Take-off point x,y,z: the views are only those a flight from there reaches "
                  "(plan's flight zone), and it is kept for plan");
  sub->add_option("--camera", args->camera, "Camera MODEL,W,H,params or a preset");
  sub->add_option("--gsd", args->gsd_m_per_px, "Target ground sample distance, metres per pixel")
      ->required();
  sub->add_option("--clearance", args->clearance_m, "Minimum distance of a view from the mesh, m")
      ->capture_default_str();
  sub->add_option("--method", args->method, "thesis (two random views per cluster) or coverage")
      ->check(CLI::IsMember({"thesis", "coverage"}))
      ->capture_default_str();
  sub->add_option("--target", args->target,
                  "deficient (large triangles only), uncovered (also the small ones the --model "
                  "photos do not cover: two views at the GSD, 5 degrees apart) or all (full "
                  "coverage of the model); default: uncovered with --model, deficient without")
      ->check(CLI::IsMember({"deficient", "uncovered", "all"}));
  sub->add_option("--max-edge", args->max_edge_m,
                  "A triangle with an edge longer than this has too little detail, m")
      ->capture_default_str();
  sub->add_option("--practical-angle", args->practical_angle_deg,
                  "Views within this angle of a cluster's normal, degrees")
      ->capture_default_str();
  sub->add_option("--wide-angle", args->wide_angle_deg,
                  "A cluster with fewer than two feasible views within the practical angle takes "
                  "them from this wider cone, degrees (at or below --practical-angle: off)")
      ->capture_default_str();
  sub->add_option("--epsilon", args->epsilon_m, "DBSCAN radius, m")->capture_default_str();
  sub->add_option("--min-points", args->min_points, "DBSCAN MinPoints")->capture_default_str();
  sub->add_option("--max-points", args->max_points, "DBSCAN MaxPoints (0 = unlimited)")
      ->capture_default_str();
  sub->add_option("--max-angle", args->max_angle_deg, "DBSCAN MaxAngle, degrees")
      ->capture_default_str();
  sub->add_option("--sphere-points", args->sphere_points,
                  "Fibonacci sphere size the candidate cones are cut from (whole sphere)")
      ->capture_default_str();
  sub->add_option("--max-samples", args->max_samples,
                  "Surface samples per cluster used to score views (0 = all)")
      ->capture_default_str();
  sub->add_option("--min-gain", args->min_gain,
                  "The least a view must add, as a fraction of one photo's footprint per 3 s "
                  "of flight (hover and photo); travel counts too")
      ->capture_default_str();
  sub->add_option("--flight-roi", args->flight_roi,
                  "Where the drone may fly (plan's --roi; default with --home: the ROI and home "
                  "grown by two clearances and 5 m, as scan flies): views lie there, and with "
                  "--home only where the flight zone reaches");
  AddFlightSpaceOptions(*sub, args->space);
  sub->add_option("--gimbal-range", args->gimbal_range,
                  "The gimbal's pitch range MIN,MAX, degrees from the horizon (-90 = nadir; "
                  "default -90,30); views that would need more are not offered")
      ->capture_default_str();
  sub->add_option("--max-incidence", args->max_incidence_deg,
                  "A view sees a sample within this angle of its normal, degrees (the evaluation "
                  "allows 60; less is a margin for a preview's normals)")
      ->capture_default_str();
  sub->add_option("--gsd-tolerance", args->gsd_tolerance,
                  "A view sees a sample up to the GSD times this (the evaluation allows 1.5)")
      ->capture_default_str();
  sub->add_option("--image-margin", args->image_margin,
                  "Samples count only this fraction of the image inside its edges")
      ->capture_default_str();
  sub->add_option("--distance-factors", args->distance_factors,
                  "Candidate rings at these multiples of the GSD's distance (comma separated)")
      ->delimiter(',')
      ->capture_default_str();
  sub->add_option("--hypotheses", args->hypothesis_weight,
                  "Weight of the upright and level orientation hypotheses of each target sample "
                  "(the preview's normals may be off; 0 = off)")
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "Seed of the thesis method's random choice")
      ->capture_default_str();
  sub->add_option("--out", args->out, "views.json to write (and views.ply beside it)")->required();
  return {.name = "views",
          .app = sub,
          .run = NamingFlags([args] { return Run(*args); }, ViewsFlagNames())};
}

}  // namespace scanplan::cli
