#include "scanplan/sim/scenes.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "scanplan/io/json_fields.h"
#include "scanplan/sim/procedural_texture.h"
#include "scanplan/sim/scene_builder.h"
#include "scanplan/util/file_util.h"
#include "scanplan/util/random.h"

namespace scanplan {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Parts that are ground, not structure (excluded from structure_bounds).
const std::set<std::string>& GroundParts() {
  static const std::set<std::string> parts = {"terrain", "water", "ground"};
  return parts;
}

// What a scene function fills in besides the geometry.
struct Layout {
  std::vector<Eigen::Vector2d> roi;
  Eigen::Vector3d home = Eigen::Vector3d::Zero();
  std::vector<std::string> default_textureless;
};

struct Styles {
  SceneBuilder* builder;
  const SceneOptions* options;
  // Adds a style; ground styles use the ground texel size.
  int Add(const std::string& name, SurfacePattern pattern, Eigen::Vector3f tint = {1, 1, 1},
          bool ground = false) {
    StatusOr<int> id = builder->AddStyle(
        SurfaceStyle{.name = name,
                     .pattern = pattern,
                     .tint = tint,
                     .texel_size_m = ground ? options->ground_texel_size_m : 0.0});
    SCANPLAN_CHECK(id.ok()) << id.status().ToString();
    return *id;
  }
};

// Walls are scene code, not user input: a bad spec is a bug.
void Wall(SceneBuilder& b, const Placement& placement, const WallSpec& spec, SurfaceRef surface) {
  const Status status = b.AddWall(placement, spec, surface);
  SCANPLAN_CHECK(status.ok()) << status.ToString();
}

double SmoothStep(double edge0, double edge1, double x) {
  const double t = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Castle (thesis 4.2/4.3). Corner tower centres at (+-24, +-24); curtain
// walls 2 m thick between them (outer faces at +-25 m); gate in the south
// wall at x = 0; keep in the north half of the courtyard.
//
//        NW (square)      north wall       NE (round)
//             +--------------------------------+
//             |        +----keep----+          |
//        west |        |  14 x 10 m |          | east
//             |        +-----door---+          |
//             |           courtyard            |
//             +---------------gate-------------+
//        SW (round)       south wall       SE (square)
Layout Castle(SceneBuilder& b, const SceneOptions& options) {
  Random rng(HashCombine(options.seed, 0xCA57u));
  Styles styles{&b, &options};
  const int stone = styles.Add("stone", SurfacePattern::kStone);
  const int tower_stone = styles.Add("tower_stone", SurfacePattern::kStone, {1.05f, 1.0f, 0.92f});
  const int roof = styles.Add("roof", SurfacePattern::kRoofTiles);
  const int slate = styles.Add("slate", SurfacePattern::kRoofTiles, {0.75f, 1.15f, 1.55f});
  const int plaster = styles.Add("plaster", SurfacePattern::kPlaster);
  const int wood = styles.Add("wood", SurfacePattern::kWood);
  const int paving = styles.Add("paving", SurfacePattern::kPaving, {1, 1, 1}, true);
  const int grass = styles.Add("grass", SurfacePattern::kGrass, {1, 1, 1}, true);
  const int soil = styles.Add("soil", SurfacePattern::kPaving, {0.9f, 0.75f, 0.6f}, true);

  // Terrain: flat (z = 0) within 34 m of the axes' box, rising into gentle
  // hills of up to ~3 m towards the 120 x 120 m edge.
  const uint64_t terrain_seed = HashCombine(options.seed, 0x7E44u);
  auto terrain = [terrain_seed](double x, double y) {
    const double w = SmoothStep(34.0, 56.0, std::max(std::abs(x), std::abs(y)));
    return w * 3.2 * Fbm(x, y, terrain_seed, 3, 1.0 / 30.0);
  };
  b.AddHeightfieldSlab({-60, -60}, {60, 60}, -1.0, terrain, 12.0,
                       {.part = b.Part("terrain"), .style = grass},
                       {.part = b.Part("terrain"), .style = soil});
  b.AddBox({.origin = {0, 0, -0.2}}, {46, 46, 0.25},
           {.part = b.Part("courtyard"), .style = paving});

  // Curtain walls with a crenellated parapet on their outer edge.
  const double wall_height = 9.0 + rng.Uniform(-0.5, 0.5);
  const double base = -0.5;
  struct Side {
    const char* name;
    Eigen::Vector3d origin;
    double yaw;
  };
  const Side sides[] = {{"wall_south", {-24, -24, base}, 0.0},
                        {"wall_east", {24, -24, base}, kPi / 2},
                        {"wall_north", {24, 24, base}, kPi},
                        {"wall_west", {-24, 24, base}, -kPi / 2}};
  for (const Side& side : sides) {
    const SurfaceRef surface{.part = b.Part(side.name), .style = stone};
    WallSpec wall{.length_m = 48, .height_m = wall_height - base, .thickness_m = 2.0};
    if (std::string(side.name) == "wall_south") {
      wall.arch = ArchOpening{
          .center_x_m = 24, .width_m = 4.0, .spring_z_m = 3.5 - base, .bottom_z_m = 0.0};
    }
    const Placement at{.origin = side.origin, .yaw_rad = side.yaw};
    Wall(b, at, wall, surface);
    Wall(b,
         Placement{.origin = at * Eigen::Vector3d(0, -0.75, wall_height - base - 0.1),
                   .yaw_rad = side.yaw},
         WallSpec{.length_m = 48,
                  .height_m = 1.2,
                  .thickness_m = 0.5,
                  .crenellation =
                      Crenellation{.merlon_width_m = 1.0, .gap_width_m = 0.8, .height_m = 0.9}},
         surface);
  }

  // Towers: round ones with conical roofs, square ones with pyramids.
  for (const auto& [name, x, y] :
       {std::tuple{"tower_ne", 24.0, 24.0}, {"tower_sw", -24.0, -24.0}}) {
    const double height = 15.5 + rng.Uniform(-1.5, 1.5);
    b.AddCylinder({.origin = {x, y, base}}, 4.5, height,
                  {.part = b.Part(name), .style = tower_stone});
    b.AddCone({.origin = {x, y, base + height}}, 5.2, 6.5,
              {.part = b.Part(std::string(name) + "_roof"), .style = roof});
  }
  for (const auto& [name, x, y] :
       {std::tuple{"tower_nw", -24.0, 24.0}, {"tower_se", 24.0, -24.0}}) {
    const double height = 14.5 + rng.Uniform(-1.0, 1.0);
    b.AddBox({.origin = {x, y, base}}, {8.5, 8.5, height},
             {.part = b.Part(name), .style = tower_stone});
    b.AddPyramid({.origin = {x, y, base + height}}, 9.5, 9.5, 5.5,
                 {.part = b.Part(std::string(name) + "_roof"), .style = slate});
  }

  // Keep: outer faces x in [-4, 10], y in [2, 12]; hollow, 0.6 m walls with
  // two storeys of window holes, an arched door facing the gate, an inner
  // floor, and a gable roof overhanging by 0.9 m (eaves) and 0.6 m (gables).
  const SurfaceRef keep{.part = b.Part("keep"), .style = plaster};
  const double keep_base = -0.3, keep_height = 13.5;  // walls reach z = 13.2, into the roof
  auto windows = [](double length, int count, double first, double pitch) {
    std::vector<RectOpening> holes;
    for (int storey = 0; storey < 2; ++storey) {
      const double z0 = storey == 0 ? 4.3 : 8.8;
      for (int k = 0; k < count; ++k) {
        const double x0 = first + pitch * k;
        if (x0 + 1.2 < length)
          holes.push_back({.x0_m = x0, .z0_m = z0, .x1_m = x0 + 1.2, .z1_m = z0 + 2.0});
      }
    }
    return holes;
  };
  WallSpec long_wall{.length_m = 14,
                     .height_m = keep_height,
                     .thickness_m = 0.6,
                     .windows = windows(14, 4, 1.8, 3.1)};
  WallSpec door_wall = long_wall;
  door_wall.arch =
      ArchOpening{.center_x_m = 7.0, .width_m = 1.6, .spring_z_m = 2.4, .bottom_z_m = 0.2};
  Wall(b, {.origin = {-4, 2.3, keep_base}}, door_wall, keep);
  Wall(b, {.origin = {10, 11.7, keep_base}, .yaw_rad = kPi}, long_wall, keep);
  const WallSpec short_wall{.length_m = 8.8,
                            .height_m = keep_height,
                            .thickness_m = 0.6,
                            .windows = windows(8.8, 2, 2.0, 3.6)};
  Wall(b, {.origin = {9.7, 2.6, keep_base}, .yaw_rad = kPi / 2}, short_wall, keep);
  Wall(b, {.origin = {-3.7, 11.4, keep_base}, .yaw_rad = -kPi / 2}, short_wall, keep);
  b.AddBox({.origin = {3, 7, 7.2}}, {12.9, 8.9, 0.3}, {.part = b.Part("keep"), .style = wood});
  b.AddGableRoof({.origin = {3, 7, keep_base + keep_height - 0.1}}, 15.2, 11.8, 5.0,
                 {.part = b.Part("keep_roof"), .style = roof});

  return Layout{.roi = {{-34, -34}, {34, -34}, {34, 34}, {-34, 34}},
                .home = {0, -42, terrain(0, -42)},
                .default_textureless = {}};
}

// Boat (thesis 4.1): a hull lofted from sections, bow towards +x, keel
// 0.6 m under the water plane; a cabin whose only opening is a doorway in
// its back wall, facing a bulkhead and the mast; a pier for take-off.
Layout Boat(SceneBuilder& b, const SceneOptions& options) {
  Random rng(HashCombine(options.seed, 0xB0A7u));
  Styles styles{&b, &options};
  const int hull_paint = styles.Add("hull", SurfacePattern::kWood, {0.55f, 0.8f, 1.35f});
  const int deck_wood = styles.Add("deck", SurfacePattern::kWood);
  const int cabin_paint = styles.Add("cabin", SurfacePattern::kPlaster, {1.0f, 0.97f, 0.9f});
  const int interior = styles.Add("interior", SurfacePattern::kWood, {1.2f, 1.1f, 0.9f});
  const int pier_wood = styles.Add("pier", SurfacePattern::kWood, {0.8f, 0.8f, 0.8f});
  const int water = styles.Add("water", SurfacePattern::kWater, {1, 1, 1}, true);

  b.AddBox({.origin = {0, 0, -1.5}}, {50, 50, 1.5}, {.part = b.Part("water"), .style = water});
  b.AddBox({.origin = {0, -7.75, -1.0}}, {20, 3.5, 1.6},
           {.part = b.Part("pier"), .style = pier_wood});

  // Sections at 17 stations, 13 points each from the port deck edge (+y)
  // round the keel to the starboard deck edge.
  const double half_beam = 2.5 + rng.Uniform(-0.1, 0.1);
  auto deck_z = [](double xn) { return 1.4 + 0.5 * xn * xn; };
  std::vector<std::vector<Eigen::Vector3d>> sections;
  constexpr int kStations = 17, kPoints = 13;
  for (int i = 0; i < kStations; ++i) {
    const double xn = static_cast<double>(i) / (kStations - 1);  // 0 stern, 1 bow
    const double x = -8.0 + 16.0 * xn;
    const double width = xn < 0.6 ? 0.85 + 0.15 * std::sin(kPi / 2 * xn / 0.6)
                                  : std::pow(std::cos(kPi / 2 * (xn - 0.6) / 0.4), 0.8);
    const double b_half = std::max(0.04, half_beam * width);
    const double keel = -0.6 + 1.4 * std::pow(std::max(0.0, (xn - 0.7) / 0.3), 2.0);
    const double top = deck_z(xn);
    std::vector<Eigen::Vector3d> section;
    for (int j = 0; j < kPoints; ++j) {
      const double phi = kPi * j / (kPoints - 1);
      section.emplace_back(x, b_half * std::cos(phi),
                           top - (top - keel) * std::sqrt(std::sin(phi)));
    }
    sections.push_back(std::move(section));
  }
  const Status loft = b.AddLoft(sections, {.part = b.Part("hull"), .style = hull_paint},
                                {.part = b.Part("deck"), .style = deck_wood});
  SCANPLAN_CHECK(loft.ok()) << loft.ToString();

  // Cabin: outer x in [-1.5, 2.5], y in [-1.4, 1.4], walls from z = 1.3
  // (inside the hull) to 3.7; the doorway in the back (-x) wall.
  const SurfaceRef cabin{.part = b.Part("cabin"), .style = cabin_paint};
  const double z0 = 1.3, height = 2.4, t = 0.12;
  Wall(b, {.origin = {2.5 - t / 2, -1.4, z0}, .yaw_rad = kPi / 2},
       {.length_m = 2.8, .height_m = height, .thickness_m = t}, cabin);
  Wall(b, {.origin = {-1.5 + t / 2, 1.4, z0}, .yaw_rad = -kPi / 2},
       {.length_m = 2.8,
        .height_m = height,
        .thickness_m = t,
        .windows = {{.x0_m = 1.0, .z0_m = 0.3, .x1_m = 1.8, .z1_m = 2.05}}},
       cabin);
  for (double y : {-1.4 + t / 2, 1.4 - t / 2}) {
    Wall(b, {.origin = {-1.5 + t, y, z0}},
         {.length_m = 4.0 - 2 * t, .height_m = height, .thickness_m = t}, cabin);
  }
  b.AddBox({.origin = {0.5, 0, z0 + height}}, {4.3, 3.1, 0.12}, cabin);
  const SurfaceRef inside{.part = b.Part("cabin_interior"), .style = interior};
  b.AddBox({.origin = {2.0, 0, z0}}, {0.6, 1.4, 1.3}, inside);     // console
  b.AddBox({.origin = {0.3, 1.0, z0}}, {2.2, 0.5, 0.75}, inside);  // bench
  // Bulkhead 1 m behind the doorway, and the mast behind it.
  Wall(b, {.origin = {-2.55, -1.6, z0}, .yaw_rad = kPi / 2},
       {.length_m = 3.2, .height_m = 1.9, .thickness_m = 0.1},
       {.part = b.Part("bulkhead"), .style = deck_wood});
  b.AddCylinder({.origin = {-3.2, 0, z0}}, 0.14, 8.7, {.part = b.Part("mast"), .style = deck_wood});

  return Layout{.roi = {{-12, -10}, {12, -10}, {12, 6}, {-12, 6}},
                .home = {-8, -8.5, 0.6},
                .default_textureless = {}};
}

// Temple (thesis 4.4): an interior. Room A (x in [-12, 0]) with an arched
// entrance in its west wall and four columns; a 2 m wide passage
// (x in [0, 4]); room B (x in [4, 14]) with a statue whose back is 0.6 m
// from the east wall, which is textureless by default.
//
//     +------------+          +----------+
//     |  o      o  |__________|          |
//   entrance       ___________      statue| <- statue_back_wall
//     |  o      o  |          |          |
//     +------------+          +----------+
Layout Temple(SceneBuilder& b, const SceneOptions& options) {
  Random rng(HashCombine(options.seed, 0x7E3Bu));
  Styles styles{&b, &options};
  const int stone = styles.Add("stone", SurfacePattern::kStone, {1.05f, 1.0f, 0.95f});
  const int floor = styles.Add("floor", SurfacePattern::kPaving);
  const int ceiling = styles.Add("ceiling", SurfacePattern::kPlaster);
  const int marble = styles.Add("marble", SurfacePattern::kPlaster, {1.1f, 1.12f, 1.15f});
  const int grass = styles.Add("grass", SurfacePattern::kGrass, {1, 1, 1}, true);

  b.AddBox({.origin = {1, 0, -0.5}}, {44, 30, 0.5}, {.part = b.Part("ground"), .style = grass});
  b.AddBox({.origin = {1, 0, -0.1}}, {26.5, 10.5, 0.15}, {.part = b.Part("floor"), .style = floor});

  const SurfaceRef walls{.part = b.Part("walls"), .style = stone};
  const double zb = -0.2, room_h = 6.4, t = 0.5;
  const double door_x0 = 3.75, door_x1 = 5.75, door_top = 3.2 - zb;
  // Room A.
  Wall(b, {.origin = {-12, 5.25, zb}, .yaw_rad = -kPi / 2},
       {.length_m = 10.5,
        .height_m = room_h,
        .thickness_m = t,
        .arch =
            ArchOpening{
                .center_x_m = 5.25, .width_m = 3.0, .spring_z_m = 3.0 - zb, .bottom_z_m = 0}},
       walls);
  for (double y : {-5.0, 5.0}) {
    Wall(b, {.origin = {-12.25, y, zb}}, {.length_m = 12.5, .height_m = room_h, .thickness_m = t},
         walls);
    Wall(b, {.origin = {3.75, y, zb}}, {.length_m = 10.5, .height_m = room_h, .thickness_m = t},
         walls);
  }
  const WallSpec door_wall{
      .length_m = 9.5,
      .height_m = room_h,
      .thickness_m = t,
      .windows = {{.x0_m = door_x0, .z0_m = 0.15, .x1_m = door_x1, .z1_m = door_top}}};
  Wall(b, {.origin = {0, -4.75, zb}, .yaw_rad = kPi / 2}, door_wall, walls);
  Wall(b, {.origin = {4, -4.75, zb}, .yaw_rad = kPi / 2}, door_wall, walls);
  // Passage.
  for (double y : {-1.25, 1.25}) {
    Wall(b, {.origin = {0.25, y, zb}}, {.length_m = 3.5, .height_m = 3.6, .thickness_m = t}, walls);
  }
  b.AddBox({.origin = {2, 0, 3.2}}, {4.0, 3.0, 0.3}, {.part = b.Part("ceiling"), .style = ceiling});
  // Room B's east wall, behind the statue.
  Wall(b, {.origin = {14, -4.75, zb}, .yaw_rad = kPi / 2},
       {.length_m = 9.5, .height_m = room_h, .thickness_m = t},
       {.part = b.Part("statue_back_wall"), .style = stone});
  // Ceilings (their tops are the roof seen from above).
  b.AddBox({.origin = {-6, 0, 6.0}}, {12.5, 10.5, 0.4},
           {.part = b.Part("ceiling"), .style = ceiling});
  b.AddBox({.origin = {9, 0, 6.0}}, {10.5, 10.5, 0.4},
           {.part = b.Part("ceiling"), .style = ceiling});
  // Columns in room A.
  for (double x : {-9.0, -4.0}) {
    for (double y : {-2.5, 2.5}) {
      b.AddCylinder({.origin = {x, y, -0.05}}, 0.35, 6.15,
                    {.part = b.Part("columns"), .style = stone});
    }
  }
  // Statue: plinth, body, shoulders, head and hat; its back at x = 13.15.
  const SurfaceRef statue{.part = b.Part("statue"), .style = marble};
  const double sx = 12.45, body_h = 1.6 + rng.Uniform(-0.1, 0.1);
  b.AddBox({.origin = {sx, 0, -0.05}}, {1.4, 1.4, 1.05}, statue);
  b.AddCylinder({.origin = {sx, 0, 1.0}}, 0.45, body_h, statue);
  b.AddBox({.origin = {sx, 0, 0.95 + body_h}}, {0.6, 1.3, 0.35}, statue);
  b.AddCylinder({.origin = {sx, 0, 1.25 + body_h}}, 0.25, 0.4, statue);
  b.AddCone({.origin = {sx, 0, 1.65 + body_h}}, 0.32, 0.35, statue);

  return Layout{.roi = {{-15, -8}, {17, -8}, {17, 8}, {-15, 8}},
                .home = {-20, 0, 0},
                .default_textureless = {"statue_back_wall"}};
}

// Block: four houses on a 40 x 40 m ground plane, for fast tests.
Layout Block(SceneBuilder& b, const SceneOptions& options) {
  Random rng(HashCombine(options.seed, 0xB10Cu));
  Styles styles{&b, &options};
  const int stone = styles.Add("stone", SurfacePattern::kStone);
  const int plaster = styles.Add("plaster", SurfacePattern::kPlaster);
  const int roof = styles.Add("roof", SurfacePattern::kRoofTiles);
  const int grass = styles.Add("grass", SurfacePattern::kGrass, {1, 1, 1}, true);
  b.AddBox({.origin = {0, 0, -0.5}}, {40, 40, 0.5}, {.part = b.Part("ground"), .style = grass});
  struct House {
    const char* name;
    double x, y, size_x, size_y, height, roof_height, yaw;
    int style;
  };
  const House houses[] = {
      {"house_a", -9, -8, 10, 7, 5.5 + rng.Uniform(-0.5, 0.5), 2.5, 0, stone},
      {"house_b", 9, -8, 8, 8, 6.5 + rng.Uniform(-0.5, 0.5), 3.0, kPi / 2, plaster},
      {"house_c", -8, 9, 12, 6, 4.5 + rng.Uniform(-0.5, 0.5), 2.5, 0, plaster},
      {"house_d", 10, 9, 6, 6, 4.0 + rng.Uniform(-0.5, 0.5), 2.0, 0, stone},
  };
  for (const House& h : houses) {
    const double along = h.yaw == 0 ? h.size_x : h.size_y,
                 across = h.yaw == 0 ? h.size_y : h.size_x;
    b.AddBox({.origin = {h.x, h.y, -0.1}, .yaw_rad = h.yaw}, {along, across, h.height + 0.1},
             {.part = b.Part(h.name), .style = h.style});
    b.AddGableRoof({.origin = {h.x, h.y, h.height - 0.05}, .yaw_rad = h.yaw}, along + 0.8,
                   across + 0.8, h.roof_height,
                   {.part = b.Part(std::string(h.name) + "_roof"), .style = roof});
  }
  return Layout{.roi = {{-20, -20}, {20, -20}, {20, 20}, {-20, 20}},
                .home = {0, 0, 0},
                .default_textureless = {}};
}

Layout Populate(SceneKind kind, SceneBuilder& builder, const SceneOptions& options) {
  switch (kind) {
    case SceneKind::kCastle:
      return Castle(builder, options);
    case SceneKind::kBoat:
      return Boat(builder, options);
    case SceneKind::kTemple:
      return Temple(builder, options);
    case SceneKind::kBlock:
      return Block(builder, options);
  }
  SCANPLAN_CHECK(false) << "unknown scene kind";
  return {};
}

double DefaultMaxEdge(SceneKind kind) { return kind == SceneKind::kBlock ? 2.5 : 2.0; }

SceneBuildOptions BuildOptions(SceneKind kind, const SceneOptions& options) {
  return SceneBuildOptions{.max_edge_m = options.max_edge_m.value_or(DefaultMaxEdge(kind)),
                           .texel_size_m = options.texel_size_m,
                           .atlas_size_px = options.atlas_size_px,
                           .seed = options.seed};
}

nlohmann::ordered_json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

std::string_view SceneKindName(SceneKind kind) {
  switch (kind) {
    case SceneKind::kCastle:
      return "castle";
    case SceneKind::kBoat:
      return "boat";
    case SceneKind::kTemple:
      return "temple";
    case SceneKind::kBlock:
      return "block";
  }
  return "unknown";
}

StatusOr<SceneKind> ParseSceneKind(std::string_view name) {
  for (SceneKind kind :
       {SceneKind::kCastle, SceneKind::kBoat, SceneKind::kTemple, SceneKind::kBlock}) {
    if (SceneKindName(kind) == name) return kind;
  }
  return InvalidArgumentError(
      fmt::format("unknown scene kind '{}': expected castle, boat, temple or block", name));
}

Status SceneOptions::Check() const {
  if (max_edge_m && (!std::isfinite(*max_edge_m) || *max_edge_m < 0.0 ||
                     (*max_edge_m > 0.0 && *max_edge_m < 0.05))) {
    return InvalidArgumentError(fmt::format(
        "SceneOptions::max_edge_m = {}: must be >= 0.05 metres, or 0 for no subdivision",
        *max_edge_m));
  }
  if (!(texel_size_m > 0.0 && texel_size_m <= 1.0)) {
    return InvalidArgumentError(
        fmt::format("SceneOptions::texel_size_m = {}: must be in (0, 1] metres", texel_size_m));
  }
  if (!(ground_texel_size_m > 0.0 && ground_texel_size_m <= 1.0)) {
    return InvalidArgumentError(fmt::format(
        "SceneOptions::ground_texel_size_m = {}: must be in (0, 1] metres", ground_texel_size_m));
  }
  if (atlas_size_px < 64 || atlas_size_px > 16384) {
    return InvalidArgumentError(
        fmt::format("SceneOptions::atlas_size_px = {}: must be in [64, 16384]", atlas_size_px));
  }
  return OkStatus();
}

std::vector<std::string> SceneParts(SceneKind kind) {
  SceneOptions options;
  SceneBuilder builder(BuildOptions(kind, options));
  Populate(kind, builder, options);
  return builder.part_names();
}

StatusOr<Scene> BuildScene(SceneKind kind, const SceneOptions& options) {
  RETURN_IF_ERROR(options.Check());
  SceneBuilder builder(BuildOptions(kind, options));
  const Layout layout = Populate(kind, builder, options);
  ASSIGN_OR_RETURN(BuiltScene built,
                   builder.Build(options.textureless_parts.value_or(layout.default_textureless)));
  Scene scene;
  SceneInfo& info = scene.info;
  info.kind = kind;
  info.seed = options.seed;
  info.bounds = built.mesh.BoundingBox();
  for (size_t t = 0; t < built.mesh.triangles.size(); ++t) {
    if (GroundParts().count(built.part_names[built.triangle_parts[t]])) continue;
    for (int k = 0; k < 3; ++k)
      info.structure_bounds.extend(built.mesh.positions[built.mesh.triangles[t][k]]);
  }
  info.roi_polygon_xy = layout.roi;
  info.home = layout.home;
  info.textureless_materials = built.textureless_materials;
  info.parts = built.part_names;
  info.triangles = built.mesh.num_triangles();
  info.texture_pixels = built.texture_pixels;
  scene.mesh = std::move(built.mesh);
  return scene;
}

std::string SceneInfoToJson(const SceneInfo& info) {
  using nlohmann::ordered_json;
  auto box = [](const Eigen::AlignedBox3d& b) -> ordered_json {
    if (b.isEmpty()) return nullptr;
    return ordered_json{{"min", Vec(b.min())}, {"max", Vec(b.max())}};
  };
  ordered_json roi = ordered_json::array();
  for (const Eigen::Vector2d& p : info.roi_polygon_xy) roi.push_back({p.x(), p.y()});
  const ordered_json json = {
      {"kind", SceneKindName(info.kind)},
      {"seed", info.seed},
      {"frame", "local ENU, metres, z up"},
      {"bounds", box(info.bounds)},
      {"structure_bounds", box(info.structure_bounds)},
      {"roi_polygon_xy", roi},
      {"home", Vec(info.home)},
      {"textureless_materials", info.textureless_materials},
      {"parts", info.parts},
      {"triangles", info.triangles},
      {"texture_pixels", info.texture_pixels},
  };
  return JsonText(json, 2) + "\n";
}

StatusOr<SceneInfo> SceneInfoFromJson(std::string_view text, std::string_view source) {
  const nlohmann::json json = nlohmann::json::parse(text, nullptr, false);
  if (json.is_discarded() || !json.is_object()) {
    return DataLossError(fmt::format("{}: not a JSON object", source));
  }
  auto bad = [&](std::string_view field, std::string_view what) {
    return DataLossError(fmt::format("{}: field '{}' {}", source, field, what));
  };
  SceneInfo info;
  try {
    if (!json.contains("kind") || !json["kind"].is_string())
      return bad("kind", "is missing or not a string");
    ASSIGN_OR_RETURN(info.kind, ParseSceneKind(json["kind"].get<std::string>()));
    info.seed = json.at("seed").get<uint64_t>();
    auto vec3 = [&](const nlohmann::json& v, std::string_view field) -> StatusOr<Eigen::Vector3d> {
      if (!v.is_array() || v.size() != 3) return bad(field, "must be [x, y, z]");
      return Eigen::Vector3d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
    };
    for (const char* field : {"bounds", "structure_bounds"}) {
      const nlohmann::json& b = json.at(field);
      if (b.is_null()) continue;
      ASSIGN_OR_RETURN(Eigen::Vector3d low, vec3(b.at("min"), field));
      ASSIGN_OR_RETURN(Eigen::Vector3d high, vec3(b.at("max"), field));
      (std::string(field) == "bounds" ? info.bounds : info.structure_bounds) =
          Eigen::AlignedBox3d(low, high);
    }
    for (const nlohmann::json& p : json.at("roi_polygon_xy")) {
      if (!p.is_array() || p.size() != 2) return bad("roi_polygon_xy", "must hold [x, y] pairs");
      info.roi_polygon_xy.emplace_back(p[0].get<double>(), p[1].get<double>());
    }
    ASSIGN_OR_RETURN(info.home, vec3(json.at("home"), "home"));
    info.textureless_materials = json.at("textureless_materials").get<std::vector<std::string>>();
    info.parts = json.at("parts").get<std::vector<std::string>>();
    info.triangles = json.at("triangles").get<size_t>();
    info.texture_pixels = json.at("texture_pixels").get<int64_t>();
  } catch (const nlohmann::json::exception& error) {
    return DataLossError(fmt::format("{}: malformed scene sidecar: {}", source, error.what()));
  }
  return info;
}

StatusOr<SceneInfo> ReadSceneInfo(const std::filesystem::path& path) {
  ASSIGN_OR_RETURN(std::string text, ReadTextFile(path, "scene sidecar"));
  return SceneInfoFromJson(text, path.string());
}

Status UserSceneOptions::Check() const {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    return InvalidArgumentError(fmt::format(
        "UserSceneOptions::scale = {} must be > 0 and finite (metres per unit)", scale));
  }
  return OkStatus();
}

StatusOr<UpAxis> ParseUpAxis(std::string_view text, const std::filesystem::path& file) {
  if (text == "z") return UpAxis::kZ;
  if (text == "y") return UpAxis::kY;
  if (text == "auto") {
    std::string extension = file.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    return extension == ".gltf" || extension == ".glb" ? UpAxis::kY : UpAxis::kZ;
  }
  return InvalidArgumentError(fmt::format("unknown up axis \"{}\": auto, y or z", text));
}

StatusOr<UserScene> SceneFromUserMesh(TriangleMesh mesh, const UserSceneOptions& options) {
  RETURN_IF_ERROR(options.Check());
  if (mesh.triangles.empty()) return InvalidArgumentError("the scene mesh has no triangles");
  // y up to z up: a quarter turn about x, (x, y, z) -> (x, -z, y).
  if (options.up == UpAxis::kY) {
    for (Eigen::Vector3d& p : mesh.positions) p = Eigen::Vector3d(p.x(), -p.z(), p.y());
    for (Eigen::Vector3f& n : mesh.normals) n = Eigen::Vector3f(n.x(), -n.z(), n.y());
  }
  for (Eigen::Vector3d& p : mesh.positions) p *= options.scale;
  // Its lowest point on z = 0, the ground's height of every scene here (a
  // survey's altitude is over it).
  const double lowest = mesh.BoundingBox().min().z();
  for (Eigen::Vector3d& p : mesh.positions) p.z() -= lowest;
  const Eigen::AlignedBox3d box = mesh.BoundingBox();
  const double footprint = (box.max().x() - box.min().x()) * (box.max().y() - box.min().y());
  double ground_area = 0.0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3d cross = mesh.TriangleCross(t);
    const Eigen::Vector3i& f = mesh.triangles[t];
    const double top =
        std::max({mesh.positions[f[0]].z(), mesh.positions[f[1]].z(), mesh.positions[f[2]].z()});
    if (cross.norm() > 0.0 && cross.z() > 0.9 * cross.norm() && top < box.min().z() + 0.3) {
      ground_area += 0.5 * cross.norm();
    }
  }
  UserScene scene;
  const double ground_z = box.min().z();
  if (options.add_ground && !(ground_area >= 0.5 * footprint && footprint > 0.0)) {
    // Far enough that the survey's edge photos still see ground.
    const Eigen::Vector3d size = box.sizes();
    const double margin = std::max(30.0, 1.5 * std::max({size.x(), size.y(), size.z()}));
    const double sx = size.x() + 2.0 * margin;
    const double sy = size.y() + 2.0 * margin;
    SceneBuilder builder(SceneBuildOptions{.seed = options.seed});
    ASSIGN_OR_RETURN(
        const int grass,
        builder.AddStyle(SurfaceStyle{.name = "ground",
                                      .pattern = SurfacePattern::kGrass,
                                      // One atlas page of 4096 texels across, 3 cm or coarser.
                                      .texel_size_m = std::max(0.03, std::max(sx, sy) / 4000.0)}));
    const Eigen::Vector3d centre = box.center();
    // Half a centimetre below the mesh: a flat base does not fight it.
    builder.AddBox({.origin = {centre.x(), centre.y(), ground_z - 0.505}}, {sx, sy, 0.5},
                   {.part = builder.Part("ground"), .style = grass});
    ASSIGN_OR_RETURN(BuiltScene ground, builder.Build());
    mesh.Append(ground.mesh);
    scene.ground_added = true;
  }
  const double grow = 3.0;
  const Eigen::Vector2d low = box.min().head<2>() - Eigen::Vector2d::Constant(grow);
  const Eigen::Vector2d high = box.max().head<2>() + Eigen::Vector2d::Constant(grow);
  scene.roi_polygon_xy = {
      {low.x(), low.y()}, {high.x(), low.y()}, {high.x(), high.y()}, {low.x(), high.y()}};
  scene.home = Eigen::Vector3d(low.x() - 6.0, low.y() - 6.0, ground_z);
  scene.mesh = std::move(mesh);
  return scene;
}

}  // namespace scanplan
