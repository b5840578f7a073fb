#include "scanplan/recon/pair_selection.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "scanplan/geometry/primitives.h"
#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

// sim640-like: PINHOLE 640 x 480, f = 500 px. At 20 m a nadir photo covers
// 25.6 m (image x) by 19.2 m (image y) of the ground.
Camera TestCamera() {
  return *Camera::Create(CameraModelId::kPinhole, 640, 480, {500.0, 500.0, 320.0, 240.0});
}

// Camera at `center` looking along `forward`, image x to the right of it
// and image y downwards (forward not vertical).
Rigid3d LookAlong(const Eigen::Vector3d& center, const Eigen::Vector3d& forward) {
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d rotation;
  rotation << x.transpose(), y.transpose(), z.transpose();
  return Rigid3d{.rotation = Eigen::Quaterniond(rotation), .translation = -(rotation * center)};
}

// Nadir camera: image x = east, image y = south (x, y, z -> x, -y, -z).
Rigid3d Nadir(const Eigen::Vector3d& center) {
  const Eigen::Matrix3d rotation = Eigen::Vector3d(1, -1, -1).asDiagonal();
  return Rigid3d{.rotation = Eigen::Quaterniond(rotation), .translation = -(rotation * center)};
}

// A grid of nadir cameras at 20 m, 10 m apart: columns along x, rows along
// y; view index = row * columns + column.
std::vector<PairView> NadirGrid(int columns, int rows) {
  std::vector<PairView> views;
  for (int row = 0; row < rows; ++row) {
    for (int column = 0; column < columns; ++column) {
      views.push_back({.camera = TestCamera(),
                       .cam_from_world = Nadir(Eigen::Vector3d(10.0 * column, 10.0 * row, 20.0))});
    }
  }
  return views;
}

bool Contains(const std::vector<std::pair<int, int>>& pairs, int i, int j) {
  return std::binary_search(pairs.begin(), pairs.end(), std::pair<int, int>(i, j));
}

TEST(PairSelectionTest, DefaultsAreValid) { EXPECT_TRUE(PairSelectionOptions{}.Check().ok()); }

TEST(PairSelectionTest, OptionsCheckNamesField) {
  const struct {
    PairSelectionOptions options;
    const char* field;
  } cases[] = {
      {{.num_nearest_neighbors = -1}, "num_nearest_neighbors = -1"},
      {{.min_overlap = 0.0}, "min_overlap = 0"},
      {{.min_overlap = 1.5}, "min_overlap = 1.5"},
      {{.max_viewing_angle_deg = 0.0}, "max_viewing_angle_deg = 0"},
      {{.samples_per_axis = 1}, "samples_per_axis = 1"},
      {{.ground_height_m = INFINITY}, "ground_height_m = inf"},
      {{.max_depth_m = -1.0}, "max_depth_m = -1"},
  };
  for (const auto& c : cases) {
    const Status status = c.options.Check();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(status.message().find(c.field), std::string::npos) << status.message();
    const auto result = SelectImagePairs(NadirGrid(2, 1), c.options);
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  }
}

// 5 columns x 4 rows, 10 samples per axis. Overlaps by hand: 10 m along x
// keeps the sample columns with (k + 0.5) 2.56 m < 25.6 - 10 m, k <= 5, so
// 6/10; 10 m along y keeps (k + 0.5) 1.92 < 19.2 - 10, k <= 4: 5/10;
// diagonal 0.6 x 0.5 = 0.3; two columns apart 0.2; two rows apart 0 (19.2 m
// < 20 m). With min_overlap 0.25 (and no k-NN) the chosen pairs are the row
// neighbours 4 x 4 = 16, column neighbours 5 x 3 = 15 and diagonals
// 2 x 4 x 3 = 24: 55 of 190.
TEST(PairSelectionTest, LawnMowerGridMatchesHandCount) {
  const std::vector<PairView> views = NadirGrid(5, 4);
  const PairSelectionOptions options{
      .num_nearest_neighbors = 0, .min_overlap = 0.25, .samples_per_axis = 10};
  const auto pairs = SelectImagePairs(views, options);
  ASSERT_TRUE(pairs.ok()) << pairs.status().ToString();
  EXPECT_EQ(pairs->size(), 55u);
  auto index = [](int column, int row) { return row * 5 + column; };
  EXPECT_TRUE(Contains(*pairs, index(1, 1), index(2, 1)));   // same row
  EXPECT_TRUE(Contains(*pairs, index(1, 1), index(1, 2)));   // next row
  EXPECT_TRUE(Contains(*pairs, index(1, 1), index(2, 2)));   // diagonal
  EXPECT_TRUE(Contains(*pairs, index(2, 1), index(1, 2)));   // anti-diagonal
  EXPECT_FALSE(Contains(*pairs, index(1, 1), index(3, 1)));  // 0.2
  EXPECT_FALSE(Contains(*pairs, index(1, 0), index(1, 2)));  // 0
  EXPECT_FALSE(Contains(*pairs, index(0, 0), index(4, 3)));  // far apart
  for (const auto& [i, j] : *pairs) {
    const int dc = std::abs(i % 5 - j % 5), dr = std::abs(i / 5 - j / 5);
    EXPECT_TRUE(dc <= 1 && dr <= 1) << i << " " << j;
  }

  // Two columns apart (20 m baseline at 20 m), the rays to the samples
  // nearest the middle meet at up to atan(8.96 / 20) + atan(11.04 / 20) =
  // 53 degrees, over the default limit of 50: lowering the threshold to 0.2
  // changes nothing. Allowing 60 degrees too adds those 3 x 4 = 12 pairs.
  const auto lower = SelectImagePairs(
      views, {.num_nearest_neighbors = 0, .min_overlap = 0.2, .samples_per_axis = 10});
  ASSERT_TRUE(lower.ok());
  EXPECT_EQ(lower->size(), 55u);
  const auto more = SelectImagePairs(views, {.num_nearest_neighbors = 0,
                                             .min_overlap = 0.2,
                                             .max_viewing_angle_deg = 60.0,
                                             .samples_per_axis = 10});
  ASSERT_TRUE(more.ok());
  EXPECT_EQ(more->size(), 67u);
}

// k-NN adds, for k = 4, the pairs two columns or rows apart that corner and
// edge cameras reach (their 4th nearest centres are 20 m away, with ties).
TEST(PairSelectionTest, NearestNeighborsAddPairsWithTies) {
  const std::vector<PairView> views = NadirGrid(3, 1);  // x = 0, 10, 20
  const auto footprint_only = SelectImagePairs(
      views, {.num_nearest_neighbors = 0, .min_overlap = 0.25, .samples_per_axis = 10});
  ASSERT_TRUE(footprint_only.ok());
  EXPECT_EQ(*footprint_only, (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}}));
  // Camera 1's nearest is tied between 0 and 2 (both 10 m): k = 1 takes
  // both; camera 0's nearest is 1. Together still (0,1), (1,2).
  const auto k1 = SelectImagePairs(
      views, {.num_nearest_neighbors = 1, .min_overlap = 0.25, .samples_per_axis = 10});
  ASSERT_TRUE(k1.ok());
  EXPECT_EQ(*k1, (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}}));
  const auto k2 = SelectImagePairs(
      views, {.num_nearest_neighbors = 2, .min_overlap = 0.25, .samples_per_axis = 10});
  ASSERT_TRUE(k2.ok());
  EXPECT_EQ(*k2, (std::vector<std::pair<int, int>>{{0, 1}, {0, 2}, {1, 2}}));
}

TEST(PairSelectionTest, CamerasLookingApartArePairedOnlyByNearestNeighbors) {
  // 5 m apart at 20 m, tilted 45 degrees away from each other: footprints
  // 20 m+ apart on the ground, no shared sample.
  const std::vector<PairView> views = {
      {.camera = TestCamera(),
       .cam_from_world = LookAlong(Eigen::Vector3d(0, 0, 20), Eigen::Vector3d(-1, 0, -1))},
      {.camera = TestCamera(),
       .cam_from_world = LookAlong(Eigen::Vector3d(5, 0, 20), Eigen::Vector3d(1, 0, -1))},
  };
  const auto none = SelectImagePairs(views, {.num_nearest_neighbors = 0});
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
  const auto knn = SelectImagePairs(views, {.num_nearest_neighbors = 1});
  ASSERT_TRUE(knn.ok());
  EXPECT_EQ(*knn, (std::vector<std::pair<int, int>>{{0, 1}}));
}

TEST(PairSelectionTest, ViewingAngleLimit) {
  // Two 45 degree obliques from opposite sides aimed at the origin: the
  // rays to each shared sample meet at about 90 degrees.
  const std::vector<PairView> views = {
      {.camera = TestCamera(),
       .cam_from_world = LookAlong(Eigen::Vector3d(-20, 0, 20), Eigen::Vector3d(1, 0, -1))},
      {.camera = TestCamera(),
       .cam_from_world = LookAlong(Eigen::Vector3d(20, 0, 20), Eigen::Vector3d(-1, 0, -1))},
  };
  const auto strict =
      SelectImagePairs(views, {.num_nearest_neighbors = 0, .max_viewing_angle_deg = 50.0});
  ASSERT_TRUE(strict.ok());
  EXPECT_TRUE(strict->empty());
  const auto loose =
      SelectImagePairs(views, {.num_nearest_neighbors = 0, .max_viewing_angle_deg = 120.0});
  ASSERT_TRUE(loose.ok());
  EXPECT_EQ(*loose, (std::vector<std::pair<int, int>>{{0, 1}}));
}

// Two nadir cameras 10 m apart with a 30 m high wall between them (x = 5):
// each sees only its own side. Ignoring occlusion, 3 of camera 0's 10
// sample columns (x = -1.28, 1.28, 3.84 m) fall inside camera 1's image,
// plus samples on the wall face: paired at min_overlap 0.25. With the
// occlusion test nothing of one side is visible from the other.
TEST(PairSelectionTest, SurfaceOcclusion) {
  TriangleMesh mesh = MakeBox(Eigen::Vector3d(-100, -100, -1), Eigen::Vector3d(100, 100, 0));
  const TriangleMesh wall = MakeBox(Eigen::Vector3d(4.9, -100, 0), Eigen::Vector3d(5.1, 100, 30));
  const int offset = static_cast<int>(mesh.positions.size());
  for (const auto& p : wall.positions) mesh.positions.push_back(p);
  for (const auto& t : wall.triangles)
    mesh.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
  const auto caster = RayCaster::Build(mesh);
  ASSERT_TRUE(caster.ok()) << caster.status().ToString();
  const std::vector<PairView> views = NadirGrid(2, 1);
  PairSelectionOptions options{
      .num_nearest_neighbors = 0, .min_overlap = 0.25, .samples_per_axis = 10};
  options.check_occlusion = false;
  const auto ignored = SelectImagePairs(views, options, caster->get());
  ASSERT_TRUE(ignored.ok());
  EXPECT_EQ(*ignored, (std::vector<std::pair<int, int>>{{0, 1}}));
  options.check_occlusion = true;
  const auto occluded = SelectImagePairs(views, options, caster->get());
  ASSERT_TRUE(occluded.ok());
  EXPECT_TRUE(occluded->empty());
}

TEST(PairSelectionTest, SurfaceGroundEqualsPlane) {
  const TriangleMesh ground =
      MakeBox(Eigen::Vector3d(-100, -100, -1), Eigen::Vector3d(200, 200, 0));
  const auto caster = RayCaster::Build(ground);
  ASSERT_TRUE(caster.ok());
  const std::vector<PairView> views = NadirGrid(5, 4);
  const PairSelectionOptions options{
      .num_nearest_neighbors = 0, .min_overlap = 0.25, .samples_per_axis = 10};
  const auto plane = SelectImagePairs(views, options);
  const auto mesh = SelectImagePairs(views, options, caster->get());
  ASSERT_TRUE(plane.ok() && mesh.ok());
  EXPECT_EQ(*plane, *mesh);
}

TEST(PairSelectionTest, SortedUniqueDeterministic) {
  std::vector<PairView> views = NadirGrid(6, 4);
  // Shuffle-free but irregular: add obliques over the grid.
  for (int k = 0; k < 8; ++k) {
    const double angle = k * std::numbers::pi / 4;
    const Eigen::Vector3d center(25 + 30 * std::cos(angle), 15 + 30 * std::sin(angle), 25);
    views.push_back({.camera = TestCamera(),
                     .cam_from_world = LookAlong(center, Eigen::Vector3d(25, 15, 0) - center)});
  }
  const auto a = SelectImagePairs(views);
  ASSERT_TRUE(a.ok());
  ASSERT_FALSE(a->empty());
  EXPECT_TRUE(std::is_sorted(a->begin(), a->end()));
  EXPECT_EQ(std::adjacent_find(a->begin(), a->end()), a->end());
  for (const auto& [i, j] : *a) {
    EXPECT_LT(i, j);
    EXPECT_GE(i, 0);
    EXPECT_LT(j, static_cast<int>(views.size()));
  }
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto b = SelectImagePairs(views);
  omp_set_num_threads(threads);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(*a, *b);
}

TEST(PairSelectionTest, BadInput) {
  EXPECT_TRUE(SelectImagePairs({})->empty());
  EXPECT_TRUE(SelectImagePairs(NadirGrid(1, 1))->empty());

  std::vector<PairView> views = NadirGrid(3, 1);
  views[1].camera = Camera{};
  auto result = SelectImagePairs(views);
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(result.status().message().find("view 1: bad camera"), std::string::npos)
      << result.status().message();

  views = NadirGrid(3, 1);
  views[2].cam_from_world.translation.x() = NAN;
  result = SelectImagePairs(views);
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(result.status().message().find("view 2: cam_from_world is not a finite pose"),
            std::string::npos)
      << result.status().message();

  views = NadirGrid(3, 1);
  views[0].cam_from_world.rotation.coeffs().setZero();
  result = SelectImagePairs(views);
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(result.status().message().find("view 0"), std::string::npos);
}

TEST(PairSelectionTest, WriteImagePairs) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / "pair_selection_test";
  std::filesystem::remove_all(dir);
  const std::filesystem::path path = dir / "pairs.txt";
  const std::vector<std::pair<std::string, std::string>> pairs = {{"a.png", "b.png"},
                                                                  {"flight1/c.png", "a.png"}};
  ASSERT_TRUE(WriteImagePairs(pairs, path).ok());
  EXPECT_EQ(*ReadTextFile(path, "pairs"), "a.png b.png\nflight1/c.png a.png\n");
  ASSERT_TRUE(WriteImagePairs({}, path).ok());
  EXPECT_EQ(*ReadTextFile(path, "pairs"), "");

  const struct {
    std::pair<std::string, std::string> pair;
    const char* message;
  } bad[] = {
      {{"", "b.png"}, "is empty"},
      {{"a b.png", "b.png"}, "whitespace"},
      {{"a.png", "b\n.png"}, "whitespace"},
      {{"#a.png", "b.png"}, "starting with '#'"},
      {{"a.png", "a.png"}, "both images are \"a.png\""},
  };
  for (const auto& c : bad) {
    const std::vector<std::pair<std::string, std::string>> one = {{"x.png", "y.png"}, c.pair};
    const Status status = WriteImagePairs(one, path);
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(status.message().find(c.message), std::string::npos) << status.message();
    EXPECT_NE(status.message().find("pair 1"), std::string::npos) << status.message();
  }
  // The failed writes left the last good file alone.
  EXPECT_EQ(*ReadTextFile(path, "pairs"), "");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace scanplan
