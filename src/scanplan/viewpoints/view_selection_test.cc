#include "scanplan/viewpoints/view_selection.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <set>
#include <vector>

#include "scanplan/geometry/drone_pose.h"
#include "scanplan/geometry/primitives.h"
#include "scanplan/util/random.h"
#include "scanplan/viewpoints/test_scene.h"

namespace scanplan {
namespace {

using ::testing::HasSubstr;

using viewpoints_test::Box;
using viewpoints_test::Build;
using viewpoints_test::kDegToRad;
using viewpoints_test::TestCamera;

// Adds a grid of nx x ny samples, 0.25 m^2 each, on a plane through
// `centre` spanned by unit vectors u and v (4 m x 3 m for 8 x 6).
void AddSamples(ViewTarget& target, const Eigen::Vector3d& centre, const Eigen::Vector3d& u,
                const Eigen::Vector3d& v, const Eigen::Vector3d& normal, int nu = 8, int nv = 6) {
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      target.sample_positions.push_back(centre + (0.5 * i + 0.25 - 0.25 * nu) * u +
                                        (0.5 * j + 0.25 - 0.25 * nv) * v);
      target.sample_normals.push_back(normal);
      target.sample_areas.push_back(0.25);
    }
  }
}

// The box's +x face centre, with 48 samples over y in [3, 7], z in [3.5, 6.5]:
// from any candidate (5.54 m out, within 40 degrees of +x) they are in the
// image, within 60 degrees of incidence and within 1.5x the target GSD.
ViewTarget FrontTarget() {
  ViewTarget target{.look_at = Eigen::Vector3d(10, 5, 5), .normal = Eigen::Vector3d::UnitX()};
  AddSamples(target, target.look_at, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
             Eigen::Vector3d::UnitX());
  return target;
}

// The +y face centre, samples likewise.
ViewTarget SideTarget() {
  ViewTarget target{.look_at = Eigen::Vector3d(5, 10, 5), .normal = Eigen::Vector3d::UnitY()};
  AddSamples(target, target.look_at, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(),
             Eigen::Vector3d::UnitY());
  return target;
}

struct Scene {
  std::unique_ptr<RayCaster> mesh;
  Camera camera = TestCamera();
  std::vector<ViewTarget> targets;
  std::vector<CandidateView> candidates;
};

Scene MakeScene(std::vector<ViewTarget> targets, const TriangleMesh& mesh = Box()) {
  Scene scene;
  scene.mesh = Build(mesh);
  scene.targets = std::move(targets);
  StatusOr<std::vector<CandidateView>> candidates =
      CameraCones(scene.targets, scene.camera, *scene.mesh, Polygon2d{},
                  CameraConeOptions{.num_sphere_points = 300});  // 35 per cone
  SCANPLAN_CHECK_OK(candidates.status());
  scene.candidates = std::move(candidates).value();
  return scene;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDegToRad;
}

TEST(ViewSelectionOptionsTest, DefaultsAreValid) {
  EXPECT_TRUE(ViewSelectionOptions{}.Check().ok());
}

TEST(ViewSelectionOptionsTest, CheckNamesTheBrokenRule) {
  struct Case {
    ViewSelectionOptions options;
    const char* substring;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Case cases[] = {
      {{.method = static_cast<ViewSelectionMethod>(7)}, "method = 7"},
      {{.min_views_per_target = 0}, "min_views_per_target = 0"},
      {{.min_triangulation_angle_deg = -1}, "min_triangulation_angle_deg = -1"},
      {{.min_triangulation_angle_deg = 100}, "min_triangulation_angle_deg = 100"},
      {{.views_per_sample = 1}, "views_per_sample = 1"},
      {{.min_triangulation_angle_deg = 80, .max_incidence_deg = 30}, "can never be met"},
      {{.image_margin = 0.5}, "image_margin = 0.5"},
      {{.line_of_sight_tolerance_m = -1}, "line_of_sight_tolerance_m = -1"},
      {{.max_incidence_deg = 0}, "max_incidence_deg = 0"},
      {{.max_incidence_deg = 95}, "max_incidence_deg = 95"},
      {{.target_gsd_m_per_px = -0.01}, "target_gsd_m_per_px = -0.01"},
      {{.gsd_tolerance = 0.5}, "gsd_tolerance = 0.5"},
      {{.gsd_tolerance = nan}, "gsd_tolerance = nan"},
      {{.min_gain_footprint_fraction = 1500}, "min_gain_footprint_fraction = 1500"},
      {{.min_gain_footprint_fraction = nan}, "min_gain_footprint_fraction = nan"},
      {{.service_time_s = 0}, "service_time_s = 0"},
      {{.cruise_speed_mps = -1}, "cruise_speed_mps = -1"},
      {{.acceleration_mps2 = nan}, "acceleration_mps2 = nan"},
      {{.max_swap_passes = -1}, "max_swap_passes = -1"},
      {{.swap_time_limit_s = -1}, "swap_time_limit_s = -1"},
      {{.swap_candidates = 0}, "swap_candidates = 0"},
      {{.max_samples_per_target = -1}, "max_samples_per_target = -1"},
  };
  for (const Case& c : cases) {
    const Status status = c.options.Check();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << c.substring;
    EXPECT_THAT(status.message(), HasSubstr("ViewSelectionOptions::"));
    EXPECT_THAT(status.message(), HasSubstr(c.substring));
  }
}

TEST(SelectViewsTest, ThesisPicksTwoRandomViewsPerTarget) {
  const Scene scene = MakeScene({FrontTarget(), SideTarget()});
  ASSERT_GT(scene.candidates.size(), 50u);
  const ViewSelectionOptions options{.method = ViewSelectionMethod::kThesis, .seed = 7};
  const StatusOr<ViewSelectionResult> result =
      SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->chosen.size(), 4u);
  EXPECT_EQ(result->views_per_target, (std::vector<int>{2, 2}));
  EXPECT_EQ(scene.candidates[result->chosen[0]].target, 0);
  EXPECT_EQ(scene.candidates[result->chosen[1]].target, 0);
  EXPECT_EQ(scene.candidates[result->chosen[2]].target, 1);
  EXPECT_EQ(scene.candidates[result->chosen[3]].target, 1);
  EXPECT_NE(result->chosen[0], result->chosen[1]);
  EXPECT_NE(result->chosen[2], result->chosen[3]);
  EXPECT_DOUBLE_EQ(result->total_area_m2, 2 * 48 * 0.25);

  // The same seed gives the same views; some other seed gives others.
  const StatusOr<ViewSelectionResult> again =
      SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh, options);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->chosen, result->chosen);
  bool differs = false;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    ViewSelectionOptions other = options;
    other.seed = seed;
    const StatusOr<ViewSelectionResult> r =
        SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh, other);
    ASSERT_TRUE(r.ok());
    differs = differs || r->chosen != result->chosen;
  }
  EXPECT_TRUE(differs);
}

// The tests' geometry is derived for the evaluation's limits (60 degrees,
// 1.5 x the GSD, the whole image), without the planning margins of the
// defaults.
ViewSelectionOptions EvaluationLimits(ViewSelectionOptions options = {}) {
  options.max_incidence_deg = 60.0;
  options.gsd_tolerance = 1.5;
  options.image_margin = 0.0;
  return options;
}

TEST(SelectViewsTest, CoverageSeesTheFaceWithTwoViewsFarEnoughApart) {
  const Scene scene = MakeScene({FrontTarget()});
  const StatusOr<ViewSelectionResult> result =
      SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh, EvaluationLimits());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_DOUBLE_EQ(result->total_area_m2, 12.0);
  // Every sample is in every candidate's view: two views cover it all, and
  // nothing is left to add.
  EXPECT_DOUBLE_EQ(result->covered_area_m2, 12.0);
  EXPECT_DOUBLE_EQ(result->single_view_area_m2, 12.0);
  EXPECT_DOUBLE_EQ(result->achievable_area_m2, 12.0);
  EXPECT_DOUBLE_EQ(result->existing_covered_area_m2, 0.0);
  EXPECT_TRUE(result->unseen_targets.empty());
  // The 48 samples are scored on max_samples_per_target = 32 of them.
  EXPECT_EQ(result->num_visible_pairs, static_cast<int64_t>(scene.candidates.size()) * 32);
  ASSERT_EQ(result->chosen.size(), 2u);
  EXPECT_EQ(result->views_per_target, (std::vector<int>{2}));
  // At every sample the two are at least the triangulation angle apart.
  const Eigen::Vector3d a = scene.candidates[result->chosen[0]].position;
  const Eigen::Vector3d b = scene.candidates[result->chosen[1]].position;
  for (const Eigen::Vector3d& p : scene.targets[0].sample_positions) {
    EXPECT_GE(AngleDeg(a - p, b - p), 5.0);
  }
}

TEST(SelectViewsTest, SamplesPerTargetAreCappedKeepingTheArea) {
  // FrontTarget has 48 samples of 0.25 m^2 that every candidate sees: all 48
  // are scored with no cap, 5 with a cap of 5, and the area is 12 m^2 either
  // way (each of the 5 stands for 12 / 5 m^2).
  const Scene scene = MakeScene({FrontTarget()});
  const int64_t num_candidates = static_cast<int64_t>(scene.candidates.size());
  for (const auto& [cap, scored] : {std::pair{0, 48}, std::pair{5, 5}, std::pair{48, 48}}) {
    const StatusOr<ViewSelectionResult> result =
        SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh,
                    EvaluationLimits({.max_samples_per_target = cap}));
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    EXPECT_EQ(result->num_visible_pairs, num_candidates * scored) << "cap " << cap;
    EXPECT_NEAR(result->total_area_m2, 12.0, 1e-12) << "cap " << cap;
    EXPECT_NEAR(result->covered_area_m2, 12.0, 1e-12) << "cap " << cap;
  }
}

TEST(SelectViewsTest, AWidePatchGetsViewsUntilNoneAddsEnough) {
  // A wider sample patch (8 m x 5 m, y in [1, 9], z in [2.5, 7.5]) does not
  // fit in one image: the greedy adds views until every sample the
  // candidates can cover is covered (min gain 0), or stops earlier with a
  // higher least worth.
  ViewTarget target{.look_at = Eigen::Vector3d(10, 5, 5), .normal = Eigen::Vector3d::UnitX()};
  AddSamples(target, target.look_at, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
             Eigen::Vector3d::UnitX(), 16, 10);
  const Scene scene = MakeScene({target});
  const StatusOr<ViewSelectionResult> all =
      SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh,
                  EvaluationLimits({.min_gain_footprint_fraction = 0.0}));
  const StatusOr<ViewSelectionResult> few =
      SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh,
                  EvaluationLimits({.min_gain_footprint_fraction = 0.5}));
  ASSERT_TRUE(all.ok() && few.ok());
  EXPECT_GT(all->chosen.size(), 2u);
  EXPECT_DOUBLE_EQ(all->covered_area_m2, all->achievable_area_m2);
  EXPECT_LT(few->chosen.size(), all->chosen.size());
  EXPECT_LT(few->covered_area_m2, all->covered_area_m2);
  std::set<int> unique(all->chosen.begin(), all->chosen.end());
  EXPECT_EQ(unique.size(), all->chosen.size());
}

TEST(SelectViewsTest, BackFacingAndOccludedSamplesAreNotCovered) {
  // Target 0 also carries samples on the box's -x face (normal -x, seen
  // from no candidate). On its +x face a post, x in [10, 10.1],
  // y in [3, 4], z in [3.5, 6.5], covers the two sample columns y = 3.25
  // and 3.75 (12 samples, 3 m^2) and hides them from every view; it is too
  // thin to block the look-at or the samples at y >= 4.25 (the cone leans
  // at most 40 degrees: 0.1 m * tan 40 = 0.084 m < 0.25 m).
  ViewTarget target = FrontTarget();
  AddSamples(target, Eigen::Vector3d(0, 5, 5), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
             -Eigen::Vector3d::UnitX());
  TriangleMesh mesh = Box();
  mesh.Append(MakeBox(Eigen::Vector3d(10, 3, 3.5), Eigen::Vector3d(10.1, 4, 6.5)));
  Scene scene = MakeScene({target}, mesh);
  ASSERT_EQ(scene.candidates.size(), MakeScene({FrontTarget()}).candidates.size());
  const StatusOr<ViewSelectionResult> result =
      SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh, EvaluationLimits());
  ASSERT_TRUE(result.ok());
  EXPECT_DOUBLE_EQ(result->total_area_m2, 24.0);
  EXPECT_DOUBLE_EQ(result->covered_area_m2, 9.0);
  EXPECT_DOUBLE_EQ(result->single_view_area_m2, 9.0);
}

TEST(SelectViewsTest, ThesisTakesMoreViewsPerTargetAndNoCandidatesGiveNone) {
  const Scene scene = MakeScene({FrontTarget(), SideTarget()});
  const StatusOr<ViewSelectionResult> three = SelectViews(
      scene.candidates, scene.targets, scene.camera, *scene.mesh,
      ViewSelectionOptions{.method = ViewSelectionMethod::kThesis, .min_views_per_target = 3});
  ASSERT_TRUE(three.ok());
  EXPECT_EQ(three->views_per_target, (std::vector<int>{3, 3}));

  const StatusOr<ViewSelectionResult> none =
      SelectViews({}, scene.targets, scene.camera, *scene.mesh, ViewSelectionOptions{});
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->chosen.empty());
  EXPECT_EQ(none->views_per_target, (std::vector<int>{0, 0}));
  EXPECT_DOUBLE_EQ(none->covered_area_m2, 0.0);
  EXPECT_DOUBLE_EQ(none->total_area_m2, 24.0);
  // No candidate sees either target: both are listed with their area.
  ASSERT_EQ(none->unseen_targets.size(), 2u);
  EXPECT_EQ(none->unseen_targets[1].target, 1);
  EXPECT_DOUBLE_EQ(none->unseen_targets[1].area_m2, 12.0);
}

TEST(SelectViewsTest, SameResultForAnyThreadCount) {
  ViewTarget wide{.look_at = Eigen::Vector3d(10, 5, 5), .normal = Eigen::Vector3d::UnitX()};
  AddSamples(wide, wide.look_at, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
             Eigen::Vector3d::UnitX(), 16, 10);
  const Scene scene = MakeScene({wide, SideTarget()});
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const StatusOr<ViewSelectionResult> one = SelectViews(
      scene.candidates, scene.targets, scene.camera, *scene.mesh, ViewSelectionOptions{});
  omp_set_num_threads(3);
  const StatusOr<ViewSelectionResult> three = SelectViews(
      scene.candidates, scene.targets, scene.camera, *scene.mesh, ViewSelectionOptions{});
  omp_set_num_threads(threads);
  ASSERT_TRUE(one.ok() && three.ok());
  EXPECT_EQ(one->chosen, three->chosen);
  EXPECT_EQ(one->covered_area_m2, three->covered_area_m2);
}

// ---- Against brute force. Candidates in front of the box's +x face
// (x = 10), at the 1 cm GSD distance, aimed at random points of it; samples
// on a 0.5 m grid over y in [0, 10], z in [2, 8]. Candidates are at least
// 1.5 m apart, so any two seeing a sample (within 1.5 x 5.54 m) are more
// than 5 degrees apart there: f is then the saturating count min(2, views)
// per sample, a submodular cover, and the greedy's count is within
// H(max_v f({v})) of the optimum (Wolsey 1982).
struct WallCase {
  Scene scene;
  std::vector<std::vector<int>> seen;  // per candidate, the sample indices
};

WallCase MakeWallCase(uint64_t seed, int num_candidates) {
  WallCase wall;
  wall.scene.mesh = Build(Box());
  ViewTarget target{.look_at = Eigen::Vector3d(10, 5, 5), .normal = Eigen::Vector3d::UnitX()};
  AddSamples(target, target.look_at, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
             Eigen::Vector3d::UnitX(), 20, 12);
  wall.scene.targets = {target};
  Random random(seed);
  const Camera& camera = wall.scene.camera;
  const double distance = camera.DistanceForGsd(0.01);
  while (static_cast<int>(wall.scene.candidates.size()) < num_candidates) {
    const Eigen::Vector3d position(10 + distance * random.Uniform(0.9, 1.1), random.Uniform(-1, 11),
                                   random.Uniform(3, 7));
    bool far = true;
    for (const CandidateView& c : wall.scene.candidates) {
      far = far && (c.position - position).norm() >= 1.5;
    }
    if (!far) continue;
    const Eigen::Vector3d look_at(10, random.Uniform(1, 9), random.Uniform(3, 7));
    const YawPitch yaw_pitch = YawPitchFromDirection(look_at - position);
    wall.scene.candidates.push_back({.position = position,
                                     .look_at = look_at,
                                     .target = 0,
                                     .cam_from_world = CamFromWorldFromYawPitch(
                                         position, yaw_pitch.yaw_deg, yaw_pitch.gimbal_pitch_deg),
                                     .yaw_deg = yaw_pitch.yaw_deg,
                                     .gimbal_pitch_deg = yaw_pitch.gimbal_pitch_deg});
  }
  // The oracle: in front, in the image, within 60 degrees and 1.5 x the GSD
  // (a convex box occludes nothing on its own face from outside).
  const double max_range = 1.5 * distance;
  for (const CandidateView& c : wall.scene.candidates) {
    std::vector<int> seen;
    for (size_t s = 0; s < target.sample_positions.size(); ++s) {
      const Eigen::Vector3d& p = target.sample_positions[s];
      const Eigen::Vector3d to_camera = c.position - p;
      const Eigen::Vector3d in_cam = c.cam_from_world * p;
      if (to_camera.norm() <= max_range && to_camera.normalized().x() >= std::cos(60 * kDegToRad) &&
          in_cam.z() > 0 && camera.InImage(camera.ImgFromCam(in_cam))) {
        seen.push_back(static_cast<int>(s));
      }
    }
    wall.seen.push_back(std::move(seen));
  }
  return wall;
}

// f in half-sample units: sum over samples of min(2, views of `set`).
int CoverUnits(const WallCase& wall, const std::vector<int>& set) {
  std::vector<int> count(wall.scene.targets[0].sample_positions.size(), 0);
  for (const int c : set) {
    for (const int s : wall.seen[c]) ++count[s];
  }
  int units = 0;
  for (const int n : count) units += std::min(n, 2);
  return units;
}

TEST(SelectViewsTest, GreedyAndRemovalAgainstExhaustiveSearch) {
  const ViewSelectionOptions exact = EvaluationLimits(
      {.min_gain_footprint_fraction = 0.0, .travel_in_cost = false, .max_samples_per_target = 0});
  ViewSelectionOptions greedy_only = exact;
  greedy_only.remove_redundant = false;
  greedy_only.max_swap_passes = 0;
  int optimal = 0;   // walls where greedy + removal found the optimum
  int improved = 0;  // walls where removal or swaps beat the greedy
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    const WallCase wall = MakeWallCase(seed, 12);
    const int n = static_cast<int>(wall.scene.candidates.size());
    std::vector<int> everything(n);
    for (int c = 0; c < n; ++c) everything[c] = c;
    const int best_units = CoverUnits(wall, everything);
    // The fewest views that reach it, over all 4,096 subsets.
    int optimum = n;
    int max_single = 0;
    for (uint32_t mask = 0; mask < (1u << n); ++mask) {
      std::vector<int> set;
      for (int c = 0; c < n; ++c) {
        if ((mask >> c) & 1u) set.push_back(c);
      }
      if (static_cast<int>(set.size()) >= optimum) continue;
      if (CoverUnits(wall, set) == best_units) optimum = static_cast<int>(set.size());
    }
    for (int c = 0; c < n; ++c) max_single = std::max(max_single, CoverUnits(wall, {c}));
    double harmonic = 0.0;
    for (int k = 1; k <= max_single; ++k) harmonic += 1.0 / k;

    const Scene& scene = wall.scene;
    const StatusOr<ViewSelectionResult> greedy =
        SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh, greedy_only);
    const StatusOr<ViewSelectionResult> full =
        SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh, exact);
    ASSERT_TRUE(greedy.ok() && full.ok()) << "seed " << seed;
    // Both reach what every candidate together reaches, by the oracle too.
    EXPECT_EQ(CoverUnits(wall, greedy->chosen), best_units) << "seed " << seed;
    EXPECT_EQ(CoverUnits(wall, full->chosen), best_units) << "seed " << seed;
    EXPECT_DOUBLE_EQ(full->covered_area_m2, full->achievable_area_m2) << "seed " << seed;
    // Removal never loses coverage and never adds views.
    EXPECT_DOUBLE_EQ(full->covered_area_m2, greedy->covered_area_m2) << "seed " << seed;
    EXPECT_LE(full->chosen.size(), greedy->chosen.size()) << "seed " << seed;
    // Within the greedy bound of the optimum; and no chosen view is
    // redundant.
    EXPECT_GE(static_cast<int>(full->chosen.size()), optimum) << "seed " << seed;
    EXPECT_LE(static_cast<double>(full->chosen.size()), harmonic * optimum) << "seed " << seed;
    if (static_cast<int>(full->chosen.size()) == optimum) ++optimal;
    if (full->chosen.size() < greedy->chosen.size()) ++improved;
    for (size_t i = 0; i < full->chosen.size(); ++i) {
      std::vector<int> others = full->chosen;
      others.erase(others.begin() + static_cast<std::ptrdiff_t>(i));
      EXPECT_LT(CoverUnits(wall, others), best_units) << "seed " << seed << " view " << i;
    }
  }
  // The bound is loose (H ~ 5.5 here); measured on these 12 walls, greedy
  // plus removal is the optimum on 12 and beats the greedy alone on one
  // (seed 4: 9 -> 8 views, the optimum). A regression guard, not a theorem.
  EXPECT_GE(optimal, 11);
  EXPECT_GE(improved, 1);
}

TEST(SelectViewsTest, RemovalDropsWhatLaterViewsMadeRedundant) {
  // Over many random walls the removal step drops views in some of them
  // (the greedy's early, wide views that later ones cover twice over), and
  // the coverage stays the same in all of them.
  const ViewSelectionOptions exact = EvaluationLimits({.min_gain_footprint_fraction = 0.0,
                                                       .travel_in_cost = false,
                                                       .max_swap_passes = 0,
                                                       .max_samples_per_target = 0});
  ViewSelectionOptions greedy_only = exact;
  greedy_only.remove_redundant = false;
  int dropped = 0;
  for (uint64_t seed = 100; seed < 140; ++seed) {
    const WallCase wall = MakeWallCase(seed, 16);
    const Scene& scene = wall.scene;
    const auto greedy =
        SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh, greedy_only);
    const auto pruned =
        SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh, exact);
    ASSERT_TRUE(greedy.ok() && pruned.ok());
    EXPECT_DOUBLE_EQ(pruned->covered_area_m2, greedy->covered_area_m2) << "seed " << seed;
    EXPECT_EQ(pruned->removed_views,
              static_cast<int>(greedy->chosen.size() - pruned->chosen.size()));
    dropped += pruned->removed_views;
  }
  EXPECT_GT(dropped, 0);
}

TEST(SelectViewsTest, AFarViewThatAddsLittleIsNotWorthItsTravel) {
  // FrontTarget near the start, and one 0.25 m^2 sample on a 1 m box 40 m
  // away. Its views add 0.125 m^2 each: 0.042 m^2/s for 3 s of service,
  // above a least worth of 0.02 m^2/s (0.00195 of the 30.72 m^2 footprint
  // per 3 s); with the ~35 m of travel (3 + 35 / 5 + 5 / 2 = 12.5 s) it is
  // 0.01 m^2/s, below it.
  TriangleMesh mesh = Box();
  mesh.Append(MakeBox(Eigen::Vector3d(50, 0, 0), Eigen::Vector3d(51, 1, 1)));
  ViewTarget far{.look_at = Eigen::Vector3d(51, 0.5, 0.5), .normal = Eigen::Vector3d::UnitX()};
  far.sample_positions = {far.look_at};
  far.sample_normals = {Eigen::Vector3d::UnitX()};
  far.sample_areas = {0.25};
  const Scene scene = MakeScene({FrontTarget(), far}, mesh);
  const SelectionContext context{.start = Eigen::Vector3d(16, 5, 5)};
  ViewSelectionOptions options = EvaluationLimits({.min_gain_footprint_fraction = 0.00195});
  const auto with_travel =
      SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh, options, context);
  options.travel_in_cost = false;
  const auto without =
      SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh, options, context);
  ASSERT_TRUE(with_travel.ok() && without.ok());
  EXPECT_EQ(with_travel->views_per_target[1], 0);
  EXPECT_EQ(without->views_per_target[1], 2);
  EXPECT_DOUBLE_EQ(with_travel->covered_area_m2, 12.0);
  EXPECT_DOUBLE_EQ(without->covered_area_m2, 12.25);
  EXPECT_GT(with_travel->estimated_time_s, 0.0);
}

TEST(SelectViewsTest, PhotosAlreadyTakenCountAndCostNothing) {
  // Every candidate sees all of FrontTarget: one photo taken already leaves
  // one view to choose; two taken far enough apart leave none.
  const Scene scene = MakeScene({FrontTarget()});
  auto photo = [&](int c) {
    return ObservingCamera{.camera = scene.camera,
                           .cam_from_world = scene.candidates[c].cam_from_world};
  };
  const std::vector<ObservingCamera> one = {photo(0)};
  const auto after_one = SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh,
                                     EvaluationLimits(), {.existing = one});
  ASSERT_TRUE(after_one.ok()) << after_one.status().ToString();
  EXPECT_EQ(after_one->chosen.size(), 1u);
  EXPECT_DOUBLE_EQ(after_one->existing_covered_area_m2, 0.0);
  EXPECT_DOUBLE_EQ(after_one->covered_area_m2, 12.0);
  const int last = static_cast<int>(scene.candidates.size()) - 1;
  const std::vector<ObservingCamera> two = {photo(0), photo(last)};
  const auto after_two = SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh,
                                     EvaluationLimits(), {.existing = two});
  ASSERT_TRUE(after_two.ok());
  EXPECT_TRUE(after_two->chosen.empty());
  EXPECT_DOUBLE_EQ(after_two->existing_covered_area_m2, 12.0);
}

TEST(SelectViewsTest, MoreViewsPerSampleAndHypothesesOutOfTheFigures) {
  const Scene scene = MakeScene({FrontTarget()});
  const auto three = SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh,
                                 EvaluationLimits({.views_per_sample = 3}));
  ASSERT_TRUE(three.ok());
  EXPECT_EQ(three->chosen.size(), 3u);
  EXPECT_DOUBLE_EQ(three->covered_area_m2, 12.0);
  // The same samples again as level hypotheses (facing up): scored, so the
  // views must also see them within 60 degrees, but not in the figures.
  ViewTarget target = FrontTarget();
  const size_t n = target.sample_positions.size();
  target.sample_is_hypothesis.assign(n, 0);
  for (size_t s = 0; s < n; ++s) {
    target.sample_positions.push_back(target.sample_positions[s]);
    target.sample_normals.push_back(Eigen::Vector3d::UnitZ());
    target.sample_areas.push_back(0.25);
    target.sample_is_hypothesis.push_back(1);
  }
  const std::vector<ViewTarget> targets = {target};
  const auto with = SelectViews(scene.candidates, targets, scene.camera, *scene.mesh,
                                EvaluationLimits({.max_samples_per_target = 0}));
  ASSERT_TRUE(with.ok());
  EXPECT_DOUBLE_EQ(with->total_area_m2, 12.0);
  EXPECT_DOUBLE_EQ(with->covered_area_m2, 12.0);
  // Two views saw the face itself; the hypotheses, seen only from above
  // (within 60 degrees of up), need more.
  EXPECT_GT(with->chosen.size(), 2u);
}

TEST(SelectViewsTest, BadInputs) {
  Scene scene = MakeScene({FrontTarget()});
  {
    std::vector<CandidateView> candidates = scene.candidates;
    candidates[3].target = 1;
    const auto result =
        SelectViews(candidates, scene.targets, scene.camera, *scene.mesh, ViewSelectionOptions{});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("candidate 3: target 1 is out of range"));
  }
  {
    std::vector<CandidateView> candidates = scene.candidates;
    candidates[2].position.x() = std::numeric_limits<double>::infinity();
    const auto result =
        SelectViews(candidates, scene.targets, scene.camera, *scene.mesh, ViewSelectionOptions{});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("candidate 2: position"));
  }
  {
    std::vector<ViewTarget> targets = scene.targets;
    targets[0].sample_areas.pop_back();
    const auto result =
        SelectViews(scene.candidates, targets, scene.camera, *scene.mesh, ViewSelectionOptions{});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("target 0: 48 sample_positions"));
  }
  {
    std::vector<ViewTarget> targets = scene.targets;
    targets[0].sample_areas[5] = -1.0;
    const auto result =
        SelectViews(scene.candidates, targets, scene.camera, *scene.mesh, ViewSelectionOptions{});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("target 0, sample 5: area -1"));
  }
  {
    std::vector<ViewTarget> targets = scene.targets;
    targets[0].sample_normals[4] = Eigen::Vector3d::Zero();
    const auto result =
        SelectViews(scene.candidates, targets, scene.camera, *scene.mesh, ViewSelectionOptions{});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("target 0, sample 4"));
  }
  {
    const auto result =
        SelectViews(scene.candidates, scene.targets, Camera{}, *scene.mesh, ViewSelectionOptions{});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("SelectViews: camera"));
  }
  {
    const auto result = SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh,
                                    ViewSelectionOptions{.views_per_sample = 0});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("views_per_sample = 0"));
  }
  {
    std::vector<ViewTarget> targets = scene.targets;
    targets[0].sample_is_hypothesis = {1, 0};
    const auto result =
        SelectViews(scene.candidates, targets, scene.camera, *scene.mesh, ViewSelectionOptions{});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("target 0: 48 sample_positions but 2"));
  }
  {
    const ObservingCamera photo{.camera = scene.camera,
                                .cam_from_world = {.rotation = Eigen::Quaterniond(0, 0, 0, 0)}};
    const auto result = SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh,
                                    ViewSelectionOptions{}, {.existing = {&photo, 1}});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("existing photo 0"));
  }
  {
    const auto result = SelectViews(
        scene.candidates, scene.targets, scene.camera, *scene.mesh, ViewSelectionOptions{},
        {.start = Eigen::Vector3d(0, std::numeric_limits<double>::quiet_NaN(), 0)});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("start"));
  }
}

}  // namespace
}  // namespace scanplan
