#include "scanplan/flight/metric_graph.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "scanplan/util/random.h"

namespace scanplan {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr double kInf = std::numeric_limits<double>::infinity();

// A planner that flies straight, length = distance; refuses `refused` pairs.
LegPlanner StraightPlanner(const std::vector<Eigen::Vector3d>& nodes,
                           const std::vector<std::pair<int, int>>& refused = {}) {
  return [nodes, refused](int from, int to) -> std::optional<GraphLeg> {
    for (const auto& [a, b] : refused) {
      if ((a == from && b == to) || (a == to && b == from)) return std::nullopt;
    }
    return GraphLeg{.points = {nodes[from], nodes[to]},
                    .length_m = (nodes[to] - nodes[from]).norm()};
  };
}

double PolylineLength(const std::vector<Eigen::Vector3d>& points) {
  double length = 0.0;
  for (size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return length;
}

TEST(MetricGraphOptionsTest, DefaultsAreValid) { EXPECT_TRUE(MetricGraphOptions{}.Check().ok()); }

TEST(MetricGraphOptionsTest, BadFieldsAreNamed) {
  const Status neighbours = MetricGraphOptions{.neighbours = 0}.Check();
  EXPECT_EQ(neighbours.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(neighbours.message(), HasSubstr("MetricGraphOptions::neighbours = 0"));
  const Status distance = MetricGraphOptions{.max_leg_distance_m = -1.0}.Check();
  EXPECT_EQ(distance.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(distance.message(), HasSubstr("MetricGraphOptions::max_leg_distance_m = -1"));
  const Status tolerance = MetricGraphOptions{.endpoint_tolerance_m = std::nan("")}.Check();
  EXPECT_EQ(tolerance.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(tolerance.message(), HasSubstr("MetricGraphOptions::endpoint_tolerance_m = nan"));
}

// Four nodes on the x axis, 1 m apart; one neighbour each (1 and 2 have two
// tied ones, both taken): legs 0-1, 1-2, 2-3 only.
TEST(MetricGraphTest, LineChainsLegs) {
  const std::vector<Eigen::Vector3d> nodes = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  std::atomic<int> calls{0};
  const LegPlanner straight = StraightPlanner(nodes);
  const LegPlanner counting = [&](int from, int to) {
    EXPECT_LT(from, to);
    ++calls;
    return straight(from, to);
  };
  const StatusOr<MetricGraph> graph =
      MetricGraph::Build(nodes, counting, MetricGraphOptions{.neighbours = 1});
  ASSERT_TRUE(graph.ok()) << graph.status().ToString();
  EXPECT_EQ(calls.load(), 3);
  EXPECT_EQ(graph->stats().legs_requested, 3);
  EXPECT_EQ(graph->stats().legs_found, 3);
  EXPECT_EQ(graph->stats().legs_shortcut, 0);
  EXPECT_THAT(graph->component(), ElementsAre(0, 1, 2, 3));
  EXPECT_TRUE(graph->disconnected().empty());
  EXPECT_EQ(graph->distance(0, 3), 3.0);
  EXPECT_EQ(graph->distance(3, 1), 2.0);
  EXPECT_EQ(graph->distance(2, 2), 0.0);
  EXPECT_THAT(graph->NodePath(0, 3), ElementsAre(0, 1, 2, 3));
  EXPECT_THAT(graph->NodePath(3, 0), ElementsAre(3, 2, 1, 0));
  // Joints once: 4 points, not 6.
  EXPECT_THAT(graph->Path(0, 3), ElementsAre(nodes[0], nodes[1], nodes[2], nodes[3]));
  EXPECT_THAT(graph->Path(2, 0), ElementsAre(nodes[2], nodes[1], nodes[0]));
  EXPECT_THAT(graph->Path(1, 1), ElementsAre(nodes[1]));
}

// A 10 m square 0 (0,0) - 1 (10,0) - 2 (10,10) - 3 (0,10); both diagonals
// refused; the leg 0-3 climbs over an obstacle 3 m high (16 m):
//
//   3 ------ 2        d(0,2) = 20 via 1, d(0,3) = 16 direct,
//   |        |        d(1,3) = 20 via 2 (26 via 0).
//   16       |
//   |        |
//   0 ------ 1
TEST(MetricGraphTest, SquareWithRefusedDiagonalsAndADetour) {
  const std::vector<Eigen::Vector3d> nodes = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}};
  const LegPlanner straight = StraightPlanner(nodes, {{0, 2}, {1, 3}});
  const LegPlanner planner = [&](int from, int to) -> std::optional<GraphLeg> {
    if (from == 0 && to == 3) {
      return GraphLeg{.points = {{0, 0, 0}, {0, 0, 3}, {0, 10, 3}, {0, 10, 0}}, .length_m = 16.0};
    }
    return straight(from, to);
  };
  const StatusOr<MetricGraph> graph =
      MetricGraph::Build(nodes, planner, MetricGraphOptions{.neighbours = 3});
  ASSERT_TRUE(graph.ok()) << graph.status().ToString();
  EXPECT_EQ(graph->stats().legs_requested, 6);
  EXPECT_EQ(graph->stats().legs_found, 4);
  EXPECT_EQ(graph->distance(0, 2), 20.0);
  EXPECT_EQ(graph->distance(0, 3), 16.0);
  EXPECT_EQ(graph->distance(1, 3), 20.0);
  EXPECT_THAT(graph->NodePath(0, 2), ElementsAre(0, 1, 2));
  EXPECT_THAT(graph->NodePath(1, 3), ElementsAre(1, 2, 3));
  const std::vector<Eigen::Vector3d> back = graph->Path(3, 0);
  EXPECT_THAT(back, ElementsAre(Eigen::Vector3d(0, 10, 0), Eigen::Vector3d(0, 10, 3),
                                Eigen::Vector3d(0, 0, 3), Eigen::Vector3d(0, 0, 0)));
  EXPECT_DOUBLE_EQ(PolylineLength(graph->Path(0, 2)), graph->distance(0, 2));

  const Eigen::MatrixXd& d = graph->component_distances();
  ASSERT_EQ(d.rows(), 4);
  Eigen::Matrix4d expected;
  expected << 0, 10, 20, 16,  //
      10, 0, 10, 20,          //
      20, 10, 0, 10,          //
      16, 20, 10, 0;
  EXPECT_EQ(d, Eigen::MatrixXd(expected));
}

// A heuristic planner's diagonal 0-2 of 25 m is longer than 0-1-2 (20 m):
// Floyd-Warshall routes around it, as the thesis's AddEdge intended.
TEST(MetricGraphTest, LongDirectLegIsShortcut) {
  const std::vector<Eigen::Vector3d> nodes = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}};
  const LegPlanner straight = StraightPlanner(nodes);
  const LegPlanner planner = [&](int from, int to) -> std::optional<GraphLeg> {
    if (from == 0 && to == 2) {
      return GraphLeg{.points = {nodes[0], {12, -2, 0}, nodes[2]}, .length_m = 25.0};
    }
    return straight(from, to);
  };
  const StatusOr<MetricGraph> graph = MetricGraph::Build(nodes, planner);
  ASSERT_TRUE(graph.ok()) << graph.status().ToString();
  EXPECT_EQ(graph->stats().legs_shortcut, 1);
  EXPECT_EQ(graph->distance(0, 2), 20.0);
  EXPECT_THAT(graph->NodePath(0, 2), ElementsAre(0, 1, 2));
}

TEST(MetricGraphTest, DisconnectedNodeIsReported) {
  const std::vector<Eigen::Vector3d> nodes = {{0, 0, 0}, {1, 0, 0}, {5, 5, 5}, {0, 1, 0}};
  const LegPlanner planner = StraightPlanner(nodes, {{0, 2}, {1, 2}, {2, 3}});
  const StatusOr<MetricGraph> graph = MetricGraph::Build(nodes, planner);
  ASSERT_TRUE(graph.ok()) << graph.status().ToString();
  EXPECT_THAT(graph->component(), ElementsAre(0, 1, 3));
  EXPECT_THAT(graph->disconnected(), ElementsAre(2));
  EXPECT_FALSE(graph->InComponent(2));
  EXPECT_EQ(graph->distance(0, 2), kInf);
  EXPECT_EQ(graph->distance(2, 2), kInf);
  EXPECT_TRUE(graph->Path(0, 2).empty());
  EXPECT_TRUE(graph->NodePath(2, 1).empty());
  EXPECT_EQ(graph->component_distances().rows(), 3);
  EXPECT_DOUBLE_EQ(graph->component_distances()(1, 2), std::sqrt(2.0));  // nodes 1 and 3
}

TEST(MetricGraphTest, HomeAloneIsItsOwnComponent) {
  const std::vector<Eigen::Vector3d> nodes = {{1, 2, 3}};
  const StatusOr<MetricGraph> graph = MetricGraph::Build(nodes, StraightPlanner(nodes));
  ASSERT_TRUE(graph.ok()) << graph.status().ToString();
  EXPECT_THAT(graph->component(), ElementsAre(0));
  EXPECT_EQ(graph->component_distances(), Eigen::MatrixXd::Zero(1, 1));
  EXPECT_THAT(graph->Path(0, 0), ElementsAre(nodes[0]));
}

// Node 2 is 4 m from its nearest node, beyond the 2 m limit: no leg is
// even asked for, and it is reported.
TEST(MetricGraphTest, MaxLegDistanceLimitsThePairs) {
  const std::vector<Eigen::Vector3d> nodes = {{0, 0, 0}, {1, 0, 0}, {5, 0, 0}};
  std::atomic<int> calls{0};
  const LegPlanner straight = StraightPlanner(nodes);
  const LegPlanner counting = [&](int from, int to) {
    ++calls;
    return straight(from, to);
  };
  const StatusOr<MetricGraph> graph =
      MetricGraph::Build(nodes, counting, MetricGraphOptions{.max_leg_distance_m = 2.0});
  ASSERT_TRUE(graph.ok()) << graph.status().ToString();
  EXPECT_EQ(calls.load(), 1);
  EXPECT_THAT(graph->disconnected(), ElementsAre(2));
}

// Ends within the tolerance are snapped exactly onto the nodes.
TEST(MetricGraphTest, LegEndsAreSnappedOntoNodes) {
  const std::vector<Eigen::Vector3d> nodes = {{0, 0, 0}, {1, 0, 0}};
  const LegPlanner planner = [](int, int) -> std::optional<GraphLeg> {
    return GraphLeg{.points = {{1e-7, 0, 0}, {1, 1e-7, 0}}, .length_m = 1.0};
  };
  const StatusOr<MetricGraph> graph = MetricGraph::Build(nodes, planner);
  ASSERT_TRUE(graph.ok()) << graph.status().ToString();
  EXPECT_THAT(graph->Path(0, 1), ElementsAre(nodes[0], nodes[1]));
}

// 30 random nodes in a 100 m cube; legs to the 5 nearest, 0-50 % longer
// than straight, about one in seven refused.
struct RandomCase {
  std::vector<Eigen::Vector3d> nodes;
  LegPlanner planner;
};

RandomCase MakeRandomCase() {
  RandomCase random_case;
  Random random(7);
  for (int i = 0; i < 30; ++i) {
    random_case.nodes.emplace_back(random.Uniform(0, 100), random.Uniform(0, 100),
                                   random.Uniform(0, 30));
  }
  random_case.planner = [nodes = random_case.nodes](int from, int to) -> std::optional<GraphLeg> {
    if ((from * 31 + to * 17) % 7 == 0) return std::nullopt;
    const double detour = 1.0 + 0.5 * static_cast<double>((from * 13 + to * 7) % 11) / 10.0;
    const Eigen::Vector3d middle = 0.5 * (nodes[from] + nodes[to]) + Eigen::Vector3d(0, 0, 1);
    return GraphLeg{.points = {nodes[from], middle, nodes[to]},
                    .length_m = detour * (nodes[to] - nodes[from]).norm()};
  };
  return random_case;
}

TEST(MetricGraphTest, RandomGraphIsMetric) {
  const RandomCase random_case = MakeRandomCase();
  const StatusOr<MetricGraph> graph = MetricGraph::Build(random_case.nodes, random_case.planner,
                                                         MetricGraphOptions{.neighbours = 5});
  ASSERT_TRUE(graph.ok()) << graph.status().ToString();
  const Eigen::MatrixXd& d = graph->component_distances();
  const int m = static_cast<int>(d.rows());
  ASSERT_GE(m, 20);
  EXPECT_EQ(m + static_cast<int>(graph->disconnected().size()), 30);
  EXPECT_GT(graph->stats().legs_shortcut, 0);
  for (int i = 0; i < m; ++i) {
    EXPECT_EQ(d(i, i), 0.0);
    for (int j = 0; j < m; ++j) {
      ASSERT_TRUE(std::isfinite(d(i, j)));
      EXPECT_EQ(d(i, j), d(j, i));
      for (int k = 0; k < m; ++k) {
        EXPECT_LE(d(i, k), d(i, j) + d(j, k) + 1e-9) << i << " " << j << " " << k;
      }
    }
  }
  // Paths run between their nodes, and backwards is the reverse.
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) {
      const int i = graph->component()[a];
      const int j = graph->component()[b];
      const std::vector<Eigen::Vector3d> path = graph->Path(i, j);
      ASSERT_FALSE(path.empty());
      EXPECT_EQ(path.front(), random_case.nodes[i]);
      EXPECT_EQ(path.back(), random_case.nodes[j]);
      std::vector<Eigen::Vector3d> reversed = graph->Path(j, i);
      std::reverse(reversed.begin(), reversed.end());
      EXPECT_EQ(path, reversed);
      for (size_t p = 1; p < path.size(); ++p) EXPECT_NE(path[p], path[p - 1]);
    }
  }
}

TEST(MetricGraphTest, ThreadCountDoesNotChangeTheGraph) {
  const RandomCase random_case = MakeRandomCase();
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const StatusOr<MetricGraph> one = MetricGraph::Build(random_case.nodes, random_case.planner,
                                                       MetricGraphOptions{.neighbours = 5});
  omp_set_num_threads(2);
  const StatusOr<MetricGraph> two = MetricGraph::Build(random_case.nodes, random_case.planner,
                                                       MetricGraphOptions{.neighbours = 5});
  omp_set_num_threads(threads);
  const StatusOr<MetricGraph> serial =
      MetricGraph::Build(random_case.nodes, random_case.planner,
                         MetricGraphOptions{.neighbours = 5, .parallel = false});
  ASSERT_TRUE(one.ok() && two.ok() && serial.ok());
  EXPECT_EQ(one->component(), two->component());
  EXPECT_EQ(one->component_distances(), two->component_distances());
  EXPECT_EQ(one->component_distances(), serial->component_distances());
  for (const int i : one->component()) {
    for (const int j : one->component()) {
      EXPECT_EQ(one->NodePath(i, j), two->NodePath(i, j));
      EXPECT_EQ(one->NodePath(i, j), serial->NodePath(i, j));
    }
  }
}

// The thesis's AddEdge alone already builds the metric closure (Floyd-
// Warshall after it changes nothing), equal to Floyd-Warshall over the
// plain legs: the thesis's running both is redundant.
TEST(ThesisAddEdgeTest, FloydWarshallMakesItRedundant) {
  const RandomCase random_case = MakeRandomCase();
  const StatusOr<MetricGraph> graph = MetricGraph::Build(random_case.nodes, random_case.planner,
                                                         MetricGraphOptions{.neighbours = 5});
  ASSERT_TRUE(graph.ok()) << graph.status().ToString();
  const std::vector<int>& component = graph->component();
  const int m = static_cast<int>(component.size());
  Eigen::MatrixXd g = Eigen::MatrixXd::Constant(m, m, kInf);
  g.diagonal().setZero();
  int added = 0;
  for (int a = 0; a < m; ++a) {
    for (int b = a + 1; b < m; ++b) {
      const int i = component[a];
      const int j = component[b];
      if ((random_case.nodes[i] - random_case.nodes[j]).norm() > 40.0) continue;
      const std::optional<GraphLeg> leg = random_case.planner(i, j);
      if (!leg.has_value()) continue;
      ThesisAddEdge(a, b, leg->length_m, &g);
      ++added;
    }
  }
  ASSERT_GT(added, 50);
  const Eigen::MatrixXd after_add_edge = g;
  for (int k = 0; k < m; ++k) {
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) g(i, j) = std::min(g(i, j), g(i, k) + g(k, j));
    }
  }
  // AddEdge maintains the shortest-path closure by itself: Floyd-Warshall
  // after it changes nothing (up to rounding of the sums' order).
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      if (std::isinf(g(i, j))) {
        EXPECT_TRUE(std::isinf(after_add_edge(i, j)));
      } else {
        EXPECT_NEAR(after_add_edge(i, j), g(i, j), 1e-9) << i << " " << j;
      }
    }
  }
  // The same legs (component nodes, within 40 m) through MetricGraph.
  std::vector<Eigen::Vector3d> component_nodes;
  component_nodes.reserve(component.size());
  for (const int i : component) component_nodes.push_back(random_case.nodes[i]);
  const LegPlanner renumbered = [&](int from, int to) -> std::optional<GraphLeg> {
    const int i = component[from];
    const int j = component[to];
    if ((random_case.nodes[i] - random_case.nodes[j]).norm() > 40.0) return std::nullopt;
    return random_case.planner(i, j);
  };
  const StatusOr<MetricGraph> plain =
      MetricGraph::Build(component_nodes, renumbered, MetricGraphOptions{.neighbours = 100});
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  ASSERT_GE(plain->component().size(), 20u);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      if (plain->InComponent(i) && plain->InComponent(j)) {
        EXPECT_NEAR(g(i, j), plain->distance(i, j), 1e-9) << i << " " << j;
      } else if (plain->InComponent(i) != plain->InComponent(j)) {
        EXPECT_TRUE(std::isinf(g(i, j))) << i << " " << j;
      }
    }
  }
}

// AddEdge on a hand-made triangle 0-1-2.
TEST(ThesisAddEdgeTest, ReplacesALongEdgeByTwoHops) {
  Eigen::MatrixXd g = Eigen::MatrixXd::Constant(3, 3, kInf);
  g.diagonal().setZero();
  ThesisAddEdge(0, 1, 10.0, &g);
  ThesisAddEdge(1, 2, 10.0, &g);
  // No edge 0-2, but AddEdge writes the route through the new edge 1-2.
  EXPECT_EQ(g(0, 2), 20.0);
  ThesisAddEdge(0, 2, 25.0, &g);  // a longer direct edge changes nothing
  EXPECT_EQ(g(0, 2), 20.0);
  EXPECT_EQ(g(2, 0), 20.0);
  ThesisAddEdge(0, 1, 3.0, &g);  // a shorter 0-1 lowers 0-2 through 1
  EXPECT_EQ(g(0, 2), 13.0);
}

TEST(MetricGraphTest, BadInputs) {
  const std::vector<Eigen::Vector3d> nodes = {{0, 0, 0}, {10, 0, 0}};
  {
    const StatusOr<MetricGraph> graph = MetricGraph::Build({}, StraightPlanner(nodes));
    EXPECT_EQ(graph.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(graph.status().message(), HasSubstr("no nodes"));
  }
  {
    const std::vector<Eigen::Vector3d> bad = {{0, 0, 0}, {kInf, 0, 0}};
    const StatusOr<MetricGraph> graph = MetricGraph::Build(bad, StraightPlanner(nodes));
    EXPECT_EQ(graph.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(graph.status().message(), HasSubstr("node 1 is not finite"));
  }
  {
    const StatusOr<MetricGraph> graph = MetricGraph::Build(nodes, LegPlanner());
    EXPECT_EQ(graph.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(graph.status().message(), HasSubstr("planner is empty"));
  }
  {
    const StatusOr<MetricGraph> graph =
        MetricGraph::Build(nodes, StraightPlanner(nodes), MetricGraphOptions{.neighbours = -2});
    EXPECT_EQ(graph.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(graph.status().message(), HasSubstr("MetricGraphOptions::neighbours = -2"));
  }
  const auto build_with = [&](const GraphLeg& leg) {
    return MetricGraph::Build(nodes, [leg](int, int) -> std::optional<GraphLeg> { return leg; });
  };
  {
    const StatusOr<MetricGraph> graph = build_with(GraphLeg{.points = {}, .length_m = 10.0});
    EXPECT_EQ(graph.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(graph.status().message(), HasSubstr("leg from node 0 to node 1 has no points"));
  }
  {
    const StatusOr<MetricGraph> graph = build_with(
        GraphLeg{.points = {{0, 0, 0}, {0, std::nan(""), 0}, {10, 0, 0}}, .length_m = 10.0});
    EXPECT_EQ(graph.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(graph.status().message(), HasSubstr("non-finite point"));
  }
  {
    const StatusOr<MetricGraph> graph =
        build_with(GraphLeg{.points = {{0, 0, 0}, {9, 0, 0}}, .length_m = 10.0});
    EXPECT_EQ(graph.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(graph.status().message(), HasSubstr("ends at (9, 0, 0), 1 m from node 1"));
  }
  {
    const StatusOr<MetricGraph> graph =
        build_with(GraphLeg{.points = {{0, 0, 0}, {10, 0, 0}}, .length_m = 9.0});
    EXPECT_EQ(graph.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(graph.status().message(), HasSubstr("length_m = 9"));
  }
  {
    const StatusOr<MetricGraph> graph =
        MetricGraph::Build(nodes, [](int, int) -> std::optional<GraphLeg> {
          throw std::runtime_error("out of memory in A*");
        });
    EXPECT_EQ(graph.status().code(), StatusCode::kInternal);
    EXPECT_THAT(graph.status().message(), HasSubstr("threw for node 0 to node 1: out of memory"));
  }
  {
    const StatusOr<MetricGraph> graph = MetricGraph::Build(
        nodes, StraightPlanner(nodes), MetricGraphOptions{}, [](const Progress&) { return false; });
    EXPECT_EQ(graph.status().code(), StatusCode::kCancelled);
    EXPECT_THAT(graph.status().message(), HasSubstr("cancelled"));
  }
}

}  // namespace
}  // namespace scanplan
