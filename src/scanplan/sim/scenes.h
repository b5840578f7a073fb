#pragma once

// The simulator's four ground-truth scenes, after the thesis's experiments
// (Feldsam 2019, chapter 4): a castle (4.2, and 4.3 "castle featureless"
// with a plain tower), a boat whose cabin is hard to see (4.1), a temple
// interior with a statue close to a wall (4.4), and a small block of houses
// for fast tests. Metric, local ENU (x east, y north, z up), ground at z = 0
// around the origin; textured with procedural, non-repeating patterns
// (procedural_texture.h) through SceneBuilder (scene_builder.h).
//
//   castle  ~58 x 58 x 23 m of buildings on 120 x 120 m of gently rolling
//           terrain (flat, z = 0, within 34 m of the origin): curtain walls
//           with a crenellated parapet, a gate arch in the south wall, round
//           towers (NE, SW) with conical roofs, square towers (NW, SE) with
//           pyramidal roofs, a hollow keep with window holes and a door, and
//           an overhanging gable roof, a paved courtyard.
//   boat    a 16 m lofted hull (bow to +x) with deck and a cabin whose only
//           opening is a doorway in its back, 1 m in front of a bulkhead and
//           a mast, in a 50 x 50 m water plane, beside a pier (home).
//   temple  two rooms (12 x 10 m and 10 x 10 m, 6 m high) joined by a 2 m
//           wide, 4 m long passage, with floor, ceilings, an arched entrance
//           in the west wall, four columns, and a statue on a plinth whose
//           back is 0.6 m from the east wall; that wall is textureless by
//           default, as in the thesis.
//   block   four houses (boxes with gable roofs) on a 40 x 40 m ground
//           plane, under 5,000 triangles.
//
// The seed changes every texture and small variations (tower and wall
// heights, terrain relief, house heights) but not the layout. The same kind,
// seed and options give bitwise identical meshes and textures.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scanplan/geometry/mesh.h"
#include "scanplan/util/status.h"

namespace scanplan {

enum class SceneKind { kCastle, kBoat, kTemple, kBlock };

// "castle", "boat", "temple", "block".
std::string_view SceneKindName(SceneKind kind);
// The kind named `name`; INVALID_ARGUMENT listing the kinds otherwise.
StatusOr<SceneKind> ParseSceneKind(std::string_view name);

struct SceneOptions {
  uint64_t seed = 1;  // textures and small variations
  // Parts that get a plain white, textureless material (the thesis's
  // featureless surfaces). Unset = the scene's default (only the temple has
  // one: "statue_back_wall"); an empty list = none. Names as in
  // SceneParts(kind); e.g. {"tower_ne"} is the castle featureless case.
  std::optional<std::vector<std::string>> textureless_parts;
  // Longest triangle edge, metres; unset = 2.0 (block: 2.5, to stay under
  // 5,000 triangles). >= 0.05, or 0 for no subdivision.
  std::optional<double> max_edge_m;
  // Texel size of walls, roofs and objects, metres; (0, 1].
  double texel_size_m = 0.02;
  // Texel size of terrain, water and ground planes (large, seen from
  // higher up), metres; (0, 1].
  double ground_texel_size_m = 0.03;
  // Atlas page size, texels; [64, 16384].
  int atlas_size_px = 4096;

  // OK, or INVALID_ARGUMENT naming SceneOptions::<field> = value.
  Status Check() const;
};

// What later steps (survey, scan loop) need to know about a scene; written
// beside the mesh as <mesh>.scene.json.
struct SceneInfo {
  SceneKind kind = SceneKind::kBlock;
  uint64_t seed = 1;
  Eigen::AlignedBox3d bounds;                   // of the whole mesh, metres
  Eigen::AlignedBox3d structure_bounds;         // of everything but terrain / water / ground
  std::vector<Eigen::Vector2d> roi_polygon_xy;  // suggested survey ROI, counter-clockwise, metres
  Eigen::Vector3d home = Eigen::Vector3d::Zero();  // suggested take-off point, on the ground
  std::vector<std::string> textureless_materials;  // materials with Material::textureless
  std::vector<std::string> parts;                  // every part name
  size_t triangles = 0;
  int64_t texture_pixels = 0;
};

struct Scene {
  TriangleMesh mesh;
  SceneInfo info;
};

// The part names of a scene, for SceneOptions::textureless_parts.
std::vector<std::string> SceneParts(SceneKind kind);

// Builds the scene. Errors: options.Check()'s; INVALID_ARGUMENT for an
// unknown textureless part (naming the known ones). Takes about a second per
// 10 million texels on 2 cores (measured numbers in scenes_test.cc's
// comments). Thread-safe (no shared state); uses all OpenMP threads.
StatusOr<Scene> BuildScene(SceneKind kind, const SceneOptions& options = {});

// The sidecar as JSON text (2-space indented, stable key order):
// {"kind", "seed", "bounds": {"min", "max"}, "structure_bounds", "roi_polygon_xy":
// [[x, y], ...], "home": [x, y, z], "textureless_materials", "parts",
// "triangles", "texture_pixels", "frame": "local ENU, metres, z up"}.
std::string SceneInfoToJson(const SceneInfo& info);
// Parses SceneInfoToJson's text; DATA_LOSS naming `source` and the field when
// it is malformed.
StatusOr<SceneInfo> SceneInfoFromJson(std::string_view text, std::string_view source);
// Reads <path> written by the CLI (`scanplan scene`). Errors: the file's, or
// SceneInfoFromJson's.
StatusOr<SceneInfo> ReadSceneInfo(const std::filesystem::path& path);

// A user's mesh as a simulator scene (`scanplan scan --scene`).
enum class UpAxis {
  kZ,  // already z up (our frame; OBJ, PLY and STL from most tools)
  kY,  // y up: glTF by its specification, and many modelling tools
};
struct UserSceneOptions {
  UpAxis up = UpAxis::kZ;
  double scale = 1.0;  // metres per unit of the file, > 0 and finite
  // A textured ground plane below a mesh without one (a statue, a single
  // building): survey photos of empty background have no features.
  bool add_ground = true;
  uint64_t seed = 1;  // the ground's texture
  Status Check() const;
};
struct UserScene {
  TriangleMesh mesh;  // z up, metres; with the ground when one was added
  bool ground_added = false;
  // The suggested ROI (the mesh's footprint grown by 3 m, counter-clockwise)
  // and take-off point (on the ground, 6 m outside the ROI's corner).
  std::vector<Eigen::Vector2d> roi_polygon_xy;
  Eigen::Vector3d home = Eigen::Vector3d::Zero();
};
// "auto" picks y for .gltf and .glb (the glTF specification's +Y up) and
// z otherwise.
StatusOr<UpAxis> ParseUpAxis(std::string_view text, const std::filesystem::path& file);
// Turns `mesh` z up, scales it and lifts its lowest point to z = 0 (x and y
// stay as they are), then adds the ground where it has none:
// a mesh "has ground" when upward-facing triangles within 0.3 m of its
// lowest point cover half its footprint. Errors: options.Check(); an empty
// mesh; the ground's texture (SceneBuilder's).
StatusOr<UserScene> SceneFromUserMesh(TriangleMesh mesh, const UserSceneOptions& options);

}  // namespace scanplan
