#include "scanplan/recon/pair_selection.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "scanplan/geometry/point_kd_tree.h"
#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

// A view with its pose checked and its footprint computed.
struct PreparedView {
  const Camera* camera = nullptr;
  Rigid3d cam_from_world;                                  // unit quaternion
  Eigen::Vector3d center;                                  // world
  std::vector<Eigen::Vector3d> samples;                    // footprint samples, world
  Eigen::Vector3d bound_center = Eigen::Vector3d::Zero();  // ball around the samples
  double bound_radius = 0.0;
};

Status PrepareView(const PairView& view, int index, PreparedView& out) {
  if (Status status = view.camera.Validate(); !status.ok()) {
    return InvalidArgumentError(
        fmt::format("SelectImagePairs: view {}: bad camera: {}; hint: check the intrinsics", index,
                    status.message()));
  }
  const Rigid3d& pose = view.cam_from_world;
  const double norm = pose.rotation.norm();
  if (!pose.rotation.coeffs().allFinite() || !pose.translation.allFinite() || !(norm > 1e-9)) {
    return InvalidArgumentError(fmt::format(
        "SelectImagePairs: view {}: cam_from_world is not a finite pose (q = {} {} {} {}, t = "
        "{} {} {}); hint: drop images without a known pose",
        index, pose.rotation.w(), pose.rotation.x(), pose.rotation.y(), pose.rotation.z(),
        pose.translation.x(), pose.translation.y(), pose.translation.z()));
  }
  out.camera = &view.camera;
  out.cam_from_world =
      Rigid3d{.rotation = pose.rotation.normalized(), .translation = pose.translation};
  out.center = CameraCenter(out.cam_from_world);
  return OkStatus();
}

// The unit world directions of the grid of pixel rays of `view`, row by row.
std::vector<Eigen::Vector3d> GridRays(const PreparedView& view, int samples_per_axis) {
  std::vector<Eigen::Vector3d> rays;
  rays.reserve(static_cast<size_t>(samples_per_axis * samples_per_axis));
  const Eigen::Quaterniond world_from_cam = view.cam_from_world.rotation.conjugate();
  for (int row = 0; row < samples_per_axis; ++row) {
    for (int col = 0; col < samples_per_axis; ++col) {
      const Eigen::Vector2d pixel((col + 0.5) * view.camera->width / samples_per_axis,
                                  (row + 0.5) * view.camera->height / samples_per_axis);
      rays.push_back((world_from_cam * view.camera->CamFromImg(pixel)).normalized());
    }
  }
  return rays;
}

void ComputeBound(PreparedView& view) {
  if (view.samples.empty()) return;
  Eigen::AlignedBox3d box;
  for (const auto& p : view.samples) box.extend(p);
  view.bound_center = box.center();
  for (const auto& p : view.samples) {
    view.bound_radius = std::max(view.bound_radius, (p - view.bound_center).norm());
  }
}

// Number of `from`'s samples that `to` sees (see SelectImagePairs).
int CountSeen(const PreparedView& from, const PreparedView& to, const PairSelectionOptions& options,
              double min_cos_angle, const RayCaster* occluder) {
  int seen = 0;
  const double max_depth_squared = options.max_depth_m * options.max_depth_m;
  for (const Eigen::Vector3d& p : from.samples) {
    const Eigen::Vector3d to_ray = p - to.center;
    if (to_ray.squaredNorm() > max_depth_squared) continue;
    const Eigen::Vector3d in_cam = to.cam_from_world * p;
    if (!(in_cam.z() > 0.0)) continue;
    if (!to.camera->InImage(to.camera->ImgFromCam(in_cam))) continue;
    const Eigen::Vector3d from_ray = p - from.center;
    const double cos_angle = from_ray.dot(to_ray) / (from_ray.norm() * to_ray.norm());
    if (!(cos_angle >= min_cos_angle)) continue;
    if (occluder != nullptr &&
        !occluder->SegmentClear(to.center, p, occluder->surface_epsilon_m())) {
      continue;
    }
    ++seen;
  }
  return seen;
}

bool OverlapReaches(int seen, size_t total, double min_overlap) {
  return total > 0 && static_cast<double>(seen) / static_cast<double>(total) >= min_overlap;
}

}  // namespace

Status PairSelectionOptions::Check() const {
  if (num_nearest_neighbors < 0) {
    return InvalidArgumentError(fmt::format(
        "PairSelectionOptions::num_nearest_neighbors = {} must be >= 0", num_nearest_neighbors));
  }
  if (!(min_overlap > 0.0 && min_overlap <= 1.0)) {
    return InvalidArgumentError(
        fmt::format("PairSelectionOptions::min_overlap = {} must be in (0, 1]", min_overlap));
  }
  if (!(max_viewing_angle_deg > 0.0 && max_viewing_angle_deg <= 180.0)) {
    return InvalidArgumentError(
        fmt::format("PairSelectionOptions::max_viewing_angle_deg = {} must be in (0, 180]",
                    max_viewing_angle_deg));
  }
  if (samples_per_axis < 2 || samples_per_axis > 1024) {
    return InvalidArgumentError(fmt::format(
        "PairSelectionOptions::samples_per_axis = {} must be in [2, 1024]", samples_per_axis));
  }
  if (!std::isfinite(ground_height_m)) {
    return InvalidArgumentError(fmt::format(
        "PairSelectionOptions::ground_height_m = {} must be finite (ENU metres)", ground_height_m));
  }
  if (!(std::isfinite(max_depth_m) && max_depth_m > 0.0)) {
    return InvalidArgumentError(fmt::format(
        "PairSelectionOptions::max_depth_m = {} must be finite and > 0 (metres)", max_depth_m));
  }
  return OkStatus();
}

StatusOr<std::vector<std::pair<int, int>>> SelectImagePairs(std::span<const PairView> views,
                                                            const PairSelectionOptions& options,
                                                            const RayCaster* surface) {
  RETURN_IF_ERROR(options.Check());
  std::vector<std::pair<int, int>> pairs;
  if (views.size() < 2) return pairs;
  const int n = static_cast<int>(views.size());

  // 1. Poses and footprints.
  //
  //        c_i                   each grid pixel's ray from the centre c_i
  //        /|\                   meets the surface (or z = ground) at a
  //       / | \                  sample p; overlap(i -> j) is the share of
  //  ____p__p__p____ surface     i's samples that project into image j
  std::vector<PreparedView> prepared(views.size());
  for (int i = 0; i < n; ++i) RETURN_IF_ERROR(PrepareView(views[i], i, prepared[i]));
  const size_t rays_per_view =
      static_cast<size_t>(options.samples_per_axis) * static_cast<size_t>(options.samples_per_axis);
  if (surface != nullptr) {
    std::vector<Eigen::Vector3d> origins, directions;
    origins.reserve(rays_per_view * views.size());
    directions.reserve(rays_per_view * views.size());
    for (const PreparedView& view : prepared) {
      for (const Eigen::Vector3d& ray : GridRays(view, options.samples_per_axis)) {
        origins.push_back(view.center);
        directions.push_back(ray);
      }
    }
    const std::vector<RayHit> hits = surface->IntersectBatch(
        origins, directions, 0.0, options.max_depth_m, RayCoherence::kCoherent);
    for (size_t k = 0; k < hits.size(); ++k) {
      if (hits[k].hit) prepared[k / rays_per_view].samples.push_back(hits[k].position);
    }
  } else {
    for (PreparedView& view : prepared) {
      for (const Eigen::Vector3d& ray : GridRays(view, options.samples_per_axis)) {
        // c.z + t d.z = ground, t in (0, max_depth].
        const double t = (options.ground_height_m - view.center.z()) / ray.z();
        if (std::isfinite(t) && t > 0.0 && t <= options.max_depth_m) {
          view.samples.push_back(view.center + t * ray);
        }
      }
    }
  }
  for (PreparedView& view : prepared) ComputeBound(view);

  // 2. Footprint overlap of every pair, both ways. A sample of i farther
  //    than max_depth_m from c_j cannot count, so a pair whose sample balls
  //    lie beyond that is skipped without projecting. Rows are independent:
  //    each thread fills its own rows, so the result does not depend on the
  //    thread count.
  const double min_cos_angle = std::cos(options.max_viewing_angle_deg * std::numbers::pi / 180.0);
  const RayCaster* occluder = options.check_occlusion ? surface : nullptr;
  std::vector<std::vector<int>> partners(views.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (int i = 0; i < n; ++i) {
    const PreparedView& a = prepared[i];
    if (a.samples.empty()) continue;
    for (int j = i + 1; j < n; ++j) {
      const PreparedView& b = prepared[j];
      if (b.samples.empty()) continue;
      if ((a.bound_center - b.center).norm() - a.bound_radius > options.max_depth_m ||
          (b.bound_center - a.center).norm() - b.bound_radius > options.max_depth_m) {
        continue;
      }
      if (!OverlapReaches(CountSeen(a, b, options, min_cos_angle, occluder), a.samples.size(),
                          options.min_overlap)) {
        continue;
      }
      if (!OverlapReaches(CountSeen(b, a, options, min_cos_angle, occluder), b.samples.size(),
                          options.min_overlap)) {
        continue;
      }
      partners[i].push_back(j);
    }
  }
  for (int i = 0; i < n; ++i) {
    for (const int j : partners[i]) pairs.emplace_back(i, j);
  }

  // 3. The k nearest camera centres, with every centre tied with the k-th
  //    (within 1e-9 relative), so the choice does not depend on the tree.
  if (options.num_nearest_neighbors > 0) {
    std::vector<Eigen::Vector3d> centers;
    centers.reserve(prepared.size());
    for (const PreparedView& view : prepared) centers.push_back(view.center);
    const Vector3dCloud cloud{.points = &centers};
    PointKdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kPointKdTreeLeafSize));
    const size_t k =
        std::min<size_t>(static_cast<size_t>(options.num_nearest_neighbors), views.size() - 1);
    std::vector<uint32_t> indices(k + 1);
    std::vector<double> squared_distances(k + 1);
    std::vector<std::pair<uint32_t, double>> within;
    for (int i = 0; i < n; ++i) {
      const double* query = prepared[i].center.data();
      const size_t found = tree.knnSearch(query, k + 1, indices.data(), squared_distances.data());
      // The farthest of the k + 1 results is at least the k-th distance
      // from i excluding i itself (i, at distance 0, is among them unless
      // k + 1 centres coincide with it, where the k-th distance is 0 too).
      const double kth = squared_distances[found - 1];
      tree.radiusSearch(query, kth * (1.0 + 1e-9) + 1e-300, within, nanoflann::SearchParams());
      for (const auto& [index, squared_distance] : within) {
        const int j = static_cast<int>(index);
        if (j != i) pairs.emplace_back(std::min(i, j), std::max(i, j));
      }
    }
  }

  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

Status CheckImagePairNames(const std::string& name1, const std::string& name2,
                           const std::filesystem::path& path, size_t pair) {
  for (const std::string* name : {&name1, &name2}) {
    const bool bad_char = std::any_of(name->begin(), name->end(), [](char c) {
      const auto u = static_cast<unsigned char>(c);
      return u <= 0x20 || u == 0x7f;
    });
    if (name->empty() || bad_char || name->front() == '#') {
      return InvalidArgumentError(fmt::format(
          "{}: pair {}: image name \"{}\" is {}; hint: COLMAP's pairs file splits lines on "
          "spaces and skips lines starting with '#', so rename the image",
          path.string(), pair, *name,
          name->empty()
              ? "empty"
              : (bad_char ? "holding whitespace or a control character" : "starting with '#'")));
    }
  }
  if (name1 == name2) {
    return InvalidArgumentError(
        fmt::format("{}: pair {}: both images are \"{}\"; hint: an image is not matched with "
                    "itself",
                    path.string(), pair, name1));
  }
  return OkStatus();
}

Status WriteImagePairs(std::span<const std::pair<std::string, std::string>> pairs,
                       const std::filesystem::path& path) {
  std::string content;
  for (size_t k = 0; k < pairs.size(); ++k) {
    RETURN_IF_ERROR(CheckImagePairNames(pairs[k].first, pairs[k].second, path, k));
    content += pairs[k].first;
    content += ' ';
    content += pairs[k].second;
    content += '\n';
  }
  return WriteFileAtomically(path, content);
}

}  // namespace scanplan
