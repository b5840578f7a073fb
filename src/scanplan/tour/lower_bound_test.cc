#include "scanplan/tour/lower_bound.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "scanplan/tour/tsp.h"
#include "scanplan/tour/tsplib.h"
#include "scanplan/util/random.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kTsplib = fs::path(SCANPLAN_SHARED_DATA_DIR) / "tsplib";

CostMatrix Euclidean(const std::vector<Eigen::Vector2d>& points) {
  const int n = static_cast<int>(points.size());
  CostMatrix costs(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) costs(i, j) = (points[i] - points[j]).norm();
  }
  return costs;
}

TEST(HeldKarpBoundOptionsTest, DefaultsAreValid) {
  EXPECT_TRUE(HeldKarpBoundOptions{}.Check().ok());
}

TEST(HeldKarpBoundOptionsTest, BadValuesAreNamed) {
  const Status iterations = HeldKarpBoundOptions{.max_iterations = 0}.Check();
  EXPECT_EQ(iterations.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(iterations.message(), HasSubstr("HeldKarpBoundOptions::max_iterations = 0"));
  const Status step = HeldKarpBoundOptions{.initial_step_fraction = -1}.Check();
  EXPECT_EQ(step.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(step.message(), HasSubstr("HeldKarpBoundOptions::initial_step_fraction = -1"));
  const Status nan = HeldKarpBoundOptions{.initial_step_fraction = std::nan("")}.Check();
  EXPECT_THAT(nan.message(), HasSubstr("initial_step_fraction = nan"));
  // The entry point checks its options and its matrix.
  const StatusOr<HeldKarpBound> options =
      HeldKarpLowerBound(CostMatrix::Zero(3, 3), {.max_iterations = -2});
  EXPECT_EQ(options.status().code(), StatusCode::kInvalidArgument);
  CostMatrix negative = CostMatrix::Zero(3, 3);
  negative(0, 2) = negative(2, 0) = -1;
  const StatusOr<HeldKarpBound> matrix = HeldKarpLowerBound(negative);
  EXPECT_EQ(matrix.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(matrix.status().message(), HasSubstr("entry (0, 2) = -1 is negative"));
}

TEST(HeldKarpLowerBoundTest, TinyInstancesAreExact) {
  StatusOr<HeldKarpBound> empty = HeldKarpLowerBound(CostMatrix(0, 0));
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->bound, 0.0);
  StatusOr<HeldKarpBound> one = HeldKarpLowerBound(CostMatrix::Zero(1, 1));
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->bound, 0.0);
  // Two nodes 5 apart: there and back, 10.
  StatusOr<HeldKarpBound> two = HeldKarpLowerBound(Euclidean({{0, 0}, {3, 4}}));
  ASSERT_TRUE(two.ok());
  EXPECT_DOUBLE_EQ(two->bound, 10.0);
  // A 3-4-5 triangle: its only 1-tree is the triangle, 12.
  StatusOr<HeldKarpBound> three = HeldKarpLowerBound(Euclidean({{0, 0}, {3, 0}, {3, 4}}));
  ASSERT_TRUE(three.ok());
  EXPECT_DOUBLE_EQ(three->bound, 12.0);
  EXPECT_TRUE(three->tour_found);
  EXPECT_EQ(three->iterations, 1);
}

TEST(HeldKarpLowerBoundTest, UnitSquareEqualsTheOptimum) {
  // Corners of a unit square, given out of order. Without penalties the
  // minimum 1-tree is already the perimeter: nodes 1, 2, 3 = (1,1), (1,0),
  // (0,1) are spanned by the two unit edges from (1,1), and node 0 = (0,0)
  // adds its two unit edges; every degree is 2, so the bound is the
  // optimal tour, 4, after one iteration.
  StatusOr<HeldKarpBound> square = HeldKarpLowerBound(Euclidean({{0, 0}, {1, 1}, {1, 0}, {0, 1}}));
  ASSERT_TRUE(square.ok());
  EXPECT_DOUBLE_EQ(square->bound, 4.0);
  EXPECT_TRUE(square->tour_found);
  EXPECT_EQ(square->iterations, 1);
  ASSERT_EQ(square->penalties.size(), 4u);
  EXPECT_EQ(square->penalties[0], 0.0);
}

TEST(HeldKarpLowerBoundTest, PenaltiesRaiseTheBoundToTheOptimumOfAStar) {
  // A centre node with three leaves at distance 1, 120 degrees apart
  // (leaf-to-leaf sqrt(3)). With node 0 a leaf, the zero-penalty 1-tree is
  // the star (1 + 1 + 1) plus node 0's second cheapest edge, sqrt(3):
  // 3 + sqrt(3) = 4.73. The optimal tour visits the centre between two
  // leaves: 1 + 1 + 2 sqrt(3) = 5.46. Subgradient steps penalise the
  // centre's degree 3 until the 1-tree is a tour or nearly so; the bound
  // rises above the zero-penalty value and never passes the optimum.
  const double s = std::sqrt(3.0) / 2;
  const CostMatrix star = Euclidean({{1, 0}, {0, 0}, {-0.5, s}, {-0.5, -s}});
  const double optimum = 2 + 2 * std::sqrt(3.0);
  StatusOr<HeldKarpBound> bound = HeldKarpLowerBound(star);
  ASSERT_TRUE(bound.ok());
  EXPECT_GT(bound->bound, 3 + std::sqrt(3.0) + 0.5);
  EXPECT_LE(bound->bound, optimum + 1e-9);
  EXPECT_NEAR(bound->bound, optimum, 0.01 * optimum);
}

TEST(HeldKarpLowerBoundTest, BoundsTheLocalSearchTourAndIsDeterministic) {
  Random random(11);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 120; ++i) points.emplace_back(random.Uniform(0, 100), random.Uniform(0, 100));
  const CostMatrix costs = Euclidean(points);
  StatusOr<HeldKarpBound> a = HeldKarpLowerBound(costs);
  StatusOr<HeldKarpBound> b = HeldKarpLowerBound(costs);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->bound, b->bound);
  EXPECT_EQ(a->penalties, b->penalties);
  StatusOr<TourResult> tour = SolveTour(costs, {.time_limit_s = 0, .max_rounds = 2000});
  ASSERT_TRUE(tour.ok());
  EXPECT_LE(a->bound, tour->length);
  // Held-Karp is within a few percent of the optimum on uniform points.
  EXPECT_GE(a->bound, 0.97 * tour->length);
}

TEST(HeldKarpLowerBoundTest, TsplibBoundsAreBelowAndNearTheOptima) {
  const fs::path values_path = kTsplib / "optimal_values.txt";
  if (!fs::exists(values_path)) {
    GTEST_FAIL() << "real data not found: " << values_path.string() << " (see shared/data/README)";
  }
  StatusOr<std::map<std::string, double>> optima = ReadTsplibOptimalValues(values_path);
  ASSERT_TRUE(optima.ok()) << optima.status().message();
  ASSERT_FALSE(optima->empty());
  for (const auto& [name, optimum] : *optima) {
    SCOPED_TRACE(name);
    StatusOr<TsplibInstance> instance = ReadTsplib(kTsplib / (name + ".tsp"));
    ASSERT_TRUE(instance.ok()) << instance.status().message();
    StatusOr<HeldKarpBound> bound = HeldKarpLowerBound(instance->costs);
    ASSERT_TRUE(bound.ok());
    EXPECT_LE(bound->bound, optimum + 1e-6);
    // pr76 is the weak one: its Held-Karp bound, 105120, is 2.8 % below.
    EXPECT_GE(bound->bound, (name == "pr76" ? 0.97 : 0.98) * optimum);
  }
}

}  // namespace
}  // namespace scanplan
