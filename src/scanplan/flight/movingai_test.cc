#include "scanplan/flight/movingai.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "scanplan/flight/path_search.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kMovingAi = fs::path(SCANPLAN_SHARED_DATA_DIR) / "movingai";

class MovingAiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("scanplan_movingai_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& content) {
    std::ofstream(dir_ / name) << content;
    return dir_ / name;
  }
  fs::path dir_;
};

TEST_F(MovingAiTest, ReadsASmallMap) {
  StatusOr<VoxelGrid> grid = ReadMovingAiMap(Write("a.3dmap", "voxel 3 2 2\n1 0 0\n\n2 1 1\n"));
  ASSERT_TRUE(grid.ok()) << grid.status().ToString();
  EXPECT_EQ(grid->dims(), Eigen::Vector3i(3, 2, 2));
  EXPECT_EQ(grid->label(Eigen::Vector3i(1, 0, 0)), VoxelGrid::kBlocked);
  EXPECT_EQ(grid->label(Eigen::Vector3i(2, 1, 1)), VoxelGrid::kBlocked);
  EXPECT_EQ(grid->label(Eigen::Vector3i(0, 0, 0)), VoxelGrid::kFree);
  // Cell centres are the integer coordinates.
  EXPECT_TRUE(grid->Centre(Eigen::Vector3i(2, 1, 1)).isApprox(Eigen::Vector3d(2, 1, 1)));
}

TEST_F(MovingAiTest, MapErrorsNameFileAndLine) {
  const Status missing = ReadMovingAiMap(dir_ / "none.3dmap").status();
  EXPECT_EQ(missing.code(), StatusCode::kNotFound);
  EXPECT_THAT(missing.message(), HasSubstr("none.3dmap: no such file"));
  const Status empty = ReadMovingAiMap(Write("e.3dmap", "")).status();
  EXPECT_EQ(empty.code(), StatusCode::kDataLoss);
  EXPECT_THAT(empty.message(), HasSubstr("empty file"));
  const Status header = ReadMovingAiMap(Write("h.3dmap", "voxels 3 2 2\n")).status();
  EXPECT_EQ(header.code(), StatusCode::kDataLoss);
  EXPECT_THAT(header.message(), HasSubstr("h.3dmap:1: expected the header"));
  const Status size = ReadMovingAiMap(Write("s.3dmap", "voxel 3 0 2\n")).status();
  EXPECT_EQ(size.code(), StatusCode::kDataLoss);
  EXPECT_THAT(size.message(), HasSubstr("s.3dmap:1: map size 3 x 0 x 2"));
  const Status voxel = ReadMovingAiMap(Write("v.3dmap", "voxel 3 2 2\n0 0 0\n1 x 0\n")).status();
  EXPECT_EQ(voxel.code(), StatusCode::kDataLoss);
  EXPECT_THAT(voxel.message(), HasSubstr("v.3dmap:3: expected a blocked voxel"));
  const Status outside = ReadMovingAiMap(Write("o.3dmap", "voxel 3 2 2\n0 2 0\n")).status();
  EXPECT_EQ(outside.code(), StatusCode::kDataLoss);
  EXPECT_THAT(outside.message(), HasSubstr("o.3dmap:2: voxel (0, 2, 0) is outside"));
}

// A 70-byte header asked for 1290^3 cells (36 GB in the bench's search) and a
// FIFO blocked the reader forever: both refused, naming the file.
TEST_F(MovingAiTest, HugeHeadersFifosAndDevicesAreRefused) {
  const Status huge = ReadMovingAiMap(Write("big.3dmap", "voxel 1290 1290 1290\n1 1 1\n")).status();
  EXPECT_EQ(huge.code(), StatusCode::kDataLoss);
  EXPECT_THAT(huge.message(), HasSubstr("big.3dmap:1: map size 1290 x 1290 x 1290"));
  EXPECT_THAT(huge.message(), HasSubstr("at most 134217728 cells"));
  EXPECT_THAT(huge.message(), HasSubstr("36.5 GB for this map"));
  // 2^27 cells exactly is read (512 x 512 x 512).
  EXPECT_TRUE(ReadMovingAiMap(Write("limit.3dmap", "voxel 512 512 512\n")).ok());
  ASSERT_EQ(::mkfifo((dir_ / "pipe.3dmap").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo((dir_ / "pipe.3dscen").c_str(), 0600), 0);
  for (const Status& status : {ReadMovingAiMap(dir_ / "pipe.3dmap").status(),
                               ReadMovingAiScenario(dir_ / "pipe.3dscen").status(),
                               ReadMovingAiMap("/dev/zero").status()}) {
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << status.ToString();
    EXPECT_THAT(status.message(), HasSubstr("is not a regular file"));
  }
}

TEST_F(MovingAiTest, ReadsAScenario) {
  StatusOr<MovingAiScenario> scenario =
      ReadMovingAiScenario(Write("a.3dscen", "version 1\na.3dmap\n0 0 0 2 1 1 2.41421356 1.000\n"));
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  EXPECT_EQ(scenario->map_name, "a.3dmap");
  ASSERT_EQ(scenario->queries.size(), 1u);
  EXPECT_EQ(scenario->queries[0].goal, Eigen::Vector3i(2, 1, 1));
  EXPECT_DOUBLE_EQ(scenario->queries[0].optimal_cost, 2.41421356);
  EXPECT_EQ(scenario->queries[0].line, 3);
}

TEST_F(MovingAiTest, ScenarioErrorsNameFileAndLine) {
  const Status missing = ReadMovingAiScenario(dir_ / "none.3dscen").status();
  EXPECT_EQ(missing.code(), StatusCode::kNotFound);
  EXPECT_THAT(missing.message(), HasSubstr("none.3dscen"));
  const Status version = ReadMovingAiScenario(Write("v.3dscen", "version 2\nx\n")).status();
  EXPECT_EQ(version.code(), StatusCode::kDataLoss);
  EXPECT_THAT(version.message(), HasSubstr("v.3dscen:1: expected \"version 1\""));
  const Status name = ReadMovingAiScenario(Write("n.3dscen", "version 1\na b\n")).status();
  EXPECT_EQ(name.code(), StatusCode::kDataLoss);
  EXPECT_THAT(name.message(), HasSubstr("n.3dscen:2: expected the map's file name"));
  const Status fields =
      ReadMovingAiScenario(Write("f.3dscen", "version 1\nm\n0 0 0 1 1 1 1.7\n")).status();
  EXPECT_EQ(fields.code(), StatusCode::kDataLoss);
  EXPECT_THAT(fields.message(), HasSubstr("f.3dscen:3: expected \"sx sy sz"));
  const Status negative =
      ReadMovingAiScenario(Write("g.3dscen", "version 1\nm\n0 -1 0 1 1 1 1.7 1\n")).status();
  EXPECT_EQ(negative.code(), StatusCode::kDataLoss);
  EXPECT_THAT(negative.message(), HasSubstr("g.3dscen:3: a coordinate is negative"));
  const Status cost =
      ReadMovingAiScenario(Write("c.3dscen", "version 1\nm\n0 1 0 1 1 1 -2 1\n")).status();
  EXPECT_EQ(cost.code(), StatusCode::kDataLoss);
  EXPECT_THAT(cost.message(), HasSubstr("c.3dscen:3: optimal_cost = -2"));
  const Status header = ReadMovingAiScenario(Write("t.3dscen", "version 1\n")).status();
  EXPECT_EQ(header.code(), StatusCode::kDataLoss);
  EXPECT_THAT(header.message(), HasSubstr("t.3dscen: the file ends before its header"));
}

#define REQUIRE_SHARED(path) \
  if (!fs::exists(path))     \
  GTEST_FAIL() << "real data not found: " << (path).string() << " (see ../shared/data/README.md)"

// Every query of the Simple map: A*'s cost equals the benchmark's optimum.
// Takes about 3-5 s in Release on one core (2-core machine shared with a CI run).
TEST(MovingAiBenchmarkTest, SimpleMapAllQueriesOptimal) {
  const fs::path map = kMovingAi / "Simple.3dmap";
  const fs::path scen = kMovingAi / "Simple.3dmap.3dscen";
  REQUIRE_SHARED(map);
  REQUIRE_SHARED(scen);
  StatusOr<VoxelGrid> grid = ReadMovingAiMap(map);
  ASSERT_TRUE(grid.ok()) << grid.status().ToString();
  StatusOr<MovingAiScenario> scenario = ReadMovingAiScenario(scen);
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  EXPECT_EQ(scenario->map_name, "Simple.3dmap");
  ASSERT_EQ(scenario->queries.size(), 10000u);
  PathSearcher searcher(*grid);
  int mismatches = 0;
  for (const MovingAiQuery& query : scenario->queries) {
    const GridPath path = searcher.AStar(query.start, query.goal);
    ASSERT_TRUE(path.found()) << "line " << query.line;
    const bool equal =
        std::abs(path.cost - query.optimal_cost) <= 1e-6 * std::max(1.0, query.optimal_cost);
    mismatches += !equal;
    EXPECT_TRUE(equal) << "line " << query.line << ": A* " << path.cost << ", optimal "
                       << query.optimal_cost;
    if (mismatches > 10) break;
  }
  EXPECT_EQ(mismatches, 0);
}

}  // namespace
}  // namespace scanplan
