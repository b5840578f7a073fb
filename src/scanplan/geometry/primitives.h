#pragma once

// Small closed meshes for tests, benchmarks and scene building: an
// axis-aligned box, a latitude-longitude sphere, and octahedra around points. Triangles are
// counter-clockwise seen from outside (mesh.h), so normals point outwards.

#include <Eigen/Core>
#include <functional>
#include <span>

#include "scanplan/geometry/mesh.h"

namespace scanplan {

// The box [min, max] as 8 vertices and 12 triangles. Vertex i has x from
// bit 0 of i (0 = min, 1 = max), y from bit 1, z from bit 2; the triangles
// come two per face in the order -z, +z, -y, +y, -x, +x (triangles 2f and
// 2f + 1 are face f). min <= max componentwise is a bug to break (CHECK).
TriangleMesh MakeBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max);

// A closed sphere around `center` with `num_lat` >= 2 latitude bands and
// `num_lon` >= 3 longitude segments: a vertex at each pole, num_lat - 1
// rings of num_lon vertices, 2 * num_lon * (num_lat - 1) triangles.
// `radius(theta, phi)` gives the radius at polar angle theta (0 = north pole,
// +z) and azimuth phi; it is called once per vertex, north pole first, then
// ring by ring (theta increasing), each ring by increasing phi, then the
// south pole, so a seeded random radius is deterministic.
TriangleMesh MakeLatLongSphere(const Eigen::Vector3d& center, int num_lat, int num_lon,
                               const std::function<double(double theta, double phi)>& radius);

// One regular octahedron around each of `centres`, its faces `inradius`
// from its centre (vertices inradius * sqrt 3 out along +-x, +-y, +-z): 6
// vertices and 8 triangles each, octahedron i's first vertex at 6 i. So a
// point at least d from the octahedra is at least d + inradius from every
// centre, and at most d + inradius * sqrt 3. Positions and triangles only.
// inradius must be finite and > 0 (CHECK).
TriangleMesh MakeOctahedra(std::span<const Eigen::Vector3d> centres, double inradius);

// Each octahedron of MakeOctahedra stretched upward by `rise`: its upper
// half raised by rise over its lower half, the gap closed by a vertical
// prism (10 vertices, 16 triangles each: 8 of the ends, 8 of the sides). So
// every point of the segment centre -> centre + rise z keeps its faces at
// least the inradius away. rise = 0 is MakeOctahedra. rise must be finite
// and >= 0 (CHECK).
TriangleMesh MakeRisingOctahedra(std::span<const Eigen::Vector3d> centres, double inradius,
                                 double rise);

}  // namespace scanplan
