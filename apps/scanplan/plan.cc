// scanplan plan --mesh MESH --views views.json --home x,y,z --roi ... --out mission.json:
// the flight through the chosen views (thesis 2.4): flight zone, safe legs,
// metric closure, tour, battery split, waypoints.

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "cli_parse.h"
#include "command.h"
#include "flag_names.h"
#include "flight_space.h"
#include "scanplan/analysis/planning_obstacles.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/io/mission.h"
#include "scanplan/mission/view_mission.h"
#include "scanplan/recon/free_space.h"
#include "scanplan/util/file_util.h"
#include "scanplan/viewpoints/view_plan.h"

namespace scanplan::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

struct PlanArgs {
  std::string mesh;
  std::string views;
  std::string home;
  std::string roi;
  std::string points;  // a COLMAP model whose points the flight keeps clear of too
  double point_margin_m = PlanningObstacleOptions{}.point_margin_m;
  double edge_extension_m = PlanningObstacleOptions{}.edge_extension_m;
  double point_rise_m = PlanningObstacleOptions{}.rise_m;
  FlightSpaceArgs space;
  std::string method = "default";
  std::optional<double> clearance_m;  // default: the views file's
  double max_flight_time_s = ViewMissionOptions{}.max_flight_time_s;
  double speed_mps = FlightTimeModelOptions{}.cruise_speed_mps;
  int neighbours = MetricGraphOptions{}.neighbours;
  // A cap only: the round limit ends the search first, so the mission is
  // the same on any machine.
  double tour_time_limit_s = 10.0;
  int64_t tour_rounds = TourOptions{}.max_rounds;
  uint64_t seed = 1;
  std::string out;
};

std::string IdList(const std::vector<int>& ids) {
  std::string text;
  for (size_t i = 0; i < ids.size() && i < 10; ++i)
    text += (i ? ", " : "") + std::to_string(ids[i]);
  if (ids.size() > 10) text += ", ...";
  return text;
}

Status Run(const PlanArgs& args) {
  ASSIGN_OR_RETURN(const ViewPlan plan, ReadViewPlan(args.views));
  Eigen::Vector3d home;
  if (!args.home.empty()) {
    ASSIGN_OR_RETURN(home, ParseVector3(args.home, "--home"));
  } else if (plan.home) {
    home = *plan.home;
  } else {
    return InvalidArgumentError(fmt::format(
        "--home is needed: {} has no home (pass --home x,y,z, the take-off point)", args.views));
  }
  ASSIGN_OR_RETURN(const Polygon2d roi, ParseRoi(args.roi, "--roi"));
  const double clearance = args.clearance_m.value_or(plan.clearance_m);
  if (!(clearance > 0.0) || !std::isfinite(clearance)) {
    return InvalidArgumentError(
        args.clearance_m
            ? fmt::format("--clearance = {} must be > 0 metres", clearance)
            : fmt::format("{}: clearance_m = {} must be > 0 to plan a flight; pass --clearance",
                          args.views, clearance));
  }
  // The model: a mesh, or a point cloud (its points become obstacles).
  ASSIGN_OR_RETURN(const auto surface,
                   ReadMeshOrPointCloud(args.mesh, MeshReadOptions{.skip_textures = true}));
  const bool is_cloud = std::holds_alternative<PointCloud>(surface);
  ASSIGN_OR_RETURN(TriangleMesh obstacles, ObstaclesOf(surface, args.space.cloud_margin_m));
  if (!(args.point_margin_m >= 0.0) || !std::isfinite(args.point_margin_m)) {
    return InvalidArgumentError(
        fmt::format("--point-margin = {} must be >= 0 metres", args.point_margin_m));
  }
  if (!(args.edge_extension_m >= 0.0) || !std::isfinite(args.edge_extension_m)) {
    return InvalidArgumentError(
        fmt::format("--edge-extension = {} must be >= 0 metres", args.edge_extension_m));
  }
  if (!(args.point_rise_m >= 0.0) || !std::isfinite(args.point_rise_m)) {
    return InvalidArgumentError(
        fmt::format("--point-rise = {} must be >= 0 metres", args.point_rise_m));
  }
  // What the flight keeps the clearance from: the model, and with --points
  // each of the model's points grown by the margin (analysis/planning_obstacles.h).
  if (!args.points.empty()) {
    StatusOr<ColmapModel> model = ReadColmapModel(args.points);
    if (!model.ok()) return model.status().WithContext("--points");
    obstacles = PlanningObstacles(obstacles, ModelPointPositions(*model, kObstacleMinTrackLength),
                                  {.point_margin_m = args.point_margin_m,
                                   .edge_extension_m = args.edge_extension_m,
                                   .rise_m = args.point_rise_m});
  }
  ASSIGN_OR_RETURN(const std::unique_ptr<FlightSpace> space,
                   MakeFlightSpace(obstacles, roi, clearance, home, args.space));

  ViewMissionOptions options;
  options.method = args.method == "thesis" ? FlightPlanMethod::kThesis : FlightPlanMethod::kDefault;
  options.zone = space->zone_options;
  options.region = space->region;
  options.graph.neighbours = args.neighbours;
  options.tour.time_limit_s = args.tour_time_limit_s;
  options.tour.max_rounds = args.tour_rounds;
  options.tour.seed = args.seed;
  options.flight_time.cruise_speed_mps = args.speed_mps;
  options.max_flight_time_s = args.max_flight_time_s;
  RETURN_IF_ERROR(options.Check());
  const RayCaster& caster = *space->caster;
  const PointPredicate& known_free = space->known_free;

  ASSIGN_OR_RETURN(ViewMissionResult result,
                   PlanViewMission(caster, plan, home, options, known_free));
  Mission& mission = result.mission;
  // Timings go to the summary line only: the mission file must be the same,
  // byte for byte, for the same inputs.
  std::string stages;
  double total_s = 0.0;
  for (const auto& [stage, s] : result.seconds) {
    stages += fmt::format(" {} {:.2f}s", stage, s);
    total_s += s;
  }
  mission.metadata = {
      {"generator", "scanplan plan"},
      {"views_file", args.views},
      {"mesh", args.mesh},
      {"model_is_point_cloud", is_cloud},
      {"cloud_margin_m",
       is_cloud ? ordered_json(args.space.cloud_margin_m) : ordered_json(nullptr)},
      {"method", args.method},
      {"clearance_m", clearance},
      {"points", args.points.empty() ? ordered_json(nullptr) : ordered_json(args.points)},
      {"point_margin_m",
       args.points.empty() ? ordered_json(nullptr) : ordered_json(args.point_margin_m)},
      {"edge_extension_m",
       args.points.empty() ? ordered_json(nullptr) : ordered_json(args.edge_extension_m)},
      {"point_rise_m",
       args.points.empty() ? ordered_json(nullptr) : ordered_json(args.point_rise_m)},
      {"resolution_m", args.space.resolution_m},
      {"max_flight_time_s", args.max_flight_time_s},
      {"summary",
       {{"views", result.num_views},
        {"flown", result.num_flown},
        {"outside_zone", result.outside_zone},
        {"disconnected", result.disconnected},
        {"beyond_battery", result.beyond_battery},
        {"flights", mission.flights.size()},
        {"length_m", result.length_m},
        {"time_s", result.time_s},
        {"tour_length_m", result.tour_length_m},
        {"mean_leg_ratio", result.mean_leg_ratio},
        {"min_clearance_m", result.min_clearance_m},
        {"reachable_cells", result.reachable_cells},
        {"legs_planned", result.legs_planned}}},
  };
  // The model's frame on the globe travels on to export: recon writes its
  // origin in report.json beside the sparse model given as --points.
  if (!args.points.empty()) {
    const fs::path report = fs::path(args.points).parent_path() / "report.json";
    if (fs::exists(report)) {
      ASSIGN_OR_RETURN(const std::string text, ReadTextFile(report, "recon report"));
      const ordered_json json = ordered_json::parse(text, nullptr, /*allow_exceptions=*/false);
      if (json.is_object() && json.contains("origin") && json.at("origin").is_object()) {
        FieldReader origin(json.at("origin"), "origin", report.string());
        mission.origin = GeodeticPoint{.latitude_deg = origin.Number("latitude_deg"),
                                       .longitude_deg = origin.Number("longitude_deg"),
                                       .height_m = origin.Number("height_m")};
        RETURN_IF_ERROR(origin.status());
      }
    }
  }
  RETURN_IF_ERROR(WriteMission(mission, args.out));
  std::printf("%s\n",
              fmt::format("plan: {} views, {} flown ({} outside the zone, {} cut off, {} beyond "
                          "the battery), {} flights, {:.0f} m, {:.0f} s, min clearance {:.2f} m "
                          "(r = {} m) -> {} |{} | total {:.2f}s",
                          result.num_views, result.num_flown, result.outside_zone.size(),
                          result.disconnected.size(), result.beyond_battery.size(),
                          mission.flights.size(), result.length_m, result.time_s,
                          result.min_clearance_m, clearance, args.out, stages, total_s)
                  .c_str());
  if (!result.outside_zone.empty()) {
    std::fprintf(stderr, "plan: views outside the flight zone, not flown: %s\n",
                 IdList(result.outside_zone).c_str());
  }
  if (!result.disconnected.empty()) {
    std::fprintf(stderr, "plan: views no safe leg reaches, not flown: %s\n",
                 IdList(result.disconnected).c_str());
  }
  if (!result.beyond_battery.empty()) {
    std::fprintf(stderr, "plan: views beyond one battery's reach, not flown: %s\n",
                 IdList(result.beyond_battery).c_str());
  }
  return OkStatus();
}

FlagNames PlanFlagNames() {
  // What the library's messages call this command's flags (flag_names.h).
  return {{"max_flight_time_s", "--max-flight-time-s"},
          {"z_min_m", "--min-height"},
          {"z_max_m", "--max-height"},
          {"neighbours", "--neighbours"},
          {"resolution_m", "--resolution"},
          {"clearance_m", "--clearance"},
          {"cruise_speed_mps", "--speed"},
          {"max_rounds", "--tour-rounds"},
          {"time_limit_s", "--tour-time-limit-s"},
          {"hover_time_s", "--hover"},
          {"photo_time_s", "--photo-time"},
          {"cloud_margin_m", "--cloud-margin"},
          {"point_margin_m", "--point-margin"},
          {"edge_extension_m", "--edge-extension"},
          {"point_rise_m", "--point-rise"}};
}

}  // namespace

Command RegisterPlan(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "plan",
      "Plan the flights through the chosen views: flight zone, safe legs, tour, battery split "
      "(thesis 2.4)");
  auto args = std::make_shared<PlanArgs>();
  sub->add_option("--mesh", args->mesh,
                  "The model the flight must keep clear of (ENU metres): a mesh, or a point cloud "
                  "(PLY without faces; its points are kept --cloud-margin farther)")
      ->required();
  sub->add_option("--views", args->views, "views.json from scanplan views")->required();
  sub->add_option("--home", args->home, "Take-off point x,y,z (default: the views file's)");
  sub->add_option("--roi", args->roi, "Where the drone may fly: x1,y1;x2,y2;... | rect:... | @file")
      ->required();
  sub->add_option("--clearance", args->clearance_m,
                  "Least distance from the model, m (default: the views file's)");
  AddFlightSpaceOptions(*sub, args->space);
  sub->add_option("--points", args->points,
                  "COLMAP model (the preview's sparse points): the flight also keeps the clearance "
                  "plus --point-margin from each point");
  sub->add_option("--point-margin", args->point_margin_m,
                  "With --points: how much farther from a point than from the mesh, m")
      ->capture_default_str();
  sub->add_option("--edge-extension", args->edge_extension_m,
                  "With --points: keep that margin this far past the edges of the points too "
                  "(a wall's top row), where the surface goes on, m (0: not past them)")
      ->capture_default_str();
  sub->add_option("--point-rise", args->point_rise_m,
                  "With --points: and this far over the points that top their neighbours (a "
                  "wall's crest), m")
      ->capture_default_str();
  sub->add_option("--method", args->method,
                  "default (Lazy Theta* legs, local-search tour) or thesis (A* legs, MST tour)")
      ->check(CLI::IsMember({"default", "thesis"}))
      ->capture_default_str();
  sub->add_option("--max-flight-time-s", args->max_flight_time_s,
                  "Longest flight one battery allows, s")
      ->capture_default_str();
  sub->add_option("--speed", args->speed_mps, "Cruise speed, m/s")->capture_default_str();
  sub->add_option("--neighbours", args->neighbours, "Legs from each view to its k nearest")
      ->capture_default_str();
  sub->add_option("--tour-time-limit-s", args->tour_time_limit_s, "Time for the tour search, s")
      ->capture_default_str();
  sub->add_option("--tour-rounds", args->tour_rounds,
                  "Rounds of the tour search (the limit that keeps it deterministic)")
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "Seed of the tour search")->capture_default_str();
  sub->add_option("--out", args->out, "mission.json to write")->required();
  return {.name = "plan",
          .app = sub,
          .run = NamingFlags([args] { return Run(*args); }, PlanFlagNames())};
}

}  // namespace scanplan::cli
