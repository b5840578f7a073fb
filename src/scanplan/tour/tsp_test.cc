#include "scanplan/tour/tsp.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "scanplan/util/random.h"

namespace scanplan {
namespace {

using ::testing::HasSubstr;

constexpr TourMethod kAllMethods[] = {TourMethod::kMstTwoApprox, TourMethod::kChristofides,
                                      TourMethod::kLocalSearch};

CostMatrix Euclidean(const std::vector<Eigen::Vector2d>& points) {
  const int n = static_cast<int>(points.size());
  CostMatrix costs(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) costs(i, j) = (points[i] - points[j]).norm();
  }
  return costs;
}

std::vector<Eigen::Vector2d> RandomPoints(int n, uint64_t seed) {
  Random random(seed);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < n; ++i) points.emplace_back(random.Uniform(0, 100), random.Uniform(0, 100));
  return points;
}

// Tries every order of nodes 1..n-1 after node 0.
double BruteForce(const CostMatrix& costs, bool closed) {
  std::vector<int> order(costs.rows());
  std::iota(order.begin(), order.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    best = std::min(best, TourLength(costs, order, closed));
  } while (std::next_permutation(order.begin() + 1, order.end()));
  return best;
}

// A round limit and no time limit: the same answer on every machine.
TourOptions Rounds(TourMethod method, bool closed, int64_t rounds = 300) {
  return {.method = method, .closed = closed, .time_limit_s = 0.0, .max_rounds = rounds};
}

void ExpectVisitsEachOnce(const TourResult& result, int n) {
  ASSERT_EQ(static_cast<int>(result.order.size()), n);
  if (n > 0) {
    EXPECT_EQ(result.order.front(), 0);
  }
  std::vector<int> sorted = result.order;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < n; ++i) EXPECT_EQ(sorted[i], i);
}

TEST(TourOptionsTest, DefaultsAreValid) { EXPECT_TRUE(TourOptions{}.Check().ok()); }

TEST(TourOptionsTest, BadValuesAreNamed) {
  const Status negative = TourOptions{.time_limit_s = -1}.Check();
  EXPECT_EQ(negative.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(negative.message(), HasSubstr("TourOptions::time_limit_s = -1"));
  const Status nan = TourOptions{.time_limit_s = std::nan("")}.Check();
  EXPECT_THAT(nan.message(), HasSubstr("TourOptions::time_limit_s = nan"));
  const Status rounds = TourOptions{.max_rounds = -3}.Check();
  EXPECT_EQ(rounds.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(rounds.message(), HasSubstr("TourOptions::max_rounds = -3"));
  const Status never = TourOptions{.time_limit_s = 0, .max_rounds = 0}.Check();
  EXPECT_EQ(never.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(never.message(), HasSubstr("never stop"));
  // MST and Christofides stop by themselves.
  const TourOptions mst{.method = TourMethod::kMstTwoApprox, .time_limit_s = 0, .max_rounds = 0};
  EXPECT_TRUE(mst.Check().ok());
  const Status neighbours = TourOptions{.neighbours = 1}.Check();
  EXPECT_EQ(neighbours.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(neighbours.message(), HasSubstr("TourOptions::neighbours = 1"));
  const Status depth = TourOptions{.lin_kernighan_depth = -1}.Check();
  EXPECT_EQ(depth.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(depth.message(), HasSubstr("TourOptions::lin_kernighan_depth = -1"));
  EXPECT_THAT(TourOptions{.lin_kernighan_depth = 51}.Check().message(),
              HasSubstr("lin_kernighan_depth = 51 must be in 0..50"));
  EXPECT_TRUE(TourOptions{.lin_kernighan_depth = 0}.Check().ok());
  // SolveTour checks its options first.
  const StatusOr<TourResult> result = SolveTour(CostMatrix::Zero(2, 2), {.neighbours = 0});
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
}

TEST(TourMethodTest, NamesRoundTrip) {
  for (TourMethod method : kAllMethods) {
    const StatusOr<TourMethod> parsed = ParseTourMethod(TourMethodName(method));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, method);
  }
  const StatusOr<TourMethod> bad = ParseTourMethod("2opt");
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), HasSubstr("unknown tour method '2opt'"));
}

TEST(CostMatrixTest, BadMatricesAreNamed) {
  EXPECT_TRUE(CheckCostMatrix(CostMatrix(0, 0)).ok());
  EXPECT_THAT(CheckCostMatrix(CostMatrix::Zero(2, 3)).message(), HasSubstr("2 x 3"));
  CostMatrix costs = CostMatrix::Zero(3, 3);
  costs(1, 2) = costs(2, 1) = -1;
  Status status = CheckCostMatrix(costs);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("entry (1, 2) = -1 is negative"));
  costs(1, 2) = costs(2, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THAT(CheckCostMatrix(costs).message(), HasSubstr("entry (1, 2) = inf is not finite"));
  costs(1, 2) = 1;
  costs(2, 1) = 2;
  status = CheckCostMatrix(costs);
  EXPECT_THAT(status.message(), HasSubstr("not symmetric: entry (1, 2) = 1 but (2, 1) = 2"));
  costs = CostMatrix::Zero(3, 3);
  costs(1, 1) = 5;
  EXPECT_THAT(CheckCostMatrix(costs).message(), HasSubstr("entry (1, 1) = 5 is on the diagonal"));
  const StatusOr<TourResult> result = SolveTour(costs);
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
}

TEST(TourLengthTest, ClosedAddsTheReturn) {
  const CostMatrix costs = Euclidean({{0, 0}, {3, 0}, {3, 4}});
  EXPECT_DOUBLE_EQ(TourLength(costs, {0, 1, 2}, false), 7.0);
  EXPECT_DOUBLE_EQ(TourLength(costs, {0, 1, 2}, true), 12.0);
  EXPECT_DOUBLE_EQ(TourLength(costs, {0}, true), 0.0);
  EXPECT_DOUBLE_EQ(TourLength(costs, {}, true), 0.0);
}

TEST(SolveTourTest, TinyInstancesAreExact) {
  for (TourMethod method : kAllMethods) {
    for (bool closed : {true, false}) {
      SCOPED_TRACE(std::string(TourMethodName(method)) + (closed ? " closed" : " open"));
      StatusOr<TourResult> empty = SolveTour(CostMatrix(0, 0), Rounds(method, closed));
      ASSERT_TRUE(empty.ok());
      EXPECT_TRUE(empty->order.empty());
      StatusOr<TourResult> one = SolveTour(CostMatrix::Zero(1, 1), Rounds(method, closed));
      ASSERT_TRUE(one.ok());
      EXPECT_EQ(one->order, std::vector<int>{0});
      EXPECT_EQ(one->length, 0.0);
      const CostMatrix two = Euclidean({{0, 0}, {3, 4}});
      StatusOr<TourResult> pair = SolveTour(two, Rounds(method, closed));
      ASSERT_TRUE(pair.ok());
      EXPECT_EQ(pair->order, (std::vector<int>{0, 1}));
      EXPECT_DOUBLE_EQ(pair->length, closed ? 10.0 : 5.0);
      // Home at the origin, 1 far away, 2 close: the open path goes to 2 first.
      const CostMatrix three = Euclidean({{0, 0}, {10, 0}, {1, 0}});
      StatusOr<TourResult> triple = SolveTour(three, Rounds(method, closed));
      ASSERT_TRUE(triple.ok());
      EXPECT_DOUBLE_EQ(triple->length, closed ? 20.0 : 10.0);
      if (!closed) {
        EXPECT_EQ(triple->order, (std::vector<int>{0, 2, 1}));
      }
    }
  }
}

TEST(SolveTourTest, UnitSquareAndGrid) {
  // Square of side 1: optimal closed tour 4, open path from a corner 3.
  const CostMatrix square = Euclidean({{0, 0}, {1, 1}, {1, 0}, {0, 1}});
  for (TourMethod method : kAllMethods) {
    StatusOr<TourResult> closed = SolveTour(square, Rounds(method, true));
    ASSERT_TRUE(closed.ok());
    EXPECT_DOUBLE_EQ(closed->length, 4.0) << TourMethodName(method);
  }
  StatusOr<TourResult> open = SolveTour(square, Rounds(TourMethod::kLocalSearch, false));
  ASSERT_TRUE(open.ok());
  EXPECT_DOUBLE_EQ(open->length, 3.0);
  // A 6 x 5 grid of unit spacing: 30 nodes, an even count, so a closed tour
  // of 30 unit steps exists and none is shorter (30 edges of length >= 1).
  std::vector<Eigen::Vector2d> grid;
  for (int y = 0; y < 5; ++y) {
    for (int x = 0; x < 6; ++x) grid.emplace_back(x, y);
  }
  StatusOr<TourResult> tour = SolveTour(Euclidean(grid), Rounds(TourMethod::kLocalSearch, true));
  ASSERT_TRUE(tour.ok());
  ExpectVisitsEachOnce(*tour, 30);
  EXPECT_NEAR(tour->length, 30.0, 1e-9);
  // Open path on the grid: 29 unit steps.
  StatusOr<TourResult> path = SolveTour(Euclidean(grid), Rounds(TourMethod::kLocalSearch, false));
  ASSERT_TRUE(path.ok());
  ExpectVisitsEachOnce(*path, 30);
  EXPECT_NEAR(path->length, 29.0, 1e-9);
}

TEST(SolveTourTest, CircleIsThePolygon) {
  // 40 points on a circle of radius 10, given in a scrambled order: the
  // optimal tour is the convex polygon, 40 chords of 2 r sin(pi / 40).
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 40; ++i) {
    const double angle = 2 * M_PI * ((i * 17) % 40) / 40.0;
    points.emplace_back(10 * std::cos(angle), 10 * std::sin(angle));
  }
  const double polygon = 40 * 2 * 10 * std::sin(M_PI / 40);
  StatusOr<TourResult> tour = SolveTour(Euclidean(points), Rounds(TourMethod::kLocalSearch, true));
  ASSERT_TRUE(tour.ok());
  EXPECT_NEAR(tour->length, polygon, 1e-9);
  // Open: the polygon less its longest... all chords are equal, so one less.
  StatusOr<TourResult> path = SolveTour(Euclidean(points), Rounds(TourMethod::kLocalSearch, false));
  ASSERT_TRUE(path.ok());
  EXPECT_NEAR(path->length, polygon * 39 / 40, 1e-9);
}

TEST(SolveTourTest, LocalSearchFindsTheBruteForceOptimum) {
  for (int n = 4; n <= 9; ++n) {
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      const CostMatrix costs = Euclidean(RandomPoints(n, 100 * n + seed));
      for (bool closed : {true, false}) {
        SCOPED_TRACE(::testing::Message()
                     << "n " << n << " seed " << seed << (closed ? " closed" : " open"));
        const double optimum = BruteForce(costs, closed);
        StatusOr<TourResult> result = SolveTour(costs, Rounds(TourMethod::kLocalSearch, closed));
        ASSERT_TRUE(result.ok());
        ExpectVisitsEachOnce(*result, n);
        EXPECT_NEAR(result->length, optimum, 1e-9);
        EXPECT_NEAR(result->length, TourLength(costs, result->order, closed), 1e-12);
      }
    }
  }
}

TEST(SolveTourTest, ApproximationBoundsHold) {
  for (int n = 4; n <= 9; ++n) {
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      const CostMatrix costs = Euclidean(RandomPoints(n, 7 * n + seed));
      for (bool closed : {true, false}) {
        SCOPED_TRACE(::testing::Message()
                     << "n " << n << " seed " << seed << (closed ? " closed" : " open"));
        const double optimum = BruteForce(costs, closed);
        StatusOr<TourResult> mst = SolveTour(costs, Rounds(TourMethod::kMstTwoApprox, closed));
        ASSERT_TRUE(mst.ok());
        ExpectVisitsEachOnce(*mst, n);
        EXPECT_LE(mst->length, 2 * optimum + 1e-9);
        StatusOr<TourResult> christofides =
            SolveTour(costs, Rounds(TourMethod::kChristofides, closed));
        ASSERT_TRUE(christofides.ok());
        ExpectVisitsEachOnce(*christofides, n);
        if (closed) {
          EXPECT_LE(christofides->length, 1.5 * optimum + 1e-6);
        }
      }
    }
  }
}

TEST(SolveTourTest, EveryMethodVisitsEachNodeOnceOnLargerInstances) {
  const CostMatrix costs = Euclidean(RandomPoints(200, 5));
  for (TourMethod method : kAllMethods) {
    for (bool closed : {true, false}) {
      StatusOr<TourResult> result = SolveTour(costs, Rounds(method, closed, 100));
      ASSERT_TRUE(result.ok());
      ExpectVisitsEachOnce(*result, 200);
    }
  }
}

TEST(SolveTourTest, SameSeedSameTour) {
  const CostMatrix costs = Euclidean(RandomPoints(150, 9));
  const TourOptions options = Rounds(TourMethod::kLocalSearch, true, 500);
  StatusOr<TourResult> a = SolveTour(costs, options);
  StatusOr<TourResult> b = SolveTour(costs, options);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->order, b->order);
  EXPECT_EQ(a->length, b->length);
  EXPECT_EQ(a->rounds, 500);
}

TEST(SolveTourTest, LinKernighanKeepsTheExactAnswers) {
  // Lin-Kernighan on and off (depth 0: 2-opt and Or-opt only) both find the
  // brute-force optimum on small instances, closed and open.
  for (int depth : {0, 1, 3, 6, 50}) {
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      const CostMatrix costs = Euclidean(RandomPoints(9, 31 * seed));
      for (bool closed : {true, false}) {
        SCOPED_TRACE(::testing::Message() << "depth " << depth << " seed " << seed);
        TourOptions options = Rounds(TourMethod::kLocalSearch, closed);
        options.lin_kernighan_depth = depth;
        StatusOr<TourResult> result = SolveTour(costs, options);
        ASSERT_TRUE(result.ok());
        ExpectVisitsEachOnce(*result, 9);
        EXPECT_NEAR(result->length, BruteForce(costs, closed), 1e-9);
      }
    }
  }
}

TEST(SolveTourTest, LinKernighanImprovesLargerTours) {
  // 300 uniform points, the same 3,000 kicks: with Lin-Kernighan moves the
  // tour is no longer than with 2-opt and Or-opt alone, still a
  // permutation, and the same for the same seed.
  const CostMatrix costs = Euclidean(RandomPoints(300, 21));
  TourOptions options = Rounds(TourMethod::kLocalSearch, true, 3000);
  options.lin_kernighan_depth = 0;
  StatusOr<TourResult> plain = SolveTour(costs, options);
  options.lin_kernighan_depth = 6;
  StatusOr<TourResult> lk = SolveTour(costs, options);
  StatusOr<TourResult> again = SolveTour(costs, options);
  ASSERT_TRUE(plain.ok() && lk.ok() && again.ok());
  ExpectVisitsEachOnce(*lk, 300);
  EXPECT_LE(lk->length, plain->length);
  EXPECT_NEAR(lk->length, TourLength(costs, lk->order, true), 1e-9);
  EXPECT_EQ(lk->order, again->order);
}

TEST(SolveTourTest, LocalSearchBeatsTheConstructions) {
  const CostMatrix costs = Euclidean(RandomPoints(100, 3));
  StatusOr<TourResult> mst = SolveTour(costs, Rounds(TourMethod::kMstTwoApprox, true));
  StatusOr<TourResult> christofides = SolveTour(costs, Rounds(TourMethod::kChristofides, true));
  StatusOr<TourResult> local = SolveTour(costs, Rounds(TourMethod::kLocalSearch, true, 1000));
  ASSERT_TRUE(mst.ok() && christofides.ok() && local.ok());
  EXPECT_LT(local->length, christofides->length);
  EXPECT_LT(local->length, mst->length);
}

}  // namespace
}  // namespace scanplan
