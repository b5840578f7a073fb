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

#include "scanplan/geometry/primitives.h"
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
      CameraCones(scene.targets, scene.camera, *scene.mesh, Polygon2d{}, CameraConeOptions{});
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
      {{.min_triangulation_angle_deg = 40}, "min_triangulation_angle_deg = 40"},
      {{.max_triangulation_angle_deg = 200}, "max_triangulation_angle_deg = 200"},
      {{.max_incidence_deg = 0}, "max_incidence_deg = 0"},
      {{.max_incidence_deg = 95}, "max_incidence_deg = 95"},
      {{.target_gsd_m_per_px = -0.01}, "target_gsd_m_per_px = -0.01"},
      {{.gsd_tolerance = 0.5}, "gsd_tolerance = 0.5"},
      {{.gsd_tolerance = nan}, "gsd_tolerance = nan"},
      {{.saturation = 0}, "saturation = 0"},
      {{.max_samples_per_target = -1}, "max_samples_per_target = -1"},
      {{.min_gain_footprint_fraction = 1500}, "min_gain_footprint_fraction = 1500"},
      {{.min_gain_footprint_fraction = nan}, "min_gain_footprint_fraction = nan"},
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

TEST(SelectViewsTest, CoverageSeesTheFaceWithATriangulatingPair) {
  const Scene scene = MakeScene({FrontTarget()});
  const StatusOr<ViewSelectionResult> result = SelectViews(
      scene.candidates, scene.targets, scene.camera, *scene.mesh, ViewSelectionOptions{});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_DOUBLE_EQ(result->total_area_m2, 12.0);
  // Every sample is in every candidate's view, so the pair alone covers it
  // twice and the coverage pass has nothing left to add.
  EXPECT_DOUBLE_EQ(result->covered_area_m2, 12.0);
  EXPECT_DOUBLE_EQ(result->single_view_area_m2, 12.0);
  // The 48 samples are scored on max_samples_per_target = 32 of them.
  EXPECT_EQ(result->num_visible_pairs, static_cast<int64_t>(scene.candidates.size()) * 32);
  ASSERT_EQ(result->chosen.size(), 2u);
  EXPECT_EQ(result->views_per_target, (std::vector<int>{2}));
  const Eigen::Vector3d& look_at = scene.targets[0].look_at;
  const double angle = AngleDeg(scene.candidates[result->chosen[0]].position - look_at,
                                scene.candidates[result->chosen[1]].position - look_at);
  EXPECT_GE(angle, 10.0);
  EXPECT_LE(angle, 30.0);
  EXPECT_DOUBLE_EQ(result->triangulation_angle_deg[0], angle);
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
                    ViewSelectionOptions{.max_samples_per_target = cap});
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    EXPECT_EQ(result->num_visible_pairs, num_candidates * scored) << "cap " << cap;
    EXPECT_NEAR(result->total_area_m2, 12.0, 1e-12) << "cap " << cap;
    EXPECT_NEAR(result->covered_area_m2, 12.0, 1e-12) << "cap " << cap;
  }
}

TEST(SelectViewsTest, CoverageAddsViewsUntilSaturated) {
  // A wider sample patch (8 m x 5 m, y in [1, 9], z in [2.5, 7.5]) does not
  // fit in one image; the greedy pass adds views until every sample the
  // candidates see is seen twice, or the gain is below 5 % of a photo.
  ViewTarget target{.look_at = Eigen::Vector3d(10, 5, 5), .normal = Eigen::Vector3d::UnitX()};
  AddSamples(target, target.look_at, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
             Eigen::Vector3d::UnitX(), 16, 10);
  const Scene scene = MakeScene({target});
  const StatusOr<ViewSelectionResult> pair_only =
      SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh,
                  ViewSelectionOptions{.min_gain_footprint_fraction = 1000.0});
  const StatusOr<ViewSelectionResult> result = SelectViews(
      scene.candidates, scene.targets, scene.camera, *scene.mesh, ViewSelectionOptions{});
  ASSERT_TRUE(result.ok() && pair_only.ok());
  EXPECT_EQ(pair_only->chosen.size(), 2u);
  EXPECT_GT(result->chosen.size(), 2u);
  EXPECT_GT(result->covered_area_m2, pair_only->covered_area_m2);
  EXPECT_GE(result->covered_area_m2, 0.9 * result->total_area_m2);
  // The first two are the pair and are kept.
  EXPECT_EQ(result->chosen[0], pair_only->chosen[0]);
  EXPECT_EQ(result->chosen[1], pair_only->chosen[1]);
  std::set<int> unique(result->chosen.begin(), result->chosen.end());
  EXPECT_EQ(unique.size(), result->chosen.size());
}

TEST(SelectViewsTest, FallsBackToThePairClosestToTheBand) {
  // Within a 40 degree cone no two directions are 100 degrees apart: the
  // widest pair is the closest to [100, 180].
  const Scene scene = MakeScene({FrontTarget()});
  const StatusOr<ViewSelectionResult> result = SelectViews(
      scene.candidates, scene.targets, scene.camera, *scene.mesh,
      ViewSelectionOptions{.min_triangulation_angle_deg = 100, .max_triangulation_angle_deg = 180});
  ASSERT_TRUE(result.ok());
  double widest = 0.0;
  const Eigen::Vector3d& look_at = scene.targets[0].look_at;
  for (const CandidateView& a : scene.candidates) {
    for (const CandidateView& b : scene.candidates) {
      widest = std::max(widest, AngleDeg(a.position - look_at, b.position - look_at));
    }
  }
  EXPECT_GT(widest, 70.0);
  EXPECT_LE(widest, 80.0 + 1e-9);
  EXPECT_NEAR(result->triangulation_angle_deg[0], widest, 1e-9);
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
  const StatusOr<ViewSelectionResult> result = SelectViews(
      scene.candidates, scene.targets, scene.camera, *scene.mesh, ViewSelectionOptions{});
  ASSERT_TRUE(result.ok());
  EXPECT_DOUBLE_EQ(result->total_area_m2, 24.0);
  EXPECT_DOUBLE_EQ(result->covered_area_m2, 9.0);
  EXPECT_DOUBLE_EQ(result->single_view_area_m2, 9.0);
}

TEST(SelectViewsTest, MoreViewsPerTargetAndNoCandidates) {
  const Scene scene = MakeScene({FrontTarget(), SideTarget()});
  const StatusOr<ViewSelectionResult> three =
      SelectViews(scene.candidates, scene.targets, scene.camera, *scene.mesh,
                  ViewSelectionOptions{.min_views_per_target = 3});
  ASSERT_TRUE(three.ok());
  EXPECT_GE(three->views_per_target[0], 3);
  EXPECT_GE(three->views_per_target[1], 3);

  const StatusOr<ViewSelectionResult> none =
      SelectViews({}, scene.targets, scene.camera, *scene.mesh, ViewSelectionOptions{});
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->chosen.empty());
  EXPECT_EQ(none->views_per_target, (std::vector<int>{0, 0}));
  EXPECT_DOUBLE_EQ(none->covered_area_m2, 0.0);
  EXPECT_DOUBLE_EQ(none->total_area_m2, 24.0);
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
                                    ViewSelectionOptions{.saturation = 0});
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(result.status().message(), HasSubstr("saturation = 0"));
  }
}

}  // namespace
}  // namespace scanplan
