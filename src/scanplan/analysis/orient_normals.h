#pragma once

// Consistent orientation of a point cloud's estimated normals: the normals
// of TargetsFromPointCloud (targets.h) come from a principal axis, whose
// sign says nothing; no single viewpoint hint can orient a closed object
// (its far side faces away from any one point), and views planned along
// inward normals land inside it.
//
// The orientation propagates along the minimum spanning tree of the
// points' k-nearest-neighbour graph, weighted by how far from parallel two
// neighbours' normals are (Hoppe et al. 1992, "Surface reconstruction from
// unorganized points"), from the highest point, whose normal is turned up:
// CGAL's mst_orient_normals. On a closed surface or a scene on the ground
// this gives every normal the outward side. Written over CGAL rather than by
// hand: the Riemannian graph and its tree are CGAL's.
//
// Frames and units: those of the points (local ENU metres, z up).

#include <vector>

#include "scanplan/analysis/targets.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct OrientNormalsResult {
  // Targets whose normal the tree could not reach (another connected piece
  // of the neighbour graph): left as they were.
  int unoriented = 0;
  // Normals the propagation turned round.
  int flipped = 0;
};

// Turns each target's normal to agree with its neighbours' (see the file
// comment), k neighbours per point. Positions, areas and order are kept.
// Fewer than k + 1 targets: nothing to propagate along, all left as they
// were (unoriented = size). Errors: INVALID_ARGUMENT for k < 2.
StatusOr<OrientNormalsResult> OrientNormalsByPropagation(std::vector<SurfaceTarget>& targets,
                                                         int k = 10);

}  // namespace scanplan
