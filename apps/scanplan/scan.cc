// scanplan scan [--scene GT | --kind castle] --out DIR: the automatic scan
// loop in the simulator (pipeline/scan_loop.h): survey, fly, reconstruct,
// plan views and flights, fly again, until nothing is left to photograph.
// Killed at any point, the same command resumes.

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "cli_parse.h"
#include "command.h"
#include "flag_names.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/io/obj_writer.h"
#include "scanplan/pipeline/scan_loop.h"
#include "scanplan/sim/scenes.h"
#include "scanplan/util/file_util.h"

namespace scanplan::cli {
namespace {

namespace fs = std::filesystem;

// The text inputs that need parsing (or name the bundled scene); every
// other flag binds to a field of ScanOptions itself.
struct ScanInputs {
  std::string scene;
  std::string kind = "castle";
  std::string roi;
  std::string home;
  std::string camera = "sim640";
  std::string out = "scan";
  // A user's mesh (--scene without a .scene.json sidecar).
  std::string up = "auto";
  double scale = 1.0;
  bool no_ground = false;
  std::string scene_texture;
  bool flip_texture_v = false;
};

Status Run(const ScanInputs& args, ScanOptions options) {
  const fs::path out = args.out;
  // Options that cannot work are refused before anything is written.
  ASSIGN_OR_RETURN(options.camera, ParseCamera(args.camera, "--camera"));
  if (options.target_gsd_m_per_px > 0.0 && options.clearance_m > 0.0) {
    RETURN_IF_ERROR(
        CheckGsdKeepsClearance(options.camera, options.target_gsd_m_per_px, options.clearance_m));
  }
  // The scene: the given mesh, or the bundled procedural one written into
  // the work folder once, after every option is checked (a refused run
  // leaves no folder behind).
  std::optional<SceneInfo> info;
  std::function<Status()> write_scene = [] { return OkStatus(); };
  const fs::path sidecar_of_scene = args.scene + ".scene.json";
  if (!args.scene.empty() && fs::exists(sidecar_of_scene)) {
    options.scene = args.scene;
    ASSIGN_OR_RETURN(SceneInfo read, ReadSceneInfo(sidecar_of_scene));
    info = std::move(read);
  } else if (!args.scene.empty()) {
    // A user's mesh: turned z up and scaled, a ground added below it when it
    // has none, written into the work folder once (the loop reads that);
    // the ROI and home default from its bounds.
    ASSIGN_OR_RETURN(const UpAxis up, ParseUpAxis(args.up, args.scene));
    StatusOr<TriangleMesh> mesh = ReadMesh(
        args.scene,
        MeshReadOptions{.texture_path = args.scene_texture, .flip_texture_v = args.flip_texture_v});
    if (!mesh.ok()) return mesh.status().WithContext("--scene");
    StatusOr<UserScene> user = SceneFromUserMesh(
        std::move(mesh).value(),
        UserSceneOptions{
            .up = up, .scale = args.scale, .add_ground = !args.no_ground, .seed = options.seed});
    if (!user.ok()) return user.status().WithContext("--scene " + args.scene);
    options.scene = out / "scene" / (fs::path(args.scene).stem().string() + ".obj");
    if (!fs::exists(options.scene)) {
      write_scene = [mesh = std::move(user->mesh), path = options.scene] {
        return WriteObj(mesh, path, ObjWriteOptions{});
      };
    }
    info = SceneInfo{.roi_polygon_xy = user->roi_polygon_xy, .home = user->home};
  } else {
    ASSIGN_OR_RETURN(const SceneKind kind, ParseSceneKind(args.kind));
    options.scene = out / "scene" / (args.kind + ".obj");
    const fs::path sidecar = options.scene.string() + ".scene.json";
    if (fs::exists(sidecar)) {
      ASSIGN_OR_RETURN(SceneInfo read, ReadSceneInfo(sidecar));
      info = std::move(read);
    } else {
      ASSIGN_OR_RETURN(Scene scene, BuildScene(kind, SceneOptions{.seed = options.seed}));
      info = scene.info;
      write_scene = [scene = std::move(scene), path = options.scene, sidecar]() -> Status {
        RETURN_IF_ERROR(WriteObj(scene.mesh, path, ObjWriteOptions{}));
        return WriteFileAtomically(sidecar, SceneInfoToJson(scene.info));
      };
    }
  }
  if (!args.roi.empty()) {
    ASSIGN_OR_RETURN(options.roi, ParseRoi(args.roi, "--roi"));
  } else if (info) {
    options.roi.vertices = info->roi_polygon_xy;
  } else {
    return InvalidArgumentError(fmt::format("--roi is needed for {}", args.scene));
  }
  if (!args.home.empty()) {
    ASSIGN_OR_RETURN(options.home, ParseVector3(args.home, "--home"));
  } else if (info) {
    options.home = info->home;
  } else {
    return InvalidArgumentError(fmt::format("--home is needed for {}", args.scene));
  }
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(write_scene());

  ASSIGN_OR_RETURN(const ScanResult result, RunScan(options, out));
  std::string table = "iteration  step     seconds\n";  // (r): done by an earlier run
  for (const ScanStepTime& t : result.times) {
    table += fmt::format("{:>9}  {:<7} {:>8}\n",
                         t.iteration < 0 ? std::string("qgc") : std::to_string(t.iteration), t.step,
                         fmt::format("{:.1f}{}", t.seconds, t.resumed ? " (r)" : ""));
  }
  std::printf("%s", table.c_str());
  std::string figures =
      "iteration  photos  flights  length_m  time_min  min_clear_m  covered%  single%  "
      "points  compl10cm%\n";
  for (const ScanIteration& it : result.per_iteration) {
    figures += fmt::format(
        "{:>9}  {:>6}  {:>7}  {:>8.0f}  {:>8.1f}  {:>11.2f}  {:>8.1f}  {:>7.1f}  "
        "{:>6}  {:>10.1f}\n",
        it.iteration, it.total_photos, it.flights, it.length_m, it.time_s / 60.0,
        it.min_clearance_m, 100.0 * it.covered_of_coverable, 100.0 * it.single_view_of_coverable,
        it.points, 100.0 * it.completeness_10cm);
  }
  if (result.thesis) {
    const ScanIteration& t = result.thesis->per_iteration.back();
    figures += fmt::format(
        "{:>9}  {:>6}  {:>7}  {:>8.0f}  {:>8.1f}  {:>11.2f}  {:>8.1f}  {:>7.1f}  "
        "{:>6}  {:>10.1f}\n",
        "thesis", t.total_photos, t.flights, t.length_m, t.time_s / 60.0, t.min_clearance_m,
        100.0 * t.covered_of_coverable, 100.0 * t.single_view_of_coverable, t.points,
        100.0 * t.completeness_10cm);
  }
  if (result.baseline_qgc) {
    const ScanIteration& q = *result.baseline_qgc;
    figures += fmt::format(
        "{:>9}  {:>6}  {:>7}  {:>8.0f}  {:>8.1f}  {:>11.2f}  {:>8.1f}  {:>7.1f}  {}\n", "qgc",
        q.total_photos, q.flights, q.length_m, q.time_s / 60.0, q.min_clearance_m,
        100.0 * q.covered_of_coverable, 100.0 * q.single_view_of_coverable,
        q.reconstructed ? fmt::format("{:>6}  {:>10.1f}", q.points, 100.0 * q.completeness_10cm)
                        : std::string("(not reconstructed)"));
  }
  std::printf("%s", figures.c_str());
  std::printf("scan: %d iteration%s after the survey, %d photos, stopped: %s -> %s\n",
              result.iterations, result.iterations == 1 ? "" : "s", result.photos,
              std::string(StopReasonName(result.stopped)).c_str(), (out / "report.md").c_str());
  return OkStatus();
}

FlagNames ScanFlagNames() {
  // What the library's messages call this command's flags (flag_names.h).
  return {{"altitude_m", "--altitude"},
          {"min_altitude_m", "the lowest survey altitude"},
          {"max_altitude_m", "the highest survey altitude"},
          {"clearance_m", "--clearance"},
          {"edge_extension_m", "--edge-extension"},
          {"free_space: ", ""},
          {"recon: ", ""},
          {"closing_cells", "--free-space-closing"},
          {"erosion_cells", "--free-space-erosion"},
          {"target_gsd_m_per_px", "--gsd"},
          {"hypothesis_weight", "--hypotheses"},
          {"max_num_features", "--max-features"},
          {"num_threads", "--colmap-threads"},
          {"max_flight_time_s", "--max-flight-time-s"},
          {"max_iterations", "--max-iterations"},
          {"min_coverage_gain", "--min-coverage-gain"},
          {"min_view_gain", "--min-gain"},
          {"point_margin_m", "--point-margin"},
          {"point_rise_m", "--point-rise"},
          {"practical_angle_deg", "--practical-angle"},
          {"target_coverage", "--target-coverage"},
          {"wide_angle_deg", "--wide-angle"}};
}

}  // namespace

Command RegisterScan(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "scan",
      "The automatic scan loop in the simulator: survey, fly, reconstruct, plan views and "
      "flights, fly again; resumes where a killed run stopped");
  auto args = std::make_shared<ScanInputs>();
  auto options = std::make_shared<ScanOptions>();
  // The command line's one preset of its own: the comparisons run unless
  // --no-baseline (a library caller opts in).
  options->baseline_qgc = true;
  sub->add_option(
      "--scene", args->scene,
      "Ground-truth scene mesh (default: the bundled --kind scene, written into --out)");
  sub->add_option("--up", args->up,
                  "The --scene mesh's up axis: auto (y for glTF, by its specification; z "
                  "otherwise), y or z")
      ->check(CLI::IsMember({"auto", "y", "z"}))
      ->capture_default_str();
  sub->add_option("--scale", args->scale, "Metres per unit of the --scene mesh")
      ->capture_default_str();
  sub->add_flag("--no-ground", args->no_ground,
                "Do not add a textured ground plane below a --scene mesh that has none");
  sub->add_option("--scene-texture", args->scene_texture,
                  "Colour map for a --scene mesh that carries none (e.g. a scan's separate JPEG)");
  sub->add_flag("--flip-texture-v", args->flip_texture_v,
                "The --scene mesh's texture rows are upside down (v = 1 - v)");
  sub->add_option("--kind", args->kind,
                  "Bundled scene when no --scene: castle, boat, temple, block")
      ->capture_default_str();
  sub->add_option("--roi", args->roi, "Region to scan (default: the scene's suggested ROI)");
  sub->add_option("--home", args->home, "Take-off point x,y,z (default: the scene's)");
  sub->add_option("--camera", args->camera, "Camera MODEL,W,H,params or a preset")
      ->capture_default_str();
  sub->add_option_function<double>(
         "--altitude", [options](double altitude) { options->survey.altitude_m = altitude; },
         "Survey altitude, m")
      ->default_str(fmt::format("{:g}", *DefaultScanSurvey().altitude_m));
  sub->add_option_function<std::string>(
         "--survey",
         [options](const std::string& survey) { options->survey.oblique = survey == "oblique"; },
         "oblique (a nadir lawn-mower and four 45 degree passes looking N, E, S and W: "
         "points on walls, edges and upright parts, which the first flights keep clear "
         "of) or nadir (the lawn-mower only, 4-5 times fewer photos)")
      ->check(CLI::IsMember({"oblique", "nadir"}))
      ->default_str("oblique");
  sub->add_option("--gsd", options->target_gsd_m_per_px, "Target GSD on the model, m/px")
      ->capture_default_str();
  sub->add_option("--clearance", options->clearance_m, "Least distance from the model, m")
      ->capture_default_str();
  sub->add_option("--point-margin", options->point_margin_m,
                  "Flights keep the clearance plus this from every model point, m (0: from the "
                  "preview mesh only)")
      ->capture_default_str();
  sub->add_option("--edge-extension", options->edge_extension_m,
                  "And that far past the edges of the points (a wall's top row, a roof's last "
                  "row), where the surface goes on, m (0: not past them)")
      ->capture_default_str();
  sub->add_option("--point-rise", options->point_rise_m,
                  "And that far over the points that top their neighbours (a wall's points stop "
                  "below its crest), m")
      ->capture_default_str();
  sub->add_option("--max-iterations", options->max_iterations, "Iterations after the survey")
      ->capture_default_str();
  sub->add_option_function<std::string>(
         "--method",
         [options](const std::string& method) {
           options->method = ParseScanMethod(method).value();
         },
         "default or thesis")
      ->check(CLI::IsMember({"default", "thesis"}))
      ->default_str("default");
  sub->add_option_function<std::string>(
         "--targets",
         [options](const std::string& targets) {
           options->uncovered_targets = targets == "uncovered";
         },
         "deficient (the preview's large triangles) or uncovered (also its small ones "
         "the photos so far do not cover: more photos, more coverage)")
      ->check(CLI::IsMember({"deficient", "uncovered"}))
      ->default_str("uncovered");
  sub->add_option("--min-gain", options->min_view_gain,
                  "The least a view must add to be flown: a fraction of one photo's footprint "
                  "per 3 s of flight (hover and photo; travel counts too)")
      ->capture_default_str();
  sub->add_option("--hypotheses", options->hypothesis_weight,
                  "Weight of each target sample's upright and level orientation hypotheses (the "
                  "preview's normals may be off; 0 = off)")
      ->capture_default_str();
  sub->add_option("--practical-angle", options->practical_angle_deg,
                  "Views' largest angle from a target's normal, degrees (more: more views, more "
                  "coverage through openings)")
      ->capture_default_str();
  sub->add_option("--wide-angle", options->wide_angle_deg,
                  "A target with fewer than two flyable views within the practical angle takes "
                  "them from this wider cone: walls seen only through a doorway, degrees (at or "
                  "below --practical-angle: off)")
      ->capture_default_str();
  sub->add_option("--max-flight-time-s", options->max_flight_time_s, "Battery: longest flight, s")
      ->capture_default_str();
  sub->add_option("--target-coverage", options->target_coverage,
                  "Stop when this fraction of the coverable surface is covered")
      ->capture_default_str();
  sub->add_option("--min-coverage-gain", options->min_coverage_gain,
                  "Stop when an iteration newly covers less than this fraction of the coverable "
                  "surface")
      ->capture_default_str();
  sub->add_option("--max-features", options->recon.max_num_features,
                  "SIFT features per photo (COLMAP)")
      ->capture_default_str();
  AddColmapThreadsOption(sub, &options->recon.colmap.num_threads);
  sub->add_flag_callback(
      "--colmap-matcher", [options] { options->recon.guided_matching = false; },
      "Match with COLMAP's brute-force matcher, not the pose-guided one (features near "
      "the epipolar line the known poses predict)");
  sub->add_option("--free-space-closing", options->free_space.closing_cells,
                  "Known free space: closing of the lines of sight, cells of 0.5 m")
      ->capture_default_str();
  sub->add_option("--free-space-erosion", options->free_space.erosion_cells,
                  "Known free space: margin from points and unseen space, cells of 0.5 m")
      ->capture_default_str();
  sub->add_flag("--compare-thesis", options->compare_thesis,
                "Also run the loop with the thesis's choices from the same survey (in OUT/thesis)");
  sub->add_flag_callback(
      "--no-baseline", [options] { options->baseline_qgc = false; },
      "Skip the baselines (the QGroundControl-like survey + structure scan with as many "
      "photos, and the strong double grid + obliques + rings swept in density)");
  sub->add_flag("--baseline-recon", options->baseline_recon,
                "Also reconstruct the QGroundControl-like baseline with COLMAP (its accuracy and "
                "completeness; as long again as the loop's reconstructions)");
  sub->add_flag_callback(
      "--no-baseline-recon", [options] { options->baseline_recon = false; },
      "Do not reconstruct the baseline (the default; kept for scripts)");
  sub->add_option("--seed", options->seed, "Seed of the scene and the planners")
      ->capture_default_str();
  sub->add_option("--out", args->out, "Work folder (resumed when it exists)")
      ->capture_default_str();
  return {.name = "scan",
          .app = sub,
          .run = NamingFlags([args, options] { return Run(*args, *options); }, ScanFlagNames())};
}

}  // namespace scanplan::cli
