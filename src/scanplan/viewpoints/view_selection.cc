#include "scanplan/viewpoints/view_selection.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <queue>
#include <utility>

#include "scanplan/geometry/point_kd_tree.h"
#include "scanplan/util/random.h"

namespace scanplan {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// All targets' samples in one flat array; target t owns the index range
// [begin[t], begin[t + 1]).
struct SampleSet {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3d> normals;  // unit
  std::vector<double> areas;
  std::vector<int> begin;
  double total_area = 0.0;
};

// A ball holding all samples of a target, for pruning targets that no
// candidate can resolve at the wanted GSD.
struct SampleBall {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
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
      set.total_area += area;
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

// visible[c]: the samples candidate c sees, ascending. One candidate per
// work item; the cheap tests (range, incidence, image) run before the ray.
std::vector<std::vector<int>> ComputeVisibility(std::span<const CandidateView> candidates,
                                                const SampleSet& samples,
                                                std::span<const SampleBall> balls,
                                                const Camera& camera, const RayCaster& mesh,
                                                const ViewSelectionOptions& options) {
  const double max_range =
      camera.DistanceForGsd(options.target_gsd_m_per_px * options.gsd_tolerance);
  const double cos_max_incidence = std::cos(options.max_incidence_deg / kRadToDeg);
  const double lift = mesh.surface_epsilon_m();
  const int num_targets = static_cast<int>(balls.size());
  const int num_candidates = static_cast<int>(candidates.size());
  // Targets near a candidate: ball centres within max_range + the largest
  // ball radius, then the exact ball test.
  std::vector<Eigen::Vector3d> centres(num_targets);
  double max_radius = 0.0;
  for (int t = 0; t < num_targets; ++t) {
    centres[t] = balls[t].centre;
    max_radius = std::max(max_radius, balls[t].radius);
  }
  const Vector3dCloud cloud{.points = &centres};
  PointKdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kPointKdTreeLeafSize));
  const double search_radius = max_range + max_radius;
  // nanoflann's radius is squared and exclusive: widen it a little.
  const double search_radius2 = search_radius * search_radius * (1.0 + 1e-9) + 1e-12;
  std::vector<std::vector<int>> visible(candidates.size());
#pragma omp parallel for schedule(dynamic, 4)
  for (int c = 0; c < num_candidates; ++c) {
    const CandidateView& view = candidates[c];
    const Eigen::Vector3d& centre = view.position;
    std::vector<int>& seen = visible[c];
    std::vector<std::pair<uint32_t, double>> near;
    if (num_targets > 0) {
      tree.radiusSearch(centre.data(), search_radius2, near,
                        nanoflann::SearchParams(32, 0.0f, false));
    }
    std::vector<int> near_targets;
    near_targets.reserve(near.size());
    for (const auto& item : near) near_targets.push_back(static_cast<int>(item.first));
    std::sort(near_targets.begin(), near_targets.end());  // samples stay ascending
    for (const int t : near_targets) {
      const int begin = samples.begin[t];
      const int end = samples.begin[t + 1];
      if (begin == end || (balls[t].centre - centre).norm() - balls[t].radius > max_range) {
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
        if (!camera.InImage(camera.ImgFromCam(point_in_cam))) continue;
        if (!mesh.SegmentClear(centre, point + lift * samples.normals[s])) continue;
        seen.push_back(s);
      }
    }
  }
  return visible;
}

// Area of the samples candidate c would still add: those seen by fewer
// than `saturation` chosen views.
double SaturatingGain(const std::vector<int>& seen, const SampleSet& samples,
                      const std::vector<int>& counts, int saturation) {
  double gain = 0.0;
  for (const int s : seen) {
    if (counts[s] < saturation) gain += samples.areas[s];
  }
  return gain;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToDeg;
}

// kCoverage step 1 for one target: the two of its candidates (indices into
// `members`) whose triangulation angle is in the band, or closest to it;
// among those the pair seeing most target area in both views; then the
// lowest indices. Both -1 with fewer than two members. O(k^2) pairs.
std::pair<int, int> BestPair(const std::vector<int>& members, const ViewTarget& target,
                             int target_begin, int target_end,
                             std::span<const CandidateView> candidates,
                             const std::vector<std::vector<int>>& visible, const SampleSet& samples,
                             const ViewSelectionOptions& options) {
  const int k = static_cast<int>(members.size());
  if (k < 2) return {-1, -1};
  const int num_samples = target_end - target_begin;
  const int words = (num_samples + 63) / 64;
  // Which of the target's own samples each member sees, as a bitset.
  std::vector<uint64_t> bits(static_cast<size_t>(k) * words, 0);
  std::vector<Eigen::Vector3d> directions(k);
  for (int i = 0; i < k; ++i) {
    const int c = members[i];
    directions[i] = (candidates[c].position - target.look_at).normalized();
    const std::vector<int>& seen = visible[c];
    for (auto it = std::lower_bound(seen.begin(), seen.end(), target_begin);
         it != seen.end() && *it < target_end; ++it) {
      const int local = *it - target_begin;
      bits[static_cast<size_t>(i) * words + local / 64] |= uint64_t{1} << (local % 64);
    }
  }
  std::pair<int, int> best = {-1, -1};
  double best_deviation = 0.0;
  double best_area = 0.0;
  for (int i = 0; i < k; ++i) {
    for (int j = i + 1; j < k; ++j) {
      const double angle = AngleDeg(directions[i], directions[j]);
      const double deviation = std::max({0.0, options.min_triangulation_angle_deg - angle,
                                         angle - options.max_triangulation_angle_deg});
      if (best.first >= 0 && deviation > best_deviation) continue;
      double area = 0.0;
      for (int w = 0; w < words; ++w) {
        uint64_t both =
            bits[static_cast<size_t>(i) * words + w] & bits[static_cast<size_t>(j) * words + w];
        while (both != 0) {
          const int bit = std::countr_zero(both);
          area += samples.areas[target_begin + w * 64 + bit];
          both &= both - 1;
        }
      }
      if (best.first < 0 || deviation < best_deviation ||
          (deviation == best_deviation && area > best_area)) {
        best = {i, j};
        best_deviation = deviation;
        best_area = area;
      }
    }
  }
  return {members[best.first], members[best.second]};
}

// Chooses views and keeps the per-sample view counts up to date.
class Chooser {
 public:
  Chooser(int num_candidates, int num_samples, const std::vector<std::vector<int>>& visible)
      : is_chosen_(num_candidates, 0), counts_(num_samples, 0), visible_(visible) {}

  void Choose(int c) {
    SCANPLAN_CHECK(!is_chosen_[c]) << "candidate " << c << " chosen twice";
    is_chosen_[c] = 1;
    chosen_.push_back(c);
    for (const int s : visible_[c]) ++counts_[s];
  }
  bool IsChosen(int c) const { return is_chosen_[c] != 0; }
  const std::vector<int>& Counts() const { return counts_; }
  std::vector<int> TakeChosen() { return std::move(chosen_); }

 private:
  std::vector<char> is_chosen_;
  std::vector<int> counts_;
  std::vector<int> chosen_;
  const std::vector<std::vector<int>>& visible_;
};

// kCoverage step 2: lazy greedy (Minoux 1978). Gains only shrink as views
// are chosen (the coverage is submodular), so a stale gain is an upper
// bound; the top of the heap is chosen once its gain is fresh. Heap order
// is (gain desc, index asc), which gives exactly the plain greedy's choice
// with ties to the lowest index.
void GreedyCoverage(int num_candidates, const std::vector<std::vector<int>>& visible,
                    const SampleSet& samples, const Camera& camera,
                    const ViewSelectionOptions& options, Chooser& chooser) {
  struct Entry {
    double gain;
    int candidate;
    bool operator<(const Entry& other) const {  // "lower priority than"
      if (gain != other.gain) return gain < other.gain;
      return candidate > other.candidate;
    }
  };
  const double threshold = options.min_gain_footprint_fraction * camera.width * camera.height *
                           options.target_gsd_m_per_px * options.target_gsd_m_per_px;
  std::priority_queue<Entry> heap;
  for (int c = 0; c < num_candidates; ++c) {
    if (chooser.IsChosen(c)) continue;
    const double gain = SaturatingGain(visible[c], samples, chooser.Counts(), options.saturation);
    if (gain > 0.0) heap.push(Entry{.gain = gain, .candidate = c});
  }
  while (!heap.empty()) {
    const Entry top = heap.top();
    heap.pop();
    const double gain =
        SaturatingGain(visible[top.candidate], samples, chooser.Counts(), options.saturation);
    if (gain != top.gain) {  // stale: re-queue with the fresh gain
      if (gain > 0.0) heap.push(Entry{.gain = gain, .candidate = top.candidate});
      continue;
    }
    if (gain <= 0.0 || gain < threshold) break;
    chooser.Choose(top.candidate);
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
  if (!(min_triangulation_angle_deg >= 0.0 &&
        min_triangulation_angle_deg <= max_triangulation_angle_deg &&
        max_triangulation_angle_deg <= 180.0)) {
    return InvalidArgumentError(
        fmt::format("ViewSelectionOptions::min_triangulation_angle_deg = {} and "
                    "max_triangulation_angle_deg = {} must satisfy 0 <= min <= max <= 180",
                    min_triangulation_angle_deg, max_triangulation_angle_deg));
  }
  if (!(max_incidence_deg > 0.0 && max_incidence_deg <= 90.0)) {
    return InvalidArgumentError(
        fmt::format("ViewSelectionOptions::max_incidence_deg = {} must be in (0, 90] degrees",
                    max_incidence_deg));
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
  if (saturation < 1 || saturation > 1000) {
    return InvalidArgumentError(
        fmt::format("ViewSelectionOptions::saturation = {} must be in [1, 1000]", saturation));
  }
  if (!(min_gain_footprint_fraction >= 0.0 && min_gain_footprint_fraction <= 1000.0)) {
    return InvalidArgumentError(
        fmt::format("ViewSelectionOptions::min_gain_footprint_fraction = {} must be in [0, 1000]",
                    min_gain_footprint_fraction));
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
                                          const ViewSelectionOptions& options) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(camera.Validate().WithContext("SelectViews: camera"));
  const int num_targets = static_cast<int>(targets.size());
  const int num_candidates = static_cast<int>(candidates.size());
  RETURN_IF_ERROR(CheckCandidates(candidates, num_targets));
  ASSIGN_OR_RETURN(const SampleSet samples, GatherSamples(targets, options.max_samples_per_target));
  const std::vector<SampleBall> balls = SampleBalls(samples, num_targets);

  const std::vector<std::vector<int>> visible =
      ComputeVisibility(candidates, samples, balls, camera, mesh, options);

  // Each target's candidates, ascending.
  std::vector<std::vector<int>> members(targets.size());
  for (int c = 0; c < num_candidates; ++c) members[candidates[c].target].push_back(c);

  Chooser chooser(num_candidates, static_cast<int>(samples.positions.size()), visible);
  if (options.method == ViewSelectionMethod::kThesis) {
    // Thesis 2.3.3: a random subset of each cone (partial Fisher-Yates on one
    // engine, targets in order, so a seed fixes the choice).
    Random random(options.seed);
    for (int t = 0; t < num_targets; ++t) {
      std::vector<int> pool = members[t];
      const size_t take = std::min(pool.size(), static_cast<size_t>(options.min_views_per_target));
      for (size_t i = 0; i < take; ++i) {
        const size_t j = i + random.UniformInt(pool.size() - i);
        std::swap(pool[i], pool[j]);
        chooser.Choose(pool[i]);
      }
    }
  } else {
    // Step 1: the pairs depend only on each target's own candidates, so
    // they are found in parallel; choosing them (and the extra views when
    // min_views_per_target > 2, by saturating gain) is serial, in target
    // order.
    std::vector<std::pair<int, int>> pairs(targets.size(), {-1, -1});
    if (options.min_views_per_target >= 2) {
#pragma omp parallel for schedule(dynamic, 1)
      for (int t = 0; t < num_targets; ++t) {
        pairs[t] = BestPair(members[t], targets[t], samples.begin[t], samples.begin[t + 1],
                            candidates, visible, samples, options);
      }
    }
    for (int t = 0; t < num_targets; ++t) {
      int taken = 0;
      if (pairs[t].first >= 0) {
        chooser.Choose(pairs[t].first);
        chooser.Choose(pairs[t].second);
        taken = 2;
      }
      const int want = std::min(options.min_views_per_target, static_cast<int>(members[t].size()));
      for (; taken < want; ++taken) {
        int best = -1;
        double best_gain = -1.0;
        for (const int c : members[t]) {
          if (chooser.IsChosen(c)) continue;
          const double gain =
              SaturatingGain(visible[c], samples, chooser.Counts(), options.saturation);
          if (gain > best_gain) {
            best = c;
            best_gain = gain;
          }
        }
        chooser.Choose(best);
      }
    }
    // Step 2.
    GreedyCoverage(num_candidates, visible, samples, camera, options, chooser);
  }

  ViewSelectionResult result;
  result.chosen = chooser.TakeChosen();
  result.total_area_m2 = samples.total_area;
  for (size_t s = 0; s < samples.areas.size(); ++s) {
    const int count = chooser.Counts()[s];
    if (count >= 1) result.single_view_area_m2 += samples.areas[s];
    if (count >= 2) result.covered_area_m2 += samples.areas[s];
  }
  result.views_per_target.assign(targets.size(), 0);
  result.triangulation_angle_deg.assign(targets.size(), 0.0);
  std::vector<int> first_view(targets.size(), -1);
  for (const int c : result.chosen) {
    const int t = candidates[c].target;
    if (++result.views_per_target[t] == 1) {
      first_view[t] = c;
    } else if (result.views_per_target[t] == 2) {
      result.triangulation_angle_deg[t] =
          AngleDeg(candidates[first_view[t]].position - targets[t].look_at,
                   candidates[c].position - targets[t].look_at);
    }
  }
  for (const std::vector<int>& seen : visible) {
    result.num_visible_pairs += static_cast<int64_t>(seen.size());
  }
  return result;
}

}  // namespace scanplan
