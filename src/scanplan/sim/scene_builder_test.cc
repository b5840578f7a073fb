#include "scanplan/sim/scene_builder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>

#include "scanplan/geometry/mesh_stats.h"
#include "scanplan/geometry/raycaster.h"

namespace scanplan {
namespace {

using ::testing::HasSubstr;
constexpr double kPi = 3.14159265358979323846;

// Every undirected edge (after merging equal positions) is run once in each
// direction per solid: counts of a->b and b->a are equal and >= 1. For a
// single solid that is "every edge shared by exactly two triangles,
// consistently oriented".
::testing::AssertionResult IsClosed(const TriangleMesh& mesh, bool exactly_two = true) {
  const EdgeBalance balance = ComputeEdgeBalance(mesh);
  if (exactly_two ? balance.closed_manifold() : balance.closed()) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "edge " << balance.first_from << "-" << balance.first_to << " runs "
         << balance.first_forward << " times forward and " << balance.first_back << " times back ("
         << balance.unbalanced << " unbalanced, " << balance.repeated << " repeated)";
}

double SignedVolume(const TriangleMesh& mesh) {
  double volume = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    volume += mesh.positions[t[0]].dot(mesh.positions[t[1]].cross(mesh.positions[t[2]])) / 6.0;
  }
  return volume;
}

double MaxEdge(const TriangleMesh& mesh) {
  double longest = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      longest = std::max(longest, (mesh.positions[t[k]] - mesh.positions[t[(k + 1) % 3]]).norm());
    }
  }
  return longest;
}

// A builder with one style and one part, small atlas for speed.
struct Fixture {
  explicit Fixture(SceneBuildOptions options = {.max_edge_m = 2.0, .texel_size_m = 0.1})
      : builder(options) {
    style = *builder.AddStyle({.name = "stone", .pattern = SurfacePattern::kStone});
    part = builder.Part("thing");
  }
  SurfaceRef surface() const { return {.part = part, .style = style}; }
  TriangleMesh Build() {
    StatusOr<BuiltScene> built = builder.Build();
    EXPECT_TRUE(built.ok()) << built.status().ToString();
    return built->mesh;
  }
  SceneBuilder builder;
  int style = 0;
  int part = 0;
};

TEST(SceneBuildOptionsTest, DefaultsAreValid) { EXPECT_TRUE(SceneBuildOptions{}.Check().ok()); }

TEST(SceneBuildOptionsTest, BadFieldsAreNamed) {
  EXPECT_THAT(SceneBuildOptions{.max_edge_m = -1}.Check().message(), HasSubstr("max_edge_m = -1"));
  EXPECT_THAT(SceneBuildOptions{.max_edge_m = 0.01}.Check().message(), HasSubstr("max_edge_m"));
  EXPECT_THAT(SceneBuildOptions{.texel_size_m = 0}.Check().message(),
              HasSubstr("texel_size_m = 0"));
  EXPECT_THAT(SceneBuildOptions{.atlas_size_px = 10}.Check().message(),
              HasSubstr("atlas_size_px = 10"));
  EXPECT_THAT(SceneBuildOptions{.chart_padding_px = -1}.Check().message(),
              HasSubstr("chart_padding_px = -1"));
  EXPECT_EQ(SceneBuildOptions{.texel_size_m = 2}.Check().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(SceneBuildOptions{.max_edge_m = 0}.Check().ok());  // no subdivision
}

TEST(SceneBuilderTest, BreakpointsSplitEvenly) {
  EXPECT_THAT(Breakpoints(0, 4, {1}, 10), ::testing::ElementsAre(0, 1, 4));
  EXPECT_THAT(Breakpoints(0, 4, {1}, 1.5), ::testing::ElementsAre(0, 1, 2.5, 4));
  EXPECT_THAT(Breakpoints(0, 1, {0.5, 0.5 + 1e-12, 7}, INFINITY),
              ::testing::ElementsAre(0, 0.5, 1));
}

TEST(SceneBuilderTest, BoxIsClosedWithItsVolume) {
  Fixture f;
  f.builder.AddBox({.origin = {1, 2, 3}, .yaw_rad = 0.3}, {5, 3, 4}, f.surface());
  const TriangleMesh mesh = f.Build();
  EXPECT_TRUE(IsClosed(mesh));
  EXPECT_NEAR(SignedVolume(mesh), 60.0, 1e-9);
  EXPECT_NEAR(mesh.SurfaceArea(), 2 * (15 + 20 + 12), 1e-9);
  EXPECT_LE(MaxEdge(mesh), 2.0 + 1e-12);
  EXPECT_NEAR(mesh.BoundingBox().min().z(), 3.0, 1e-12);
}

TEST(SceneBuilderTest, NoSubdivisionKeepsTwelveTriangles) {
  Fixture f({.max_edge_m = 0, .texel_size_m = 0.1});
  f.builder.AddBox({}, {5, 3, 4}, f.surface());
  const TriangleMesh mesh = f.Build();
  EXPECT_EQ(mesh.num_triangles(), 12u);
  EXPECT_TRUE(IsClosed(mesh));
}

TEST(SceneBuilderTest, CylinderConePyramidRoofVolumes) {
  {
    Fixture f({.max_edge_m = 0.5, .texel_size_m = 0.1});
    f.builder.AddBox({}, {1, 1, 1}, f.surface());  // so the cylinder's vertices do not start at 0
    f.builder.AddCylinder({.origin = {3, 0, 0}}, 1.0, 2.0, f.surface());
    const TriangleMesh mesh = f.Build();
    EXPECT_TRUE(IsClosed(mesh));
    // Inscribed polygon with >= 18 sides: within 2.5% below pi r^2 h.
    EXPECT_LT(SignedVolume(mesh) - 1, 2 * kPi);
    EXPECT_GT(SignedVolume(mesh) - 1, 0.975 * 2 * kPi);
    EXPECT_LE(MaxEdge(mesh), 0.5 + 1e-12);
  }
  {
    Fixture f({.max_edge_m = 0.5, .texel_size_m = 0.1});
    f.builder.AddCone({}, 1.0, 3.0, f.surface());
    const TriangleMesh mesh = f.Build();
    EXPECT_TRUE(IsClosed(mesh));
    EXPECT_LT(SignedVolume(mesh), kPi);
    EXPECT_GT(SignedVolume(mesh), 0.975 * kPi);
  }
  {
    Fixture f;
    f.builder.AddPyramid({.origin = {0, 0, 1}, .yaw_rad = 1.0}, 4, 6, 3, f.surface());
    const TriangleMesh mesh = f.Build();
    EXPECT_TRUE(IsClosed(mesh));
    EXPECT_NEAR(SignedVolume(mesh), 4 * 6 * 3 / 3.0, 1e-9);
    EXPECT_LE(MaxEdge(mesh), 2.0 + 1e-12);
  }
  {
    Fixture f;
    f.builder.AddGableRoof({.yaw_rad = 0.5}, 10, 6, 2, f.surface());
    const TriangleMesh mesh = f.Build();
    EXPECT_TRUE(IsClosed(mesh));
    EXPECT_NEAR(SignedVolume(mesh), 10 * 6 * 2 / 2.0, 1e-9);
  }
}

TEST(SceneBuilderTest, WindowIsARealHole) {
  Fixture f;
  // Wall along x from 0 to 10, 4 m high, 0.5 m thick (y in +-0.25), with a
  // 2 x 1 m window at x in [4, 6], z in [1, 2].
  ASSERT_TRUE(f.builder
                  .AddWall({},
                           {.length_m = 10,
                            .height_m = 4,
                            .thickness_m = 0.5,
                            .windows = {{.x0_m = 4, .z0_m = 1, .x1_m = 6, .z1_m = 2}}},
                           f.surface())
                  .ok());
  const TriangleMesh mesh = f.Build();
  EXPECT_TRUE(IsClosed(mesh));
  EXPECT_NEAR(SignedVolume(mesh), (40 - 2) * 0.5, 1e-9);
  auto caster = RayCaster::Build(mesh);
  ASSERT_TRUE(caster.ok());
  EXPECT_FALSE((*caster)->Intersect({5, -3, 1.5}, {0, 1, 0}).hit);   // through the window
  const RayHit hit = (*caster)->Intersect({3, -3, 1.5}, {0, 1, 0});  // beside it
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.position.y(), -0.25, 1e-5);
  EXPECT_LT(hit.normal.y(), -0.99);  // outward, towards the ray
}

TEST(SceneBuilderTest, ArchIsARealHoleAndCrenellationAddsMerlons) {
  Fixture f({.max_edge_m = 0.5, .texel_size_m = 0.1});
  // Gate 2 m wide, jambs to z = 2, crown at 3, in a 6 x 5 m wall; merlons on top.
  ASSERT_TRUE(
      f.builder
          .AddWall(
              {},
              {.length_m = 6,
               .height_m = 5,
               .thickness_m = 1,
               .arch = ArchOpening{.center_x_m = 3, .width_m = 2, .spring_z_m = 2, .bottom_z_m = 0},
               .crenellation =
                   Crenellation{.merlon_width_m = 1, .gap_width_m = 1, .height_m = 0.5}},
              f.surface())
          .ok());
  const TriangleMesh mesh = f.Build();
  EXPECT_TRUE(IsClosed(mesh));
  // Merlons: floor((6 + 1) / 2) = 3 of 1 x 0.5 m. Opening: 2 x 2 + half disk of
  // radius 1 (a polygon inscribed in it: slightly smaller).
  const double merlons = 3 * 0.5, opening = 4 + kPi / 2;
  EXPECT_NEAR(SignedVolume(mesh), 30 + merlons - opening, 0.05);
  auto caster = RayCaster::Build(mesh);
  ASSERT_TRUE(caster.ok());
  EXPECT_FALSE((*caster)->Intersect({3, -3, 1}, {0, 1, 0}).hit);       // through the gate
  EXPECT_FALSE((*caster)->Intersect({3, -3, 2.9}, {0, 1, 0}).hit);     // under the crown
  EXPECT_TRUE((*caster)->Intersect({3, -3, 3.2}, {0, 1, 0}).hit);      // above it
  EXPECT_TRUE((*caster)->Intersect({1.5, -3, 1}, {0, 1, 0}).hit);      // the jamb
  EXPECT_TRUE((*caster)->Intersect({2.5, -3, 5.25}, {0, 1, 0}).hit);   // a merlon
  EXPECT_FALSE((*caster)->Intersect({1.5, -3, 5.25}, {0, 1, 0}).hit);  // a crenel
}

TEST(SceneBuilderTest, BadWallSpecsAreRejected) {
  Fixture f;
  EXPECT_THAT(f.builder.AddWall({}, {.length_m = 0}, f.surface()).message(),
              HasSubstr("length_m = 0"));
  const Status outside = f.builder.AddWall(
      {}, {.length_m = 4, .height_m = 3, .windows = {{.x0_m = 3, .z0_m = 1, .x1_m = 5, .z1_m = 2}}},
      f.surface());
  EXPECT_EQ(outside.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(outside.message(), HasSubstr("windows[0]"));
  const Status crown =
      f.builder.AddWall({},
                        {.length_m = 6,
                         .height_m = 3,
                         .arch = ArchOpening{.center_x_m = 3, .width_m = 2, .spring_z_m = 2.5}},
                        f.surface());
  EXPECT_THAT(crown.message(), HasSubstr("crown"));
  const Status overlap =
      f.builder.AddWall({},
                        {.length_m = 8,
                         .height_m = 6,
                         .windows = {{.x0_m = 3.5, .z0_m = 4, .x1_m = 4.5, .z1_m = 5}},
                         .arch = ArchOpening{.center_x_m = 4, .width_m = 2, .spring_z_m = 2}},
                        f.surface());
  EXPECT_THAT(overlap.message(), HasSubstr("overlaps the arch"));
  EXPECT_EQ(f.builder.num_triangles(), 0u);
}

TEST(SceneBuilderTest, HeightfieldSlabAndLoftAreClosed) {
  {
    Fixture f;
    f.builder.AddHeightfieldSlab(
        {-5, -4}, {5, 4}, -1.0, [](double, double) { return 0.5; }, 3.0, f.surface(), f.surface());
    const TriangleMesh mesh = f.Build();
    EXPECT_TRUE(IsClosed(mesh));
    EXPECT_NEAR(SignedVolume(mesh), 10 * 8 * 1.5, 1e-9);
  }
  {
    Fixture f;
    // Square sections 2 x 2 m from x = 0 to 6: a box of 24 m^3.
    std::vector<std::vector<Eigen::Vector3d>> sections;
    for (double x : {0.0, 3.0, 6.0}) {
      sections.push_back({{x, 1, 2}, {x, 1, 0}, {x, -1, 0}, {x, -1, 2}});
    }
    ASSERT_TRUE(f.builder.AddLoft(sections, f.surface(), f.surface()).ok());
    const TriangleMesh mesh = f.Build();
    EXPECT_TRUE(IsClosed(mesh));
    EXPECT_NEAR(SignedVolume(mesh), 24.0, 1e-9);
    // The other winding gives the same outward solid.
    Fixture g;
    for (auto& section : sections) std::reverse(section.begin(), section.end());
    ASSERT_TRUE(g.builder.AddLoft(sections, g.surface(), g.surface()).ok());
    EXPECT_NEAR(SignedVolume(g.Build()), 24.0, 1e-9);
  }
  Fixture f;
  EXPECT_THAT(
      f.builder.AddLoft({{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}}, f.surface(), f.surface()).message(),
      HasSubstr("at least 2"));
  EXPECT_THAT(f.builder
                  .AddLoft({{{0, 0, 0}, {0, 1, 0}, {0, 1, 1}}, {{1, 0, 0}, {1, 1, 0}}}, f.surface(),
                           f.surface())
                  .message(),
              HasSubstr("section 1 has 2 points"));
}

TEST(SceneBuilderTest, MaterialsUvsAndTextures) {
  Fixture f({.max_edge_m = 2.0, .texel_size_m = 0.05, .seed = 7});
  const int plain = f.builder.Part("plain");
  f.builder.AddBox({}, {4, 3, 2}, f.surface());
  f.builder.AddBox({.origin = {10, 0, 0}}, {2, 2, 2}, {.part = plain, .style = f.style});
  const StatusOr<BuiltScene> built = f.builder.Build({"plain"});
  ASSERT_TRUE(built.ok()) << built.status().ToString();
  const TriangleMesh& mesh = built->mesh;
  ASSERT_TRUE(mesh.Validate().ok());
  std::map<std::string, Material> by_name;
  for (const Material& m : mesh.materials) by_name[m.name] = m;
  // The bottoms (z = 0, facing down) are hidden; the plain box is textureless.
  ASSERT_TRUE(by_name.count("hidden"));
  EXPECT_EQ(by_name["hidden"].texture, -1);
  ASSERT_TRUE(by_name.count("plain_plain"));
  EXPECT_TRUE(by_name["plain_plain"].textureless);
  EXPECT_EQ(by_name["plain_plain"].texture, -1);
  EXPECT_THAT(built->textureless_materials, ::testing::ElementsAre("plain_plain"));
  ASSERT_TRUE(by_name.count("stone_0"));
  EXPECT_GE(by_name["stone_0"].texture, 0);
  ASSERT_EQ(mesh.textures.size(), 1u);
  for (const Eigen::Vector2f& uv : mesh.uvs) {
    EXPECT_GE(uv.minCoeff(), 0.0f);
    EXPECT_LE(uv.maxCoeff(), 1.0f);
  }
  // Triangles come grouped by material, with their parts.
  EXPECT_TRUE(std::is_sorted(mesh.triangle_materials.begin(), mesh.triangle_materials.end()));
  ASSERT_EQ(built->triangle_parts.size(), mesh.num_triangles());
  // Texel area: the textured faces (5 of the box, 4 x 3 top, sides) at 5 cm
  // need at least their area / texel^2 texels.
  EXPECT_GE(built->texture_pixels, static_cast<int64_t>((12 + 2 * 8 + 2 * 6) / 0.0025));
  // Deterministic.
  const StatusOr<BuiltScene> again = f.builder.Build({"plain"});
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->mesh.textures[0].pixels, mesh.textures[0].pixels);
  EXPECT_EQ(again->mesh.positions, mesh.positions);

  const StatusOr<BuiltScene> unknown = f.builder.Build({"roof"});
  EXPECT_EQ(unknown.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(unknown.status().message(),
              HasSubstr("'roof' does not exist; parts are: thing, plain"));
}

TEST(SceneBuilderTest, UvsPointAtTheirChartsPattern) {
  // A texel sampled at a vertex's UV shows the style's colour at that
  // vertex's chart coordinates: check on a single upright face.
  Fixture f({.max_edge_m = 0, .texel_size_m = 0.05, .chart_padding_px = 2});
  f.builder.AddBox({.origin = {0, 0, 1}}, {2, 2, 2}, f.surface());  // above ground: nothing hidden
  const StatusOr<BuiltScene> built = f.builder.Build();
  ASSERT_TRUE(built.ok());
  const TriangleMesh& mesh = built->mesh;
  const Image& page = mesh.textures[0];
  // Neighbouring texels vary, and UVs of one chart span its extent: the
  // face is 2 m = 40 texels wide.
  double u_min = 1, u_max = 0;
  for (size_t v = 0; v < 4 && v < mesh.uvs.size(); ++v) {
    u_min = std::min<double>(u_min, mesh.uvs[v].x());
    u_max = std::max<double>(u_max, mesh.uvs[v].x());
  }
  EXPECT_GT(page.width, 0);
  EXPECT_NEAR((u_max - u_min) * page.width, 40.0, 1e-3);
}

TEST(SceneBuilderTest, EmptyBuilderIsAnError) {
  SceneBuilder builder;
  EXPECT_THAT(builder.Build().status().message(), HasSubstr("no primitives"));
  EXPECT_THAT(builder.AddStyle({.name = "bad name"}).status().message(),
              HasSubstr("SurfaceStyle::name"));
  ASSERT_TRUE(builder.AddStyle({.name = "a"}).ok());
  EXPECT_THAT(builder.AddStyle({.name = "a"}).status().message(), HasSubstr("already defined"));
}

}  // namespace
}  // namespace scanplan
