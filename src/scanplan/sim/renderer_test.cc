#include "scanplan/sim/renderer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "scanplan/geometry/drone_pose.h"
#include "scanplan/geometry/primitives.h"
#include "scanplan/io/image_io.h"
#include "scanplan/io/mesh_io.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kSharedData = SCANPLAN_SHARED_DATA_DIR;
const fs::path kTestData = SCANPLAN_TEST_DATA_DIR;

// A square of side 2 * half at height z, counter-clockwise seen from above
// (normal +z), uv (0, 0) at the south-west corner, (1, 1) at the north-east.
TriangleMesh Quad(double half, double z) {
  TriangleMesh mesh;
  mesh.positions = {{-half, -half, z}, {half, -half, z}, {half, half, z}, {-half, half, z}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  mesh.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  return mesh;
}

// size x size RGB checkerboard of cells x cells squares, a and b alternating.
Image Checker(int size, int cells, const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
  Image image(size, size, 3);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const bool odd = ((x * cells / size) + (y * cells / size)) % 2 == 1;
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = static_cast<uint8_t>(odd ? b[c] : a[c]);
    }
  }
  return image;
}

// A 4 x 4 m checker-textured ground quad (z = 0) with a red 1 m box on it.
TriangleMesh QuadAndBox() {
  TriangleMesh scene = Quad(2.0, 0.0);
  scene.materials = {Material{.name = "checker", .texture = 0}};
  scene.textures = {Checker(64, 8, {230, 230, 230}, {40, 90, 160})};
  TriangleMesh box = MakeBox({-0.5, -0.5, 0.0}, {0.5, 0.5, 1.0});
  box.materials = {Material{.name = "red", .base_color = {0.8f, 0.1f, 0.1f}}};
  scene.Append(box);
  return scene;
}

// cam_from_world of a camera at `eye` looking at `target`, image up along
// `up` (COLMAP axes: x right, y down, z forward).
Rigid3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
               const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d y = -(up - up.dot(z) * z).normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d r;
  r.row(0) = x;
  r.row(1) = y;
  r.row(2) = z;
  const Eigen::Quaterniond q(r);
  return Rigid3d{.rotation = q, .translation = -(q * eye)};
}

std::unique_ptr<Renderer> MakeRenderer(TriangleMesh scene, const RenderOptions& options = {}) {
  StatusOr<std::unique_ptr<Renderer>> renderer = Renderer::Create(std::move(scene), options);
  SCANPLAN_CHECK_OK(renderer.status());
  return std::move(renderer).value();
}

Eigen::Vector3d Pixel(const Image& image, int x, int y) {
  return Eigen::Vector3d(image.at(x, y, 0), image.at(x, y, 1), image.at(x, y, 2));
}

// Mean of a (2r+1)^2 window.
Eigen::Vector3d WindowMean(const Image& image, int cx, int cy, int r) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (int y = cy - r; y <= cy + r; ++y) {
    for (int x = cx - r; x <= cx + r; ++x) {
      sum += Pixel(image, x, y);
      ++count;
    }
  }
  return sum / count;
}

TEST(RenderOptionsTest, DefaultsAreValid) {
  EXPECT_TRUE(RenderOptions{}.Check().ok());
  const Eigen::Vector3d sun = RenderOptions{}.sun_direction;
  EXPECT_NEAR(sun.norm(), 1.0, 1e-12);
  EXPECT_NEAR(std::asin(sun.z()) * 180.0 / M_PI, 50.0, 1e-9);
  EXPECT_GT(sun.x(), 0.0);  // south-east: east and south
  EXPECT_LT(sun.y(), 0.0);
}

TEST(RenderOptionsTest, BadValuesNameTheField) {
  const auto message = [](const RenderOptions& options) {
    const Status status = options.Check();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    return status.message();
  };
  EXPECT_THAT(message({.samples_per_axis = 0}), HasSubstr("RenderOptions::samples_per_axis = 0"));
  EXPECT_THAT(message({.samples_per_axis = 17}), HasSubstr("[1, 16]"));
  EXPECT_THAT(message({.sun_direction = Eigen::Vector3d::Zero()}),
              HasSubstr("RenderOptions::sun_direction"));
  EXPECT_THAT(message({.sun_intensity = -1}), HasSubstr("RenderOptions::sun_intensity = -1"));
  EXPECT_THAT(message({.ambient_intensity = NAN}), HasSubstr("RenderOptions::ambient_intensity"));
  EXPECT_THAT(message({.sky_zenith_color = {0.f, 2.f, 0.f}}),
              HasSubstr("RenderOptions::sky_zenith_color = (0, 2, 0)"));
  EXPECT_THAT(message({.ground_height_m = INFINITY}), HasSubstr("RenderOptions::ground_height_m"));
  EXPECT_THAT(message({.ground_noise_scale_m = 0}),
              HasSubstr("RenderOptions::ground_noise_scale_m = 0"));
  EXPECT_THAT(message({.ground_noise_octaves = 0}),
              HasSubstr("RenderOptions::ground_noise_octaves = 0"));
  EXPECT_THAT(message({.mip_bias = NAN}), HasSubstr("RenderOptions::mip_bias"));
}

TEST(SunDirectionTest, CompassDirections) {
  EXPECT_TRUE(SunDirectionEnu(90, 0).isApprox(Eigen::Vector3d(0, 0, 1), 1e-12));
  EXPECT_LT((SunDirectionEnu(0, 0) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);   // north
  EXPECT_LT((SunDirectionEnu(0, 90) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);  // east
  EXPECT_LT((SunDirectionEnu(30, 180) - Eigen::Vector3d(0, -std::sqrt(0.75), 0.5)).norm(), 1e-12);
}

TEST(RendererTest, CreateRejectsBadScenes) {
  StatusOr<std::unique_ptr<Renderer>> empty = Renderer::Create(TriangleMesh{});
  EXPECT_EQ(empty.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(empty.status().message(), HasSubstr("no triangles"));

  TriangleMesh bad_index = Quad(1, 0);
  bad_index.triangles[1] = {0, 2, 9};
  StatusOr<std::unique_ptr<Renderer>> index = Renderer::Create(bad_index);
  EXPECT_EQ(index.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(index.status().message(), HasSubstr("Renderer::Create"));

  TriangleMesh bad_texture = Quad(1, 0);
  bad_texture.materials = {Material{.texture = 0}};
  bad_texture.textures = {Image()};
  StatusOr<std::unique_ptr<Renderer>> texture = Renderer::Create(bad_texture);
  EXPECT_EQ(texture.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(texture.status().message(), HasSubstr("texture 0 is empty"));

  StatusOr<std::unique_ptr<Renderer>> options =
      Renderer::Create(Quad(1, 0), {.samples_per_axis = 0});
  EXPECT_THAT(options.status().message(), HasSubstr("samples_per_axis"));
}

// The golden image: QuadAndBox from the south-east, 64 x 48, 2 x 2 samples.
// Regenerate (after a deliberate change to the renderer, checking the new
// image by eye) with
//   SCANPLAN_UPDATE_GOLDEN=1 build/src/scanplan/sim/scanplan_sim_test
//       --gtest_filter=RendererTest.MatchesGoldenImage
// (one command line), which writes tests/data/render/quad_box.png.
TEST(RendererTest, MatchesGoldenImage) {
  const std::unique_ptr<Renderer> renderer = MakeRenderer(QuadAndBox());
  const Camera camera = Camera::FromHorizontalFov(64, 48, 60.0 * M_PI / 180.0);
  const Rigid3d pose = LookAt({3.0, -3.0, 2.5}, {0.0, 0.0, 0.3}, Eigen::Vector3d::UnitZ());
  const Image image = renderer->Render(camera, pose).image;
  const fs::path golden = kTestData / "render" / "quad_box.png";
  if (std::getenv("SCANPLAN_UPDATE_GOLDEN") != nullptr) {
    fs::create_directories(golden.parent_path());
    ASSERT_TRUE(WriteImage(image, golden).ok());
  }
  StatusOr<Image> expected = ReadImage(golden);
  ASSERT_TRUE(expected.ok()) << expected.status().ToString();
  ASSERT_EQ(expected->width, image.width);
  ASSERT_EQ(expected->height, image.height);
  ASSERT_EQ(expected->channels, 3);
  double sum = 0.0;
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    sum += std::abs(static_cast<int>(image.pixels[i]) - static_cast<int>(expected->pixels[i]));
  }
  EXPECT_LT(sum / image.pixels.size(), 2.0);
}

// Depth of every pixel = RayCaster distance along the centre ray / |ray in
// camera| exactly, for a distorted camera too; 0 where nothing is hit.
TEST(RendererTest, DepthIsRayDistanceOnTheCameraAxis) {
  for (const int samples : {1, 2}) {
    const std::unique_ptr<Renderer> renderer =
        MakeRenderer(QuadAndBox(), {.samples_per_axis = samples});
    StatusOr<Camera> camera =
        Camera::Create(CameraModelId::kOpenCv, 40, 30, {30, 31, 20.5, 14.5, -0.1, 0.02, 0.001, 0});
    ASSERT_TRUE(camera.ok());
    const Rigid3d pose = LookAt({3.0, -2.0, 1.5}, {0.0, 0.0, 0.5}, Eigen::Vector3d::UnitZ());
    const Renderer::Output output = renderer->Render(*camera, pose, /*with_depth=*/true);
    ASSERT_EQ(output.depth_m.size(), 40u * 30u);
    int hits = 0, misses = 0;
    for (int y = 0; y < 30; ++y) {
      for (int x = 0; x < 40; ++x) {
        const Eigen::Vector3d ray = camera->CamFromImg(Eigen::Vector2d(x + 0.5, y + 0.5));
        const RayHit hit =
            renderer->ray_caster().Intersect(CameraCenter(pose), pose.rotation.conjugate() * ray);
        const float expected = hit.hit ? static_cast<float>(hit.distance / ray.norm()) : 0.0f;
        EXPECT_EQ(output.depth_m[y * 40 + x], expected) << x << ", " << y;
        (hit.hit ? hits : misses)++;
      }
    }
    EXPECT_GT(hits, 100);
    EXPECT_GT(misses, 10);  // the top rows see sky
  }
}

// Straight down from 3 m onto the plane z = 0: every depth is 3 m.
TEST(RendererTest, NadirDepthIsTheHeight) {
  const std::unique_ptr<Renderer> renderer = MakeRenderer(Quad(10.0, 0.0));
  const Camera camera = Camera::FromHorizontalFov(20, 20, 60.0 * M_PI / 180.0);
  const Renderer::Output output =
      renderer->Render(camera, CamFromWorldFromYawPitch({0, 0, 3}, 0, -90), true);
  for (float depth : output.depth_m) EXPECT_NEAR(depth, 3.0f, 2e-5f);
}

// A small box floating at z in [1, 2], seen level from z = 1.5: the top
// row shows the sky gradient, the bottom row the ground plane (z = 1, the
// scene's min z), neither black, both with depth 0.
TEST(RendererTest, MissesShowSkyAboveAndGroundBelow) {
  const RenderOptions options{.samples_per_axis = 1};
  const std::unique_ptr<Renderer> renderer =
      MakeRenderer(MakeBox({-0.2, -0.2, 1.0}, {0.2, 0.2, 2.0}), options);
  EXPECT_EQ(renderer->ground_height_m(), 1.0);
  const Camera camera = Camera::FromHorizontalFov(32, 32, 90.0 * M_PI / 180.0);
  // Looking north from 5 m south of the box.
  const Rigid3d pose = CamFromWorldFromYawPitch({0, -5, 1.5}, 0, 0);
  const Renderer::Output output = renderer->Render(camera, pose, true);
  // The centre of pixel (16, 0) is at normalised (0.5, -15.5) / 16: the ray
  // (east, north, up) = (0.5, 16, 15.5) / norm.
  const double elevation_sine = Eigen::Vector3d(0.5, 16.0, 15.5).normalized().z();
  const float blend = static_cast<float>(std::sqrt(elevation_sine));
  const Eigen::Vector3f sky =
      (1 - blend) * options.sky_horizon_color + blend * options.sky_zenith_color;
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(output.image.at(16, 0, c), 255.0 * std::pow(sky[c], 1 / 2.2), 1.0);
  }
  EXPECT_GT(output.image.at(16, 0, 2), output.image.at(16, 0, 0));  // blue-ish
  const Eigen::Vector3d ground = Pixel(output.image, 16, 31);
  EXPECT_GT(ground.sum(), 60.0) << ground.transpose();
  EXPECT_GT(ground.x(), ground.z());  // earth, not sky
  EXPECT_EQ(output.depth_m[0 * 32 + 16], 0.0f);
  EXPECT_EQ(output.depth_m[31 * 32 + 16], 0.0f);
  EXPECT_GT(output.depth_m[16 * 32 + 16], 4.7f);  // the box's south face at 4.8 m
  EXPECT_NEAR(output.depth_m[16 * 32 + 16], 4.8f, 1e-5f);
}

TEST(RendererTest, SameImageForOneAndTwoThreadsAndWithoutPackets) {
  const std::unique_ptr<Renderer> renderer = MakeRenderer(QuadAndBox(), {.samples_per_axis = 3});
  const std::unique_ptr<Renderer> single_rays =
      MakeRenderer(QuadAndBox(), {.samples_per_axis = 3, .use_ray_packets = false});
  const Camera camera = Camera::FromHorizontalFov(70, 50, 70.0 * M_PI / 180.0);
  const Rigid3d pose = LookAt({2.5, -3.5, 2.0}, {0.0, 0.0, 0.3}, Eigen::Vector3d::UnitZ());
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const Renderer::Output one = renderer->Render(camera, pose, true);
  omp_set_num_threads(2);
  const Renderer::Output two = renderer->Render(camera, pose, true);
  const Renderer::Output unpacked = single_rays->Render(camera, pose, true);
  omp_set_num_threads(threads);
  EXPECT_EQ(one.image.pixels, two.image.pixels);
  EXPECT_EQ(one.depth_m, two.depth_m);
  EXPECT_EQ(one.image.pixels, unpacked.image.pixels);
  EXPECT_EQ(one.depth_m, unpacked.depth_m);
}

// Sun from the east at 45 degrees: the box's shadow falls on the ground
// west of it (x in [-1.5, -0.5]); east of it the ground is lit. Without
// shadows both sides are equally bright.
TEST(RendererTest, ShadowBehindTheBoxIsDarker) {
  TriangleMesh scene = Quad(3.0, 0.0);
  scene.Append(MakeBox({-0.5, -0.5, 0.0}, {0.5, 0.5, 1.0}));
  const Camera camera = Camera::FromHorizontalFov(60, 60, 90.0 * M_PI / 180.0);
  // 3 m above the box top, north up, east right; x = 0 at column 30.
  const Rigid3d pose = CamFromWorldFromYawPitch({0, 0, 4}, 0, -90);
  const auto brightness = [&](bool shadows, double x_m) {
    const std::unique_ptr<Renderer> renderer =
        MakeRenderer(scene, {.sun_direction = SunDirectionEnu(45, 90), .shadows = shadows});
    const Image image = renderer->Render(camera, pose).image;
    return WindowMean(image, static_cast<int>(30 + x_m * 7.5), 30, 1).sum();
  };
  // At z = 0 the camera is 4 m away: 1 px = 4 * 2 / 60 m, x_m * 7.5 px.
  // White ground: ambient 0.3 in the shadow, 0.3 + 0.8 sin(45 deg) in the
  // sun, each encoded with gamma 1/2.2, times 3 channels.
  const double shadowed = 3 * 255 * std::pow(0.3, 1 / 2.2);
  const double lit = 3 * 255 * std::pow(0.3 + 0.8 * std::sqrt(0.5), 1 / 2.2);
  EXPECT_NEAR(brightness(true, -1.0), shadowed, 3.0);
  EXPECT_NEAR(brightness(true, 1.0), lit, 3.0);
  EXPECT_NEAR(brightness(false, -1.0), lit, 3.0);
  EXPECT_NEAR(brightness(false, 1.0), lit, 3.0);
}

// A checker of 1-texel cells seen from far away: with mipmaps every pixel
// is close to the mean grey; without, single samples alias to black and
// white.
TEST(RendererTest, MipmapsRemoveAliasing) {
  TriangleMesh scene = Quad(1.0, 0.0);
  scene.materials = {Material{.texture = 0}};
  scene.textures = {Checker(256, 256, {255, 255, 255}, {0, 0, 0})};
  const Camera camera = Camera::FromHorizontalFov(16, 16, 10.0 * M_PI / 180.0);
  const Rigid3d pose = CamFromWorldFromYawPitch({0, 0, 8}, 0, -90);
  const auto spread = [&](bool mipmaps) {
    const Image image = MakeRenderer(scene, {.samples_per_axis = 1, .mipmaps = mipmaps})
                            .get()
                            ->Render(camera, pose)
                            .image;
    double lo = 255, hi = 0;
    for (uint8_t v : image.pixels) {
      lo = std::min<double>(lo, v);
      hi = std::max<double>(hi, v);
    }
    return hi - lo;
  };
  EXPECT_LT(spread(true), 20.0);
  EXPECT_GT(spread(false), 100.0);
}

// Texture top half red, bottom half blue; uv v = 1 is north. A nadir view
// with north up shows red at the top: v = 0 is the bottom texture row.
TEST(RendererTest, TextureVZeroIsTheBottomRow) {
  TriangleMesh scene = Quad(1.0, 0.0);
  Image texture(8, 8, 3);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x) {
      texture.at(x, y, 0) = y < 4 ? 255 : 0;
      texture.at(x, y, 2) = y < 4 ? 0 : 255;
    }
  }
  scene.materials = {Material{.texture = 0}};
  scene.textures = {texture};
  const Camera camera = Camera::FromHorizontalFov(20, 20, 40.0 * M_PI / 180.0);
  const Image image =
      MakeRenderer(scene)->Render(camera, CamFromWorldFromYawPitch({0, 0, 2}, 0, -90)).image;
  const Eigen::Vector3d top = Pixel(image, 10, 3);
  const Eigen::Vector3d bottom = Pixel(image, 10, 16);
  EXPECT_GT(top.x(), 100);
  EXPECT_LT(top.z(), 10);
  EXPECT_GT(bottom.z(), 100);
  EXPECT_LT(bottom.x(), 10);
}

// Vertex colours multiply the base colour; a quad wound clockwise (normal
// down) seen and lit from above renders as bright as one wound the right
// way (two-sided lighting).
TEST(RendererTest, VertexColorsAndTwoSidedLighting) {
  TriangleMesh up = Quad(1.0, 0.0);
  up.colors.assign(4, Eigen::Vector3f(0.0f, 1.0f, 0.0f));
  TriangleMesh down = up;
  for (Eigen::Vector3i& t : down.triangles) std::swap(t[1], t[2]);
  const Camera camera = Camera::FromHorizontalFov(10, 10, 40.0 * M_PI / 180.0);
  const Rigid3d pose = CamFromWorldFromYawPitch({0, 0, 2}, 0, -90);
  const Image a = MakeRenderer(up)->Render(camera, pose).image;
  const Image b = MakeRenderer(down)->Render(camera, pose).image;
  EXPECT_EQ(a.pixels, b.pixels);
  const Eigen::Vector3d center = Pixel(a, 5, 5);
  EXPECT_EQ(center.x(), 0);
  EXPECT_EQ(center.z(), 0);
  // Lit green: ambient 0.3 + sun 0.8 sin(50 deg) = 0.913 -> 255 * 0.913^(1/2.2).
  EXPECT_NEAR(center.y(), 255.0 * std::pow(0.3 + 0.8 * std::sin(50 * M_PI / 180), 1 / 2.2), 1.0);
}

// The head scan (model units, y up, face looking along +z): seen from the
// front with y up, the lips below the nose are red-ish, the forehead above
// them is skin, and the eyebrows are darker than the forehead: the texture
// comes out upright, as in preview_render.png.
TEST(RendererRealDataTest, HeadScanRendersUpright) {
  const fs::path dir = kSharedData / "models/headscan";
  if (!fs::exists(dir / "LeePerrySmith.glb")) GTEST_FAIL() << "real data not found: " << dir;
  StatusOr<TriangleMesh> mesh = ReadMesh(
      dir / "LeePerrySmith.glb", {.texture_path = dir / "Map-COL.jpg", .flip_texture_v = true});
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  // Sun from the camera side, so the face is lit.
  const std::unique_ptr<Renderer> renderer =
      MakeRenderer(std::move(mesh).value(), {.sun_direction = {0.3, 0.5, 1.0}});
  const Camera camera = Camera::FromHorizontalFov(200, 200, 40.0 * M_PI / 180.0);
  const Eigen::Vector3d eye(0.0, 1.2, 16.0);
  const Rigid3d pose = LookAt(eye, {0.0, 1.2, 0.0}, Eigen::Vector3d::UnitY());
  const Renderer::Output output = renderer->Render(camera, pose, true);
  if (std::getenv("SCANPLAN_WRITE_DEBUG_IMAGES") != nullptr) {
    WriteImage(output.image, "/tmp/headscan_render.png").IgnoreError();
  }
  // Where a model point appears in the image.
  const auto pixel_of = [&](const Eigen::Vector3d& point) {
    const Eigen::Vector2d p = camera.ImgFromCam(pose * point);
    return Eigen::Vector2i(static_cast<int>(p.x()), static_cast<int>(p.y()));
  };
  const Eigen::Vector2i lips = pixel_of({0.0, 0.4, 2.0});
  const Eigen::Vector2i forehead = pixel_of({0.0, 2.5, 2.0});
  const Eigen::Vector2i eyebrow = pixel_of({-0.7, 2.0, 2.0});
  ASSERT_LT(forehead.y(), lips.y());  // up is up
  const Eigen::Vector3d lips_rgb = WindowMean(output.image, lips.x(), lips.y(), 1);
  const Eigen::Vector3d forehead_rgb = WindowMean(output.image, forehead.x(), forehead.y(), 2);
  const Eigen::Vector3d eyebrow_rgb = WindowMean(output.image, eyebrow.x(), eyebrow.y(), 1);
  // The face is there (depth) and lit skin, not sky.
  EXPECT_GT(output.depth_m[forehead.y() * 200 + forehead.x()], 10.0f);
  EXPECT_GT(forehead_rgb.x(), forehead_rgb.z());
  // Red-ish lips: red leads green by more than on the forehead.
  EXPECT_GT(lips_rgb.x() / lips_rgb.y(), forehead_rgb.x() / forehead_rgb.y() * 1.1)
      << "lips " << lips_rgb.transpose() << " forehead " << forehead_rgb.transpose();
  EXPECT_LT(eyebrow_rgb.sum(), forehead_rgb.sum() - 60)
      << "eyebrow " << eyebrow_rgb.transpose() << " forehead " << forehead_rgb.transpose();
}

}  // namespace
}  // namespace scanplan
