#pragma once

// Summary statistics of meshes and point sets, for `scanplan info`, reports
// and option defaults (the deficient-region filter's edge threshold is chosen
// from the edge-length distribution).

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "scanplan/geometry/mesh.h"

namespace scanplan {

// Order statistics of a list of values. All zero when empty.
struct ValueStatistics {
  size_t count = 0;
  double min = 0.0;
  double max = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double p90 = 0.0;     // 90th percentile (nearest rank)
  double stddev = 0.0;  // population standard deviation
};

// Statistics of `values` (copied and sorted; O(n log n)). Non-finite values
// are a bug in the caller and are CHECKed.
ValueStatistics ComputeStatistics(std::vector<double> values);

// Lengths of the unique undirected edges of the mesh (an edge shared by two
// triangles counts once), in the mesh's units.
std::vector<double> UniqueEdgeLengths(const TriangleMesh& mesh);

// How the directed edges of a mesh pair up once vertices at exactly equal
// positions are welded (so a solid whose faces do not share vertices, as
// scene builders write them, still counts as closed). Edge a->b is balanced
// when b->a occurs as often. A union of closed, consistently oriented solids
// has no unbalanced edge; a single 2-manifold solid also has no repeated
// one. O(triangles log triangles).
struct EdgeBalance {
  int64_t directed_edges = 0;  // distinct welded directed edges
  int64_t unbalanced = 0;      // a->b occurs more or less often than b->a
  int64_t repeated = 0;        // a->b occurs more than once (non-manifold)
  // The first unbalanced or repeated edge (welded vertex ids) and its
  // counts forward and back, for messages; -1 when there is none.
  int first_from = -1, first_to = -1, first_forward = 0, first_back = 0;

  bool closed() const { return unbalanced == 0; }
  bool closed_manifold() const { return unbalanced == 0 && repeated == 0; }
};
EdgeBalance ComputeEdgeBalance(const TriangleMesh& mesh);

}  // namespace scanplan
