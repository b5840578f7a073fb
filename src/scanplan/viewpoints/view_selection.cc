#include "scanplan/viewpoints/view_selection.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <queue>
#include <utility>

#include "scanplan/geometry/point_kd_tree.h"
#include "scanplan/util/check.h"
#include "scanplan/util/random.h"
#include "scanplan/util/timer.h"

namespace scanplan {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// All targets' samples in one flat array; target t owns the index range
// [begin[t], begin[t + 1]).
struct SampleSet {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3d> normals;  // unit
  std::vector<double> areas;
  std::vector<uint8_t> is_hypothesis;  // ViewTarget::sample_is_hypothesis
  std::vector<int> begin;
  double total_area = 0.0;  // of the samples that are not hypotheses
};

// A ball holding all samples of a target, for pruning targets that no view
// can resolve at the wanted GSD.
struct SampleBall {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

// A posed camera whose visibility is computed: a candidate or a photo
// already taken.
struct PosedView {
  const Camera* camera = nullptr;
  Rigid3d cam_from_world;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
};

Status CheckCandidates(std::span<const CandidateView> candidates, int num_targets) {
  for (size_t c = 0; c < candidates.size(); ++c) {
    const CandidateView& view = candidates[c];
    if (view.target < 0 || view.target >= num_targets) {
      return InvalidArgumentError(
          fmt::format("candidate {}: target {} is out of range [0, {}); hint: pass the targets the "
                      "candidates were made from",
                      c, view.target, num_targets));
    }
    if (!view.position.allFinite() || !view.cam_from_world.translation.allFinite() ||
        !view.cam_from_world.rotation.coeffs().allFinite()) {
      return InvalidArgumentError(
          fmt::format("candidate {}: position or cam_from_world is not finite", c));
    }
  }
  return OkStatus();
}

StatusOr<std::vector<PosedView>> PoseExisting(std::span<const ObservingCamera> existing) {
  std::vector<PosedView> posed;
  posed.reserve(existing.size());
  for (size_t i = 0; i < existing.size(); ++i) {
    const ObservingCamera& photo = existing[i];
    if (Status valid = photo.camera.Validate(); !valid.ok()) {
      return InvalidArgumentError(fmt::format("existing photo {}: {}", i, valid.message()));
    }
    const Eigen::Quaterniond& q = photo.cam_from_world.rotation;
    if (!q.coeffs().allFinite() || !(q.norm() > 1e-9) ||
        !photo.cam_from_world.translation.allFinite()) {
      return InvalidArgumentError(fmt::format(
          "existing photo {}: the pose (cam_from_world) is not finite or its rotation is zero", i));
    }
    const Rigid3d pose{.rotation = q.normalized(), .translation = photo.cam_from_world.translation};
    posed.push_back(
        {.camera = &photo.camera, .cam_from_world = pose, .centre = CameraCenter(pose)});
  }
  return posed;
}

// Indices of the samples of one target used for scoring, with the area
// each stands for: all of them when there are at most `cap` (or cap is 0);
// otherwise systematic area-weighted sampling: the cap points (k + 1/2) A /
// cap of the cumulative area A pick the sample whose area interval holds
// them, each pick standing for A / cap (a sample picked twice adds up). By
// index when the total area is 0. Deterministic: it follows the sample order.
std::vector<std::pair<int, double>> CappedSamples(std::span<const double> areas, int cap) {
  const int n = static_cast<int>(areas.size());
  std::vector<std::pair<int, double>> taken;
  if (cap == 0 || n <= cap) {
    taken.reserve(n);
    for (int s = 0; s < n; ++s) taken.emplace_back(s, areas[s]);
    return taken;
  }
  double total = 0.0;
  for (const double area : areas) total += area;
  taken.reserve(cap);
  if (!(total > 0.0)) {
    for (int k = 0; k < cap; ++k) {
      const int s = static_cast<int>((static_cast<int64_t>(2 * k + 1) * n) / (2 * cap));
      taken.emplace_back(s, 0.0);
    }
    return taken;
  }
  const double share = total / cap;
  double cumulative = 0.0;  // area of the samples before s
  int s = 0;
  for (int k = 0; k < cap; ++k) {
    const double point = (k + 0.5) * share;
    while (s + 1 < n && cumulative + areas[s] <= point) cumulative += areas[s++];
    if (!taken.empty() && taken.back().first == s) {
      taken.back().second += share;
    } else {
      taken.emplace_back(s, share);
    }
  }
  return taken;
}

StatusOr<SampleSet> GatherSamples(std::span<const ViewTarget> targets, int cap) {
  SampleSet set;
  set.begin.reserve(targets.size() + 1);
  for (size_t t = 0; t < targets.size(); ++t) {
    const ViewTarget& target = targets[t];
    set.begin.push_back(static_cast<int>(set.positions.size()));
    const size_t n = target.sample_positions.size();
    if (target.sample_normals.size() != n || target.sample_areas.size() != n) {
      return InvalidArgumentError(fmt::format(
          "target {}: {} sample_positions but {} sample_normals and {} sample_areas; the three "
          "must have the same size",
          t, n, target.sample_normals.size(), target.sample_areas.size()));
    }
    if (!target.sample_is_hypothesis.empty() && target.sample_is_hypothesis.size() != n) {
      return InvalidArgumentError(
          fmt::format("target {}: {} sample_positions but {} sample_is_hypothesis; give none or "
                      "one per sample",
                      t, n, target.sample_is_hypothesis.size()));
    }
    for (size_t s = 0; s < n; ++s) {
      const double normal_norm = target.sample_normals[s].norm();
      const double area = target.sample_areas[s];
      if (!target.sample_positions[s].allFinite() || !std::isfinite(normal_norm) ||
          !(normal_norm > 0.0)) {
        return InvalidArgumentError(fmt::format(
            "target {}, sample {}: position or normal is not finite, or the normal is zero", t, s));
      }
      if (!(area >= 0.0) || !std::isfinite(area)) {
        return InvalidArgumentError(
            fmt::format("target {}, sample {}: area {} must be >= 0 and finite (m^2)", t, s, area));
      }
    }
    for (const auto& [s, area] : CappedSamples(target.sample_areas, cap)) {
      set.positions.push_back(target.sample_positions[s]);
      set.normals.push_back(target.sample_normals[s].normalized());
      set.areas.push_back(area);
      const bool hypothesis =
          !target.sample_is_hypothesis.empty() && target.sample_is_hypothesis[s] != 0;
      set.is_hypothesis.push_back(hypothesis ? 1 : 0);
      if (!hypothesis) set.total_area += area;
    }
  }
  set.begin.push_back(static_cast<int>(set.positions.size()));
  return set;
}

std::vector<SampleBall> SampleBalls(const SampleSet& samples, int num_targets) {
  std::vector<SampleBall> balls(num_targets);
  for (int t = 0; t < num_targets; ++t) {
    const int begin = samples.begin[t];
    const int end = samples.begin[t + 1];
    if (begin == end) continue;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int s = begin; s < end; ++s) centre += samples.positions[s];
    centre /= static_cast<double>(end - begin);
    double radius = 0.0;
    for (int s = begin; s < end; ++s) {
      radius = std::max(radius, (samples.positions[s] - centre).norm());
    }
    balls[t] = SampleBall{.centre = centre, .radius = radius};
  }
  return balls;
}

// A camera's frustum as bounds on the normalised image coordinates x/z and
// y/z, from its image border unprojected (distortion included), widened by
// 5 %: for culling whole targets, never for the per-sample test.
struct FrustumBounds {
  double min_x = 0.0, max_x = 0.0, min_y = 0.0, max_y = 0.0;
};

FrustumBounds FrustumOf(const Camera& camera) {
  FrustumBounds b;
  constexpr int kSteps = 16;
  bool first = true;
  for (int i = 0; i <= kSteps; ++i) {
    const double u = camera.width * static_cast<double>(i) / kSteps;
    const double v = camera.height * static_cast<double>(i) / kSteps;
    for (const Eigen::Vector2d& pixel :
         {Eigen::Vector2d(u, 0.0), Eigen::Vector2d(u, camera.height), Eigen::Vector2d(0.0, v),
          Eigen::Vector2d(camera.width, v)}) {
      const Eigen::Vector2d n = camera.NormalizedFromImg(pixel);
      if (first) {
        b = {n.x(), n.x(), n.y(), n.y()};
        first = false;
      }
      b.min_x = std::min(b.min_x, n.x());
      b.max_x = std::max(b.max_x, n.x());
      b.min_y = std::min(b.min_y, n.y());
      b.max_y = std::max(b.max_y, n.y());
    }
  }
  const double pad_x = 0.05 * (b.max_x - b.min_x);
  const double pad_y = 0.05 * (b.max_y - b.min_y);
  return {b.min_x - pad_x, b.max_x + pad_x, b.min_y - pad_y, b.max_y + pad_y};
}

// Whether a ball (centre in camera coordinates, radius) can meet the
// frustum: it is outside when it lies wholly behind the camera or wholly
// beyond one of the four side planes x = t z (unit normal (1, 0, -t) /
// sqrt(1 + t^2)), and so on.
bool BallMeetsFrustum(const Eigen::Vector3d& c, double radius, const FrustumBounds& f) {
  if (c.z() < -radius) return false;
  auto beyond = [radius](double along, double z, double t, double sign) {
    return sign * (along - t * z) > radius * std::sqrt(1.0 + t * t);
  };
  return !(beyond(c.x(), c.z(), f.max_x, 1.0) || beyond(c.x(), c.z(), f.min_x, -1.0) ||
           beyond(c.y(), c.z(), f.max_y, 1.0) || beyond(c.y(), c.z(), f.min_y, -1.0));
}

// visible[v]: the samples view v sees, ascending. One view per work item;
// targets whose sample ball misses the view's range or frustum are skipped
// whole; the cheap tests (range, incidence, image) run before the ray.
std::vector<std::vector<int>> ComputeVisibility(std::span<const PosedView> views,
                                                const SampleSet& samples,
                                                std::span<const SampleBall> balls,
                                                const RayCaster& mesh,
                                                const ViewSelectionOptions& options) {
  const double max_gsd = options.target_gsd_m_per_px * options.gsd_tolerance;
  const double cos_max_incidence = std::cos(options.max_incidence_deg * kDegToRad);
  const double lift = mesh.surface_epsilon_m();
  const int num_targets = static_cast<int>(balls.size());
  const int num_views = static_cast<int>(views.size());
  // Targets near a view: ball centres within its range + the largest ball
  // radius of their group, then the exact ball test. Two groups, the balls
  // up to the 95th percentile radius and the rest, so a few large targets
  // (ground clusters) do not widen every view's search.
  struct Group {
    std::vector<int> targets;
    std::vector<Eigen::Vector3d> centres;
    double max_radius = 0.0;
    Vector3dCloud cloud;
    std::unique_ptr<PointKdTree> tree;
  };
  std::vector<double> radii;
  for (const SampleBall& ball : balls) radii.push_back(ball.radius);
  double split_radius = 0.0;
  if (!radii.empty()) {
    std::nth_element(radii.begin(),
                     radii.begin() + static_cast<std::ptrdiff_t>(radii.size() * 95 / 100),
                     radii.end());
    split_radius = radii[radii.size() * 95 / 100];
  }
  Group groups[2];
  for (int t = 0; t < num_targets; ++t) {
    Group& group = groups[balls[t].radius <= split_radius ? 0 : 1];
    group.targets.push_back(t);
    group.centres.push_back(balls[t].centre);
    group.max_radius = std::max(group.max_radius, balls[t].radius);
  }
  for (Group& group : groups) {
    if (group.targets.empty()) continue;
    group.cloud = Vector3dCloud{.points = &group.centres};
    group.tree = std::make_unique<PointKdTree>(
        3, group.cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kPointKdTreeLeafSize));
  }
  std::vector<std::vector<int>> visible(views.size());
  // Frusta per distinct camera (the candidates share one).
  std::vector<std::pair<const Camera*, FrustumBounds>> frusta;
  for (const PosedView& view : views) {
    if (std::none_of(frusta.begin(), frusta.end(),
                     [&](const auto& f) { return f.first == view.camera; })) {
      frusta.emplace_back(view.camera, FrustumOf(*view.camera));
    }
  }
#pragma omp parallel for schedule(dynamic, 4)
  for (int v = 0; v < num_views; ++v) {
    const PosedView& view = views[v];
    const FrustumBounds& frustum = std::find_if(frusta.begin(), frusta.end(), [&](const auto& f) {
                                     return f.first == view.camera;
                                   })->second;
    const Eigen::Vector3d& centre = view.centre;
    const double max_range = view.camera->DistanceForGsd(max_gsd);
    const double inset_x = options.image_margin * view.camera->width;
    const double inset_y = options.image_margin * view.camera->height;
    std::vector<int> near;
    for (const Group& group : groups) {
      if (!group.tree) continue;
      const double search_radius = max_range + group.max_radius;
      // nanoflann's radius is squared and exclusive: widen it a little.
      const double search_radius2 = search_radius * search_radius * (1.0 + 1e-9) + 1e-12;
      std::vector<std::pair<uint32_t, double>> found;
      group.tree->radiusSearch(centre.data(), search_radius2, found,
                               nanoflann::SearchParams(32, 0.0f, false));
      for (const auto& item : found) near.push_back(group.targets[item.first]);
    }
    std::vector<int>& seen = visible[v];
    // The cheap tests first; the lines of sight of the samples that pass
    // go to the ray caster together, as coherent packets (one origin).
    std::vector<int> passed;
    std::vector<Eigen::Vector3d> ends;
    for (const int t : near) {
      const int begin = samples.begin[t];
      const int end = samples.begin[t + 1];
      if (begin == end || (balls[t].centre - centre).norm() - balls[t].radius > max_range ||
          !BallMeetsFrustum(view.cam_from_world * balls[t].centre, balls[t].radius, frustum)) {
        continue;
      }
      for (int s = begin; s < end; ++s) {
        const Eigen::Vector3d& point = samples.positions[s];
        const Eigen::Vector3d to_camera = centre - point;
        const double range = to_camera.norm();
        if (!(range <= max_range)) continue;
        if (to_camera.dot(samples.normals[s]) < cos_max_incidence * range) continue;
        const Eigen::Vector3d point_in_cam = view.cam_from_world * point;
        if (!(point_in_cam.z() > 0.0)) continue;
        const Eigen::Vector2d pixel = view.camera->ImgFromCam(point_in_cam);
        if (!(pixel.x() >= inset_x && pixel.x() <= view.camera->width - inset_x &&
              pixel.y() >= inset_y && pixel.y() <= view.camera->height - inset_y)) {
          continue;
        }
        passed.push_back(s);
        ends.push_back(point + lift * samples.normals[s]);
      }
    }
    const std::vector<Eigen::Vector3d> starts(ends.size(), centre);
    const std::vector<uint8_t> clear = mesh.SegmentClearBatch(
        starts, ends, options.line_of_sight_tolerance_m, RayCoherence::kCoherent);
    for (size_t i = 0; i < passed.size(); ++i) {
      if (clear[i] != 0) seen.push_back(passed[i]);
    }
    std::sort(seen.begin(), seen.end());
  }
  return visible;
}

// The rest-to-rest time over a distance (the trapezoid of
// flight/flight_time.h's RestToRestTime, which lives a layer above).
double RestToRest(double distance_m, double speed_mps, double acceleration_mps2) {
  if (!(distance_m > 0.0)) return 0.0;
  const double ramp_m = speed_mps * speed_mps / acceleration_mps2;
  if (distance_m >= ramp_m) return distance_m / speed_mps + speed_mps / acceleration_mps2;
  return 2.0 * std::sqrt(distance_m / acceleration_mps2);
}

// The state of a selection: per sample the views that see it (with their
// unit directions from the sample), whether two of them are the angle
// apart, and its level: the views seeing it up to `k`, the k-th counting
// only with such a pair (k = 2: 0 unseen, 1 seen, 2 covered). f is the area
// times level / k. Views are numbered candidates first (0..C-1), then
// existing photos (C..C+E-1).
class CoverageState {
 public:
  CoverageState(const SampleSet& samples, std::span<const PosedView> views,
                const std::vector<std::vector<int>>& visible, double min_angle_deg, int k)
      : samples_(samples),
        views_(views),
        visible_(visible),
        cos_min_(std::cos(min_angle_deg * kDegToRad)),
        k_(k),
        rays_(samples.positions.size()),
        paired_(samples.positions.size(), 0) {}

  // The level of sample s (0..k); k = covered.
  int Level(int s) const { return LevelOf(static_cast<int>(rays_[s].size()), paired_[s] != 0); }
  bool Covered(int s) const { return Level(s) == k_; }
  bool Seen(int s) const { return !rays_[s].empty(); }

  // f's gain from adding view v (not in the set).
  double Gain(int v) const {
    double gain = 0.0;
    for (const int s : visible_[v]) {
      const int count = static_cast<int>(rays_[s].size());
      const bool paired = paired_[s] != 0;
      const int before = LevelOf(count, paired);
      if (before == k_) continue;
      const int after =
          LevelOf(count + 1, paired || (count > 0 && PairsWithAny(s, Direction(v, s), -1)));
      gain += Weight(s) * (after - before);
    }
    return gain;
  }

  // f's loss from removing view v (in the set).
  double Loss(int v) const {
    double loss = 0.0;
    for (const int s : visible_[v]) loss += Weight(s) * (Level(s) - LevelWithout(s, v));
    return loss;
  }

  void Add(int v) {
    for (const int s : visible_[v]) {
      const Eigen::Vector3d direction = Direction(v, s);
      if (paired_[s] == 0 && PairsWithAny(s, direction, -1)) paired_[s] = 1;
      rays_[s].push_back({v, direction});
    }
  }

  void Remove(int v) {
    for (const int s : visible_[v]) {
      std::vector<Ray>& rays = rays_[s];
      const auto it =
          std::find_if(rays.begin(), rays.end(), [v](const Ray& r) { return r.view == v; });
      SCANPLAN_CHECK(it != rays.end())
          << "view " << v << " removed from sample " << s << " it was not added to";
      rays.erase(it);
      paired_[s] = HasPair(s, -1) ? 1 : 0;
    }
  }

  // The views sharing a sample with v, v excluded, ascending, unique.
  std::vector<int> Neighbours(int v) const {
    std::vector<int> out;
    for (const int s : visible_[v]) {
      for (const Ray& r : rays_[s]) {
        if (r.view != v) out.push_back(r.view);
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

  // Whether sample s would be covered with every view of `seeing` (indices
  // into views_) in the set: for the achievable figure.
  bool CoveredBy(int s, const std::vector<int>& seeing) const {
    if (static_cast<int>(seeing.size()) < k_) return false;
    std::vector<Eigen::Vector3d> directions;
    directions.reserve(seeing.size());
    for (const int v : seeing) directions.push_back(Direction(v, s));
    for (size_t i = 0; i < directions.size(); ++i) {
      for (size_t j = i + 1; j < directions.size(); ++j) {
        if (directions[i].dot(directions[j]) <= cos_min_) return true;
      }
    }
    return false;
  }

 private:
  struct Ray {
    int view;
    Eigen::Vector3d direction;  // unit, from the sample to the camera
  };

  int LevelOf(int count, bool paired) const { return std::min(count, paired ? k_ : k_ - 1); }
  double Weight(int s) const { return samples_.areas[s] / k_; }

  Eigen::Vector3d Direction(int v, int s) const {
    return (views_[v].centre - samples_.positions[s]).normalized();
  }

  // Whether `direction` is at least the angle apart from one of the rays of
  // s other than view `skip`'s.
  bool PairsWithAny(int s, const Eigen::Vector3d& direction, int skip) const {
    for (const Ray& r : rays_[s]) {
      if (r.view != skip && r.direction.dot(direction) <= cos_min_) return true;
    }
    return false;
  }

  // Whether two rays of s, neither view `skip`'s, are the angle apart.
  bool HasPair(int s, int skip) const {
    const std::vector<Ray>& rays = rays_[s];
    for (size_t i = 0; i < rays.size(); ++i) {
      if (rays[i].view == skip) continue;
      for (size_t j = i + 1; j < rays.size(); ++j) {
        if (rays[j].view != skip && rays[i].direction.dot(rays[j].direction) <= cos_min_) {
          return true;
        }
      }
    }
    return false;
  }

  int LevelWithout(int s, int v) const {
    const int count = static_cast<int>(rays_[s].size()) - 1;
    return LevelOf(count, paired_[s] != 0 && HasPair(s, v));
  }

  const SampleSet& samples_;
  std::span<const PosedView> views_;
  const std::vector<std::vector<int>>& visible_;
  const double cos_min_;
  const int k_;
  std::vector<std::vector<Ray>> rays_;
  std::vector<uint8_t> paired_;
};

// The travel part of a view's cost: the rest-to-rest time from the nearest
// of `others` (positions) and the start.
class TravelCost {
 public:
  TravelCost(const ViewSelectionOptions& options, std::optional<Eigen::Vector3d> start)
      : options_(options), start_(start) {}

  double FromDistance(double distance_m) const {
    if (!options_.travel_in_cost || !std::isfinite(distance_m)) return options_.service_time_s;
    return options_.service_time_s +
           RestToRest(distance_m, options_.cruise_speed_mps, options_.acceleration_mps2);
  }
  // Distance from p to the start, +inf without one.
  double FromStart(const Eigen::Vector3d& p) const {
    return start_ ? (p - *start_).norm() : std::numeric_limits<double>::infinity();
  }
  // The cost of a view at p given the chosen positions (p itself skipped
  // by index `self`).
  double Of(const Eigen::Vector3d& p, std::span<const CandidateView> candidates,
            const std::vector<int>& chosen, int self) const {
    double nearest = FromStart(p);
    for (const int c : chosen) {
      if (c != self) nearest = std::min(nearest, (candidates[c].position - p).norm());
    }
    // No start and nothing chosen: the first view travels nothing.
    return FromDistance(std::isfinite(nearest) ? nearest : 0.0);
  }

 private:
  const ViewSelectionOptions& options_;
  std::optional<Eigen::Vector3d> start_;
};

// The kCoverage passes over one state; see the file comment.
class GlobalSelection {
 public:
  GlobalSelection(std::span<const CandidateView> candidates,
                  const std::vector<std::vector<int>>& visible, const SampleSet& samples,
                  CoverageState& state, const TravelCost& travel, double rate_min)
      : candidates_(candidates),
        visible_(visible),
        samples_(samples),
        state_(state),
        travel_(travel),
        rate_min_(rate_min),
        is_chosen_(candidates.size(), 0) {}

  void Greedy();
  int RemovalPass(const std::vector<int>& among);
  void Swaps(const ViewSelectionOptions& options);

  // The chosen set, in the order of first choice.
  std::vector<int> Chosen() const {
    std::vector<int> out;
    std::vector<char> listed(candidates_.size(), 0);
    for (const int c : order_) {
      if (is_chosen_[c] != 0 && listed[c] == 0) {
        listed[c] = 1;
        out.push_back(c);
      }
    }
    return out;
  }
  int greedy_views() const { return greedy_views_; }
  int removed_views() const { return removed_views_; }
  int swaps() const { return swaps_; }

 private:
  struct Entry {
    double key;
    int candidate;
    int version;
    bool operator<(const Entry& other) const {  // "lower priority than"
      if (key != other.key) return key < other.key;
      return candidate > other.candidate;
    }
  };

  void Choose(int c) {
    SCANPLAN_CHECK(is_chosen_[c] == 0) << "candidate " << c << " chosen twice";
    is_chosen_[c] = 1;
    order_.push_back(c);
    chosen_list_.push_back(c);
    state_.Add(c);
  }
  void Drop(int c) {
    SCANPLAN_CHECK(is_chosen_[c] != 0) << "candidate " << c << " dropped but not chosen";
    is_chosen_[c] = 0;
    chosen_list_.erase(std::find(chosen_list_.begin(), chosen_list_.end(), c));
    state_.Remove(c);
  }
  double Cost(int c) const {
    return travel_.Of(candidates_[c].position, candidates_, chosen_list_, c);
  }

  std::span<const CandidateView> candidates_;
  const std::vector<std::vector<int>>& visible_;
  const SampleSet& samples_;
  CoverageState& state_;
  const TravelCost& travel_;
  const double rate_min_;
  std::vector<char> is_chosen_;
  std::vector<int> order_;        // every view ever chosen, in order (may repeat after swaps)
  std::vector<int> chosen_list_;  // the chosen set
  int greedy_views_ = 0;
  int removed_views_ = 0;
  int swaps_ = 0;
};

// Step 1: lazy greedy on gain per second. The nearest chosen view of every
// candidate is kept up to date; when it comes closer the candidate is
// queued again with its lower cost (its stale gain stays an estimate).
void GlobalSelection::Greedy() {
  const int n = static_cast<int>(candidates_.size());
  std::vector<double> nearest(n);
  std::vector<double> last_gain(n, 0.0);
  std::vector<int> version(n, 0);
  std::priority_queue<Entry> heap;
  for (int c = 0; c < n; ++c) {
    nearest[c] = travel_.FromStart(candidates_[c].position);
    last_gain[c] = state_.Gain(c);
    const double cost = travel_.FromDistance(std::isfinite(nearest[c]) ? nearest[c] : 0.0);
    if (last_gain[c] > 0.0) heap.push({.key = last_gain[c] / cost, .candidate = c, .version = 0});
  }
  while (!heap.empty()) {
    const Entry top = heap.top();
    heap.pop();
    if (top.version != version[top.candidate] || is_chosen_[top.candidate] != 0) continue;
    const int c = top.candidate;
    const double gain = state_.Gain(c);
    last_gain[c] = gain;
    if (!(gain > 0.0)) continue;
    const double cost = travel_.FromDistance(std::isfinite(nearest[c]) ? nearest[c] : 0.0);
    const Entry fresh{.key = gain / cost, .candidate = c, .version = ++version[c]};
    // Drop the stale heads first, so the comparison is against a live entry.
    while (!heap.empty() && heap.top().version != version[heap.top().candidate]) heap.pop();
    if (!heap.empty() && fresh < heap.top()) {
      heap.push(fresh);
      continue;
    }
    if (fresh.key < rate_min_) break;
    Choose(c);
    ++greedy_views_;
    const Eigen::Vector3d& at = candidates_[c].position;
    for (int u = 0; u < n; ++u) {
      if (is_chosen_[u] != 0) continue;
      const double d = (candidates_[u].position - at).norm();
      if (!(d < nearest[u])) continue;
      nearest[u] = d;
      if (last_gain[u] > 0.0) {
        heap.push({.key = last_gain[u] / travel_.FromDistance(d),
                   .candidate = u,
                   .version = ++version[u]});
      }
    }
  }
}

// Step 2 among `among` (chosen views): drops, lowest first, the views whose
// loss per second of cost is below rate_min (loss 0 always). Losses only
// grow as others go, so a stale loss is a lower bound (lazy, as the greedy).
// Returns how many it dropped.
int GlobalSelection::RemovalPass(const std::vector<int>& among) {
  struct Low {
    double key;
    int candidate;
    int version;
    bool operator<(const Low& other) const {  // "lower priority than": larger keys last
      if (key != other.key) return key > other.key;
      return candidate > other.candidate;
    }
  };
  std::priority_queue<Low> heap;
  std::vector<int> version(candidates_.size(), 0);
  auto rate = [&](int c) {
    const double loss = state_.Loss(c);
    return loss <= 0.0 ? -1.0 : loss / Cost(c);
  };
  const int n = static_cast<int>(candidates_.size());
  for (const int c : among) {  // existing photos (>= n) are never dropped
    if (c < n && is_chosen_[c] != 0) heap.push({.key = rate(c), .candidate = c, .version = 0});
  }
  int dropped = 0;
  while (!heap.empty()) {
    const Low top = heap.top();
    heap.pop();
    const int c = top.candidate;
    if (top.version != version[c] || is_chosen_[c] == 0) continue;
    const double fresh = rate(c);
    if (fresh > top.key) {  // stale: queue it again with its fresh rate
      heap.push({.key = fresh, .candidate = c, .version = ++version[c]});
      continue;
    }
    if (fresh >= 0.0 && fresh >= rate_min_) break;  // the lowest is worth its cost
    const std::vector<int> neighbours = state_.Neighbours(c);
    Drop(c);
    ++dropped;
    for (const int u : neighbours) {
      if (u < n && is_chosen_[u] != 0) {
        heap.push({.key = rate(u), .candidate = u, .version = ++version[u]});
      }
    }
  }
  removed_views_ += dropped;
  return dropped;
}

// Step 3: swaps; see the file comment.
void GlobalSelection::Swaps(const ViewSelectionOptions& options) {
  if (options.max_swap_passes == 0) return;
  const int n = static_cast<int>(candidates_.size());
  // Which candidates see each sample.
  std::vector<std::vector<int>> seen_by(samples_.positions.size());
  for (int c = 0; c < n; ++c) {
    for (const int s : visible_[c]) seen_by[s].push_back(c);
  }
  Timer timer;
  auto out_of_time = [&] {
    return options.swap_time_limit_s > 0.0 && timer.ElapsedSeconds() > options.swap_time_limit_s;
  };
  std::vector<int> hits(n, 0);
  for (int pass = 0; pass < options.max_swap_passes && !out_of_time(); ++pass) {
    bool improved = false;
    const std::vector<int> snapshot = chosen_list_;
    for (const int v : snapshot) {
      if (out_of_time()) break;
      if (is_chosen_[v] == 0) continue;
      const double cost_v = Cost(v);
      std::vector<uint8_t> before;
      before.reserve(visible_[v].size());
      for (const int s : visible_[v]) before.push_back(static_cast<uint8_t>(state_.Level(s)));
      Drop(v);
      // What only v gave: the samples whose level fell, and the candidates
      // that see most of them.
      std::vector<int> touched;
      for (size_t i = 0; i < visible_[v].size(); ++i) {
        const int s = visible_[v][i];
        if (state_.Level(s) >= before[i]) continue;
        for (const int c : seen_by[s]) {
          if (c == v || is_chosen_[c] != 0) continue;
          if (hits[c]++ == 0) touched.push_back(c);
        }
      }
      const double loss_v = state_.Gain(v);
      std::vector<int> tried = touched;
      std::sort(tried.begin(), tried.end(),
                [&](int a, int b) { return hits[a] != hits[b] ? hits[a] > hits[b] : a < b; });
      for (const int c : touched) hits[c] = 0;
      if (!(loss_v > 0.0)) {  // redundant: gone for good
        ++removed_views_;
        improved = true;
        continue;
      }
      if (static_cast<int>(tried.size()) > options.swap_candidates) {
        tried.resize(options.swap_candidates);
      }
      const double keep_value = loss_v - rate_min_ * cost_v;
      int best = -1;
      double best_delta = 1e-9 * std::max(1.0, loss_v);
      for (const int u : tried) {
        const double delta = state_.Gain(u) - rate_min_ * Cost(u) - keep_value;
        if (delta > best_delta) {
          best = u;
          best_delta = delta;
        }
      }
      if (best < 0) {
        Choose(v);
        order_.pop_back();  // v keeps its place in the order
        continue;
      }
      Choose(best);
      ++swaps_;
      improved = true;
      RemovalPass(state_.Neighbours(best));
    }
    if (!improved) break;
  }
}

}  // namespace

Status ViewSelectionOptions::Check() const {
  if (method != ViewSelectionMethod::kThesis && method != ViewSelectionMethod::kCoverage) {
    return InvalidArgumentError(
        fmt::format("ViewSelectionOptions::method = {} is not a ViewSelectionMethod (kThesis, "
                    "kCoverage)",
                    static_cast<int>(method)));
  }
  if (min_views_per_target < 1 || min_views_per_target > 1000) {
    return InvalidArgumentError(fmt::format(
        "ViewSelectionOptions::min_views_per_target = {} must be in [1, 1000] (SfM needs 2)",
        min_views_per_target));
  }
  if (!(min_triangulation_angle_deg >= 0.0 && min_triangulation_angle_deg <= 90.0)) {
    return InvalidArgumentError(fmt::format(
        "ViewSelectionOptions::min_triangulation_angle_deg = {} must be in [0, 90] degrees",
        min_triangulation_angle_deg));
  }
  if (!(line_of_sight_tolerance_m >= 0.0) || !std::isfinite(line_of_sight_tolerance_m)) {
    return InvalidArgumentError(
        fmt::format("ViewSelectionOptions::line_of_sight_tolerance_m = {} must be >= 0 and finite",
                    line_of_sight_tolerance_m));
  }
  if (!(image_margin >= 0.0 && image_margin < 0.5)) {
    return InvalidArgumentError(fmt::format(
        "ViewSelectionOptions::image_margin = {} must be in [0, 0.5) (a fraction of the image)",
        image_margin));
  }
  if (views_per_sample < 2 || views_per_sample > 100) {
    return InvalidArgumentError(fmt::format(
        "ViewSelectionOptions::views_per_sample = {} must be in [2, 100] (coverage needs two "
        "views)",
        views_per_sample));
  }
  if (!(max_incidence_deg > 0.0 && max_incidence_deg <= 90.0)) {
    return InvalidArgumentError(
        fmt::format("ViewSelectionOptions::max_incidence_deg = {} must be in (0, 90] degrees",
                    max_incidence_deg));
  }
  if (min_triangulation_angle_deg > 2.0 * max_incidence_deg) {
    return InvalidArgumentError(fmt::format(
        "ViewSelectionOptions::min_triangulation_angle_deg = {} can never be met: two views "
        "within max_incidence_deg = {} of a sample's normal are at most {} degrees apart",
        min_triangulation_angle_deg, max_incidence_deg, 2.0 * max_incidence_deg));
  }
  if (!(target_gsd_m_per_px > 0.0) || !std::isfinite(target_gsd_m_per_px)) {
    return InvalidArgumentError(
        fmt::format("ViewSelectionOptions::target_gsd_m_per_px = {} must be > 0 and finite",
                    target_gsd_m_per_px));
  }
  if (!(gsd_tolerance >= 1.0) || !std::isfinite(gsd_tolerance)) {
    return InvalidArgumentError(fmt::format(
        "ViewSelectionOptions::gsd_tolerance = {} must be >= 1 and finite", gsd_tolerance));
  }
  if (!(min_gain_footprint_fraction >= 0.0 && min_gain_footprint_fraction <= 1000.0)) {
    return InvalidArgumentError(
        fmt::format("ViewSelectionOptions::min_gain_footprint_fraction = {} must be in [0, 1000]",
                    min_gain_footprint_fraction));
  }
  const std::pair<const char*, double> positive[] = {{"service_time_s", service_time_s},
                                                     {"cruise_speed_mps", cruise_speed_mps},
                                                     {"acceleration_mps2", acceleration_mps2}};
  for (const auto& [name, value] : positive) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      return InvalidArgumentError(
          fmt::format("ViewSelectionOptions::{} = {} must be > 0 and finite", name, value));
    }
  }
  if (max_swap_passes < 0 || max_swap_passes > 100) {
    return InvalidArgumentError(fmt::format(
        "ViewSelectionOptions::max_swap_passes = {} must be in [0, 100]", max_swap_passes));
  }
  if (!(swap_time_limit_s >= 0.0) || !std::isfinite(swap_time_limit_s)) {
    return InvalidArgumentError(fmt::format(
        "ViewSelectionOptions::swap_time_limit_s = {} must be >= 0 and finite (0 = no limit)",
        swap_time_limit_s));
  }
  if (swap_candidates < 1 || swap_candidates > 10000) {
    return InvalidArgumentError(fmt::format(
        "ViewSelectionOptions::swap_candidates = {} must be in [1, 10000]", swap_candidates));
  }
  if (max_samples_per_target < 0 || max_samples_per_target > 1'000'000) {
    return InvalidArgumentError(
        fmt::format("ViewSelectionOptions::max_samples_per_target = {} must be in [0, 1000000] "
                    "(0 = all samples)",
                    max_samples_per_target));
  }
  return OkStatus();
}

StatusOr<ViewSelectionResult> SelectViews(std::span<const CandidateView> candidates,
                                          std::span<const ViewTarget> targets, const Camera& camera,
                                          const RayCaster& mesh,
                                          const ViewSelectionOptions& options,
                                          const SelectionContext& context) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(camera.Validate().WithContext("SelectViews: camera"));
  const int num_targets = static_cast<int>(targets.size());
  const int num_candidates = static_cast<int>(candidates.size());
  RETURN_IF_ERROR(CheckCandidates(candidates, num_targets));
  if (context.start && !context.start->allFinite()) {
    return InvalidArgumentError("SelectViews: the start (home) is not finite");
  }
  ASSIGN_OR_RETURN(std::vector<PosedView> views, PoseExisting(context.existing));
  // Candidates first, then the existing photos.
  std::vector<PosedView> all;
  all.reserve(candidates.size() + views.size());
  for (const CandidateView& c : candidates) {
    all.push_back({.camera = &camera, .cam_from_world = c.cam_from_world, .centre = c.position});
  }
  all.insert(all.end(), views.begin(), views.end());
  ViewSelectionResult result;
  Timer timer;
  auto mark = [&](const char* step) {
    result.seconds.emplace_back(step, timer.ElapsedSeconds());
    timer.Restart();
  };
  ASSIGN_OR_RETURN(const SampleSet samples, GatherSamples(targets, options.max_samples_per_target));
  const std::vector<SampleBall> balls = SampleBalls(samples, num_targets);
  const std::vector<std::vector<int>> visible =
      ComputeVisibility(all, samples, balls, mesh, options);
  mark("visibility");

  CoverageState state(samples, all, visible, options.min_triangulation_angle_deg,
                      options.views_per_sample);
  for (int e = num_candidates; e < static_cast<int>(all.size()); ++e) state.Add(e);
  for (size_t s = 0; s < samples.areas.size(); ++s) {
    if (state.Covered(static_cast<int>(s)) && samples.is_hypothesis[s] == 0) {
      result.existing_covered_area_m2 += samples.areas[s];
    }
  }

  std::vector<int> chosen;
  if (options.method == ViewSelectionMethod::kThesis) {
    // Thesis 2.3.3: a random subset of each cone (partial Fisher-Yates on one
    // engine, targets in order, so a seed fixes the choice).
    std::vector<std::vector<int>> members(targets.size());
    for (int c = 0; c < num_candidates; ++c) members[candidates[c].target].push_back(c);
    Random random(options.seed);
    for (int t = 0; t < num_targets; ++t) {
      std::vector<int> pool = members[t];
      const size_t take = std::min(pool.size(), static_cast<size_t>(options.min_views_per_target));
      for (size_t i = 0; i < take; ++i) {
        const size_t j = i + random.UniformInt(pool.size() - i);
        std::swap(pool[i], pool[j]);
        chosen.push_back(pool[i]);
        state.Add(pool[i]);
      }
    }
    mark("choice");
  } else {
    const double footprint = static_cast<double>(camera.width) * camera.height *
                             options.target_gsd_m_per_px * options.target_gsd_m_per_px;
    const double rate_min =
        options.min_gain_footprint_fraction * footprint / options.service_time_s;
    const TravelCost travel(options, context.start);
    GlobalSelection selection(candidates, visible, samples, state, travel, rate_min);
    selection.Greedy();
    mark("greedy");
    const std::vector<int> greedy = selection.Chosen();
    if (options.remove_redundant) selection.RemovalPass(greedy);
    mark("removal");
    selection.Swaps(options);
    mark("swaps");
    chosen = selection.Chosen();
    result.greedy_views = selection.greedy_views();
    result.removed_views = selection.removed_views();
    result.swaps = selection.swaps();
    const TravelCost cost(options, context.start);
    for (const int c : chosen) {
      result.estimated_time_s += cost.Of(candidates[c].position, candidates, chosen, c);
    }
  }

  result.chosen = chosen;
  result.total_area_m2 = samples.total_area;
  // Per sample: its level, and what every view together could reach.
  std::vector<std::vector<int>> seeing(samples.positions.size());
  for (int v = 0; v < static_cast<int>(all.size()); ++v) {
    for (const int s : visible[v]) seeing[s].push_back(v);
  }
  std::vector<char> target_seen(targets.size(), 0);
  for (int t = 0; t < num_targets; ++t) {
    for (int s = samples.begin[t]; s < samples.begin[t + 1]; ++s) {
      const double area = samples.is_hypothesis[s] != 0 ? 0.0 : samples.areas[s];
      if (state.Seen(s)) result.single_view_area_m2 += area;
      if (state.Covered(s)) result.covered_area_m2 += area;
      if (state.Covered(s) || state.CoveredBy(s, seeing[s])) {
        result.achievable_area_m2 += area;
      }
      for (const int v : seeing[s]) {
        if (v < num_candidates) target_seen[t] = 1;
      }
    }
  }
  for (int t = 0; t < num_targets; ++t) {
    if (target_seen[t] != 0 || samples.begin[t] == samples.begin[t + 1]) continue;
    double area = 0.0;
    for (int s = samples.begin[t]; s < samples.begin[t + 1]; ++s) {
      if (samples.is_hypothesis[s] == 0) area += samples.areas[s];
    }
    result.unseen_targets.push_back({.target = t, .area_m2 = area});
  }
  result.views_per_target.assign(targets.size(), 0);
  for (const int c : result.chosen) ++result.views_per_target[candidates[c].target];
  for (int c = 0; c < num_candidates; ++c) {
    result.num_visible_pairs += static_cast<int64_t>(visible[c].size());
  }
  mark("figures");
  return result;
}

}  // namespace scanplan
