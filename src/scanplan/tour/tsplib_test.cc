#include "scanplan/tour/tsplib.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "scanplan/tour/tsp.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kTsplib = fs::path(SCANPLAN_SHARED_DATA_DIR) / "tsplib";

std::string Coordinates(std::string_view type, std::string_view nodes, int n) {
  return "NAME : t\nTYPE : TSP\nDIMENSION : " + std::to_string(n) +
         "\nEDGE_WEIGHT_TYPE : " + std::string(type) + "\nNODE_COORD_SECTION\n" +
         std::string(nodes) + "EOF\n";
}

TEST(TsplibTest, DistanceFunctionsByHand) {
  // EUC_2D rounds to nearest, CEIL_2D up: |(1, 1)| = 1.414.
  EXPECT_EQ(TsplibDistance(TsplibEdgeWeightType::kEuc2d, {0, 0}, {1, 1}), 1.0);
  EXPECT_EQ(TsplibDistance(TsplibEdgeWeightType::kCeil2d, {0, 0}, {1, 1}), 2.0);
  EXPECT_EQ(TsplibDistance(TsplibEdgeWeightType::kEuc2d, {0, 0}, {1.5, 2}), 3.0);  // 2.5 -> 3
  // ATT: r = sqrt(100 / 10) = 3.162, t = 3 < r, so 4; r = sqrt(1000 / 10) = 10 exactly.
  EXPECT_EQ(TsplibDistance(TsplibEdgeWeightType::kAtt, {0, 0}, {10, 0}), 4.0);
  EXPECT_EQ(TsplibDistance(TsplibEdgeWeightType::kAtt, {0, 0}, {30, 10}), 10.0);
  // GEO along a meridian: 0 deg 30 min apart = 0.5 deg = 6378.388 * 0.5 *
  // 3.141592 / 180 = 55.66 km -> (int)(55.66 + 1) = 56.
  EXPECT_EQ(TsplibDistance(TsplibEdgeWeightType::kGeo, {0.0, 0.0}, {0.30, 0.0}), 56.0);
  // 10 deg 50 min vs 10 deg: 50 min = 0.8333 deg = 92.77 km -> 93 (the
  // integer part of 10.50 is 10; nint would give 11 and 19 km).
  EXPECT_EQ(TsplibDistance(TsplibEdgeWeightType::kGeo, {10.0, 0.0}, {10.50, 0.0}), 93.0);
}

TEST(TsplibTest, ParsesCoordinatesAndSpacing) {
  // Keys with and without spaces around ':'; ids in any order.
  const std::string text =
      "NAME: three\nCOMMENT : a\nCOMMENT : b\nTYPE:TSP\nDIMENSION : 3\n"
      "EDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n3 0 4\n1 0 0\n2 3 0\n";
  const StatusOr<TsplibInstance> instance = ParseTsplib(text, "three.tsp");
  ASSERT_TRUE(instance.ok()) << instance.status().ToString();
  EXPECT_EQ(instance->name, "three");
  EXPECT_EQ(instance->comment, "a; b");
  EXPECT_EQ(instance->edge_weight_type, TsplibEdgeWeightType::kEuc2d);
  ASSERT_EQ(instance->costs.rows(), 3);
  EXPECT_EQ(instance->costs(0, 1), 3.0);
  EXPECT_EQ(instance->costs(0, 2), 4.0);
  EXPECT_EQ(instance->costs(1, 2), 5.0);
  EXPECT_EQ(instance->costs(2, 1), 5.0);
  EXPECT_EQ(instance->coordinates[2], Eigen::Vector2d(0, 4));
  EXPECT_TRUE(CheckCostMatrix(instance->costs).ok());
}

TEST(TsplibTest, ExplicitFormatsGiveTheSameMatrix) {
  // The symmetric matrix
  //   0 1 2 3
  //   1 0 4 5
  //   2 4 0 6
  //   3 5 6 0
  const std::pair<std::string, std::string> formats[] = {
      {"FULL_MATRIX", "0 1 2 3\n1 0 4 5\n2 4 0 6\n3 5 6 0\n"},
      {"UPPER_ROW", "1 2 3\n4 5\n6\n"},
      {"LOWER_ROW", "1\n2 4\n3 5 6\n"},
      {"UPPER_DIAG_ROW", "0 1 2 3\n0 4 5\n0 6\n0\n"},
      {"LOWER_DIAG_ROW", "0\n1 0\n2 4 0\n3 5 6 0\n"},
      {"UPPER_COL", "1\n2 4\n3 5 6\n"},
      {"LOWER_DIAG_COL", "0 1 2 3 0 4 5 0 6 0\n"},  // numbers may wrap anyhow
  };
  CostMatrix expected(4, 4);
  expected << 0, 1, 2, 3, 1, 0, 4, 5, 2, 4, 0, 6, 3, 5, 6, 0;
  for (const auto& [format, weights] : formats) {
    SCOPED_TRACE(format);
    const std::string text =
        "NAME : e\nTYPE : TSP\nDIMENSION : 4\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
        "EDGE_WEIGHT_FORMAT : " +
        format + "\nEDGE_WEIGHT_SECTION\n" + weights + "EOF\n";
    const StatusOr<TsplibInstance> instance = ParseTsplib(text, "e.tsp");
    ASSERT_TRUE(instance.ok()) << instance.status().ToString();
    EXPECT_EQ(instance->costs, expected);
    EXPECT_TRUE(instance->coordinates.empty());
  }
  // Each of the three tours of four nodes has length 14:
  //   0-1-2-3: 1 + 4 + 6 + 3, 0-1-3-2: 1 + 5 + 6 + 2, 0-2-1-3: 2 + 4 + 5 + 3.
  const StatusOr<TourResult> tour = SolveTour(expected);
  ASSERT_TRUE(tour.ok());
  EXPECT_EQ(tour->length, 14.0);
}

TEST(TsplibTest, Burma14GeoOptimum) {
  // TSPLIB burma14 (GEO), written out here; its published optimum is 3323
  // and this is its optimal tour.
  const std::string nodes =
      "1 16.47 96.10\n2 16.47 94.44\n3 20.09 92.54\n4 22.39 93.37\n5 25.23 97.24\n"
      "6 22.00 96.05\n7 20.47 97.02\n8 17.20 96.29\n9 16.30 97.38\n10 14.05 98.12\n"
      "11 16.53 97.38\n12 21.52 95.59\n13 19.41 97.13\n14 20.09 94.55\n";
  const StatusOr<TsplibInstance> instance =
      ParseTsplib(Coordinates("GEO", nodes, 14), "burma14.tsp");
  ASSERT_TRUE(instance.ok()) << instance.status().ToString();
  const StatusOr<std::vector<int>> tour = ParseTsplibTour(
      "NAME : burma14.opt.tour\nTYPE : TOUR\nDIMENSION : 14\nTOUR_SECTION\n"
      "1 2 14 3 4 5 6 12 7 13 8 11 9 10\n-1\nEOF\n",
      "burma14.opt.tour");
  ASSERT_TRUE(tour.ok()) << tour.status().ToString();
  EXPECT_EQ(TourLength(instance->costs, *tour, true), 3323.0);
  const StatusOr<TourResult> solved =
      SolveTour(instance->costs, {.time_limit_s = 0, .max_rounds = 500});
  ASSERT_TRUE(solved.ok());
  EXPECT_EQ(solved->length, 3323.0);
}

struct BadCase {
  std::string text;
  StatusCode code;
  std::string message;
};

TEST(TsplibTest, BadFilesNameFileAndLine) {
  const std::string head = "NAME : b\nTYPE : TSP\nDIMENSION : 3\n";
  const BadCase cases[] = {
      {head + "EDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 1\n3 2 2\n",
       StatusCode::kDataLoss, "b.tsp:7: NODE_COORD_SECTION line '2 1' has 2 fields"},
      {head + "EDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 1 x\n",
       StatusCode::kDataLoss, "b.tsp:7: NODE_COORD_SECTION line '2 1 x' is not 'id x y'"},
      {head + "EDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 1 1\n",
       StatusCode::kDataLoss, "NODE_COORD_SECTION ends after 2 of its 3 nodes"},
      {head + "EDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n4 1 1\n3 2 2\n",
       StatusCode::kDataLoss, "b.tsp:7: node id 4 is outside 1..3"},
      {head + "EDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n1 1 1\n3 2 2\n",
       StatusCode::kDataLoss, "b.tsp:7: node id 1 appears twice"},
      {head + "EDGE_WEIGHT_TYPE : EUC_2D\nCAPACITY : 5\n", StatusCode::kDataLoss,
       "b.tsp:5: unknown keyword 'CAPACITY'"},
      {"NAME : b\nTYPE : ATSP\n", StatusCode::kInvalidArgument, "b.tsp:2: TYPE ATSP is not"},
      {head + "EDGE_WEIGHT_TYPE : MAN_2D\n", StatusCode::kInvalidArgument,
       "b.tsp:4: EDGE_WEIGHT_TYPE MAN_2D is not supported"},
      {head + "EDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : FUNCTION\n",
       StatusCode::kInvalidArgument, "b.tsp:5: EDGE_WEIGHT_FORMAT FUNCTION is not supported"},
      {"NAME : b\nTYPE : TSP\nDIMENSION : many\n", StatusCode::kDataLoss,
       "b.tsp:3: DIMENSION 'many' is not an integer"},
      {"NAME : b\nTYPE : TSP\nEDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n",
       StatusCode::kDataLoss, "b.tsp:4: NODE_COORD_SECTION before DIMENSION"},
      {"NAME : b\nDIMENSION : 3\nEDGE_WEIGHT_TYPE : EUC_2D\n", StatusCode::kDataLoss,
       "no TYPE line"},
      {head + "EOF\n", StatusCode::kDataLoss, "no EDGE_WEIGHT_TYPE line"},
      {head + "EDGE_WEIGHT_TYPE : EUC_2D\nEOF\n", StatusCode::kDataLoss,
       "EDGE_WEIGHT_TYPE EUC_2D but no NODE_COORD_SECTION"},
      {head + "EDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_SECTION\n1 2 3\n", StatusCode::kDataLoss,
       "b.tsp:5: EDGE_WEIGHT_SECTION without an EDGE_WEIGHT_FORMAT"},
      {head + "EDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : UPPER_ROW\nEDGE_WEIGHT_SECTION\n"
              "1 2\n",
       StatusCode::kDataLoss, "EDGE_WEIGHT_SECTION (line 6) ends after 2 of its 3 numbers"},
      {head + "EDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : UPPER_ROW\nEDGE_WEIGHT_SECTION\n"
              "1 2 3 4\n",
       StatusCode::kDataLoss, "b.tsp:7: EDGE_WEIGHT_SECTION has more than the 3 numbers"},
      {head + "EDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : UPPER_ROW\nEDGE_WEIGHT_SECTION\n"
              "1 two 3\n",
       StatusCode::kDataLoss, "b.tsp:7: 'two' in EDGE_WEIGHT_SECTION is not a number"},
      {head + "EDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : UPPER_ROW\nEDGE_WEIGHT_SECTION\n"
              "1\n-2 3\n",
       StatusCode::kInvalidArgument, "b.tsp:8: edge weight -2 is negative"},
      {head + "EDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : FULL_MATRIX\n"
              "EDGE_WEIGHT_SECTION\n0 1 2\n1 0 3\n2 4 0\n",
       StatusCode::kInvalidArgument, "b.tsp:6: FULL_MATRIX is not symmetric: entry (2, 3) = 3"},
      {head + "EDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : UPPER_ROW\n",
       StatusCode::kDataLoss, "EDGE_WEIGHT_TYPE EXPLICIT but no EDGE_WEIGHT_SECTION"},
      // Found by probing: a dense n^2 matrix for DIMENSION 100000 (80 GB); a
      // coordinate whose distance overflowed int (undefined behaviour, then
      // "cost matrix entry (0, 1) = -2147483648 is negative" naming no file).
      {"NAME : b\nTYPE : TSP\nDIMENSION : 100000\n", StatusCode::kDataLoss,
       "b.tsp:3: DIMENSION '100000' is not an integer in 1..10000 (the cost matrix is dense"},
      {head + "EDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 4294967296 0\n3 0 5\n",
       StatusCode::kDataLoss,
       "b.tsp:7: node 2 has the coordinate (4294967296, 0); coordinates must be finite and "
       "within +-1e+08"},
      {head + "EDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 0 -1e300\n3 0 5\n",
       StatusCode::kDataLoss, "b.tsp:7: node 2 has the coordinate (0, -1e300)"},
      {head + "EDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : UPPER_ROW\nEDGE_WEIGHT_SECTION\n"
              "1 2e9 3\n",
       StatusCode::kInvalidArgument,
       "b.tsp:7: edge weight 2000000000 is not a number of at most 1e+09"},
  };
  for (const BadCase& bad : cases) {
    SCOPED_TRACE(bad.text);
    const StatusOr<TsplibInstance> instance = ParseTsplib(bad.text, "b.tsp");
    ASSERT_FALSE(instance.ok());
    EXPECT_EQ(instance.status().code(), bad.code) << instance.status().ToString();
    EXPECT_THAT(instance.status().message(), HasSubstr(bad.message));
  }
}

TEST(TsplibTest, BadToursNameFileAndLine) {
  const std::string head = "NAME : t\nTYPE : TOUR\nDIMENSION : 3\nTOUR_SECTION\n";
  const BadCase cases[] = {
      {head + "1\n2\n3\n", StatusCode::kDataLoss, "t.tour:7: TOUR_SECTION does not end with -1"},
      {head + "1\n2\n-1\n", StatusCode::kDataLoss, "t.tour:7: the tour has 2 nodes but"},
      {head + "1\n2\n2\n-1\n", StatusCode::kDataLoss, "t.tour:7: node id 2 appears twice"},
      {head + "1\n0\n", StatusCode::kDataLoss, "t.tour:6: node id 0 is outside 1..3"},
      {head + "1\nx\n", StatusCode::kDataLoss, "t.tour:6: 'x' in TOUR_SECTION is not an"},
      {"NAME : t\nTYPE : TSP\n", StatusCode::kInvalidArgument, "t.tour:2: TYPE TSP where a tour"},
      {"NAME : t\nTOUR_SECTION\n1\n3\n-1\n", StatusCode::kDataLoss,
       "t.tour:5: the tour of 2 nodes (no DIMENSION) lacks node id 2"},
      {"NAME : t\nTYPE : TOUR\nDIMENSION : 3\n", StatusCode::kDataLoss, "no TOUR_SECTION"},
  };
  for (const BadCase& bad : cases) {
    SCOPED_TRACE(bad.text);
    const StatusOr<std::vector<int>> tour = ParseTsplibTour(bad.text, "t.tour");
    ASSERT_FALSE(tour.ok());
    EXPECT_EQ(tour.status().code(), bad.code) << tour.status().ToString();
    EXPECT_THAT(tour.status().message(), HasSubstr(bad.message));
  }
  const StatusOr<std::vector<int>> good = ParseTsplibTour(head + "3 1\n2 -1\n", "t.tour");
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, (std::vector<int>{2, 0, 1}));
  const StatusOr<std::vector<int>> no_dimension =
      ParseTsplibTour("TYPE : TOUR\nTOUR_SECTION\n2 1 3\n-1\n", "t.tour");
  ASSERT_TRUE(no_dimension.ok());
  EXPECT_EQ(*no_dimension, (std::vector<int>{1, 0, 2}));
}

TEST(TsplibTest, MissingFilesAndBadOptimalValues) {
  const fs::path dir =
      fs::temp_directory_path() / ("scanplan_tsplib_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const StatusOr<TsplibInstance> missing = ReadTsplib(dir / "none.tsp");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(missing.status().message(), HasSubstr("none.tsp: no such file"));
  EXPECT_EQ(ReadTsplibTour(dir / "none.opt.tour").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(ReadTsplib(dir).status().code(), StatusCode::kInvalidArgument);
  // /dev/zero ran out of memory after 10 s and a FIFO blocked forever: not regular files.
  ASSERT_EQ(::mkfifo((dir / "pipe.tsp").c_str(), 0600), 0);
  for (const fs::path& special : {fs::path("/dev/zero"), dir / "pipe.tsp"}) {
    const Status status = ReadTsplib(special).status();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << status.ToString();
    EXPECT_THAT(status.message(), HasSubstr(special.string() + ": is not a regular file"));
    EXPECT_EQ(ReadTsplibTour(special).status().code(), StatusCode::kInvalidArgument);
  }
  std::ofstream(dir / "optimal_values.txt") << "# comment\nabc 3 EUC_2D 10\nabc 3 EUC_2D 11\n";
  const StatusOr<std::map<std::string, double>> twice =
      ReadTsplibOptimalValues(dir / "optimal_values.txt");
  EXPECT_EQ(twice.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(twice.status().message(),
              HasSubstr("optimal_values.txt:3: instance 'abc' is listed"));
  std::ofstream(dir / "optimal_values.txt") << "abc 3 EUC_2D\n";
  const StatusOr<std::map<std::string, double>> short_line =
      ReadTsplibOptimalValues(dir / "optimal_values.txt");
  EXPECT_EQ(short_line.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(short_line.status().message(), HasSubstr("optimal_values.txt:1: 'abc 3 EUC_2D'"));
  fs::remove_all(dir);
}

// ---- real data (../shared/data/tsplib)

TEST(TsplibTest, ShippedOptimalToursHaveTheOptimalLengths) {
  const fs::path values_path = kTsplib / "optimal_values.txt";
  if (!fs::exists(values_path)) {
    GTEST_FAIL() << "real data not found: " << values_path.string()
                 << " (see ../shared/data/README.md)";
  }
  const StatusOr<std::map<std::string, double>> values = ReadTsplibOptimalValues(values_path);
  ASSERT_TRUE(values.ok()) << values.status().ToString();
  EXPECT_EQ(values->size(), 8u);
  for (const auto& [name, optimum] : *values) {
    SCOPED_TRACE(name);
    const StatusOr<TsplibInstance> instance = ReadTsplib(kTsplib / (name + ".tsp"));
    ASSERT_TRUE(instance.ok()) << instance.status().ToString();
    EXPECT_EQ(instance->name, name);
    const StatusOr<std::vector<int>> tour = ReadTsplibTour(kTsplib / (name + ".opt.tour"));
    ASSERT_TRUE(tour.ok()) << tour.status().ToString();
    EXPECT_EQ(TourLength(instance->costs, *tour, true), optimum);
    // The default solver, limited by rounds only (the same on every
    // machine), within 1 % of the optimum (measured: 0 % on all but ch130,
    // 0.3 %).
    const StatusOr<TourResult> solved =
        SolveTour(instance->costs, {.time_limit_s = 0, .max_rounds = 5000});
    ASSERT_TRUE(solved.ok());
    EXPECT_LE(solved->length, 1.01 * optimum);
    EXPECT_GE(solved->length, optimum);
  }
}

}  // namespace
}  // namespace scanplan
