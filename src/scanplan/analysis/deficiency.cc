#include "scanplan/analysis/deficiency.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <unordered_map>
#include <utility>

#include "scanplan/geometry/point_kd_tree.h"
#include "scanplan/util/check.h"
#include "scanplan/util/log.h"

namespace scanplan {
namespace {

// 4^13 = 2^26: the most triangles subdivision may produce.
constexpr int kMaxSubdivisionLevels = 13;
constexpr int64_t kMaxOutputTriangles = int64_t{1} << 26;

// What the first pass decides about one input triangle.
struct TriangleInfo {
  bool degenerate = false;
  bool flagged = false;
  int levels = 0;  // 1 -> 4 splits to apply when flagged
};

// A camera with its pose normalised and its centre precomputed.
struct PreparedCamera {
  const Camera* camera = nullptr;
  Rigid3d cam_from_world;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
};

// Appends edge midpoints to a mesh, once per undirected edge, interpolating
// the per-vertex attributes the mesh has.
class MidpointCache {
 public:
  explicit MidpointCache(TriangleMesh& mesh) : mesh_(mesh) {}

  int Get(int a, int b) {
    const auto low = static_cast<uint32_t>(std::min(a, b));
    const auto high = static_cast<uint32_t>(std::max(a, b));
    const uint64_t key = (static_cast<uint64_t>(low) << 32) | high;
    const auto [it, inserted] =
        midpoints_.try_emplace(key, static_cast<int>(mesh_.positions.size()));
    if (!inserted) return it->second;
    // Values are computed before push_back, which may reallocate.
    const Eigen::Vector3d position = 0.5 * (mesh_.positions[a] + mesh_.positions[b]);
    mesh_.positions.push_back(position);
    if (mesh_.has_normals()) {
      const Eigen::Vector3f sum = mesh_.normals[a] + mesh_.normals[b];
      const Eigen::Vector3f normal = sum.norm() > 1e-12f ? sum.normalized() : mesh_.normals[a];
      mesh_.normals.push_back(normal);
    }
    if (mesh_.has_uvs()) {
      const Eigen::Vector2f uv = 0.5f * (mesh_.uvs[a] + mesh_.uvs[b]);
      mesh_.uvs.push_back(uv);
    }
    if (mesh_.has_colors()) {
      const Eigen::Vector3f color = 0.5f * (mesh_.colors[a] + mesh_.colors[b]);
      mesh_.colors.push_back(color);
    }
    return it->second;
  }

 private:
  TriangleMesh& mesh_;
  std::unordered_map<uint64_t, int> midpoints_;
};

// Splits `triangle` `levels` times (1 -> 4 at the edge midpoints):
//
//          v2                  corner triangles keep the vertex order
//         /  \                 (counter-clockwise stays counter-clockwise);
//      m20 -- m12              the centre one (m01, m12, m20) is the
//      /  \  /  \              parent rotated by 180 degrees, same
//    v0 -- m01 -- v1           orientation.
//
// Every child is the parent scaled by 1/2, so all children of one level
// have the same edge lengths and one level count serves the whole tree.
std::vector<Eigen::Vector3i> Subdivide(const Eigen::Vector3i& triangle, int levels,
                                       MidpointCache& cache) {
  std::vector<Eigen::Vector3i> current = {triangle};
  for (int level = 0; level < levels; ++level) {
    std::vector<Eigen::Vector3i> next;
    next.reserve(current.size() * 4);
    for (const Eigen::Vector3i& t : current) {
      const int m01 = cache.Get(t[0], t[1]);
      const int m12 = cache.Get(t[1], t[2]);
      const int m20 = cache.Get(t[2], t[0]);
      next.emplace_back(t[0], m01, m20);
      next.emplace_back(m01, t[1], m12);
      next.emplace_back(m20, m12, t[2]);
      next.emplace_back(m01, m12, m20);
    }
    current = std::move(next);
  }
  return current;
}

// The non-degenerate triangles of `mesh` with only the vertices they use,
// so a RayCaster can be built even when unused vertices are not finite.
TriangleMesh OccluderMesh(const TriangleMesh& mesh, const std::vector<TriangleInfo>& info) {
  TriangleMesh out;
  std::vector<int> remap(mesh.positions.size(), -1);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (info[t].degenerate) continue;
    Eigen::Vector3i tri;
    for (int k = 0; k < 3; ++k) {
      int& index = remap[mesh.triangles[t][k]];
      if (index < 0) {
        index = static_cast<int>(out.positions.size());
        out.positions.push_back(mesh.positions[mesh.triangles[t][k]]);
      }
      tri[k] = index;
    }
    out.triangles.push_back(tri);
  }
  return out;
}

// The cameras near a point: a KD-tree over the centres, queried within the
// largest distance at which any camera still reaches the GSD limit.
class CameraIndex {
 public:
  CameraIndex(std::span<const PreparedCamera> cameras, double max_gsd_m_per_px)
      : cameras_(cameras), cloud_{.points = &centres_} {
    double radius = 0.0;
    for (const PreparedCamera& view : cameras) {
      centres_.push_back(view.center);
      radius = std::max(radius, view.camera->DistanceForGsd(max_gsd_m_per_px));
    }
    // nanoflann's radius is squared and exclusive: widen it a little.
    radius2_ = radius * radius * (1.0 + 1e-6) + 1e-9;
    tree_ = std::make_unique<PointKdTree>(
        3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(kPointKdTreeLeafSize));
  }

  // Indices of the cameras within the radius of `point`, ascending (so the
  // callers' results do not depend on the tree's order).
  void Near(const Eigen::Vector3d& point, std::vector<std::pair<uint32_t, double>>& scratch,
            std::vector<uint32_t>& out) const {
    scratch.clear();
    tree_->radiusSearch(point.data(), radius2_, scratch, nanoflann::SearchParams(32, 0.0f, false));
    out.clear();
    for (const auto& item : scratch) out.push_back(item.first);
    std::sort(out.begin(), out.end());
  }

  const PreparedCamera& operator[](uint32_t i) const { return cameras_[i]; }

 private:
  std::span<const PreparedCamera> cameras_;
  std::vector<Eigen::Vector3d> centres_;
  Vector3dCloud cloud_;
  double radius2_ = 0.0;
  std::unique_ptr<PointKdTree> tree_;
};

// Scratch space of one thread.
struct ViewScratch {
  std::vector<std::pair<uint32_t, double>> found;
  std::vector<uint32_t> near;
  std::vector<Eigen::Vector3d> directions;
};

// The unit directions from `centroid` to the existing images that see a
// (sub-)triangle well with pixels of at most `max_gsd_m_per_px` (see
// FindDeficientSurface), in camera order, into scratch.directions.
void GoodViewDirections(const Eigen::Vector3d& centroid, const Eigen::Vector3d& unit_normal,
                        const CameraIndex& cameras, double max_gsd_m_per_px,
                        double cos_max_incidence, const RayCaster& occluders,
                        ViewScratch& scratch) {
  const Eigen::Vector3d origin = centroid + occluders.surface_epsilon_m() * unit_normal;
  cameras.Near(centroid, scratch.found, scratch.near);
  scratch.directions.clear();
  for (const uint32_t index : scratch.near) {
    const PreparedCamera& view = cameras[index];
    const Eigen::Vector3d to_camera = view.center - centroid;
    const double distance = to_camera.norm();
    if (!(distance > 0.0)) continue;
    // Incidence: cos(angle) = n . (C - c) / |C - c|; also rejects the back side.
    if (unit_normal.dot(to_camera) < cos_max_incidence * distance) continue;
    // Resolution (tolerance for rounding at exactly the limit).
    if (view.camera->GsdAtDistance(distance) > max_gsd_m_per_px * (1.0 + 1e-9)) continue;
    // In the image.
    const Eigen::Vector3d in_cam = view.cam_from_world * centroid;
    if (!(in_cam.z() > 0.0)) continue;
    if (!view.camera->InImage(view.camera->ImgFromCam(in_cam))) continue;
    // Line of sight, last: the only test that touches the BVH.
    if (!occluders.SegmentClear(origin, view.center)) continue;
    scratch.directions.push_back(to_camera / distance);
  }
}

// Whether some pair of unit directions is at least the angle whose cosine
// is given apart.
bool HasWidePair(const std::vector<Eigen::Vector3d>& directions, double cos_min_angle) {
  for (size_t a = 0; a < directions.size(); ++a) {
    for (size_t b = a + 1; b < directions.size(); ++b) {
      if (directions[a].dot(directions[b]) <= cos_min_angle) return true;
    }
  }
  return false;
}

}  // namespace

std::string_view SurfaceClassName(SurfaceClass c) {
  switch (c) {
    case SurfaceClass::kDetailed:
      return "detailed";
    case SurfaceClass::kDeficient:
      return "deficient";
    case SurfaceClass::kTextureless:
      return "textureless";
  }
  return "unknown";
}

Status DeficiencyOptions::Check() const {
  if (!std::isfinite(max_edge_length_m) || !(max_edge_length_m > 0.0)) {
    return InvalidArgumentError(
        fmt::format("DeficiencyOptions::max_edge_length_m = {} must be finite and > 0 (metres)",
                    max_edge_length_m));
  }
  if (!std::isfinite(max_subdivided_edge_m) || !(max_subdivided_edge_m > 0.0)) {
    return InvalidArgumentError(
        fmt::format("DeficiencyOptions::max_subdivided_edge_m = {} must be finite and > 0 (metres)",
                    max_subdivided_edge_m));
  }
  if (!std::isfinite(target_gsd_m_per_px) || !(target_gsd_m_per_px > 0.0)) {
    return InvalidArgumentError(fmt::format(
        "DeficiencyOptions::target_gsd_m_per_px = {} must be finite and > 0 (metres per pixel)",
        target_gsd_m_per_px));
  }
  if (!(max_incidence_deg > 0.0 && max_incidence_deg < 90.0)) {
    return InvalidArgumentError(fmt::format(
        "DeficiencyOptions::max_incidence_deg = {} must be in (0, 90) degrees", max_incidence_deg));
  }
  if (min_good_views < 1) {
    return InvalidArgumentError(
        fmt::format("DeficiencyOptions::min_good_views = {} must be >= 1", min_good_views));
  }
  if (!std::isfinite(covered_gsd_tolerance) || !(covered_gsd_tolerance >= 1.0)) {
    return InvalidArgumentError(
        fmt::format("DeficiencyOptions::covered_gsd_tolerance = {} must be finite and >= 1",
                    covered_gsd_tolerance));
  }
  if (!(min_triangulation_angle_deg >= 0.0 && min_triangulation_angle_deg <= 90.0)) {
    return InvalidArgumentError(fmt::format(
        "DeficiencyOptions::min_triangulation_angle_deg = {} must be in [0, 90] degrees",
        min_triangulation_angle_deg));
  }
  return OkStatus();
}

StatusOr<DeficiencyResult> FindDeficientSurface(const TriangleMesh& mesh,
                                                std::span<const ObservingCamera> cameras,
                                                const DeficiencyOptions& options,
                                                const RayCaster* occluders) {
  RETURN_IF_ERROR(options.Check().WithContext("FindDeficientSurface"));
  if (mesh.triangles.empty()) {
    return InvalidArgumentError(
        "FindDeficientSurface: the mesh has no triangles; hint: a point cloud needs "
        "TargetsFromPointCloud");
  }
  const auto num_vertices = static_cast<int64_t>(mesh.positions.size());

  // 1. Cameras: valid intrinsics, finite pose; rotation normalised.
  std::vector<PreparedCamera> prepared;
  prepared.reserve(cameras.size());
  for (size_t i = 0; i < cameras.size(); ++i) {
    const ObservingCamera& view = cameras[i];
    if (Status status = view.camera.Validate(); !status.ok()) {
      return InvalidArgumentError(fmt::format(
          "FindDeficientSurface: camera {}: {}; hint: check the intrinsics", i, status.message()));
    }
    const Rigid3d& pose = view.cam_from_world;
    if (!pose.rotation.coeffs().allFinite() || !pose.translation.allFinite() ||
        !(pose.rotation.norm() > 1e-9)) {
      return InvalidArgumentError(fmt::format(
          "FindDeficientSurface: camera {}: cam_from_world is not a finite pose (q = {} {} {} {}, "
          "t = {} {} {}); hint: drop images without a known pose",
          i, pose.rotation.w(), pose.rotation.x(), pose.rotation.y(), pose.rotation.z(),
          pose.translation.x(), pose.translation.y(), pose.translation.z()));
    }
    PreparedCamera p{.camera = &view.camera,
                     .cam_from_world = Rigid3d{.rotation = pose.rotation.normalized(),
                                               .translation = pose.translation}};
    p.center = CameraCenter(p.cam_from_world);
    prepared.push_back(p);
  }

  // 2. Per input triangle: degenerate, flagged, how many splits.
  std::vector<TriangleInfo> info(mesh.triangles.size());
  int first_degenerate = -1;
  int degenerate = 0;
  int64_t output_triangles = 0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (tri[k] < 0 || tri[k] >= num_vertices) {
        return InvalidArgumentError(fmt::format(
            "FindDeficientSurface: triangle {} has vertex index {} out of range [0, {}); hint: "
            "check the mesh with `scanplan info`",
            t, tri[k], num_vertices));
      }
    }
    const Eigen::Vector3d& a = mesh.positions[tri[0]];
    const Eigen::Vector3d& b = mesh.positions[tri[1]];
    const Eigen::Vector3d& c = mesh.positions[tri[2]];
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const double cross = (b - a).cross(c - a).norm();
    if (!std::isfinite(longest) || !std::isfinite(cross) || cross <= 1e-12 * longest * longest) {
      info[t].degenerate = true;
      if (first_degenerate < 0) first_degenerate = static_cast<int>(t);
      ++degenerate;
      continue;
    }
    info[t].flagged = options.target_all || longest > options.max_edge_length_m;
    if (!info[t].flagged) {
      ++output_triangles;
      continue;
    }
    double edge = longest;
    while (edge > options.max_subdivided_edge_m) {
      edge *= 0.5;
      if (++info[t].levels > kMaxSubdivisionLevels) break;
    }
    if (info[t].levels <= kMaxSubdivisionLevels) {
      output_triangles += int64_t{1} << (2 * info[t].levels);
    }
    if (info[t].levels > kMaxSubdivisionLevels || output_triangles > kMaxOutputTriangles) {
      return InvalidArgumentError(fmt::format(
          "FindDeficientSurface: DeficiencyOptions::max_subdivided_edge_m = {} would split the "
          "mesh into more than {} triangles (triangle {} has an edge of {} m); hint: raise it",
          options.max_subdivided_edge_m, kMaxOutputTriangles, t, longest));
    }
  }
  if (degenerate > 0) {
    LogWarning(
        "FindDeficientSurface: ignored {} degenerate triangle(s) (zero area or a non-finite "
        "vertex), the first is triangle {}",
        degenerate, first_degenerate);
  }

  // 3. The output mesh: unflagged triangles as they are, flagged ones
  //    replaced in place by their sub-triangles.
  DeficiencyResult result;
  result.degenerate_ignored = degenerate;
  result.mesh.positions = mesh.positions;
  result.mesh.normals = mesh.normals;
  result.mesh.uvs = mesh.uvs;
  result.mesh.colors = mesh.colors;
  result.mesh.materials = mesh.materials;
  result.mesh.textures = mesh.textures;
  result.mesh.triangles.reserve(static_cast<size_t>(output_triangles));
  result.source_triangle.reserve(static_cast<size_t>(output_triangles));
  std::vector<uint8_t> flagged;
  flagged.reserve(static_cast<size_t>(output_triangles));
  const bool has_materials = !mesh.triangle_materials.empty();
  MidpointCache cache(result.mesh);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (info[t].degenerate) continue;
    std::vector<Eigen::Vector3i> pieces = info[t].flagged
                                              ? Subdivide(mesh.triangles[t], info[t].levels, cache)
                                              : std::vector<Eigen::Vector3i>{mesh.triangles[t]};
    for (const Eigen::Vector3i& piece : pieces) {
      result.mesh.triangles.push_back(piece);
      result.source_triangle.push_back(static_cast<int>(t));
      flagged.push_back(info[t].flagged ? 1 : 0);
      if (has_materials) result.mesh.triangle_materials.push_back(mesh.triangle_materials[t]);
    }
  }
  const auto num_out = static_cast<int64_t>(result.mesh.triangles.size());
  SCANPLAN_CHECK(num_out == output_triangles) << num_out << " != " << output_triangles;

  // 4. Good views of every flagged triangle, and with require_covered the
  //    multi-view test of the others. Each triangle writes only its own
  //    entries, so the result does not depend on the thread count.
  result.good_views.assign(static_cast<size_t>(num_out), 0);
  const bool multi_view = options.require_covered && !options.target_all;
  std::vector<uint8_t> covered(static_cast<size_t>(num_out), 0);
  const bool any_flagged = std::find(flagged.begin(), flagged.end(), 1) != flagged.end();
  if ((any_flagged || multi_view) && !prepared.empty()) {
    std::unique_ptr<RayCaster> own_occluders;
    if (occluders == nullptr) {
      ASSIGN_OR_RETURN(own_occluders, RayCaster::Build(OccluderMesh(mesh, info)));
      occluders = own_occluders.get();
    }
    const double covered_gsd = options.target_gsd_m_per_px * options.covered_gsd_tolerance;
    const CameraIndex index(prepared, multi_view ? covered_gsd : options.target_gsd_m_per_px);
    const double cos_max_incidence = std::cos(options.max_incidence_deg * std::numbers::pi / 180.0);
    const double cos_min_angle =
        std::cos(options.min_triangulation_angle_deg * std::numbers::pi / 180.0);
    const TriangleMesh& out = result.mesh;
#pragma omp parallel
    {
      ViewScratch scratch;
#pragma omp for schedule(dynamic, 64)
      for (int64_t t = 0; t < num_out; ++t) {
        if (!flagged[t] && !multi_view) continue;
        const Eigen::Vector3i& tri = out.triangles[t];
        const Eigen::Vector3d centroid =
            (out.positions[tri[0]] + out.positions[tri[1]] + out.positions[tri[2]]) / 3.0;
        const Eigen::Vector3d normal = out.TriangleCross(static_cast<size_t>(t)).normalized();
        GoodViewDirections(centroid, normal, index,
                           flagged[t] ? options.target_gsd_m_per_px : covered_gsd,
                           cos_max_incidence, *occluders, scratch);
        result.good_views[t] = static_cast<int>(scratch.directions.size());
        if (!flagged[t]) covered[t] = HasWidePair(scratch.directions, cos_min_angle) ? 1 : 0;
      }
    }
  }

  // 5. Classes and totals.
  result.classes.resize(static_cast<size_t>(num_out));
  for (int64_t t = 0; t < num_out; ++t) {
    SurfaceClass c = SurfaceClass::kDetailed;
    if (flagged[t]) {
      c = !options.target_all && result.good_views[t] >= options.min_good_views
              ? SurfaceClass::kTextureless
              : SurfaceClass::kDeficient;
    } else if (multi_view && covered[t] == 0) {
      c = SurfaceClass::kDeficient;
      ++result.uncovered.triangles;
      result.uncovered.area_m2 += result.mesh.TriangleArea(static_cast<size_t>(t));
    }
    result.classes[t] = c;
    DeficiencyResult::ClassTotal& total = result.totals[static_cast<size_t>(c)];
    ++total.triangles;
    total.area_m2 += result.mesh.TriangleArea(static_cast<size_t>(t));
  }
  return result;
}

}  // namespace scanplan
