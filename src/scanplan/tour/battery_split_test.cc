#include "scanplan/tour/battery_split.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "scanplan/util/random.h"

namespace scanplan {
namespace {

using ::testing::HasSubstr;

// The time of one flight home -> run -> home.
double FlightTime(const CostMatrix& t, const std::vector<double>& s, const std::vector<int>& run) {
  double time = t(0, run.front()) + t(run.back(), 0);
  for (size_t k = 0; k < run.size(); ++k) {
    time += s[run[k]];
    if (k + 1 < run.size()) time += t(run[k], run[k + 1]);
  }
  return time;
}

// Every way to cut `order` into contiguous runs (2^(m-1) of them).
double BruteForce(const CostMatrix& t, const std::vector<double>& s, const std::vector<int>& order,
                  double limit) {
  const int m = static_cast<int>(order.size());
  if (m == 0) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (int cuts = 0; cuts < (1 << (m - 1)); ++cuts) {
    double total = 0.0;
    std::vector<int> run = {order[0]};
    bool feasible = true;
    for (int k = 1; k <= m; ++k) {
      if (k == m || (cuts >> (k - 1)) & 1) {
        const double time = FlightTime(t, s, run);
        if (time > limit) feasible = false;
        total += time;
        if (k < m) run = {order[k]};
      } else {
        run.push_back(order[k]);
      }
    }
    if (feasible) best = std::min(best, total);
  }
  return best;
}

TEST(BatterySplitOptionsTest, DefaultsAreValid) { EXPECT_TRUE(BatterySplitOptions{}.Check().ok()); }

TEST(BatterySplitOptionsTest, BadLimit) {
  for (double bad : {0.0, -5.0, std::numeric_limits<double>::infinity()}) {
    const Status status = BatterySplitOptions{.max_flight_time_s = bad}.Check();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(status.message(), HasSubstr("BatterySplitOptions::max_flight_time_s = "));
  }
}

// Home at 0 and views on a line at x = 1, 2, 3 (metres = seconds at 1 m/s),
// 1 s of service each.
struct Line {
  CostMatrix t = CostMatrix::Zero(4, 4);
  std::vector<double> s = {0, 1, 1, 1};
  Line() {
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) t(i, j) = std::abs(i - j);
    }
  }
};

TEST(BatterySplitTest, OneFlightWhenEverythingFits) {
  const Line line;
  // 0 -> 1 -> 2 -> 3 -> 0: 1 + 1 + 1 + 3 travel, 3 service = 9 s.
  const StatusOr<BatterySplit> split =
      SplitByBattery({1, 2, 3}, line.t, line.s, {.max_flight_time_s = 9});
  ASSERT_TRUE(split.ok()) << split.status().ToString();
  ASSERT_EQ(split->flights.size(), 1u);  // the limit exactly equals the flight's time
  EXPECT_EQ(split->flights[0].views, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(split->flights[0].time_s, 9.0);
  EXPECT_EQ(split->total_time_s, 9.0);
  EXPECT_TRUE(split->unreachable_views.empty());
}

TEST(BatterySplitTest, SplitsWhenTheLimitIsShort) {
  const Line line;
  // Limit 8.9: not all three. {1,2} = 1 + 1 + 2 + 2 = 6, {3} = 3 + 1 + 3 = 7:
  // 13; {1}, {2,3} = 3 + (2 + 1 + 3 + 2) = 11: the better split.
  const StatusOr<BatterySplit> split =
      SplitByBattery({1, 2, 3}, line.t, line.s, {.max_flight_time_s = 8.9});
  ASSERT_TRUE(split.ok());
  ASSERT_EQ(split->flights.size(), 2u);
  EXPECT_EQ(split->flights[0].views, std::vector<int>{1});
  EXPECT_EQ(split->flights[1].views, (std::vector<int>{2, 3}));
  EXPECT_EQ(split->total_time_s, 11.0);
}

TEST(BatterySplitTest, UnreachableViewsAreReported) {
  const Line line;
  // Limit 6: view 3 alone takes 3 + 1 + 3 = 7 > 6; views 1, 2 fit together
  // (1 + 1 + 1 + 1 + 2 = 6, exactly the limit).
  const StatusOr<BatterySplit> split =
      SplitByBattery({3, 1, 2}, line.t, line.s, {.max_flight_time_s = 6});
  ASSERT_TRUE(split.ok());
  EXPECT_EQ(split->unreachable_views, std::vector<int>{3});
  ASSERT_EQ(split->flights.size(), 1u);
  EXPECT_EQ(split->flights[0].views, (std::vector<int>{1, 2}));
  EXPECT_EQ(split->total_time_s, 6.0);
  // Nothing reachable: no flights, every view reported.
  const StatusOr<BatterySplit> none =
      SplitByBattery({1, 2, 3}, line.t, line.s, {.max_flight_time_s = 2.5});
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->flights.empty());
  EXPECT_EQ(none->unreachable_views, (std::vector<int>{1, 2, 3}));
}

TEST(BatterySplitTest, EmptyOrder) {
  const Line line;
  const StatusOr<BatterySplit> split = SplitByBattery({}, line.t, line.s);
  ASSERT_TRUE(split.ok());
  EXPECT_TRUE(split->flights.empty());
  EXPECT_EQ(split->total_time_s, 0.0);
}

TEST(BatterySplitTest, EqualsBruteForceOnRandomTimes) {
  Random random(42);
  for (int trial = 0; trial < 200; ++trial) {
    const int m = 1 + static_cast<int>(random.UniformInt(10));  // views 1..m
    const int n = m + 1;
    CostMatrix t(n, n);  // asymmetric, not metric
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) t(i, j) = i == j ? 0 : std::floor(random.Uniform(0, 20));
    }
    std::vector<double> s(n, 0.0);
    for (int v = 1; v < n; ++v) s[v] = std::floor(random.Uniform(0, 5));
    std::vector<int> order;
    for (int v = 1; v < n; ++v) order.push_back(v);
    for (int i = m - 1; i > 0; --i) std::swap(order[i], order[random.UniformInt(i + 1)]);
    const double limit = std::floor(random.Uniform(15, 80));
    SCOPED_TRACE(::testing::Message() << "trial " << trial << " m " << m << " limit " << limit);
    const StatusOr<BatterySplit> split = SplitByBattery(order, t, s, {.max_flight_time_s = limit});
    ASSERT_TRUE(split.ok());
    // The reachable views in order, as the split must keep them.
    std::vector<int> reachable;
    for (int v : order) {
      if (t(0, v) + s[v] + t(v, 0) <= limit) {
        reachable.push_back(v);
      } else {
        EXPECT_NE(std::find(split->unreachable_views.begin(), split->unreachable_views.end(), v),
                  split->unreachable_views.end());
      }
    }
    EXPECT_EQ(split->unreachable_views.size() + reachable.size(), order.size());
    EXPECT_EQ(split->total_time_s, BruteForce(t, s, reachable, limit));
    std::vector<int> flown;
    double total = 0.0;
    for (const BatteryFlight& flight : split->flights) {
      EXPECT_LE(flight.time_s, limit);
      EXPECT_EQ(flight.time_s, FlightTime(t, s, flight.views));
      total += flight.time_s;
      flown.insert(flown.end(), flight.views.begin(), flight.views.end());
    }
    EXPECT_EQ(flown, reachable);
    EXPECT_EQ(total, split->total_time_s);
  }
}

TEST(BatterySplitTest, FunctionOverloadMatchesMatrix) {
  const Line line;
  const StatusOr<BatterySplit> split =
      SplitByBattery({1, 2, 3}, [](int a, int b) { return static_cast<double>(std::abs(a - b)); },
                     line.s, {.max_flight_time_s = 8.9});
  ASSERT_TRUE(split.ok());
  EXPECT_EQ(split->total_time_s, 11.0);
}

TEST(BatterySplitTest, BadInputsAreNamed) {
  const Line line;
  const auto expect = [](const StatusOr<BatterySplit>& result, std::string_view text) {
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr(text));
  };
  expect(SplitByBattery({1, 0}, line.t, line.s), "order[1] = 0 is not a view id");
  expect(SplitByBattery({1, 4}, line.t, line.s), "order[1] = 4 is not a view id: ids are 1..3");
  expect(SplitByBattery({2, 1, 2}, line.t, line.s), "order[2] = 2 repeats a view");
  expect(SplitByBattery({1}, line.t, {0, -1, 1, 1}), "service_time_s[1] = -1");
  expect(SplitByBattery({1}, line.t, {0, 1, 1}), "travel-time matrix is 4 x 4 and service_time_s");
  expect(SplitByBattery({1}, line.t, line.s, {.max_flight_time_s = -1}),
         "BatterySplitOptions::max_flight_time_s = -1");
  CostMatrix bad = line.t;
  bad(2, 3) = std::nan("");
  expect(SplitByBattery({1, 2, 3}, bad, line.s), "travel time from node 2 to node 3 is nan");
  bad(2, 3) = -1;
  expect(SplitByBattery({1, 2, 3}, bad, line.s), "travel time from node 2 to node 3 is -1");
}

}  // namespace
}  // namespace scanplan
