#pragma once

// Mesh simplification by edge collapse: a fine model made coarse, as a
// preview mesh from a sparse reconstruction is, to plan on (the head scan's
// "coarsened" case) or to make a large model cheap to plan against.
//
// CGAL's Surface_mesh_simplification (Lindstrom-Turk cost and placement,
// Lindstrom & Turk 1998, "Fast and memory efficient polygonal
// simplification"), run on the mesh welded at equal positions. Not written
// by hand: CGAL's keeps the mesh a valid 2-manifold and handles borders.

#include "scanplan/geometry/mesh.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct SimplifyOptions {
  // Stop when at most this many triangles are left. >= 4.
  int max_triangles = 2000;

  // OK, or INVALID_ARGUMENT naming "SimplifyOptions::field = value".
  Status Check() const;
};

// The simplified mesh: positions and triangles only (no normals, uvs,
// colours or materials; the collapse moves vertices, so the old attributes
// no longer apply). Vertices at equal positions are welded first (seams of
// UV charts), degenerate and repeated triangles dropped; a mesh that is not
// a valid polygon mesh after that (non-manifold edges CGAL cannot orient) is
// repaired by CGAL's polygon-soup orientation, which may duplicate vertices.
// A mesh with no more than max_triangles triangles is returned welded but
// otherwise unchanged. Deterministic. Errors: INVALID_ARGUMENT for invalid
// options or a mesh without triangles; INTERNAL when CGAL cannot build a
// polygon mesh from the triangles.
StatusOr<TriangleMesh> SimplifyMesh(const TriangleMesh& mesh, const SimplifyOptions& options);

}  // namespace scanplan
