#include "scanplan/recon/preview_mesher.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>
#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <boost/property_map/property_map.hpp>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>
#include <utility>

#include "scanplan/geometry/transform.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/util/log.h"
#include "scanplan/util/timer.h"

namespace scanplan {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<uint32_t, Kernel>;
using CellBase =
    CGAL::Triangulation_cell_base_with_info_3<uint32_t, Kernel,
                                              CGAL::Delaunay_triangulation_cell_base_3<Kernel>>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase, CellBase>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;
using VertexHandle = Delaunay::Vertex_handle;
using CellHandle = Delaunay::Cell_handle;

// Boost graph over the cells: a CSR graph (4 facet edges per cell plus the
// terminal links and their reverses), capacities in external vectors.
using Graph =
    boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, boost::no_property,
                                       boost::no_property, uint32_t, uint32_t>;
using GraphEdge = boost::graph_traits<Graph>::edge_descriptor;

Point ToPoint(const Eigen::Vector3d& p) { return Point(p.x(), p.y(), p.z()); }
Eigen::Vector3d ToEigen(const Point& p) { return Eigen::Vector3d(p.x(), p.y(), p.z()); }

Status CheckInput(const PreviewMeshInput& input) {
  const size_t n = input.points_in_world.size();
  if (n < 4) {
    return InvalidArgumentError(fmt::format(
        "PreviewMeshInput::points_in_world has {} points; a 3D Delaunay triangulation needs at "
        "least 4 that are not coplanar (is the sparse model empty?)",
        n));
  }
  if (!input.colors.empty() && input.colors.size() != n) {
    return InvalidArgumentError(fmt::format(
        "PreviewMeshInput::colors has {} entries for {} points; give one per point or none",
        input.colors.size(), n));
  }
  if (input.visibility.size() != n) {
    return InvalidArgumentError(fmt::format(
        "PreviewMeshInput::visibility has {} entries for {} points; give one list (possibly "
        "empty) per point",
        input.visibility.size(), n));
  }
  for (size_t i = 0; i < n; ++i) {
    if (!input.points_in_world[i].allFinite()) {
      return InvalidArgumentError(fmt::format(
          "PreviewMeshInput::points_in_world[{}] has a non-finite coordinate; drop the point", i));
    }
  }
  const size_t num_cameras = input.camera_centers_in_world.size();
  for (size_t c = 0; c < num_cameras; ++c) {
    if (!input.camera_centers_in_world[c].allFinite()) {
      return InvalidArgumentError(fmt::format(
          "PreviewMeshInput::camera_centers_in_world[{}] has a non-finite coordinate", c));
    }
  }
  for (size_t i = 0; i < n; ++i) {
    for (uint32_t camera : input.visibility[i]) {
      if (camera >= num_cameras) {
        return InvalidArgumentError(fmt::format(
            "PreviewMeshInput::visibility[{}] names camera {}, but there are only {} camera "
            "centres; indices are into camera_centers_in_world",
            i, camera, num_cameras));
      }
    }
  }
  // All coplanar? Exact predicates: find a non-degenerate tetrahedron.
  const std::vector<Eigen::Vector3d>& p = input.points_in_world;
  size_t i1 = 1;
  while (i1 < n && p[i1] == p[0]) ++i1;
  size_t i2 = i1 + 1;
  while (i2 < n && CGAL::collinear(ToPoint(p[0]), ToPoint(p[i1]), ToPoint(p[i2]))) ++i2;
  size_t i3 = i2 + 1;
  while (i3 < n && CGAL::orientation(ToPoint(p[0]), ToPoint(p[i1]), ToPoint(p[i2]),
                                     ToPoint(p[i3])) == CGAL::COPLANAR) {
    ++i3;
  }
  if (i3 >= n) {
    return InvalidArgumentError(fmt::format(
        "PreviewMeshInput::points_in_world: all {} points are {}; a 3D Delaunay triangulation "
        "needs points spanning a volume",
        n, i2 >= n ? "collinear (or equal)" : "coplanar"));
  }
  return OkStatus();
}

// Sink link of every infinite cell: outside the convex hull of the points
// and cameras is occupied, for good (no ray can cross it; see the header).
constexpr double kOutsideCapacity = 1e9;

// Union-find with path halving; the smaller index becomes the root.
int FindRoot(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

Status PreviewMeshOptions::Check() const {
  if (!(visibility_weight > 0.0) || !std::isfinite(visibility_weight)) {
    return InvalidArgumentError(fmt::format(
        "PreviewMeshOptions::visibility_weight = {} must be finite and > 0", visibility_weight));
  }
  if (!(smoothness_weight >= 0.0) || !std::isfinite(smoothness_weight)) {
    return InvalidArgumentError(fmt::format(
        "PreviewMeshOptions::smoothness_weight = {} must be finite and >= 0", smoothness_weight));
  }
  if (!(unseen_weight >= 0.0) || !std::isfinite(unseen_weight)) {
    return InvalidArgumentError(fmt::format(
        "PreviewMeshOptions::unseen_weight = {} must be finite and >= 0", unseen_weight));
  }
  if (!(sink_distance_factor > 0.0 && sink_distance_factor <= 10.0)) {
    return InvalidArgumentError(fmt::format(
        "PreviewMeshOptions::sink_distance_factor = {} must be in (0, 10] (a multiple of the "
        "nearest-neighbour spacing)",
        sink_distance_factor));
  }
  if (min_component_triangles < 0) {
    return InvalidArgumentError(fmt::format(
        "PreviewMeshOptions::min_component_triangles = {} must be >= 0", min_component_triangles));
  }
  return OkStatus();
}

PreviewMeshInput PreviewMeshInputFromModel(const ColmapModel& model, int min_track_length,
                                           double max_reprojection_error_px) {
  PreviewMeshInput input;
  input.camera_centers_in_world.reserve(model.images.size());
  for (const auto& [image_id, image] : model.images) {
    input.camera_centers_in_world.push_back(CameraCenter(image.cam_from_world));
  }
  for (const auto& [point_id, point] : model.points3d) {
    std::vector<uint32_t> cameras;
    bool complete = true;
    for (const ColmapTrackElement& element : point.track) {
      const size_t index = model.images.IndexOf(element.image_id);
      if (index == ColmapImages::kNotFound) {
        complete = false;
        break;
      }
      cameras.push_back(static_cast<uint32_t>(index));
    }
    std::sort(cameras.begin(), cameras.end());
    cameras.erase(std::unique(cameras.begin(), cameras.end()), cameras.end());
    if (!complete || static_cast<int>(cameras.size()) < min_track_length ||
        point.error > max_reprojection_error_px) {
      continue;
    }
    input.points_in_world.push_back(point.xyz);
    input.colors.push_back(point.rgb);
    input.visibility.push_back(std::move(cameras));
  }
  return input;
}

StatusOr<PreviewMeshResult> BuildPreviewMesh(const PreviewMeshInput& input,
                                             const PreviewMeshOptions& options,
                                             const ProgressCallback& progress) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(CheckInput(input));
  const uint32_t num_points = static_cast<uint32_t>(input.points_in_world.size());
  const uint32_t num_cameras = static_cast<uint32_t>(input.camera_centers_in_world.size());
  auto position_of = [&](uint32_t info) -> const Eigen::Vector3d& {
    return info < num_points ? input.points_in_world[info]
                             : input.camera_centers_in_world[info - num_points];
  };
  PreviewMeshResult result;
  try {
    // ---- 1. Delaunay of points and cameras (info = point index, or
    // num_points + camera index). The range insertion sorts spatially
    // (Hilbert order after a shuffle with a fixed seed): deterministic.
    Timer timer;
    ProgressTracker delaunay_progress(progress, "delaunay", 1);
    std::vector<std::pair<Point, uint32_t>> sites;
    sites.reserve(num_points + num_cameras);
    for (uint32_t i = 0; i < num_points + num_cameras; ++i) {
      sites.emplace_back(ToPoint(position_of(i)), i);
    }
    Delaunay dt;
    dt.insert(sites.begin(), sites.end());
    if (dt.dimension() < 3) {
      return InvalidArgumentError(
          "PreviewMeshInput: the points and cameras span no volume; need non-coplanar points");
    }
    // Vertex of each site; duplicates of an earlier site share its vertex.
    std::vector<VertexHandle> vertex_of(num_points + num_cameras);
    for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
      vertex_of[v->info()] = v;
    }
    for (uint32_t i = 0; i < num_points + num_cameras; ++i) {
      if (vertex_of[i] != VertexHandle()) continue;
      Delaunay::Locate_type type;
      int li = 0, lj = 0;
      const CellHandle cell = dt.locate(sites[i].first, type, li, lj);
      if (type == Delaunay::VERTEX) vertex_of[i] = cell->vertex(li);
    }
    auto is_point_vertex = [&](VertexHandle v) {
      return !dt.is_infinite(v) && v->info() < num_points;
    };
    for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
      if (v->info() < num_points) ++result.num_points;
    }
    std::vector<CellHandle> cells;
    cells.reserve(dt.number_of_cells());
    for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c) {
      c->info() = static_cast<uint32_t>(cells.size());
      cells.push_back(c);
    }
    const size_t num_cells = cells.size();
    result.num_tetrahedra = static_cast<int>(dt.number_of_finite_cells());
    // Nearest Delaunay neighbour point of each point (the local spacing).
    std::vector<double> spacing(num_points, std::numeric_limits<double>::infinity());
    for (auto e = dt.finite_edges_begin(); e != dt.finite_edges_end(); ++e) {
      const VertexHandle a = e->first->vertex(e->second);
      const VertexHandle b = e->first->vertex(e->third);
      if (!is_point_vertex(a) || !is_point_vertex(b)) continue;
      const double d = std::sqrt(CGAL::squared_distance(a->point(), b->point()));
      spacing[a->info()] = std::min(spacing[a->info()], d);
      spacing[b->info()] = std::min(spacing[b->info()], d);
    }
    result.seconds_delaunay = timer.ElapsedSeconds();
    if (!delaunay_progress.Advance()) return CancelledError("preview mesh cancelled (delaunay)");

    // ---- 2. Rays. Counts per directed facet (cell * 4 + facet index: flow
    // from the cell to that neighbour), per source and sink link.
    timer.Restart();
    std::vector<std::pair<uint32_t, uint32_t>> rays;  // (point, camera)
    for (uint32_t i = 0; i < num_points; ++i) {
      std::vector<uint32_t> cameras = input.visibility[i];
      std::sort(cameras.begin(), cameras.end());
      cameras.erase(std::unique(cameras.begin(), cameras.end()), cameras.end());
      for (uint32_t c : cameras) {
        if (vertex_of[i] == VertexHandle() || vertex_of[i] == vertex_of[num_points + c]) continue;
        rays.emplace_back(i, c);
      }
    }
    result.num_rays = static_cast<int>(rays.size());
    std::vector<std::atomic<uint32_t>> facet_count(num_cells * 4);
    std::vector<std::atomic<uint32_t>> source_count(num_cells), sink_count(num_cells);
    for (auto& count : facet_count) count.store(0, std::memory_order_relaxed);
    for (auto& count : source_count) count.store(0, std::memory_order_relaxed);
    for (auto& count : sink_count) count.store(0, std::memory_order_relaxed);
    // Cells some ray passed through: only these can be known free.
    std::vector<std::atomic<uint8_t>> crossed(num_cells);
    for (auto& flag : crossed) flag.store(0, std::memory_order_relaxed);
    ProgressTracker ray_progress(progress, "visibility rays", rays.size());
    std::atomic<bool> failed{false};
    std::string failure;
    const int64_t num_rays = static_cast<int64_t>(rays.size());
    constexpr int64_t kChunk = 1024;
#pragma omp parallel for schedule(dynamic, 1)
    for (int64_t chunk = 0; chunk < (num_rays + kChunk - 1) / kChunk; ++chunk) {
      if (failed.load() || ray_progress.cancelled()) continue;
      const int64_t end = std::min(num_rays, (chunk + 1) * kChunk);
      try {
        for (int64_t r = chunk * kChunk; r < end; ++r) {
          const auto [point, camera] = rays[r];
          const VertexHandle vp = vertex_of[point];
          const VertexHandle vc = vertex_of[num_points + camera];
          // Walk from the point to the camera: starting at the point's
          // vertex only visits its star (a camera vertex may have thousands
          // of incident cells), and the walk stops at the first cell
          // incident to the camera.
          CellHandle first, previous;
          auto it = dt.segment_traverser_cells_begin(vp, vc);
          const auto end_it = dt.segment_traverser_cells_end();
          for (; it != end_it; ++it) {
            const CellHandle current = it;
            crossed[current->info()].store(1, std::memory_order_relaxed);
            if (previous == CellHandle()) {
              first = current;
            } else {
              // The ray (camera -> point) goes from `current` into `previous`.
              int facet = 0;
              if (current->has_neighbor(previous, facet)) {
                facet_count[current->info() * 4 + facet].fetch_add(1, std::memory_order_relaxed);
              }
            }
            previous = current;
          }
          if (previous == CellHandle()) continue;
          source_count[previous->info()].fetch_add(1, std::memory_order_relaxed);
          const Eigen::Vector3d& p = input.points_in_world[point];
          const Eigen::Vector3d direction =
              (p - input.camera_centers_in_world[camera]).normalized();
          const uint32_t site = vp->info();
          double sigma =
              options.sink_distance_factor * (site < num_points ? spacing[site] : spacing[point]);
          if (!std::isfinite(sigma)) {
            sigma = 1e-3 * (p - input.camera_centers_in_world[camera]).norm();
          }
          Delaunay::Locate_type type;
          int li = 0, lj = 0;
          const CellHandle sink = dt.locate(ToPoint(p + sigma * direction), type, li, lj, first);
          sink_count[sink->info()].fetch_add(1, std::memory_order_relaxed);
        }
      } catch (const std::exception& e) {
#pragma omp critical(scanplan_preview_mesh_failure)
        {
          if (!failed.exchange(true)) failure = e.what();
        }
      }
      ray_progress.Advance(static_cast<size_t>(end - chunk * kChunk));
    }
    if (failed.load()) return InternalError("preview mesh: CGAL failed walking a ray: " + failure);
    if (ray_progress.cancelled()) return CancelledError("preview mesh cancelled (visibility rays)");
    result.seconds_rays = timer.ElapsedSeconds();

    // ---- 3. Min cut. Nodes: cells, then source, then sink. Out-edges of a
    // cell: its 4 facets (edge 4k + i of the cell's block = facet i), then
    // the sink link (when it has one), then the reverse of its source link.
    timer.Restart();
    ProgressTracker cut_progress(progress, "min cut", 1);
    const uint32_t source = static_cast<uint32_t>(num_cells);
    const uint32_t sink = source + 1;
    const double w = options.visibility_weight;
    std::vector<double> source_capacity(num_cells), sink_capacity(num_cells);
    for (size_t c = 0; c < num_cells; ++c) {
      source_capacity[c] = w * source_count[c].load(std::memory_order_relaxed);
      sink_capacity[c] = w * sink_count[c].load(std::memory_order_relaxed);
      if (dt.is_infinite(cells[c])) {
        sink_capacity[c] += kOutsideCapacity;
      } else if (crossed[c].load(std::memory_order_relaxed) == 0) {
        sink_capacity[c] += options.unseen_weight;
      }
    }
    // Smoothness per facet: smoothness_weight * area / the mean squared
    // nearest-neighbour spacing of its point vertices, so a typical surface
    // triangle costs ~0.4 smoothness_weight in dense and sparse regions
    // alike. Facets with a camera or the infinite vertex can never be
    // surface triangles and get none (smoothing there would only drag the
    // free cells by the cameras towards the occupied outside). Area weighting is what keeps the
    // inside of a closed object occupied: facets inside span the object and are large against the
    // spacing, surface facets small, so the cut follows the surface.
    auto FacetAreaRatio = [&](const CellHandle& cell, int i) {
      const VertexHandle v[3] = {cell->vertex((i + 1) & 3), cell->vertex((i + 2) & 3),
                                 cell->vertex((i + 3) & 3)};
      double squared_spacing = 0.0;
      int num_spaced = 0;
      for (const VertexHandle& vertex : v) {
        if (!is_point_vertex(vertex)) return 0.0;
        if (std::isfinite(spacing[vertex->info()])) {
          squared_spacing += spacing[vertex->info()] * spacing[vertex->info()];
          ++num_spaced;
        }
      }
      if (num_spaced == 0 || squared_spacing <= 0.0) return 1.0;
      const Eigen::Vector3d a = ToEigen(v[0]->point());
      return 0.5 * (ToEigen(v[1]->point()) - a).cross(ToEigen(v[2]->point()) - a).norm() /
             (squared_spacing / num_spaced);
    };
    std::vector<uint32_t> first_edge(num_cells + 3, 0);  // CSR offsets per node
    for (size_t c = 0; c < num_cells; ++c) {
      first_edge[c + 1] = 4 + (sink_capacity[c] > 0 ? 1 : 0) + (source_capacity[c] > 0 ? 1 : 0);
    }
    size_t num_source_links = 0, num_sink_links = 0;
    for (size_t c = 0; c < num_cells; ++c) {
      num_source_links += source_capacity[c] > 0;
      num_sink_links += sink_capacity[c] > 0;
    }
    first_edge[source + 1] = static_cast<uint32_t>(num_source_links);
    first_edge[sink + 1] = static_cast<uint32_t>(num_sink_links);
    for (size_t node = 0; node < num_cells + 2; ++node) first_edge[node + 1] += first_edge[node];
    const size_t num_edges = first_edge[num_cells + 2];
    std::vector<std::pair<uint32_t, uint32_t>> edge_list(num_edges);
    std::vector<double> capacity(num_edges, 0.0);
    std::vector<uint32_t> reverse_index(num_edges);
    uint32_t next_source_edge = first_edge[source], next_sink_edge = first_edge[sink];
    for (size_t c = 0; c < num_cells; ++c) {
      const CellHandle cell = cells[c];
      uint32_t e = first_edge[c];
      for (int i = 0; i < 4; ++i, ++e) {
        const CellHandle neighbor = cell->neighbor(i);
        const uint32_t n = neighbor->info();
        edge_list[e] = {static_cast<uint32_t>(c), n};
        capacity[e] = w * facet_count[c * 4 + i].load(std::memory_order_relaxed) +
                      options.smoothness_weight * FacetAreaRatio(cell, i);
        reverse_index[e] = first_edge[n] + static_cast<uint32_t>(neighbor->index(cell));
      }
      if (sink_capacity[c] > 0) {
        edge_list[e] = {static_cast<uint32_t>(c), sink};
        capacity[e] = sink_capacity[c];
        edge_list[next_sink_edge] = {sink, static_cast<uint32_t>(c)};
        reverse_index[e] = next_sink_edge;
        reverse_index[next_sink_edge++] = e;
        ++e;
      }
      if (source_capacity[c] > 0) {
        edge_list[e] = {static_cast<uint32_t>(c), source};
        edge_list[next_source_edge] = {source, static_cast<uint32_t>(c)};
        capacity[next_source_edge] = source_capacity[c];
        reverse_index[e] = next_source_edge;
        reverse_index[next_source_edge++] = e;
        ++e;
      }
    }
    std::vector<std::atomic<uint32_t>>().swap(facet_count);
    const Graph graph(boost::edges_are_sorted, edge_list.begin(), edge_list.end(), num_cells + 2);
    edge_list = {};
    std::vector<GraphEdge> edge_of(num_edges);
    for (uint32_t node = 0; node < num_cells + 2; ++node) {
      for (uint32_t e = first_edge[node]; e < first_edge[node + 1]; ++e) {
        edge_of[e] = GraphEdge(node, e);
      }
    }
    std::vector<GraphEdge> reverse_edge(num_edges);
    for (size_t e = 0; e < num_edges; ++e) reverse_edge[e] = edge_of[reverse_index[e]];
    reverse_index = {};
    edge_of = {};
    std::vector<double> residual(num_edges, 0.0);
    std::vector<boost::default_color_type> color(num_cells + 2);
    std::vector<GraphEdge> predecessor(num_cells + 2);
    std::vector<int64_t> distance(num_cells + 2, 0);
    const auto edge_index = boost::get(boost::edge_index, graph);
    const auto vertex_index = boost::get(boost::vertex_index, graph);
    boost::boykov_kolmogorov_max_flow(
        graph, boost::make_iterator_property_map(capacity.begin(), edge_index),
        boost::make_iterator_property_map(residual.begin(), edge_index),
        boost::make_iterator_property_map(reverse_edge.begin(), edge_index),
        boost::make_iterator_property_map(predecessor.begin(), vertex_index),
        boost::make_iterator_property_map(color.begin(), vertex_index),
        boost::make_iterator_property_map(distance.begin(), vertex_index), vertex_index, source,
        sink);
    std::vector<uint8_t> free(num_cells);
    for (size_t c = 0; c < num_cells; ++c) {
      free[c] = color[c] == boost::color_traits<boost::default_color_type>::black();
    }
    result.seconds_cut = timer.ElapsedSeconds();
    if (!cut_progress.Advance()) return CancelledError("preview mesh cancelled (min cut)");

    // ---- 4. Surface: facets from a free cell into an occupied one.
    ProgressTracker surface_progress(progress, "surface", 1);
    std::vector<Eigen::Vector3i> triangles;  // point indices
    for (size_t c = 0; c < num_cells; ++c) {
      if (!free[c]) continue;
      const CellHandle cell = cells[c];
      for (int i = 0; i < 4; ++i) {
        const CellHandle other = cell->neighbor(i);
        if (free[other->info()]) continue;
        VertexHandle v[3];
        bool usable = true;
        for (int k = 0; k < 3; ++k) {
          v[k] = cell->vertex((i + 1 + k) & 3);
          usable = usable && is_point_vertex(v[k]);
        }
        if (!usable) continue;
        if (options.drop_degenerate_triangles &&
            CGAL::collinear(v[0]->point(), v[1]->point(), v[2]->point())) {
          continue;
        }
        // Orient the normal into the free cell (exact predicate).
        bool flip = false;
        if (!dt.is_infinite(cell)) {
          flip = CGAL::orientation(v[0]->point(), v[1]->point(), v[2]->point(),
                                   cell->vertex(i)->point()) != CGAL::POSITIVE;
        } else {
          flip = CGAL::orientation(v[0]->point(), v[1]->point(), v[2]->point(),
                                   other->vertex(other->index(cell))->point()) != CGAL::NEGATIVE;
        }
        if (flip) std::swap(v[1], v[2]);
        triangles.emplace_back(static_cast<int>(v[0]->info()), static_cast<int>(v[1]->info()),
                               static_cast<int>(v[2]->info()));
      }
    }
    if (options.min_component_triangles > 1 && !triangles.empty()) {
      // Edge-connected components: sort (edge, triangle) and join runs.
      std::vector<std::pair<uint64_t, int>> edges;
      edges.reserve(triangles.size() * 3);
      for (size_t t = 0; t < triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
          const uint64_t a = static_cast<uint32_t>(triangles[t][k]);
          const uint64_t b = static_cast<uint32_t>(triangles[t][(k + 1) % 3]);
          edges.emplace_back((std::min(a, b) << 32) | std::max(a, b), static_cast<int>(t));
        }
      }
      std::sort(edges.begin(), edges.end());
      std::vector<int> parent(triangles.size());
      std::iota(parent.begin(), parent.end(), 0);
      for (size_t e = 1; e < edges.size(); ++e) {
        if (edges[e].first != edges[e - 1].first) continue;
        const int a = FindRoot(parent, edges[e].second);
        const int b = FindRoot(parent, edges[e - 1].second);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
      std::vector<int> component_size(triangles.size(), 0);
      for (size_t t = 0; t < triangles.size(); ++t) ++component_size[FindRoot(parent, t)];
      std::vector<Eigen::Vector3i> kept;
      for (size_t t = 0; t < triangles.size(); ++t) {
        if (component_size[FindRoot(parent, t)] >= options.min_component_triangles) {
          kept.push_back(triangles[t]);
        }
      }
      triangles = std::move(kept);
    }
    // Compact the vertices: the points used, in input order.
    std::vector<int> new_index(num_points, -1);
    for (const Eigen::Vector3i& t : triangles) {
      for (int k = 0; k < 3; ++k) new_index[t[k]] = 0;
    }
    for (uint32_t i = 0; i < num_points; ++i) {
      if (new_index[i] < 0) continue;
      new_index[i] = static_cast<int>(result.mesh.positions.size());
      result.mesh.positions.push_back(input.points_in_world[i]);
      result.mesh_vertex_point_indices.push_back(static_cast<int>(i));
      if (!input.colors.empty()) {
        const std::array<uint8_t, 3>& rgb = input.colors[i];
        result.mesh.colors.emplace_back(rgb[0] / 255.0f, rgb[1] / 255.0f, rgb[2] / 255.0f);
      }
    }
    result.mesh.triangles.reserve(triangles.size());
    for (const Eigen::Vector3i& t : triangles) {
      result.mesh.triangles.emplace_back(new_index[t[0]], new_index[t[1]], new_index[t[2]]);
    }

    // ---- 5. Free space: the free finite cells, vertices compacted in site
    // order.
    std::vector<int> free_vertex_index(num_points + num_cameras, -1);
    std::vector<std::array<int, 4>> tetrahedra;
    double hull_volume6 = 0.0;
    for (size_t c = 0; c < num_cells; ++c) {
      const CellHandle cell = cells[c];
      if (dt.is_infinite(cell)) continue;
      const Eigen::Vector3d a = ToEigen(cell->vertex(0)->point());
      hull_volume6 += std::abs((ToEigen(cell->vertex(1)->point()) - a)
                                   .dot((ToEigen(cell->vertex(2)->point()) - a)
                                            .cross(ToEigen(cell->vertex(3)->point()) - a)));
      if (!free[c] || crossed[c].load(std::memory_order_relaxed) == 0) continue;
      std::array<int, 4> tet;
      for (int k = 0; k < 4; ++k) {
        tet[k] = static_cast<int>(cell->vertex(k)->info());
        free_vertex_index[tet[k]] = 0;
      }
      tetrahedra.push_back(tet);
    }
    result.hull_volume_m3 = hull_volume6 / 6.0;
    std::vector<Eigen::Vector3d> free_vertices;
    for (uint32_t i = 0; i < num_points + num_cameras; ++i) {
      if (free_vertex_index[i] < 0) continue;
      free_vertex_index[i] = static_cast<int>(free_vertices.size());
      free_vertices.push_back(position_of(i));
    }
    for (std::array<int, 4>& tet : tetrahedra) {
      for (int& index : tet) index = free_vertex_index[index];
    }
    result.num_free_tetrahedra = static_cast<int>(tetrahedra.size());
    ASSIGN_OR_RETURN(result.free_space,
                     FreeSpace::FromTetrahedra(std::move(free_vertices), std::move(tetrahedra)));
    if (!surface_progress.Advance()) return CancelledError("preview mesh cancelled (surface)");
  } catch (const std::exception& e) {
    return InternalError(std::string("preview mesh: CGAL failed: ") + e.what());
  }
  if (result.mesh.triangles.empty()) {
    LogWarning(
        "preview mesh: empty surface ({} points, {} rays, {} of {} tetrahedra free); are the "
        "visibility lists empty or the cameras inside the object?",
        result.num_points, result.num_rays, result.num_free_tetrahedra, result.num_tetrahedra);
  }
  return result;
}

}  // namespace scanplan
