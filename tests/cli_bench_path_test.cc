// `scanplan bench path` run as a user runs it: on the Moving AI Simple map
// (real data, skipped when absent) and on bad files.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

const fs::path kMovingAi = fs::path(SCANPLAN_SHARED_DATA_DIR) / "movingai";

class CliBenchPathTest : public ::scanplan::testing::CliTest {};

TEST_F(CliBenchPathTest, SimpleMapFirst200Queries) {
  const fs::path map = kMovingAi / "Simple.3dmap";
  const fs::path scen = kMovingAi / "Simple.3dmap.3dscen";
  if (!fs::exists(map) || !fs::exists(scen)) {
    GTEST_FAIL() << "real data not found: " << map << " (see ../shared/data/README.md)";
  }
  const CliResult result =
      RunCli("bench path " + map.string() + " " + scen.string() + " --limit 200 --json");
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json out = nlohmann::json::parse(result.out);
  EXPECT_EQ(out["queries"], 200);
  EXPECT_EQ(out["mismatches"], 0);
  EXPECT_LT(out["max_abs_error"].get<double>(), 1e-5);
  EXPECT_GE(out["mean_ms"].get<double>(), 0.0);
  // Lazy Theta* is any-angle: never much longer than A*, usually shorter.
  EXPECT_GT(out["theta_ratio_mean"].get<double>(), 0.8);
  EXPECT_LE(out["theta_ratio_mean"].get<double>(), 1.0);
}

TEST_F(CliBenchPathTest, TextOutput) {
  const fs::path map = Write("a.3dmap", "voxel 3 3 1\n1 1 0\n");
  const fs::path scen = Write("a.3dscen", "version 1\na.3dmap\n0 0 0 2 2 0 4.00000000 1\n");
  const CliResult result = RunCli("bench path " + map.string() + " " + scen.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("queries: 1\n"));
  EXPECT_THAT(result.out, HasSubstr("mismatches: 0\n"));
}

TEST_F(CliBenchPathTest, BadFiles) {
  const fs::path map = Write("a.3dmap", "voxel 3 3 1\n1 1 0\n");
  const fs::path scen = Write("a.3dscen", "version 1\na.3dmap\n0 0 0 2 2 0 4.00000000 1\n");
  CliResult result = RunCli("bench path " + (dir_ / "none.3dmap").string() + " " + scen.string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("none.3dmap"));
  result = RunCli("bench path " + Write("b.3dmap", "voxel 3 3\n").string() + " " + scen.string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("b.3dmap:1"));
  result = RunCli("bench path " + map.string() + " " +
                  Write("b.3dscen", "version 1\na.3dmap\n0 0 0 2\n").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("b.3dscen:3"));
  // A query on a blocked voxel: the wrong map for this scenario.
  result = RunCli("bench path " + map.string() + " " +
                  Write("c.3dscen", "version 1\na.3dmap\n1 1 0 2 2 0 1 1\n").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("c.3dscen:3: voxel (1, 1, 0)"));
  EXPECT_EQ(RunCli("bench path " + map.string()).exit_code, 2);  // scenario missing
}

// A walled-in goal made A* search every free cell of a large map (past 120 s):
// --max-expansions bounds each search and the run fails naming the query.
TEST_F(CliBenchPathTest, AWalledInGoalStopsAtTheExpansionLimit) {
  // 20 x 20 x 20 free cells; the goal (10, 10, 10) is boxed in by its 26 neighbours.
  std::string walls = "voxel 20 20 20\n";
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        if (dx != 0 || dy != 0 || dz != 0) {
          walls += std::to_string(10 + dx) + " " + std::to_string(10 + dy) + " " +
                   std::to_string(10 + dz) + "\n";
        }
      }
    }
  }
  const fs::path map = Write("walled.3dmap", walls);
  const fs::path scen = Write("walled.3dscen", "version 1\nwalled.3dmap\n0 0 0 10 10 10 17.3 1\n");
  const CliResult limited =
      RunCli("bench path " + map.string() + " " + scen.string() + " --max-expansions 1000");
  EXPECT_EQ(limited.exit_code, 1);
  EXPECT_THAT(limited.err, HasSubstr("walled.3dscen:3: A* stopped after 1000 expanded cells"));
  EXPECT_THAT(limited.err, HasSubstr("--max-expansions = 1000"));
  // Without the limit biting, the whole free component (8000 - 27 cells) is
  // searched and the query counts as a mismatch (no path), exit 0.
  const CliResult whole = RunCli("bench path " + map.string() + " " + scen.string() + " --json");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_EQ(nlohmann::json::parse(whole.out)["mismatches"], 1);
  EXPECT_EQ(
      RunCli("bench path " + map.string() + " " + scen.string() + " --max-expansions 0").exit_code,
      1);
}

}  // namespace
}  // namespace scanplan
