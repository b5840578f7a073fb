#include "scanplan/sim/scenes.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>

#include "scanplan/geometry/mesh_stats.h"
#include "scanplan/geometry/primitives.h"
#include "scanplan/geometry/raycaster.h"

namespace scanplan {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;

// Undirected edges (after merging equal positions) run as often forward as
// back: a union of closed, consistently oriented solids.
bool IsUnionOfClosedSolids(const TriangleMesh& mesh) { return ComputeEdgeBalance(mesh).closed(); }

double MaxEdge(const TriangleMesh& mesh) {
  double longest = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      longest = std::max(longest, (mesh.positions[t[k]] - mesh.positions[t[(k + 1) % 3]]).norm());
    }
  }
  return longest;
}

const Material* FindMaterial(const TriangleMesh& mesh, const std::string& name) {
  for (const Material& m : mesh.materials) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

// Small textures keep the tests quick; geometry does not depend on them.
SceneOptions Quick(uint64_t seed = 1) {
  return SceneOptions{
      .seed = seed, .texel_size_m = 0.2, .ground_texel_size_m = 0.5, .atlas_size_px = 1024};
}

std::unique_ptr<RayCaster> Caster(const TriangleMesh& mesh) {
  auto caster = RayCaster::Build(mesh);
  SCANPLAN_CHECK(caster.ok()) << caster.status().ToString();
  return std::move(caster).value();
}

TEST(ScenesTest, OptionsDefaultsAreValidAndBadOnesNamed) {
  EXPECT_TRUE(SceneOptions{}.Check().ok());
  EXPECT_THAT(SceneOptions{.max_edge_m = -1.0}.Check().message(), HasSubstr("max_edge_m = -1"));
  EXPECT_THAT(SceneOptions{.texel_size_m = 0}.Check().message(), HasSubstr("texel_size_m = 0"));
  EXPECT_THAT(SceneOptions{.ground_texel_size_m = 5}.Check().message(),
              HasSubstr("ground_texel_size_m = 5"));
  EXPECT_THAT(SceneOptions{.atlas_size_px = 1}.Check().message(), HasSubstr("atlas_size_px = 1"));
  EXPECT_EQ(BuildScene(SceneKind::kBlock, SceneOptions{.texel_size_m = -1}).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(ScenesTest, KindNames) {
  for (SceneKind kind :
       {SceneKind::kCastle, SceneKind::kBoat, SceneKind::kTemple, SceneKind::kBlock}) {
    EXPECT_EQ(*ParseSceneKind(SceneKindName(kind)), kind);
  }
  EXPECT_THAT(ParseSceneKind("palace").status().message(),
              HasSubstr("unknown scene kind 'palace': expected castle, boat, temple or block"));
}

TEST(ScenesTest, BlockIsSmallClosedAndDocumentedSize) {
  const StatusOr<Scene> scene = BuildScene(SceneKind::kBlock, Quick());
  ASSERT_TRUE(scene.ok()) << scene.status().ToString();
  const TriangleMesh& mesh = scene->mesh;
  EXPECT_LT(mesh.num_triangles(), 5000u);
  EXPECT_TRUE(IsUnionOfClosedSolids(mesh));
  EXPECT_LE(MaxEdge(mesh), 2.5 + 1e-9);
  const Eigen::AlignedBox3d& s = scene->info.structure_bounds;
  EXPECT_GE(s.min().x(), -20);
  EXPECT_LE(s.max().x(), 20);
  EXPECT_GE(s.min().y(), -20);
  EXPECT_LE(s.max().y(), 20);
  EXPECT_LE(s.max().z(), 10.5);
  EXPECT_GT(s.max().z(), 6);
  EXPECT_NEAR(scene->info.bounds.max().z(), s.max().z(), 1e-12);
  EXPECT_NEAR(scene->info.bounds.sizes().x(), 40, 1e-9);  // the ground plane
  EXPECT_EQ(scene->info.triangles, mesh.num_triangles());
  EXPECT_TRUE(scene->info.textureless_materials.empty());
  EXPECT_THAT(scene->info.parts, Contains("house_a_roof"));
}

TEST(ScenesTest, SameSeedSameSceneOtherSeedOtherTextures) {
  const StatusOr<Scene> a = BuildScene(SceneKind::kBlock, Quick(5));
  const StatusOr<Scene> b = BuildScene(SceneKind::kBlock, Quick(5));
  const StatusOr<Scene> c = BuildScene(SceneKind::kBlock, Quick(6));
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->mesh.positions, b->mesh.positions);
  EXPECT_EQ(a->mesh.triangles, b->mesh.triangles);
  EXPECT_EQ(a->mesh.uvs, b->mesh.uvs);
  ASSERT_EQ(a->mesh.textures.size(), b->mesh.textures.size());
  for (size_t t = 0; t < a->mesh.textures.size(); ++t) {
    EXPECT_EQ(a->mesh.textures[t].pixels, b->mesh.textures[t].pixels);
  }
  EXPECT_NE(a->mesh.textures[0].pixels, c->mesh.textures[0].pixels);
  // The layout stays: same ROI and parts.
  EXPECT_EQ(a->info.roi_polygon_xy, c->info.roi_polygon_xy);
  EXPECT_EQ(a->info.parts, c->info.parts);
}

class CastleTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SceneOptions options = Quick();
    options.textureless_parts = std::vector<std::string>{"tower_ne"};
    StatusOr<Scene> built = BuildScene(SceneKind::kCastle, options);
    ASSERT_TRUE(built.ok()) << built.status().ToString();
    scene_ = new Scene(std::move(built).value());
    caster_ = Caster(scene_->mesh).release();
  }
  static void TearDownTestSuite() {
    delete caster_;
    delete scene_;
  }
  static Scene* scene_;
  static RayCaster* caster_;
};
Scene* CastleTest::scene_ = nullptr;
RayCaster* CastleTest::caster_ = nullptr;

TEST_F(CastleTest, BoundsAsDocumented) {
  const Eigen::AlignedBox3d& s = scene_->info.structure_bounds;
  EXPECT_NEAR(s.sizes().x(), 58.4, 0.5);
  EXPECT_NEAR(s.sizes().y(), 58.4, 0.5);
  EXPECT_LE(s.max().z(), 25.0);
  EXPECT_GT(s.max().z(), 20.0);
  EXPECT_NEAR(scene_->info.bounds.sizes().x(), 120.0, 1e-9);  // terrain
  EXPECT_NEAR(scene_->info.bounds.sizes().y(), 120.0, 1e-9);
  EXPECT_TRUE(IsUnionOfClosedSolids(scene_->mesh));
  EXPECT_LE(MaxEdge(scene_->mesh), 2.0 + 1e-9);
  // Ground at z = 0 around the origin: a ray down in the courtyard lands on
  // the paving, just above 0.
  const RayHit ground = caster_->Intersect({-10, -10, 30}, {0, 0, -1});
  ASSERT_TRUE(ground.hit);
  EXPECT_NEAR(ground.position.z(), 0.05, 1e-4);
}

TEST_F(CastleTest, GateAndKeepWindowsAreOpen) {
  // Through the gate (x = 0, 2 m up) from outside: nothing until the keep's
  // door wall at y = 2 (the keep spans x in [-4, 10]).
  const RayHit gate = caster_->Intersect({0, -40, 2}, {0, 1, 0});
  ASSERT_TRUE(gate.hit);
  EXPECT_NEAR(gate.position.y(), 2.0, 1e-3);
  // Beside the gate the south wall's outer face at y = -25 stops the ray.
  const RayHit wall = caster_->Intersect({5, -40, 2}, {0, 1, 0});
  ASSERT_TRUE(wall.hit);
  EXPECT_NEAR(wall.position.y(), -25.0, 1e-3);
  // Through a ground-floor window of the keep's south wall (x in [0.9, 2.1],
  // z in [4, 6]): the ray enters the keep.
  const RayHit window = caster_->Intersect({1.5, -5, 5}, {0, 1, 0});
  ASSERT_TRUE(window.hit);
  EXPECT_GT(window.position.y(), 3.0);
  // Through the keep's arched door (x = 3, up to z = 2.1 + 0.8).
  const RayHit door = caster_->Intersect({3, -5, 1.5}, {0, 1, 0});
  ASSERT_TRUE(door.hit);
  EXPECT_GT(door.position.y(), 3.0);
}

TEST_F(CastleTest, FeaturelessTowerIsPlain) {
  const Material* plain = FindMaterial(scene_->mesh, "plain_tower_ne");
  ASSERT_NE(plain, nullptr);
  EXPECT_TRUE(plain->textureless);
  EXPECT_EQ(plain->texture, -1);
  EXPECT_THAT(scene_->info.textureless_materials, ::testing::ElementsAre("plain_tower_ne"));
  // Its roof keeps its texture: a ray down onto the NE cone hits a textured material.
  const RayHit roof = caster_->Intersect({24, 24, 40}, {0, 0, -1});
  ASSERT_TRUE(roof.hit);
  const Material& hit = scene_->mesh.materials[scene_->mesh.triangle_materials[roof.triangle]];
  EXPECT_GE(hit.texture, 0);
  // Its wall is plain: a ray towards the tower's side.
  const RayHit side = caster_->Intersect({40, 24, 8}, {-1, 0, 0});
  ASSERT_TRUE(side.hit);
  EXPECT_EQ(scene_->mesh.materials[scene_->mesh.triangle_materials[side.triangle]].name,
            "plain_tower_ne");
}

TEST(ScenesTest, BoatCabinIsOnlyOpenAtItsBack) {
  const StatusOr<Scene> scene = BuildScene(SceneKind::kBoat, Quick());
  ASSERT_TRUE(scene.ok()) << scene.status().ToString();
  EXPECT_TRUE(IsUnionOfClosedSolids(scene->mesh));
  const auto caster = Caster(scene->mesh);
  // From between the bulkhead and the cabin, through the doorway: the
  // console inside at x = 1.7.
  const RayHit door = caster->Intersect({-2.2, 0, 2.5}, {1, 0, 0});
  ASSERT_TRUE(door.hit);
  EXPECT_NEAR(door.position.x(), 1.7, 1e-3);
  // Beside the doorway: the back wall's outer face at x = -1.5.
  const RayHit wall = caster->Intersect({-2.2, 1.0, 2.5}, {1, 0, 0});
  ASSERT_TRUE(wall.hit);
  EXPECT_NEAR(wall.position.x(), -1.5, 1e-3);
  // The front of the cabin is closed.
  const RayHit front = caster->Intersect({7, 0, 2.5}, {-1, 0, 0});
  ASSERT_TRUE(front.hit);
  EXPECT_NEAR(front.position.x(), 2.5, 1e-3);
  const Eigen::AlignedBox3d& s = scene->info.structure_bounds;
  EXPECT_NEAR(s.min().x(), -10, 0.01);   // the pier
  EXPECT_NEAR(s.max().z(), 10.0, 0.01);  // the mast top
  EXPECT_LT(s.min().z(), 0.0);           // the keel below the water line
}

TEST(ScenesTest, TempleStatueFacesAPlainWallClosely) {
  const StatusOr<Scene> scene = BuildScene(SceneKind::kTemple, Quick());
  ASSERT_TRUE(scene.ok()) << scene.status().ToString();
  EXPECT_TRUE(IsUnionOfClosedSolids(scene->mesh));
  EXPECT_THAT(scene->info.textureless_materials, ::testing::ElementsAre("plain_statue_back_wall"));
  const auto caster = Caster(scene->mesh);
  // Behind the statue, looking east: the plain wall 0.6 m away.
  const RayHit wall = caster->Intersect({13.2, 0, 0.5}, {1, 0, 0});
  ASSERT_TRUE(wall.hit);
  EXPECT_NEAR(wall.distance, 0.55, 1e-3);  // the wall at 13.75, the plinth back at 13.15
  EXPECT_EQ(scene->mesh.materials[scene->mesh.triangle_materials[wall.triangle]].name,
            "plain_statue_back_wall");
  // Through the arched entrance from the west, on through the passage
  // (2 m wide) into room B: the statue's plinth at x = 11.75.
  const RayHit through = caster->Intersect({-20, 0, 0.5}, {1, 0, 0});
  ASSERT_TRUE(through.hit);
  EXPECT_NEAR(through.position.x(), 11.75, 1e-3);
  // Covered: straight up from room B hits the ceiling at z = 6.
  const RayHit up = caster->Intersect({9, 3, 1}, {0, 0, 1});
  ASSERT_TRUE(up.hit);
  EXPECT_NEAR(up.position.z(), 6.0, 1e-3);
  // Textureless parts can be switched off.
  SceneOptions options = Quick();
  options.textureless_parts = std::vector<std::string>{};
  const StatusOr<Scene> textured = BuildScene(SceneKind::kTemple, options);
  ASSERT_TRUE(textured.ok());
  EXPECT_TRUE(textured->info.textureless_materials.empty());
}

TEST(ScenesTest, UnknownTexturelessPart) {
  SceneOptions options = Quick();
  options.textureless_parts = std::vector<std::string>{"tower_zz"};
  const StatusOr<Scene> scene = BuildScene(SceneKind::kCastle, options);
  EXPECT_EQ(scene.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(scene.status().message(), HasSubstr("'tower_zz' does not exist"));
  EXPECT_THAT(scene.status().message(), HasSubstr("tower_ne"));
  EXPECT_THAT(SceneParts(SceneKind::kCastle), Contains("keep"));
}

TEST(ScenesTest, SidecarRoundTrip) {
  SceneInfo info{
      .kind = SceneKind::kBoat,
      .seed = 42,
      .bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-1, -2, -3), Eigen::Vector3d(1, 2, 3)),
      .structure_bounds = {},
      .roi_polygon_xy = {{0, 0}, {1, 0}, {1, 1}},
      .home = {1.5, 2, 0},
      .textureless_materials = {"plain_mast"},
      .parts = {"hull", "mast"},
      .triangles = 7,
      .texture_pixels = 99};
  const std::string json = SceneInfoToJson(info);
  EXPECT_THAT(json, HasSubstr("\"kind\": \"boat\""));
  const StatusOr<SceneInfo> back = SceneInfoFromJson(json, "x.json");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->kind, SceneKind::kBoat);
  EXPECT_EQ(back->seed, 42u);
  EXPECT_EQ(back->bounds.min(), info.bounds.min());
  EXPECT_TRUE(back->structure_bounds.isEmpty());
  EXPECT_EQ(back->roi_polygon_xy, info.roi_polygon_xy);
  EXPECT_EQ(back->home, info.home);
  EXPECT_EQ(back->textureless_materials, info.textureless_materials);
  EXPECT_EQ(back->triangles, 7u);
  EXPECT_THAT(SceneInfoFromJson("[1]", "x.json").status().message(),
              HasSubstr("x.json: not a JSON object"));
  EXPECT_EQ(SceneInfoFromJson("{\"kind\": \"boat\"}", "x.json").status().code(),
            StatusCode::kDataLoss);
  EXPECT_THAT(SceneInfoFromJson("{\"kind\": 3}", "x.json").status().message(), HasSubstr("'kind'"));
}

TEST(UserSceneTest, AYUpMeshStandsUpScaledOnAGroundOfItsOwn) {
  // A 1 x 2 x 3 box, y up (glTF): 2 high. Scaled 5 times: 5 x 15 m across,
  // 10 m high, on a ground it lacked.
  const TriangleMesh box = MakeBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 2, 3));
  const StatusOr<UserScene> scene =
      SceneFromUserMesh(box, UserSceneOptions{.up = UpAxis::kY, .scale = 5.0});
  ASSERT_TRUE(scene.ok()) << scene.status().ToString();
  EXPECT_TRUE(scene->ground_added);
  TriangleMesh structure = scene->mesh;
  structure.triangles.resize(box.triangles.size());  // the box comes first
  structure.triangle_materials.resize(
      std::min(structure.triangle_materials.size(), box.triangles.size()));
  Eigen::AlignedBox3d bounds;
  for (const Eigen::Vector3i& t : structure.triangles) {
    for (int k = 0; k < 3; ++k) bounds.extend(structure.positions[t[k]]);
  }
  EXPECT_NEAR(bounds.min().x(), 0.0, 1e-9);
  EXPECT_NEAR(bounds.max().x(), 5.0, 1e-9);
  EXPECT_NEAR(bounds.min().y(), -15.0, 1e-9);  // z became -y
  EXPECT_NEAR(bounds.max().y(), 0.0, 1e-9);
  EXPECT_NEAR(bounds.min().z(), 0.0, 1e-9);
  EXPECT_NEAR(bounds.max().z(), 10.0, 1e-9);
  // The ground: just below, textured, reaching 30 m or more past the mesh.
  const Eigen::AlignedBox3d all = scene->mesh.BoundingBox();
  EXPECT_NEAR(all.max().z(), 10.0, 1e-9);
  EXPECT_LE(all.min().x(), -30.0);
  EXPECT_FALSE(scene->mesh.textures.empty());
  // The ROI: the footprint grown by 3 m; home 6 m beyond its corner, on the
  // ground.
  ASSERT_EQ(scene->roi_polygon_xy.size(), 4u);
  EXPECT_EQ(scene->roi_polygon_xy[0], Eigen::Vector2d(-3, -18));
  EXPECT_EQ(scene->roi_polygon_xy[2], Eigen::Vector2d(8, 3));
  EXPECT_EQ(scene->home, Eigen::Vector3d(-9, -24, 0));
}

TEST(UserSceneTest, AMeshWithItsOwnGroundGetsNoOther) {
  // A 40 m square slab (its top faces up, at the mesh's bottom) and a box.
  TriangleMesh mesh = MakeBox(Eigen::Vector3d(-20, -20, -0.2), Eigen::Vector3d(20, 20, 0));
  mesh.Append(MakeBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(5, 5, 5)));
  const StatusOr<UserScene> scene = SceneFromUserMesh(mesh, UserSceneOptions{});
  ASSERT_TRUE(scene.ok()) << scene.status().ToString();
  EXPECT_FALSE(scene->ground_added);
  EXPECT_EQ(scene->mesh.num_triangles(), mesh.num_triangles());
  // Without the ground, nothing is added either way.
  const StatusOr<UserScene> bare = SceneFromUserMesh(
      MakeBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1)), {.add_ground = false});
  ASSERT_TRUE(bare.ok());
  EXPECT_FALSE(bare->ground_added);
  EXPECT_EQ(bare->mesh.num_triangles(), 12u);
}

TEST(UserSceneTest, TheUpAxisFollowsTheFormatAndBadValuesAreNamed) {
  EXPECT_EQ(ParseUpAxis("auto", "statue.glb").value(), UpAxis::kY);
  EXPECT_EQ(ParseUpAxis("auto", "statue.GLTF").value(), UpAxis::kY);
  EXPECT_EQ(ParseUpAxis("auto", "statue.obj").value(), UpAxis::kZ);
  EXPECT_EQ(ParseUpAxis("z", "statue.glb").value(), UpAxis::kZ);
  EXPECT_THAT(ParseUpAxis("x", "a.obj").status().message(), HasSubstr("\"x\""));
  EXPECT_THAT(SceneFromUserMesh(TriangleMesh{}, {}).status().message(), HasSubstr("no triangles"));
  EXPECT_THAT(SceneFromUserMesh(MakeBox({0, 0, 0}, {1, 1, 1}), {.scale = 0}).status().message(),
              HasSubstr("UserSceneOptions::scale = 0"));
}

}  // namespace
}  // namespace scanplan
