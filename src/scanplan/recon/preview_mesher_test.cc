#include "scanplan/recon/preview_mesher.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>

#include "scanplan/geometry/fibonacci.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/util/file_util.h"
#include "scanplan/util/log.h"
#include "scanplan/util/random.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kSphereNoise = 0.002;  // radial noise of the sphere points

// `n` Fibonacci points on the unit sphere with radius 1 + U(-noise, noise),
// and 40 cameras on a sphere of radius 3; a point is seen by the cameras
// within 60 degrees of its normal.
PreviewMeshInput SphereInput(int n, double noise = kSphereNoise) {
  PreviewMeshInput input;
  Random random(5);
  for (const Eigen::Vector3d& d : FibonacciSphere(n)) {
    input.points_in_world.push_back(d * (1.0 + random.Uniform(-noise, noise)));
  }
  for (const Eigen::Vector3d& d : FibonacciSphere(40)) {
    input.camera_centers_in_world.push_back(3.0 * d);
  }
  for (const Eigen::Vector3d& p : input.points_in_world) {
    std::vector<uint32_t> cameras;
    for (size_t c = 0; c < input.camera_centers_in_world.size(); ++c) {
      const Eigen::Vector3d view = input.camera_centers_in_world[c] - p;
      if (view.normalized().dot(p.normalized()) > 0.5) cameras.push_back(static_cast<uint32_t>(c));
    }
    input.visibility.push_back(cameras);
  }
  return input;
}

// Cameras on a 3 x 3 grid at height `height` over [-1.5, 1.5]^2, each seeing
// every point.
void AddCamerasAbove(PreviewMeshInput& input, double height) {
  for (int i = -1; i <= 1; ++i) {
    for (int j = -1; j <= 1; ++j)
      input.camera_centers_in_world.emplace_back(1.5 * i, 1.5 * j, height);
  }
  std::vector<uint32_t> all(input.camera_centers_in_world.size());
  for (size_t c = 0; c < all.size(); ++c) all[c] = static_cast<uint32_t>(c);
  input.visibility.assign(input.points_in_world.size(), all);
}

// Ground z = 0 over [-1, 1]^2 (31 x 31 grid, jittered in x, y) with a bump
// z = 0.3 exp(-(x^2 + y^2) / 0.1), seen from 3 m above.
double Bump(double x, double y) { return 0.3 * std::exp(-(x * x + y * y) / 0.1); }
PreviewMeshInput BumpInput() {
  PreviewMeshInput input;
  Random random(9);
  for (int i = 0; i <= 30; ++i) {
    for (int j = 0; j <= 30; ++j) {
      const double x = -1.0 + i / 15.0 + random.Uniform(-0.01, 0.01);
      const double y = -1.0 + j / 15.0 + random.Uniform(-0.01, 0.01);
      input.points_in_world.emplace_back(x, y, Bump(x, y));
    }
  }
  AddCamerasAbove(input, 3.0);
  return input;
}

double MaxEdgeLength(const TriangleMesh& mesh, size_t t) {
  double longest = 0.0;
  for (int k = 0; k < 3; ++k) {
    longest = std::max(longest, (mesh.positions[mesh.triangles[t][k]] -
                                 mesh.positions[mesh.triangles[t][(k + 1) % 3]])
                                    .norm());
  }
  return longest;
}

Eigen::Vector3d Centroid(const TriangleMesh& mesh, size_t t) {
  return (mesh.positions[mesh.triangles[t][0]] + mesh.positions[mesh.triangles[t][1]] +
          mesh.positions[mesh.triangles[t][2]]) /
         3.0;
}

PreviewMeshResult Build(const PreviewMeshInput& input, const PreviewMeshOptions& options = {}) {
  StatusOr<PreviewMeshResult> result = BuildPreviewMesh(input, options);
  SCANPLAN_CHECK(result.ok()) << result.status().ToString();
  return std::move(result).value();
}

TEST(PreviewMeshTest, DefaultsAreValid) { EXPECT_TRUE(PreviewMeshOptions{}.Check().ok()); }

TEST(PreviewMeshTest, CheckNamesTheField) {
  struct Case {
    PreviewMeshOptions options;
    std::string message;
  };
  const Case cases[] = {
      {{.visibility_weight = 0.0}, "PreviewMeshOptions::visibility_weight = 0"},
      {{.visibility_weight = INFINITY}, "PreviewMeshOptions::visibility_weight = inf"},
      {{.smoothness_weight = -1.0}, "PreviewMeshOptions::smoothness_weight = -1"},
      {{.unseen_weight = NAN}, "PreviewMeshOptions::unseen_weight = nan"},
      {{.sink_distance_factor = 0.0}, "PreviewMeshOptions::sink_distance_factor = 0"},
      {{.sink_distance_factor = 11.0}, "PreviewMeshOptions::sink_distance_factor = 11"},
      {{.min_component_triangles = -2}, "PreviewMeshOptions::min_component_triangles = -2"},
  };
  for (const Case& c : cases) {
    const Status status = c.options.Check();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << c.message;
    EXPECT_THAT(status.message(), HasSubstr(c.message));
    // BuildPreviewMesh checks the options first.
    EXPECT_EQ(BuildPreviewMesh(SphereInput(50), c.options).status().code(),
              StatusCode::kInvalidArgument);
  }
}

TEST(PreviewMeshTest, BadInputIsInvalidArgument) {
  struct Case {
    std::string name;
    PreviewMeshInput input;
    std::string message;
  };
  std::vector<Case> cases;
  {
    PreviewMeshInput input = SphereInput(50);
    input.points_in_world.resize(3);
    input.visibility.resize(3);
    cases.push_back({"three points", input, "has 3 points; a 3D Delaunay triangulation needs"});
  }
  {
    PreviewMeshInput input;
    input.points_in_world = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 3, 0}};
    AddCamerasAbove(input, 2.0);
    cases.push_back({"coplanar", input, "all 5 points are coplanar"});
  }
  {
    PreviewMeshInput input;
    input.points_in_world = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
    AddCamerasAbove(input, 2.0);
    cases.push_back({"collinear", input, "collinear"});
  }
  {
    PreviewMeshInput input = SphereInput(50);
    input.visibility[7].push_back(40);
    cases.push_back(
        {"camera index", input, "visibility[7] names camera 40, but there are only 40"});
  }
  {
    PreviewMeshInput input = SphereInput(50);
    input.visibility.pop_back();
    cases.push_back({"visibility size", input, "visibility has 49 entries for 50 points"});
  }
  {
    PreviewMeshInput input = SphereInput(50);
    input.colors.resize(3);
    cases.push_back({"colors size", input, "colors has 3 entries for 50 points"});
  }
  {
    PreviewMeshInput input = SphereInput(50);
    input.points_in_world[12].y() = NAN;
    cases.push_back({"nan point", input, "points_in_world[12] has a non-finite coordinate"});
  }
  {
    PreviewMeshInput input = SphereInput(50);
    input.camera_centers_in_world[3].x() = INFINITY;
    cases.push_back({"inf camera", input, "camera_centers_in_world[3]"});
  }
  for (const Case& c : cases) {
    const StatusOr<PreviewMeshResult> result = BuildPreviewMesh(c.input);
    ASSERT_FALSE(result.ok()) << c.name;
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument) << c.name;
    EXPECT_THAT(result.status().message(), HasSubstr(c.message)) << c.name;
  }
}

TEST(PreviewMeshTest, SphereIsClosedSurfaceOnTheSphere) {
  const PreviewMeshInput input = SphereInput(1500);
  const PreviewMeshResult result = Build(input);
  const TriangleMesh& mesh = result.mesh;
  ASSERT_TRUE(mesh.Validate().ok());
  EXPECT_EQ(result.num_points, 1500);
  EXPECT_GT(result.num_rays, 1500 * 3);
  // Nearly every point is used; each lies on the sphere within the noise.
  EXPECT_GE(mesh.num_vertices(), 1500u * 98 / 100);
  for (const Eigen::Vector3d& p : mesh.positions) {
    EXPECT_NEAR(p.norm(), 1.0, kSphereNoise + 1e-12);
  }
  // Triangles are small chords: with vertices at radius in [1 - e, 1 + e] and
  // edges <= L, |centroid| >= (1 - e) sqrt(1 - L^2 / 3) (from |a + b + c|^2 =
  // 3 + 2 sum a.b for unit vectors and a.b = 1 - |a - b|^2 / 2), up to the
  // noise's effect on the edges. Normals point out (to the free side).
  double longest = 0.0;
  for (size_t t = 0; t < mesh.num_triangles(); ++t)
    longest = std::max(longest, MaxEdgeLength(mesh, t));
  EXPECT_LT(longest, 0.3);
  const double min_centroid =
      (1.0 - kSphereNoise) * std::sqrt(1.0 - longest * longest / 3.0) - 0.005;
  int outward = 0;
  for (size_t t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3d centroid = Centroid(mesh, t);
    EXPECT_GE(centroid.norm(), min_centroid) << t;
    EXPECT_LE(centroid.norm(), 1.0 + kSphereNoise);
    outward += mesh.TriangleCross(t).dot(centroid) > 0.0;
  }
  EXPECT_EQ(outward, static_cast<int>(mesh.num_triangles()));
  // Closed: every edge is shared by exactly two triangles (Euler: T = 2V - 4).
  std::map<std::pair<int, int>, int> edge_uses;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      ++edge_uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  int manifold_edges = 0;
  for (const auto& [edge, uses] : edge_uses) manifold_edges += uses == 2;
  EXPECT_GE(manifold_edges, static_cast<int>(edge_uses.size()) * 99 / 100);
  EXPECT_NEAR(mesh.SurfaceArea(), 4.0 * std::numbers::pi, 0.02 * 4.0 * std::numbers::pi);
}

TEST(PreviewMeshTest, SphereFreeSpaceIsBetweenCamerasAndSurface) {
  const PreviewMeshResult result = Build(SphereInput(1500));
  const FreeSpace& free = result.free_space;
  EXPECT_FALSE(free.IsKnownFree(Eigen::Vector3d::Zero()));
  Random random(3);
  int free_inside = 0, free_between = 0;
  const std::vector<Eigen::Vector3d> directions = FibonacciSphere(500);
  for (const Eigen::Vector3d& d : directions) {
    free_inside += free.IsKnownFree(0.9 * d) + free.IsKnownFree(0.5 * d);
    free_between += free.IsKnownFree(1.5 * d) && free.IsKnownFree(2.0 * d);
  }
  EXPECT_EQ(free_inside, 0);
  EXPECT_EQ(free_between, 500);
  // Free volume: the convex hull of the cameras (= the triangulation's hull)
  // minus the inscribed polyhedron of the points, whose volume is between
  // that of the sphere of radius (1 - e) sqrt(1 - L^2/3) (L the longest
  // surface edge, < 0.3 above: radius >= 0.983) and 4/3 pi (1 + e)^3, so
  // hull - 4.21 <= free <= hull - 3.98, less any tetrahedron near the
  // cameras that no ray crossed (cells spanned only by cameras): allow 2 %
  // of the hull for those.
  const double sphere = 4.0 / 3.0 * std::numbers::pi;
  EXPECT_LE(free.FreeVolumeM3(), result.hull_volume_m3 - sphere * std::pow(0.983, 3));
  EXPECT_GE(free.FreeVolumeM3(), result.hull_volume_m3 - sphere * std::pow(1.0 + kSphereNoise, 3) -
                                     0.02 * result.hull_volume_m3);
  EXPECT_EQ(free.num_tetrahedra(), result.num_free_tetrahedra);
  EXPECT_LT(result.num_free_tetrahedra, result.num_tetrahedra);
}

TEST(PreviewMeshTest, BumpPatchSeenFromAbove) {
  const PreviewMeshInput input = BumpInput();
  const PreviewMeshResult result = Build(input);
  const TriangleMesh& mesh = result.mesh;
  ASSERT_GT(mesh.num_triangles(), 0u);
  EXPECT_GE(mesh.num_vertices(), input.points_in_world.size() * 95 / 100);
  // The surface is the patch: normals up (the bump's steepest slope is
  // 0.3 / sqrt(0.05) e^-1/2 = 0.81, so n.z >= 1 / sqrt(1 + 0.81^2) = 0.78 on
  // the true surface; chords deviate a little), area ~ 4 m^2 plus the bump's.
  for (size_t t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3d n = mesh.TriangleCross(t).normalized();
    EXPECT_GT(n.z(), 0.5) << "triangle " << t << " centroid " << Centroid(mesh, t).transpose();
  }
  EXPECT_GT(mesh.SurfaceArea(), 0.9 * 4.0);
  EXPECT_LT(mesh.SurfaceArea(), 1.1 * 4.0 + 0.3);
  // Above the patch (inside the hull of the points and cameras): free. Below
  // the ground (outside the hull) and under the bump's cap: not free.
  const FreeSpace& free = result.free_space;
  for (double x = -0.8; x <= 0.8; x += 0.2) {
    for (double y = -0.8; y <= 0.8; y += 0.2) {
      EXPECT_TRUE(free.IsKnownFree({x, y, Bump(x, y) + 0.5})) << x << " " << y;
      EXPECT_TRUE(free.IsKnownFree({x, y, 2.0})) << x << " " << y;
      EXPECT_FALSE(free.IsKnownFree({x, y, -0.05})) << x << " " << y;
    }
  }
  EXPECT_FALSE(free.IsKnownFree({0.0, 0.0, 0.15}));
  EXPECT_FALSE(free.IsKnownFree({0.05, -0.05, 0.1}));
}

TEST(PreviewMeshTest, SparseHalfGivesLargerTriangles) {
  // A gently curved ground patch z = 0.03 sin(2x) sin(3y): x in [0, 1) on a
  // 0.05 m grid, x in [1, 2] on a 0.2 m grid, y in [0, 1], each point
  // jittered in x and y by up to 10 % of its spacing.
  PreviewMeshInput input;
  Random random(21);
  auto add = [&](double x, double y, double spacing) {
    x += spacing * random.Uniform(-0.1, 0.1);
    y += spacing * random.Uniform(-0.1, 0.1);
    input.points_in_world.emplace_back(x, y, 0.03 * std::sin(2 * x) * std::sin(3 * y));
  };
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j <= 20; ++j) add(0.05 * i, 0.05 * j, 0.05);
  for (int i = 0; i <= 5; ++i)
    for (int j = 0; j <= 5; ++j) add(1.0 + 0.2 * i, 0.2 * j, 0.2);
  AddCamerasAbove(input, 3.0);
  const PreviewMeshResult result = Build(input);
  const TriangleMesh& mesh = result.mesh;
  double dense_sum = 0.0, sparse_sum = 0.0;
  int dense = 0, sparse = 0;
  for (size_t t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3d centroid = Centroid(mesh, t);
    EXPECT_GT(mesh.TriangleCross(t).z(), 0.0);
    if (centroid.x() < 0.9) {
      dense_sum += MaxEdgeLength(mesh, t);
      ++dense;
    } else if (centroid.x() > 1.1) {
      sparse_sum += MaxEdgeLength(mesh, t);
      ++sparse;
    }
  }
  ASSERT_GT(dense, 100);
  ASSERT_GT(sparse, 10);
  // Grid triangles' longest edge is the diagonal, spacing * sqrt(2): the
  // ratio of the means is the spacing ratio, 4.
  const double ratio = (sparse_sum / sparse) / (dense_sum / dense);
  EXPECT_GT(ratio, 3.0);
  EXPECT_LT(ratio, 5.0);
  EXPECT_NEAR(dense_sum / dense, 0.05 * std::sqrt(2.0), 0.02);
}

class PreviewMeshFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           fmt::format("scanplan_preview_mesh_{}_{}", info->name(), static_cast<int>(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(PreviewMeshFileTest, SameInputGivesIdenticalFilesForAnyThreadCount) {
  PreviewMeshInput input = SphereInput(800);
  for (size_t i = 0; i < input.points_in_world.size(); ++i) {
    input.colors.push_back({static_cast<uint8_t>(i % 256), 100, 200});
  }
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const PreviewMeshResult one = Build(input);
  omp_set_num_threads(std::max(threads, 2));
  const PreviewMeshResult two = Build(input);
  omp_set_num_threads(threads);
  ASSERT_TRUE(one.mesh.has_colors());
  const int first = one.mesh_vertex_point_indices[0];
  EXPECT_EQ(one.mesh.colors[0],
            Eigen::Vector3f((first % 256) / 255.0f, 100 / 255.0f, 200 / 255.0f));
  ASSERT_TRUE(WritePly(one.mesh, dir_ / "one.ply").ok());
  ASSERT_TRUE(WritePly(two.mesh, dir_ / "two.ply").ok());
  EXPECT_EQ(*ReadTextFile(dir_ / "one.ply", "mesh"), *ReadTextFile(dir_ / "two.ply", "mesh"));
  ASSERT_TRUE(WriteFreeSpace(one.free_space, dir_ / "free_one.ply").ok());
  ASSERT_TRUE(WriteFreeSpace(two.free_space, dir_ / "free_two.ply").ok());
  EXPECT_EQ(*ReadTextFile(dir_ / "free_one.ply", "free space"),
            *ReadTextFile(dir_ / "free_two.ply", "free space"));
  // Mesh vertices are the input points, in input order.
  ASSERT_EQ(one.mesh_vertex_point_indices.size(), one.mesh.num_vertices());
  for (size_t v = 0; v < one.mesh.num_vertices(); ++v) {
    EXPECT_EQ(one.mesh.positions[v], input.points_in_world[one.mesh_vertex_point_indices[v]]);
    if (v > 0) {
      EXPECT_LT(one.mesh_vertex_point_indices[v - 1], one.mesh_vertex_point_indices[v]);
    }
  }
}

TEST_F(PreviewMeshFileTest, FreeSpaceRoundTripGivesTheSameAnswers) {
  const PreviewMeshResult result = Build(SphereInput(800));
  const fs::path path = dir_ / "free_space.ply";
  ASSERT_TRUE(WriteFreeSpace(result.free_space, path).ok());
  const StatusOr<FreeSpace> read = ReadFreeSpace(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->FreeVolumeM3(), result.free_space.FreeVolumeM3());
  Random random(17);
  std::vector<Eigen::Vector3d> queries;
  for (int i = 0; i < 1000; ++i) {
    queries.emplace_back(random.Uniform(-3, 3), random.Uniform(-3, 3), random.Uniform(-3, 3));
  }
  const std::vector<uint8_t> before = result.free_space.IsKnownFreeBatch(queries);
  EXPECT_EQ(read->IsKnownFreeBatch(queries), before);
  int free = 0;
  for (size_t i = 0; i < queries.size(); ++i) {
    EXPECT_EQ(result.free_space.IsKnownFree(queries[i]), before[i] != 0);
    free += before[i];
  }
  EXPECT_GT(free, 100);
}

TEST(PreviewMeshTest, NoRaysGiveEmptyMeshAndWarning) {
  PreviewMeshInput input = SphereInput(100);
  for (auto& cameras : input.visibility) cameras.clear();
  std::vector<std::string> warnings;
  const LogSink previous = SetLogSink([&](LogLevel level, std::string_view message) {
    if (level == LogLevel::kWarning) warnings.emplace_back(message);
  });
  const StatusOr<PreviewMeshResult> result = BuildPreviewMesh(input);
  SetLogSink(previous);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->num_rays, 0);
  EXPECT_EQ(result->mesh.num_triangles(), 0u);
  EXPECT_EQ(result->mesh.num_vertices(), 0u);
  EXPECT_TRUE(result->free_space.empty());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("empty surface"));
}

TEST(PreviewMeshTest, ProgressCanCancel) {
  std::vector<std::string> stages;
  const StatusOr<PreviewMeshResult> result =
      BuildPreviewMesh(SphereInput(200), {}, [&](const Progress& progress) {
        stages.emplace_back(progress.stage);
        return progress.stage != "visibility rays";
      });
  EXPECT_EQ(result.status().code(), StatusCode::kCancelled);
  ASSERT_GE(stages.size(), 2u);
  EXPECT_EQ(stages[0], "delaunay");
  std::vector<std::string> all;
  ASSERT_TRUE(BuildPreviewMesh(SphereInput(200), {}, [&](const Progress& progress) {
                all.emplace_back(progress.stage);
                return true;
              }).ok());
  EXPECT_EQ(all.back(), "surface");
}

TEST(PreviewMeshTest, SmallComponentsAreDropped) {
  // The sphere plus a far-away tetrahedron: three points facing two cameras
  // at x = 10 and one behind them that no camera sees. Its surface is a
  // separate small piece.
  PreviewMeshInput input = SphereInput(600);
  const uint32_t camera = static_cast<uint32_t>(input.camera_centers_in_world.size());
  input.camera_centers_in_world.emplace_back(10.0, 0.4, 0.3);
  input.camera_centers_in_world.emplace_back(10.0, -0.3, 0.5);
  const Eigen::Vector3d corners[] = {{8, 0, 0}, {8, 0.3, 0}, {8, 0, 0.3}, {7.7, 0.1, 0.1}};
  for (int k = 0; k < 4; ++k) {
    input.points_in_world.push_back(corners[k]);
    input.visibility.push_back(k < 3 ? std::vector<uint32_t>{camera, camera + 1}
                                     : std::vector<uint32_t>{});
  }
  const PreviewMeshResult all = Build(input);
  const PreviewMeshResult pruned = Build(input, {.min_component_triangles = 50});
  auto far_triangles = [](const TriangleMesh& mesh) {
    int far = 0;
    for (size_t t = 0; t < mesh.num_triangles(); ++t) far += Centroid(mesh, t).x() > 5.0;
    return far;
  };
  EXPECT_GT(far_triangles(all.mesh), 0);
  EXPECT_EQ(far_triangles(pruned.mesh), 0);
  EXPECT_GT(pruned.mesh.num_triangles(), 1000u);
  EXPECT_TRUE(pruned.mesh.Validate().ok());
}

TEST(PreviewMeshTest, InputFromColmapModel) {
  ColmapModel model;
  ASSERT_TRUE(
      model.AddCamera(1, *Camera::Create(CameraModelId::kSimplePinhole, 100, 100, {50, 50, 50}))
          .ok());
  for (uint32_t id = 1; id <= 3; ++id) {
    ColmapImage image;
    image.image_id = id * 10;
    image.camera_id = 1;
    image.name = fmt::format("{}.jpg", id);
    image.cam_from_world.translation = Eigen::Vector3d(0, 0, -static_cast<double>(id));
    image.points2d.resize(4);
    ASSERT_TRUE(model.AddImage(image).ok());
  }
  auto add_point = [&](uint64_t id, std::vector<uint32_t> images) {
    ColmapPoint3d point;
    point.point3d_id = id;
    point.xyz = Eigen::Vector3d(static_cast<double>(id), 0, 0);
    point.rgb = {1, 2, static_cast<uint8_t>(id)};
    for (uint32_t image : images) {
      point.track.push_back({.image_id = image, .point2d_idx = static_cast<uint32_t>(id)});
    }
    ASSERT_TRUE(model.AddPoint3dWithTrack(point).ok());
  };
  add_point(0, {10, 30});
  add_point(1, {20});  // track too short: dropped
  add_point(2, {30, 20, 10});
  add_point(3, {10, 20, 30});
  model.FindPoint3d(3)->error = 2.5;  // above the default 2 px: dropped
  const PreviewMeshInput input = PreviewMeshInputFromModel(model, 2);
  ASSERT_EQ(input.camera_centers_in_world.size(), 3u);
  EXPECT_EQ(input.camera_centers_in_world[1], Eigen::Vector3d(0, 0, 2));  // -R^T t
  ASSERT_EQ(input.points_in_world.size(), 2u);
  EXPECT_EQ(input.points_in_world[1], Eigen::Vector3d(2, 0, 0));
  EXPECT_EQ(input.colors[1], (std::array<uint8_t, 3>{1, 2, 2}));
  EXPECT_EQ(input.visibility[0], (std::vector<uint32_t>{0, 2}));
  EXPECT_EQ(input.visibility[1], (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(PreviewMeshInputFromModel(model).points_in_world.size(), 1u);  // track >= 3
  EXPECT_EQ(PreviewMeshInputFromModel(model, 2, 3.0).points_in_world.size(), 3u);
}

}  // namespace
}  // namespace scanplan
