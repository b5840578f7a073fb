// scanplan render --scene FILE --cameras COLMAP_MODEL --out DIR [--format jpg|png]
//   [--samples N] [--no-shadows] [--depth] [--min-clearance M]
//   [--texture PATH --flip-texture-v]
// Renders every image of a COLMAP model (camera + pose + name) of a
// ground-truth scene, as the simulated flight's photos: DIR/images/,
// DIR/sparse/ (the true poses) and with --depth DIR/depth/ (COLMAP depth
// maps). See sim/render_set.h for the layout and the checks: cameras inside
// the scene's geometry, closer than --min-clearance, or farther than 10
// scene diagonals from the scene's bounding box are errors naming the image
// (exit 1).

#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <string>

#include "command.h"
#include "flag_names.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/sim/render_set.h"
#include "scanplan/sim/renderer.h"
#include "scanplan/util/progress.h"

namespace scanplan::cli {

namespace {

FlagNames RenderFlagNames() {
  // What the library's messages call this command's flags (flag_names.h).
  return {{"min_clearance_m", "--min-clearance"}, {"texture_path", "--texture"}};
}

}  // namespace

Command RegisterRender(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "render", "Render the photos of a COLMAP model's cameras from a ground-truth scene mesh");
  struct Args {
    std::string scene;
    std::string cameras;
    std::string out;
    std::string format = "jpg";
    int samples = RenderOptions{}.samples_per_axis;
    bool no_shadows = false;
    bool depth = false;
    double min_clearance_m = 0.0;
    std::string texture;
    bool flip_texture_v = false;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("--scene", args->scene,
                  "Ground-truth scene mesh (PLY, OBJ, glTF/GLB, ...) in the cameras' frame")
      ->required();
  sub->add_option("--cameras", args->cameras,
                  "COLMAP model folder (cameras, images, points3D .txt or .bin): every image is "
                  "rendered with its camera and pose")
      ->required();
  sub->add_option("--out", args->out, "Output folder (images/, sparse/, depth/)")->required();
  sub->add_option("--format", args->format, "Image format")
      ->check(CLI::IsMember({"jpg", "png"}))
      ->capture_default_str();
  sub->add_option("--samples", args->samples, "Supersampling: N x N rays per pixel")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  sub->add_flag("--no-shadows", args->no_shadows, "Do not cast shadow rays (faster)");
  sub->add_flag("--depth", args->depth, "Also write COLMAP depth maps to OUT/depth/");
  sub->add_option("--min-clearance", args->min_clearance_m,
                  "Refuse cameras closer than this to the scene surface (metres)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--texture", args->texture,
                  "Colour map to use instead of the scene file's textures (e.g. the head scan's "
                  "Map-COL.jpg)");
  sub->add_flag("--flip-texture-v", args->flip_texture_v,
                "Replace every texture coordinate v by 1 - v (files that break their format's "
                "UV convention, such as the head scan GLB)");
  return Command{
      .name = "render",
      .app = sub,
      .run = NamingFlags(
          [args]() -> Status {
            ASSIGN_OR_RETURN(TriangleMesh scene,
                             ReadMesh(args->scene, {.texture_path = args->texture,
                                                    .flip_texture_v = args->flip_texture_v}));
            ASSIGN_OR_RETURN(const ColmapModel model, ReadColmapModel(args->cameras));
            ASSIGN_OR_RETURN(const std::vector<RenderView> views, ViewsFromColmapModel(model));
            if (views.empty()) {
              return InvalidArgumentError(
                  fmt::format("{}: the COLMAP model has no images to render", args->cameras));
            }
            ASSIGN_OR_RETURN(std::unique_ptr<Renderer> renderer,
                             Renderer::Create(std::move(scene), {.samples_per_axis = args->samples,
                                                                 .shadows = !args->no_shadows}));
            ProgressBar bar;
            ASSIGN_OR_RETURN(const RenderSetResult result,
                             RenderSet(*renderer, views, args->out,
                                       {.image_format = args->format,
                                        .write_depth = args->depth,
                                        .min_clearance_m = args->min_clearance_m},
                                       bar.AsCallback()));
            std::printf("rendered %zu images to %s in %.2f s (%.2f megapixels/s)\n",
                        result.images_written, args->out.c_str(), result.seconds,
                        result.megapixels_per_second);
            return OkStatus();
          },
          RenderFlagNames())};
}

}  // namespace scanplan::cli
