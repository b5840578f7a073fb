#include "scanplan/geometry/mesh_stats.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>

#include "scanplan/util/check.h"

namespace scanplan {

ValueStatistics ComputeStatistics(std::vector<double> values) {
  ValueStatistics stats;
  if (values.empty()) return stats;
  for (double v : values) SCANPLAN_CHECK(std::isfinite(v)) << "non-finite value " << v;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  stats.count = n;
  stats.min = values.front();
  stats.max = values.back();
  stats.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(n);
  stats.median = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  // Nearest-rank percentile: the smallest value with at least 90 % of the values <= it.
  const size_t rank = static_cast<size_t>(std::ceil(0.9 * static_cast<double>(n)));
  stats.p90 = values[std::max<size_t>(rank, 1) - 1];
  double squares = 0.0;
  for (double v : values) squares += (v - stats.mean) * (v - stats.mean);
  stats.stddev = std::sqrt(squares / static_cast<double>(n));
  return stats;
}

std::vector<double> UniqueEdgeLengths(const TriangleMesh& mesh) {
  // Each edge as (low vertex << 32 | high vertex); sort and deduplicate.
  std::vector<uint64_t> edges;
  edges.reserve(mesh.triangles.size() * 3);
  for (const Eigen::Vector3i& tri : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<uint32_t>(tri[k]);
      const auto b = static_cast<uint32_t>(tri[(k + 1) % 3]);
      edges.push_back((static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<double> lengths;
  lengths.reserve(edges.size());
  for (uint64_t edge : edges) {
    const auto a = static_cast<size_t>(edge >> 32);
    const auto b = static_cast<size_t>(edge & 0xffffffffu);
    lengths.push_back((mesh.positions[a] - mesh.positions[b]).norm());
  }
  return lengths;
}

EdgeBalance ComputeEdgeBalance(const TriangleMesh& mesh) {
  // Weld on exact positions (+ 0.0 folds -0.0 into 0.0).
  std::map<std::array<double, 3>, int> weld;
  std::vector<int> id(mesh.num_vertices());
  for (size_t v = 0; v < mesh.num_vertices(); ++v) {
    const Eigen::Vector3d& p = mesh.positions[v];
    id[v] = weld.emplace(std::array<double, 3>{p.x() + 0.0, p.y() + 0.0, p.z() + 0.0},
                         static_cast<int>(weld.size()))
                .first->second;
  }
  std::map<std::pair<int, int>, int> directed;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{id[t[k]], id[t[(k + 1) % 3]]}];
  }
  EdgeBalance balance;
  balance.directed_edges = static_cast<int64_t>(directed.size());
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    const int back = reverse == directed.end() ? 0 : reverse->second;
    const bool unbalanced = back != count;
    if (unbalanced) ++balance.unbalanced;
    if (count > 1) ++balance.repeated;
    if ((unbalanced || count > 1) && balance.first_from < 0) {
      balance.first_from = edge.first;
      balance.first_to = edge.second;
      balance.first_forward = count;
      balance.first_back = back;
    }
  }
  return balance;
}

}  // namespace scanplan
