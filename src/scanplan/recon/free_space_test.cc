#include "scanplan/recon/free_space.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "scanplan/util/file_util.h"
#include "scanplan/util/random.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// The unit tetrahedron: volume 1/6; p inside iff x, y, z >= 0 and x + y + z <= 1.
FreeSpace UnitTetrahedron() {
  return *FreeSpace::FromTetrahedra({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 1, 2, 3}});
}

// An n x n x n grid of unit cubes of which those with (i + j + k) % 3 != 0
// are kept, each split into the 6 Kuhn tetrahedra along its main diagonal.
bool KeptCube(int i, int j, int k) { return (i + j + k) % 3 != 0; }
FreeSpace CubeGrid(int n, int* num_kept = nullptr) {
  std::vector<Eigen::Vector3d> vertices;
  auto id = [n](int i, int j, int k) { return (k * (n + 1) + j) * (n + 1) + i; };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) vertices.emplace_back(i, j, k);
  const int permutations[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  std::vector<std::array<int, 4>> tetrahedra;
  int kept = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        if (!KeptCube(i, j, k)) continue;
        ++kept;
        for (const auto& permutation : permutations) {
          Eigen::Vector3i corner(i, j, k);
          std::array<int, 4> tet;
          tet[0] = id(corner.x(), corner.y(), corner.z());
          for (int s = 0; s < 3; ++s) {
            corner[permutation[s]] += 1;
            tet[s + 1] = id(corner.x(), corner.y(), corner.z());
          }
          tetrahedra.push_back(tet);
        }
      }
  if (num_kept != nullptr) *num_kept = kept;
  return *FreeSpace::FromTetrahedra(std::move(vertices), std::move(tetrahedra));
}

std::vector<Eigen::Vector3d> RandomPoints(int count, double low, double high, uint64_t seed) {
  Random random(seed);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    points.emplace_back(random.Uniform(low, high), random.Uniform(low, high),
                        random.Uniform(low, high));
  }
  return points;
}

class FreeSpaceFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           fmt::format("scanplan_free_space_{}_{}", info->name(), static_cast<int>(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Bytes(const fs::path& path) { return *ReadTextFile(path, "test"); }
  fs::path Write(const std::string& name, const std::string& bytes) {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  // A valid file of the unit tetrahedron.
  std::string UnitTetrahedronBytes() {
    const fs::path path = dir_ / "unit.ply";
    EXPECT_TRUE(WriteFreeSpace(UnitTetrahedron(), path).ok());
    return Bytes(path);
  }

  fs::path dir_;
};

TEST(FreeSpaceTest, EmptyKnowsNothing) {
  const FreeSpace space;
  EXPECT_TRUE(space.empty());
  EXPECT_EQ(space.num_tetrahedra(), 0);
  EXPECT_EQ(space.FreeVolumeM3(), 0.0);
  EXPECT_TRUE(space.bounding_box().isEmpty());
  EXPECT_FALSE(space.IsKnownFree(Eigen::Vector3d::Zero()));
  const FreeSpace from_nothing = *FreeSpace::FromTetrahedra({}, {});
  EXPECT_TRUE(from_nothing.empty());
  EXPECT_FALSE(from_nothing.IsKnownFree(Eigen::Vector3d::Zero()));
}

TEST(FreeSpaceTest, UnitTetrahedronInsideOutside) {
  const FreeSpace space = UnitTetrahedron();
  EXPECT_NEAR(space.FreeVolumeM3(), 1.0 / 6.0, 1e-15);
  EXPECT_EQ(space.num_tetrahedra(), 1);
  EXPECT_TRUE(space.IsKnownFree({0.1, 0.1, 0.1}));
  EXPECT_TRUE(space.IsKnownFree({0.3, 0.3, 0.39}));    // x + y + z = 0.99
  EXPECT_FALSE(space.IsKnownFree({0.3, 0.3, 0.41}));   // x + y + z = 1.01
  EXPECT_FALSE(space.IsKnownFree({0.5, 0.5, 0.5}));    // in the bounding box, outside
  EXPECT_FALSE(space.IsKnownFree({-0.01, 0.2, 0.2}));  // behind the x = 0 face
  EXPECT_TRUE(space.IsKnownFree({0.0, 0.0, 0.0}));     // vertices and faces count as inside
  EXPECT_TRUE(space.IsKnownFree({0.0, 0.2, 0.2}));
  EXPECT_FALSE(space.IsKnownFree({NAN, 0.1, 0.1}));
  EXPECT_FALSE(space.IsKnownFree({5, 5, 5}));
  EXPECT_EQ(space.bounding_box().min(), Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(space.bounding_box().max(), Eigen::Vector3d(1, 1, 1));
}

TEST(FreeSpaceTest, NegativeOrientationIsFixed) {
  // Swapping two vertices flips the orientation: same tetrahedron, same answers.
  const FreeSpace space =
      *FreeSpace::FromTetrahedra({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1, 3}});
  EXPECT_NEAR(space.FreeVolumeM3(), 1.0 / 6.0, 1e-15);
  EXPECT_TRUE(space.IsKnownFree({0.1, 0.1, 0.1}));
  EXPECT_FALSE(space.IsKnownFree({0.5, 0.5, 0.5}));
}

TEST(FreeSpaceTest, FlatTetrahedronContainsNothing) {
  const FreeSpace space =
      *FreeSpace::FromTetrahedra({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}, {{0, 1, 2, 3}});
  EXPECT_EQ(space.num_tetrahedra(), 1);
  EXPECT_EQ(space.FreeVolumeM3(), 0.0);
  EXPECT_FALSE(space.IsKnownFree({0.2, 0.2, 0.0}));
}

TEST(FreeSpaceTest, CubeGridMatchesTheCubes) {
  int kept = 0;
  const FreeSpace space = CubeGrid(5, &kept);
  EXPECT_EQ(space.num_tetrahedra(), 6 * kept);
  EXPECT_NEAR(space.FreeVolumeM3(), kept, 1e-12);
  // Random points almost never hit a face; inside iff in a kept cube.
  const std::vector<Eigen::Vector3d> points = RandomPoints(2000, -0.5, 5.5, 7);
  for (const Eigen::Vector3d& p : points) {
    const bool in_grid = (p.array() > 0.0).all() && (p.array() < 5.0).all();
    const bool expected = in_grid && KeptCube(static_cast<int>(p.x()), static_cast<int>(p.y()),
                                              static_cast<int>(p.z()));
    EXPECT_EQ(space.IsKnownFree(p), expected) << p.transpose();
  }
}

TEST(FreeSpaceTest, BatchEqualsSingleQueries) {
  const FreeSpace space = CubeGrid(4);
  const std::vector<Eigen::Vector3d> points = RandomPoints(10000, -0.5, 4.5, 11);
  const std::vector<uint8_t> batch = space.IsKnownFreeBatch(points);
  ASSERT_EQ(batch.size(), points.size());
  int free = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(batch[i] != 0, space.IsKnownFree(points[i])) << i;
    free += batch[i];
  }
  EXPECT_GT(free, 0);
  EXPECT_LT(free, static_cast<int>(points.size()));
}

TEST(FreeSpaceTest, FromTetrahedraRejectsBadInput) {
  const StatusOr<FreeSpace> bad_index = FreeSpace::FromTetrahedra(
      {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 1, 2, 3}, {0, 1, 2, 4}});
  ASSERT_FALSE(bad_index.ok());
  EXPECT_EQ(bad_index.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(bad_index.status().message(), HasSubstr("tetrahedron 1 has vertex index 4"));
  const StatusOr<FreeSpace> negative =
      FreeSpace::FromTetrahedra({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, -1, 2, 3}});
  EXPECT_EQ(negative.status().code(), StatusCode::kInvalidArgument);
  const StatusOr<FreeSpace> not_finite =
      FreeSpace::FromTetrahedra({{0, 0, 0}, {1, 0, 0}, {0, INFINITY, 0}, {0, 0, 1}}, {});
  ASSERT_FALSE(not_finite.ok());
  EXPECT_EQ(not_finite.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(not_finite.status().message(), HasSubstr("vertex 2"));
}

TEST_F(FreeSpaceFileTest, RoundTripGivesTheSameAnswers) {
  const FreeSpace space = CubeGrid(4);
  const fs::path path = dir_ / "sub" / "free_space.ply";
  ASSERT_TRUE(WriteFreeSpace(space, path).ok());
  const StatusOr<FreeSpace> read = ReadFreeSpace(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->vertices(), space.vertices());
  EXPECT_EQ(read->tetrahedra(), space.tetrahedra());
  EXPECT_EQ(read->FreeVolumeM3(), space.FreeVolumeM3());
  const std::vector<Eigen::Vector3d> points = RandomPoints(1000, -0.5, 4.5, 3);
  EXPECT_EQ(read->IsKnownFreeBatch(points), space.IsKnownFreeBatch(points));
  // Writing what was read gives the same bytes; no temporary file is left.
  const fs::path again = dir_ / "again.ply";
  ASSERT_TRUE(WriteFreeSpace(*read, again).ok());
  EXPECT_EQ(Bytes(again), Bytes(path));
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir_ / "sub")) ++files;
  EXPECT_EQ(files, 1);
}

TEST_F(FreeSpaceFileTest, FileLayoutIsTheDocumentedOne) {
  const std::string bytes = UnitTetrahedronBytes();
  const std::string header =
      "ply\nformat binary_little_endian 1.0\n"
      "comment scanplan known free space: free tetrahedra of the preview mesh\n"
      "element vertex 4\nproperty double x\nproperty double y\nproperty double z\n"
      "element tetrahedron 1\nproperty list uchar int vertex_indices\nend_header\n";
  ASSERT_EQ(bytes.substr(0, header.size()), header);
  ASSERT_EQ(bytes.size(), header.size() + 4 * 24 + 17);
  double x1 = 0;
  std::memcpy(&x1, bytes.data() + header.size() + 24, 8);  // vertex 1 = (1, 0, 0)
  EXPECT_EQ(x1, 1.0);
  EXPECT_EQ(bytes[header.size() + 96], 4);  // list count
  // The empty free space is a valid file too.
  const fs::path empty = dir_ / "empty.ply";
  ASSERT_TRUE(WriteFreeSpace(FreeSpace(), empty).ok());
  const StatusOr<FreeSpace> read = ReadFreeSpace(empty);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_TRUE(read->empty());
}

TEST_F(FreeSpaceFileTest, AcceptsCommentsAndCrLf) {
  std::string bytes = UnitTetrahedronBytes();
  const size_t end = bytes.find("end_header\n");
  std::string header = bytes.substr(0, end);
  std::string crlf;
  for (char c : header) {
    if (c == '\n') crlf += "\r";
    crlf += c;
  }
  bytes = crlf + "comment extra\r\nend_header\r\n" + bytes.substr(end + 11);
  const StatusOr<FreeSpace> read = ReadFreeSpace(Write("crlf.ply", bytes));
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_TRUE(read->IsKnownFree({0.1, 0.1, 0.1}));
}

TEST_F(FreeSpaceFileTest, MissingFileAndFolder) {
  const StatusOr<FreeSpace> missing = ReadFreeSpace(dir_ / "nope.ply");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(missing.status().message(), HasSubstr("nope.ply"));
  EXPECT_EQ(ReadFreeSpace(dir_).status().code(), StatusCode::kInvalidArgument);
}

TEST_F(FreeSpaceFileTest, MalformedFilesAreDataLoss) {
  const std::string good = UnitTetrahedronBytes();
  const size_t body = good.find("end_header\n") + 11;
  struct Case {
    std::string name, bytes, message;
  };
  std::string wrong_count = good;
  wrong_count[body + 96] = 3;
  std::string bad_index = good;
  const int32_t nine = 9;
  std::memcpy(bad_index.data() + body + 96 + 1 + 8, &nine, 4);
  std::string not_finite = good;
  const double nan = NAN;
  std::memcpy(not_finite.data() + body + 24 * 2 + 8, &nan, 8);
  std::string ascii = good;
  ascii.replace(ascii.find("binary_little_endian"), 20, "ascii");
  std::string float_x = good;
  float_x.replace(float_x.find("double x"), 8, "float x");
  const Case cases[] = {
      {"truncated.ply", good.substr(0, good.size() - 5), "truncated"},
      {"trailing.ply", good + "xx", "extra bytes"},
      {"noheader.ply", "ply\nformat binary_little_endian 1.0\n", "header ends"},
      {"notply.ply", "solid cube\n", "header line 1 is 'solid cube', expected 'ply'"},
      {"ascii.ply", ascii, "header line 2"},
      {"float.ply", float_x, "expected 'property double x'"},
      {"count.ply", wrong_count, "tetrahedron 0 lists 3 vertex indices"},
      {"index.ply", bad_index, "tetrahedron 0 has vertex index 9"},
      {"nan.ply", not_finite, "vertex 2 has a non-finite coordinate"},
      {"huge.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 99999999999\nproperty double x\n"
       "property double y\nproperty double z\nelement tetrahedron 0\n"
       "property list uchar int vertex_indices\nend_header\n",
       "truncated"},
      {"badcount.ply", "ply\nformat binary_little_endian 1.0\nelement vertex -4\n",
       "expected 'element vertex <count>'"},
  };
  for (const Case& c : cases) {
    const StatusOr<FreeSpace> read = ReadFreeSpace(Write(c.name, c.bytes));
    ASSERT_FALSE(read.ok()) << c.name;
    EXPECT_EQ(read.status().code(), StatusCode::kDataLoss) << c.name;
    EXPECT_THAT(read.status().message(), HasSubstr(c.message)) << c.name;
    EXPECT_THAT(read.status().message(), HasSubstr(c.name)) << c.name;
  }
}

}  // namespace
}  // namespace scanplan
