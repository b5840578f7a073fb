// scanplan scene --kind castle|boat|temple|block --seed N --out FILE.obj:
// writes a procedural ground-truth scene (sim/scenes.h) as OBJ + MTL +
// texture images, and FILE.obj.scene.json with its bounds, suggested ROI,
// home and textureless materials.

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "command.h"
#include "flag_names.h"
#include "scanplan/io/obj_writer.h"
#include "scanplan/sim/scenes.h"
#include "scanplan/util/file_util.h"
#include "scanplan/util/timer.h"

namespace scanplan::cli {
namespace {

namespace fs = std::filesystem;

struct SceneArgs {
  std::string kind;
  uint64_t seed = 1;
  std::string out;
  std::vector<std::string> textureless;
  bool textureless_given = false;
  double max_edge_m = -1.0;  // < 0 = the scene's default
  double texel_size_m = SceneOptions{}.texel_size_m;
  double ground_texel_size_m = SceneOptions{}.ground_texel_size_m;
  int jpeg_quality = ObjWriteOptions{}.jpeg_quality;
  bool png = false;
};

int64_t FileSize(const fs::path& path) {
  std::error_code error;
  const auto size = fs::file_size(path, error);
  return error ? 0 : static_cast<int64_t>(size);
}

Status RunScene(const SceneArgs& args) {
  ASSIGN_OR_RETURN(const SceneKind kind, ParseSceneKind(args.kind));
  const fs::path out = args.out;
  if (LowerExtension(out) != ".obj") {
    return InvalidArgumentError(fmt::format("--out {}: must name an .obj file", args.out));
  }
  SceneOptions options{.seed = args.seed,
                       .texel_size_m = args.texel_size_m,
                       .ground_texel_size_m = args.ground_texel_size_m};
  if (args.textureless_given) {
    std::vector<std::string> parts;
    for (const std::string& part : args.textureless) {
      if (part != "none" && !part.empty()) parts.push_back(part);
    }
    options.textureless_parts = parts;
  }
  if (args.max_edge_m >= 0.0) options.max_edge_m = args.max_edge_m;
  const ObjWriteOptions write_options{
      .texture_extension = args.png ? ".png" : ".jpg",
      .jpeg_quality = args.jpeg_quality,
      .comments = {fmt::format("scanplan scene --kind {} --seed {}", args.kind, args.seed),
                   "frame: local ENU, metres, z up"}};
  RETURN_IF_ERROR(write_options.Check());

  Timer timer;
  StatusOr<Scene> built = BuildScene(kind, options);
  if (!built.ok() && args.textureless_given &&
      built.status().message().find("textureless part") != std::string_view::npos) {
    return built.status().WithContext("--textureless");
  }
  ASSIGN_OR_RETURN(Scene scene, std::move(built));
  const double build_s = timer.ElapsedSeconds();
  timer.Restart();
  RETURN_IF_ERROR(WriteObj(scene.mesh, out, write_options));
  const fs::path sidecar = out.string() + ".scene.json";
  RETURN_IF_ERROR(WriteFileAtomically(sidecar, SceneInfoToJson(scene.info)));
  const double write_s = timer.ElapsedSeconds();

  int64_t bytes = FileSize(out) + FileSize(out.parent_path() / (out.stem().string() + ".mtl"));
  const std::string prefix = out.stem().string() + "_";
  std::error_code error;
  for (const auto& entry :
       fs::directory_iterator(out.has_parent_path() ? out.parent_path() : ".", error)) {
    const std::string file = entry.path().filename().string();
    const std::string ext = LowerExtension(entry.path());
    if (file.rfind(prefix, 0) == 0 && (ext == ".jpg" || ext == ".png"))
      bytes += FileSize(entry.path());
  }
  std::printf("%s", fmt::format("scene {} (seed {}): {} triangles, {} vertices, {} materials, {} "
                                "textures ({:.1f} Mpx), {:.1f} MB; built in {:.1f} s, written in "
                                "{:.1f} s\n  {}\n  {}\n",
                                args.kind, args.seed, scene.mesh.num_triangles(),
                                scene.mesh.num_vertices(), scene.mesh.materials.size(),
                                scene.mesh.textures.size(), scene.info.texture_pixels / 1e6,
                                bytes / 1e6, build_s, write_s, out.string(), sidecar.string())
                        .c_str());
  return OkStatus();
}

FlagNames SceneFlagNames() {
  // What the library's messages call this command's flags (flag_names.h).
  return {{"ground_texel_size_m", "--ground-texel"}, {"texel_size_m", "--texel"}};
}

}  // namespace

Command RegisterScene(CLI::App& app) {
  CLI::App* sub =
      app.add_subcommand("scene",
                         "Write a procedural, textured ground-truth scene (OBJ + MTL + textures + "
                         "<FILE>.scene.json)");
  auto args = std::make_shared<SceneArgs>();
  sub->add_option("--kind", args->kind, "Scene: castle, boat, temple or block")
      ->required()
      ->check(CLI::IsMember({"castle", "boat", "temple", "block"}));
  sub->add_option("--seed", args->seed, "Seed of textures and small variations (default 1)");
  sub->add_option("--out", args->out, "Output .obj file (MTL and textures are written beside it)")
      ->required();
  sub->add_option("--textureless", args->textureless,
                  "Comma-separated parts made plain white and textureless (e.g. tower_ne for "
                  "the castle featureless case); 'none' for none. Default: the scene's own "
                  "(temple: statue_back_wall)")
      ->delimiter(',')
      ->each([args](const std::string&) { args->textureless_given = true; });
  sub->add_option("--max-edge", args->max_edge_m,
                  "Longest triangle edge in metres (0 = no subdivision; default 2, block 2.5)");
  sub->add_option("--texel", args->texel_size_m,
                  "Texel size of buildings and objects in metres (default 0.02)");
  sub->add_option("--ground-texel", args->ground_texel_size_m,
                  "Texel size of terrain, water and ground in metres (default 0.03)");
  sub->add_option("--jpeg-quality", args->jpeg_quality, "JPEG quality of the textures, 1-100")
      ->check(CLI::Range(1, 100));
  sub->add_flag("--png", args->png, "Write lossless PNG textures instead of JPEG");
  return Command{.name = "scene",
                 .app = sub,
                 .run = NamingFlags([args]() { return RunScene(*args); }, SceneFlagNames())};
}

}  // namespace scanplan::cli
