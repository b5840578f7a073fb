#include "scanplan/analysis/simplify.h"

#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <fmt/format.h>

#include <array>
#include <map>
#include <utility>
#include <vector>

namespace scanplan {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
namespace pmp = CGAL::Polygon_mesh_processing;
namespace sms = CGAL::Surface_mesh_simplification;

// Six times the signed volume of the triangles' cones from `apex`: positive
// when a closed mesh is oriented outwards (a hint for an open one).
double SignedVolume6(const std::vector<Eigen::Vector3d>& positions,
                     const std::vector<Eigen::Vector3i>& triangles, const Eigen::Vector3d& apex) {
  double volume = 0.0;
  for (const Eigen::Vector3i& t : triangles) {
    volume += (positions[t[0]] - apex).dot((positions[t[1]] - apex).cross(positions[t[2]] - apex));
  }
  return volume;
}

}  // namespace

Status SimplifyOptions::Check() const {
  if (max_triangles < 4) {
    return InvalidArgumentError(
        fmt::format("SimplifyOptions::max_triangles = {} must be >= 4", max_triangles));
  }
  return OkStatus();
}

StatusOr<TriangleMesh> SimplifyMesh(const TriangleMesh& mesh, const SimplifyOptions& options) {
  RETURN_IF_ERROR(options.Check());
  if (mesh.triangles.empty()) {
    return InvalidArgumentError("SimplifyMesh: the mesh has no triangles");
  }
  // Polygon soup, welded at equal positions (std::map: deterministic ids).
  std::vector<Point> points;
  std::vector<std::array<size_t, 3>> polygons;
  std::map<std::array<double, 3>, size_t> ids;
  std::vector<size_t> welded(mesh.positions.size());
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    const Eigen::Vector3d& p = mesh.positions[v];
    const auto [it, inserted] = ids.try_emplace({p.x(), p.y(), p.z()}, points.size());
    if (inserted) points.emplace_back(p.x(), p.y(), p.z());
    welded[v] = it->second;
  }
  polygons.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    polygons.push_back({welded[t[0]], welded[t[1]], welded[t[2]]});
  }
  pmp::repair_polygon_soup(points, polygons);
  pmp::orient_polygon_soup(points, polygons);
  if (polygons.empty()) {
    return InvalidArgumentError("SimplifyMesh: every triangle is degenerate");
  }
  SurfaceMesh surface;
  pmp::polygon_soup_to_polygon_mesh(points, polygons, surface);
  if (surface.number_of_faces() == 0 || !CGAL::is_triangle_mesh(surface)) {
    return InternalError("SimplifyMesh: CGAL could not build a triangle mesh from the triangles");
  }
  if (static_cast<int>(surface.number_of_faces()) > options.max_triangles) {
    // Count_stop_predicate counts edges; a closed triangle mesh has 3/2 edges
    // per face, an open one a little more: stop at 3/2 x max_triangles edges.
    const sms::Count_stop_predicate<SurfaceMesh> stop(static_cast<size_t>(options.max_triangles) *
                                                      3 / 2);
    sms::edge_collapse(surface, stop);
    surface.collect_garbage();
  }

  TriangleMesh out;
  std::vector<int> index(surface.number_of_vertices() + surface.number_of_removed_vertices(), -1);
  for (const SurfaceMesh::Vertex_index v : surface.vertices()) {
    index[v] = static_cast<int>(out.positions.size());
    const Point& p = surface.point(v);
    out.positions.emplace_back(p.x(), p.y(), p.z());
  }
  for (const SurfaceMesh::Face_index f : surface.faces()) {
    Eigen::Vector3i triangle;
    int k = 0;
    for (const SurfaceMesh::Vertex_index v :
         CGAL::vertices_around_face(surface.halfedge(f), surface)) {
      triangle[k++] = index[v];
    }
    out.triangles.push_back(triangle);
  }
  // Soup orientation picks one of the two consistent orientations; keep the
  // input's (by the sign of the enclosed volume about the input's centroid).
  Eigen::Vector3d apex = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : mesh.positions) apex += p;
  apex /= static_cast<double>(mesh.positions.size());
  if (SignedVolume6(mesh.positions, mesh.triangles, apex) *
          SignedVolume6(out.positions, out.triangles, apex) <
      0.0) {
    for (Eigen::Vector3i& t : out.triangles) std::swap(t[1], t[2]);
  }
  return out;
}

}  // namespace scanplan
