#pragma once

// DBSCAN with the thesis's two extensions (thesis section 2.3.2,
// "Clustering"): groups the points of insufficient detail (vertices of the
// flagged triangles, thesis 2.3.1) into clusters that one photograph can
// cover; each cluster's centroid is a look-at position and its mean normal
// the axis of the camera cone (thesis 2.3.3).
//
// Plain DBSCAN (Ester et al. 1996, thesis 2.1.3) with Epsilon and MinPoints:
//   N_eps(p) = { q : |p - q| <= eps }, p itself included;
//   p is a core point when |N_eps(p)| >= MinPoints;
//   a cluster is grown from a core point by adding every point of the
//   neighbourhood of each core member; non-core members (border points) do
//   not grow it further; points no cluster reaches are noise.
// Extensions:
//   MaxPoints  a cluster stops growing once it holds MaxPoints points, so it
//              fits one image (thesis Figure 2.10); the points it did not
//              take stay free and start or join later clusters.
//   MaxAngle   a point joins a cluster only when the angle between its
//              normal and the cluster's mean normal is <= MaxAngle, so the
//              two sides of a wall thinner than eps fall apart.
//
// Why a canonical order: with MaxPoints and MaxAngle the result depends on
// which point a cluster starts from and in which order it takes its
// neighbours (which points a full cluster leaves out; which mean normal a
// candidate is compared with). The thesis starts "at a random point"; here
// the points are processed in an order derived from the data alone, so the
// clusters do not depend on the order of the input:
//   rank   = the position of a point when all points are sorted by
//            (position.x, y, z, normal.x, y, z, weight), lexicographically;
//            exact duplicates (equal in every field) are interchangeable and
//            keep their input order among themselves;
//   seeds  = points in rank order; an unassigned core point starts a cluster;
//   growth = first-in first-out queue of members; each core member offers its
//            free neighbours in rank order.
// Clusters are then numbered by their smallest member rank, and reported in
// input numbering.
//
// The mean normal that MaxAngle compares with is the running weighted mean
// of the members taken so far (sum of weight * unit normal, in the order they
// joined); a candidate joins when dot(n, mean) >= cos(MaxAngle) * |mean|. A
// border point joins the first cluster (in this order) that reaches it and
// whose mean normal allows it; otherwise it is noise.
//
// Distances are Euclidean in the input's frame and units (metres in the
// local ENU frame, DESIGN.md). Neighbours are found with a nanoflann KD-tree
// over the positions; a point is a neighbour when its squared distance is
// <= epsilon^2 in double arithmetic. Time O(n log n + n k) for k neighbours
// per point, memory O(n). Thread-safe: pure function of its inputs.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>
#include <vector>

#include "scanplan/util/status.h"

namespace scanplan {

// One point to cluster: typically a vertex of a flagged triangle with that
// triangle's normal, or a flagged triangle's centre with its area as weight.
struct ClusterPoint {
  Eigen::Vector3d position;  // metres, local ENU (any frame works: distances only)
  Eigen::Vector3d normal;    // surface normal; need not be unit (normalised inside), not zero
  double weight = 1.0;       // > 0, e.g. the triangle's area in m^2; weights the means only
};

struct DbscanOptions {
  // Neighbourhood radius eps, metres, finite and > 0. The thesis derives eps
  // from the triangle-size filter that flagged the points (section 2.3.2:
  // "we know how we filtered the model ... this leads to the right eps") and
  // gives no number. 1.5 m is about the edge of a flagged (too large)
  // triangle in a building-scale mesh, so the vertices of adjacent flagged
  // triangles are neighbours while separate defects a few metres apart are
  // not.
  double epsilon_m = 1.5;
  // MinPoints: a point is a core point when at least this many points lie
  // within epsilon_m of it, itself included. >= 1 (1: every point is core,
  // nothing is noise). The thesis leaves it to the user ("how small detail to
  // capture", 2.3.2). 4: a lone flagged triangle (3 vertices) is noise, two
  // adjacent ones (4 vertices) already form a cluster.
  int min_points = 4;
  // MaxPoints: a cluster stops growing when it has this many points; the
  // points it leaves start new clusters. 0 = unlimited (plain DBSCAN);
  // otherwise >= min_points. The thesis gives no number (2.3.2, Figure
  // 2.10). 400 points at the ~0.75 m spacing implied by epsilon_m span about
  // 15 m x 15 m, what one frame covers from the 20-30 m stand-off of a
  // building survey.
  int max_points = 400;
  // MaxAngle: a point joins a cluster only when the angle between its normal
  // and the cluster's running mean normal is <= this, degrees, in (0, 180]
  // (180 = no normal constraint). 45 deg matches the thesis's maximal
  // practical viewing angle of 30-45 deg (section 2.3.3, after Mikolajczyk):
  // a camera on the cone axis then still sees every member's surface within
  // that angle.
  double max_angle_deg = 45.0;

  // OK, or INVALID_ARGUMENT naming "DbscanOptions::<field> = <value>" and the
  // rule it breaks.
  Status Check() const;
};

// Label of a point that belongs to no cluster.
inline constexpr int kNoiseLabel = -1;

struct Cluster {
  // Indices into the input points, ascending; never empty.
  std::vector<int> members;
  // Weighted mean position of the members (the thesis's look-at position,
  // equation 2.2 with weights), same frame as the input.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  // Normalised weighted mean of the members' unit normals (the thesis's
  // cone axis, 2.3.3). Zero only when the weighted normals cancel exactly,
  // which max_angle_deg < 90 rules out.
  Eigen::Vector3d mean_normal = Eigen::Vector3d::Zero();
  // Sum of the members' weights.
  double weight = 0.0;
  // Axis-aligned box of the members' positions.
  Eigen::AlignedBox3d bounds;
};

struct DbscanResult {
  // Per input point: the index of its cluster in `clusters`, or kNoiseLabel.
  std::vector<int> labels;
  // Clusters, ordered by their smallest member in the canonical order (see
  // the top of this file), so the order does not depend on input order.
  std::vector<Cluster> clusters;
  // Number of points labelled kNoiseLabel.
  int num_noise = 0;
};

// Clusters `points` with DBSCAN + MaxPoints + MaxAngle (see the top of this
// file). The same points in any order give the same clusters (as sets of
// points), in the same order, with bit-identical centroids and normals.
// Empty input gives an empty result (no labels, no clusters).
// Errors (INVALID_ARGUMENT): options.Check() fails; a point has a non-finite
// position, normal or weight, a zero-length normal or a weight <= 0 (the
// message names the point's index); more than 2^31 - 1 points.
StatusOr<DbscanResult> Dbscan(std::span<const ClusterPoint> points,
                              const DbscanOptions& options = {});

}  // namespace scanplan
