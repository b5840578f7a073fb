// `scanplan bench tsp`, run as a user runs it: the built binary, its exit
// code and what it prints.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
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

const fs::path kTsplib = fs::path(SCANPLAN_SHARED_DATA_DIR) / "tsplib";

class CliBenchTspTest : public ::scanplan::testing::CliTest {};

nlohmann::json Json(const CliResult& result) {
  EXPECT_EQ(result.exit_code, 0) << result.err;
  return nlohmann::json::parse(result.out);
}

TEST_F(CliBenchTspTest, HandMadeFile) {
  // A 3-4-5 triangle: every tour is 12; no optimal_values.txt beside it.
  const fs::path file = Write("tri.tsp",
                              "NAME : tri\nTYPE : TSP\nDIMENSION : 3\nEDGE_WEIGHT_TYPE : EUC_2D\n"
                              "NODE_COORD_SECTION\n1 0 0\n2 3 0\n3 3 4\nEOF\n");
  const nlohmann::json out = Json(RunCli("bench tsp --json " + file.string()));
  EXPECT_EQ(out["name"], "tri");
  EXPECT_EQ(out["n"], 3);
  EXPECT_EQ(out["length"], 12.0);
  EXPECT_TRUE(out.contains("seconds"));
  EXPECT_FALSE(out.contains("optimal"));
  const nlohmann::json given = Json(RunCli("bench tsp --json --optimal 10 " + file.string()));
  EXPECT_NEAR(given["gap_percent"].get<double>(), 20.0, 1e-9);
  const CliResult text = RunCli("bench tsp " + file.string());
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("length: 12"));
}

TEST_F(CliBenchTspTest, ConstructedInstances) {
  const nlohmann::json grid =
      Json(RunCli("bench tsp --json --grid 6x5 --max-rounds 2000 --time-limit-s 0"));
  EXPECT_EQ(grid["n"], 30);
  EXPECT_EQ(grid["optimal"], 30.0);
  EXPECT_NEAR(grid["length"].get<double>(), 30.0, 1e-9);
  const nlohmann::json circle = Json(RunCli("bench tsp --json --circle 12 --method christofides"));
  EXPECT_NEAR(circle["optimal"].get<double>(), 12 * 200 * std::sin(M_PI / 12), 1e-9);
  EXPECT_GE(circle["gap_percent"].get<double>(), -1e-9);
}

TEST_F(CliBenchTspTest, BadInputs) {
  const CliResult bad = RunCli(
      "bench tsp " + Write("bad.tsp",
                           "NAME : bad\nTYPE : TSP\nDIMENSION : 2\nEDGE_WEIGHT_TYPE : EUC_2D\n"
                           "NODE_COORD_SECTION\n1 0 0\n2 zero 1\n")
                         .string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.err, HasSubstr("bad.tsp:7"));
  const CliResult missing = RunCli("bench tsp " + (dir_ / "none.tsp").string());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr("none.tsp: no such file"));
  EXPECT_EQ(RunCli("bench tsp").exit_code, 1);  // no instance
  EXPECT_EQ(RunCli("bench tsp --grid 1x5").exit_code, 1);
  EXPECT_EQ(RunCli("bench tsp --grid 4x4 --method greedy").exit_code, 2);
  EXPECT_EQ(RunCli("bench tsp --grid 4x4 --time-limit-s -1").exit_code, 1);
}

TEST_F(CliBenchTspTest, ShippedInstance) {
  const fs::path file = kTsplib / "berlin52.tsp";
  if (!fs::exists(file)) {
    GTEST_FAIL() << "real data not found: " << file.string() << " (see ../shared/data/README.md)";
  }
  const nlohmann::json out =
      Json(RunCli("bench tsp --json --max-rounds 5000 --time-limit-s 0 " + file.string()));
  EXPECT_EQ(out["name"], "berlin52");
  EXPECT_EQ(out["n"], 52);
  EXPECT_EQ(out["optimal"], 7542.0);  // from optimal_values.txt beside it
  EXPECT_EQ(out["length"], 7542.0);
  EXPECT_EQ(out["gap_percent"], 0.0);
  const nlohmann::json mst = Json(RunCli("bench tsp --json --method mst " + file.string()));
  EXPECT_LE(mst["length"].get<double>(), 2 * 7542.0);
}

}  // namespace
}  // namespace scanplan
