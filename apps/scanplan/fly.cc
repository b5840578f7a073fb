// scanplan fly --scene GT --mission M --out DIR: flies a mission in the
// simulator. Checks every metre of every flight against the ground-truth
// scene (sim/flight_check.h: exact segment-to-mesh distances), writes
// DIR/flight_report.json, then renders the photo of every capture waypoint
// with the mission's camera at the waypoint's pose (sim/render_set.h):
// DIR/images/fNN_wNNNN.<jpg|png>, DIR/sparse (the TRUE poses, COLMAP TXT)
// and, with --depth, DIR/depth. Exit code 1 when a segment violates the
// clearance (nothing is rendered) unless --allow-collisions.

#include "scanplan/sim/fly.h"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command.h"
#include "flag_names.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/io/mission.h"
#include "scanplan/sim/flight_check.h"
#include "scanplan/sim/render_set.h"
#include "scanplan/sim/renderer.h"
#include "scanplan/util/file_util.h"
#include "scanplan/util/log.h"
#include "scanplan/util/progress.h"

namespace scanplan::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

struct FlyArgs {
  std::string scene;
  std::string mission;
  std::string out;
  double drone_radius_m = FlightCheckOptions{}.drone_radius_m;
  double margin_m = FlightCheckOptions{}.margin_m;
  std::string format = "jpg";
  int samples = RenderOptions{}.samples_per_axis;
  bool depth = false;
  bool allow_collisions = false;
  std::string name_prefix;
};

std::string Point(const Eigen::Vector3d& v) {
  return fmt::format("({:.3f}, {:.3f}, {:.3f})", v.x(), v.y(), v.z());
}

std::string Summary(const Mission& mission, const FlightCheckResult& check, size_t photos,
                    const fs::path& out) {
  const std::string min =
      check.min_flight >= 0
          ? fmt::format("min clearance {:.3f} m at {} (flight {} segment {})",
                        check.min_clearance_m, Point(check.min_clearance_position),
                        check.min_flight, check.min_segment)
          : std::string("nothing to check");
  return fmt::format(
      "fly: {} flight{}, {} segments, {:.1f} m, {}, {} violation{}, {} photo{} -> {}",
      mission.flights.size(), mission.flights.size() == 1 ? "" : "s", check.segments_checked,
      check.path_length_m, min, check.violations.size(), check.violations.size() == 1 ? "" : "s",
      photos, photos == 1 ? "" : "s", out.string());
}

Status Run(const FlyArgs& args) {
  const FlightCheckOptions check_options{.drone_radius_m = args.drone_radius_m,
                                         .margin_m = args.margin_m};
  RETURN_IF_ERROR(check_options.Check());
  const RenderOptions render_options{.samples_per_axis = args.samples};
  RETURN_IF_ERROR(render_options.Check());
  const RenderSetOptions set_options{.image_format = args.format,
                                     .write_depth = args.depth,
                                     // Flying with --allow-collisions renders whatever the camera
                                     // sees, from inside a solid too.
                                     .refuse_inside_views = !args.allow_collisions};
  RETURN_IF_ERROR(set_options.Check());

  const FlyOptions fly_options{.check = check_options,
                               .render_set = set_options,
                               .allow_collisions = args.allow_collisions,
                               .name_prefix = args.name_prefix,
                               .scene_name = args.scene,
                               .mission_name = args.mission};
  RETURN_IF_ERROR(fly_options.Check());
  ASSIGN_OR_RETURN(const Mission mission, ReadMission(args.mission));
  ASSIGN_OR_RETURN(TriangleMesh mesh, ReadMesh(args.scene));
  ASSIGN_OR_RETURN(const std::unique_ptr<Renderer> renderer,
                   Renderer::Create(std::move(mesh), render_options));
  ProgressBar bar;
  const fs::path out = args.out;
  ASSIGN_OR_RETURN(const FlyResult result,
                   FlyMission(mission, *renderer, out, fly_options, bar.AsCallback()));
  std::printf("%s\n", Summary(mission, result.check, result.photos.size(), out).c_str());
  if (!args.allow_collisions) {
    const Status violation = FlightViolationError(result.check, out / "flight_report.json");
    if (!violation.ok()) {
      return FailedPreconditionError(violation.message() + " (here: pass --allow-collisions)");
    }
  }
  return OkStatus();
}

FlagNames FlyFlagNames() {
  // What the library's messages call this command's flags (flag_names.h).
  return {{"drone_radius_m", "--drone-radius"},
          {"margin_m", "--margin"},
          {"name_prefix", "--name-prefix"}};
}

}  // namespace

Command RegisterFly(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "fly",
      "Fly a mission in the simulator: check every segment's clearance against the ground-truth "
      "scene exactly, then render the photo of every capture waypoint (images + true poses)");
  auto args = std::make_shared<FlyArgs>();
  sub->add_option("--scene", args->scene,
                  "Ground-truth scene mesh (PLY, OBJ, glTF/GLB, STL) in the mission's ENU frame")
      ->required();
  sub->add_option("--mission", args->mission, "Mission to fly (mission.json)")->required();
  sub->add_option("--out", args->out,
                  "Output folder: flight_report.json, images/, sparse/ (true poses), depth/")
      ->required();
  sub->add_option("--drone-radius", args->drone_radius_m,
                  "Radius of the sphere holding the drone, metres")
      ->capture_default_str();
  sub->add_option("--margin", args->margin_m,
                  "Safety margin on top of the radius, metres; every segment must keep "
                  "radius + margin from the scene")
      ->capture_default_str();
  sub->add_option("--format", args->format, "Photo format")
      ->check(CLI::IsMember({"jpg", "png"}))
      ->capture_default_str();
  sub->add_option("--samples", args->samples, "Supersampling: N x N rays per pixel")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  sub->add_option("--name-prefix", args->name_prefix,
                  "Put this before every photo name (the scan loop uses \"iNN_\")");
  sub->add_flag("--depth", args->depth, "Also write COLMAP depth maps (depth/<name>.bin)");
  sub->add_flag("--allow-collisions", args->allow_collisions,
                "Report clearance violations but render the photos anyway (exit code 0)");
  return Command{.name = "fly",
                 .app = sub,
                 .run = NamingFlags([args]() -> Status { return Run(*args); }, FlyFlagNames())};
}

}  // namespace scanplan::cli
