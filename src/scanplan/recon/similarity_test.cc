#include "scanplan/recon/similarity.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <vector>

#include "scanplan/util/random.h"

namespace scanplan {
namespace {

Eigen::Quaterniond RandomRotation(Random& random) {
  Eigen::Vector4d q(random.Normal(), random.Normal(), random.Normal(), random.Normal());
  q.normalize();
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

Sim3d RandomSimilarity(Random& random) {
  return Sim3d{.scale = std::exp(random.Uniform(std::log(0.1), std::log(10.0))),
               .rotation = RandomRotation(random),
               .translation = Eigen::Vector3d(random.Uniform(-100, 100), random.Uniform(-100, 100),
                                              random.Uniform(-100, 100))};
}

std::vector<Eigen::Vector3d> RandomPoints(Random& random, int n, double extent) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) {
    points.emplace_back(random.Uniform(-extent, extent), random.Uniform(-extent, extent),
                        random.Uniform(-extent, extent));
  }
  return points;
}

std::vector<Eigen::Vector3d> Apply(const Sim3d& transform,
                                   const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : points) out.push_back(transform * p);
  return out;
}

double RotationAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a.conjugate() * b).angle();
}

TEST(SimilarityTest, DefaultsAreValid) { EXPECT_TRUE(SimilarityRansacOptions{}.Check().ok()); }

TEST(SimilarityTest, OptionsCheckNamesField) {
  const struct {
    SimilarityRansacOptions options;
    const char* field;
  } cases[] = {
      {{.inlier_threshold_m = 0.0}, "inlier_threshold_m = 0"},
      {{.inlier_threshold_m = NAN}, "inlier_threshold_m = nan"},
      {{.max_iterations = 0}, "max_iterations = 0"},
      {{.confidence = 1.0}, "confidence = 1"},
      {{.min_inliers = 2}, "min_inliers = 2"},
  };
  for (const auto& c : cases) {
    const Status status = c.options.Check();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(status.message().find(c.field), std::string::npos) << status.message();
  }
}

TEST(SimilarityTest, RecoversExactSimilarity) {
  Random random(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Sim3d truth = RandomSimilarity(random);
    const std::vector<Eigen::Vector3d> source = RandomPoints(random, 3 + trial, 10.0);
    const std::vector<Eigen::Vector3d> target = Apply(truth, source);
    const StatusOr<Sim3d> estimate = EstimateSimilarity(source, target);
    ASSERT_TRUE(estimate.ok()) << estimate.status().ToString();
    EXPECT_NEAR(estimate->scale / truth.scale, 1.0, 1e-9);
    EXPECT_LT(RotationAngle(estimate->rotation, truth.rotation), 1e-9);
    EXPECT_LT((estimate->translation - truth.translation).norm(), 1e-9 * 100.0);
    for (size_t i = 0; i < source.size(); ++i) {
      EXPECT_LT((*estimate * source[i] - target[i]).norm(), 1e-9 * target[i].norm() + 1e-9);
    }
  }
}

// Isotropic noise of sigma on the targets only: with n points spread over a
// cube of half-size L (RMS radius L, spread per axis L / sqrt(3)), the
// translation error is ~ sigma / sqrt(n) and the rotation error ~ sigma /
// (L sqrt(n)); the residual RMS ~ sigma sqrt(3 - 7 / n) (7 parameters).
TEST(SimilarityTest, NoiseGivesErrorsOfExpectedSize) {
  Random random(11);
  const Sim3d truth{
      .scale = 2.0,
      .rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())),
      .translation = Eigen::Vector3d(10, -20, 5)};
  const int n = 400;
  const double sigma = 0.01;
  const std::vector<Eigen::Vector3d> source = RandomPoints(random, n, 10.0);
  std::vector<Eigen::Vector3d> target = Apply(truth, source);
  for (auto& t : target)
    t += sigma * Eigen::Vector3d(random.Normal(), random.Normal(), random.Normal());
  const StatusOr<Sim3d> estimate = EstimateSimilarity(source, target);
  ASSERT_TRUE(estimate.ok());
  double sum_squared = 0.0;
  for (int i = 0; i < n; ++i) sum_squared += (*estimate * source[i] - target[i]).squaredNorm();
  const double rmse = std::sqrt(sum_squared / n);
  EXPECT_NEAR(rmse, sigma * std::sqrt(3.0), 0.1 * sigma * std::sqrt(3.0));
  // Target-frame extent is 20 m: scale and rotation within a few sigma/(L sqrt n).
  EXPECT_LT(std::abs(estimate->scale / truth.scale - 1.0), 5 * sigma / (20.0 * std::sqrt(n)));
  EXPECT_LT(RotationAngle(estimate->rotation, truth.rotation), 5 * sigma / (20.0 * std::sqrt(n)));
  // The centroid of the targets is the origin of the fit: translation error
  // there is ~ sigma / sqrt(n) per axis.
  EXPECT_LT((*estimate * Eigen::Vector3d::Zero() - truth * Eigen::Vector3d::Zero()).norm(),
            5 * sigma);
}

// Planar points with noise, mirrored through their plane: the best
// ORTHOGONAL fit is the mirror diag(1, 1, -1) itself (Arun 1987 returns it,
// a det -1 "rotation"), but the mirrored set differs from the original only
// by the small noise, so the best proper rotation is the identity, residuals
// of the noise's size. Umeyama must return that.
TEST(SimilarityTest, ReflectionCaseGivesProperRotation) {
  Random random(3);
  std::vector<Eigen::Vector3d> source;
  for (int i = 0; i < 50; ++i) {
    source.emplace_back(random.Uniform(-10, 10), random.Uniform(-10, 10), 0.01 * random.Normal());
  }
  std::vector<Eigen::Vector3d> target;
  for (const auto& p : source) target.emplace_back(p.x(), p.y(), -p.z());

  // Arun's method, for contrast: R = V U^T of the cross-covariance.
  Eigen::Vector3d source_mean = Eigen::Vector3d::Zero(), target_mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < source.size(); ++i) {
    source_mean += source[i] / 50.0;
    target_mean += target[i] / 50.0;
  }
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < source.size(); ++i) {
    h += (source[i] - source_mean) * (target[i] - target_mean).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d arun = svd.matrixV() * svd.matrixU().transpose();
  EXPECT_NEAR(arun.determinant(), -1.0, 1e-9);  // the failure Umeyama fixes

  const StatusOr<Sim3d> estimate = EstimateSimilarity(source, target);
  ASSERT_TRUE(estimate.ok());
  EXPECT_NEAR(estimate->rotation.norm(), 1.0, 1e-12);
  EXPECT_NEAR(estimate->rotation.toRotationMatrix().determinant(), 1.0, 1e-12);
  // The proper rotation closest to the mirror of a near-planar set is
  // (nearly) the identity; residuals are of the size of the z noise
  // (2 x 0.01 m RMS at most).
  EXPECT_LT(RotationAngle(estimate->rotation, Eigen::Quaterniond::Identity()), 1e-2);
  EXPECT_NEAR(estimate->scale, 1.0, 1e-3);
  for (size_t i = 0; i < source.size(); ++i) {
    EXPECT_LT((*estimate * source[i] - target[i]).norm(), 0.1);
  }
}

TEST(SimilarityTest, PlanarPointsAreFine) {
  // Exact planar data (a flat survey's camera centres): not collinear.
  Random random(5);
  const Sim3d truth = RandomSimilarity(random);
  std::vector<Eigen::Vector3d> source;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 3; ++j) source.emplace_back(10.0 * i, 10.0 * j, 30.0);
  }
  const StatusOr<Sim3d> estimate = EstimateSimilarity(source, Apply(truth, source));
  ASSERT_TRUE(estimate.ok());
  EXPECT_LT(RotationAngle(estimate->rotation, truth.rotation), 1e-9);
  EXPECT_NEAR(estimate->scale / truth.scale, 1.0, 1e-9);
}

TEST(SimilarityTest, BadInputIsInvalidArgument) {
  const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {1, 0, 0}};
  const std::vector<Eigen::Vector3d> three = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<Eigen::Vector3d> four = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const std::vector<Eigen::Vector3d> collinear = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {5, 5, 5}};
  const std::vector<Eigen::Vector3d> nearly_collinear = {
      {0, 0, 0}, {1, 0, 0}, {2, 1e-6, 0}, {3, 0, 0}};
  const std::vector<Eigen::Vector3d> equal = {{1, 2, 3}, {1, 2, 3}, {1, 2, 3}};
  const std::vector<Eigen::Vector3d> non_finite = {{0, 0, 0}, {1, 0, NAN}, {0, 1, 0}};
  const struct {
    const std::vector<Eigen::Vector3d>& source;
    const std::vector<Eigen::Vector3d>& target;
    const char* message;
  } cases[] = {
      {two, two, "2 point pairs"},
      {three, four, "3 source points but 4 target points"},
      {collinear, four, "source points are (near-)collinear"},
      {four, collinear, "target points are (near-)collinear"},
      {nearly_collinear, four, "source points are (near-)collinear"},
      {equal, three, "source points are all equal"},
      {non_finite, three, "pair 1 has a non-finite coordinate"},
  };
  for (const auto& c : cases) {
    const StatusOr<Sim3d> plain = EstimateSimilarity(c.source, c.target);
    ASSERT_FALSE(plain.ok()) << c.message;
    EXPECT_EQ(plain.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(plain.status().message().find(c.message), std::string::npos)
        << plain.status().message();
    EXPECT_NE(plain.status().message().find("hint"), std::string::npos);
    const StatusOr<SimilarityEstimate> robust = EstimateSimilarityRansac(c.source, c.target);
    ASSERT_FALSE(robust.ok()) << c.message;
    EXPECT_EQ(robust.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(robust.status().message().find(c.message), std::string::npos)
        << robust.status().message();
  }
  const StatusOr<SimilarityEstimate> bad_options =
      EstimateSimilarityRansac(four, four, {.min_inliers = 1});
  EXPECT_EQ(bad_options.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad_options.status().message().find("min_inliers = 1"), std::string::npos);
}

// 100 pairs, 30 of them gross outliers (moved 5-50 m): RANSAC keeps exactly
// the 70 true pairs and recovers the similarity to the noise level; plain
// least squares is pulled metres away.
struct OutlierSet {
  Sim3d truth;
  std::vector<Eigen::Vector3d> source, target;
  std::vector<uint8_t> is_inlier;
};

OutlierSet MakeOutlierSet(uint64_t seed) {
  Random random(seed);
  OutlierSet set{.truth = RandomSimilarity(random)};
  set.truth.scale = 3.0;
  set.source = RandomPoints(random, 100, 10.0);
  set.target = Apply(set.truth, set.source);
  for (int i = 0; i < 100; ++i) {
    set.target[i] += 0.001 * Eigen::Vector3d(random.Normal(), random.Normal(), random.Normal());
    const bool outlier = i % 10 < 3;
    set.is_inlier.push_back(outlier ? 0 : 1);
    if (outlier) {
      Eigen::Vector3d direction(random.Normal(), random.Normal(), random.Normal());
      set.target[i] += random.Uniform(5.0, 50.0) * direction.normalized();
    }
  }
  return set;
}

TEST(SimilarityTest, RansacFindsInliersExactly) {
  const OutlierSet set = MakeOutlierSet(21);
  const SimilarityRansacOptions options{.inlier_threshold_m = 0.05};
  const StatusOr<SimilarityEstimate> estimate =
      EstimateSimilarityRansac(set.source, set.target, options);
  ASSERT_TRUE(estimate.ok()) << estimate.status().ToString();
  EXPECT_EQ(estimate->inlier_mask, set.is_inlier);
  EXPECT_EQ(estimate->num_inliers, 70);
  EXPECT_LT(estimate->rmse_m, 0.003);  // sqrt(3) * 1 mm expected
  EXPECT_LT(estimate->max_error_m, 0.01);
  EXPECT_GE(estimate->max_error_m, estimate->rmse_m);
  EXPECT_NEAR(estimate->world_from_model.scale, 3.0, 1e-3);
  EXPECT_LT(RotationAngle(estimate->world_from_model.rotation, set.truth.rotation), 1e-3);

  const StatusOr<Sim3d> plain = EstimateSimilarity(set.source, set.target);
  ASSERT_TRUE(plain.ok());
  double worst = 0.0;
  for (int i = 0; i < 100; ++i) {
    if (set.is_inlier[i]) worst = std::max(worst, (*plain * set.source[i] - set.target[i]).norm());
  }
  EXPECT_GT(worst, 1.0);  // least squares is dragged by the outliers
}

TEST(SimilarityTest, RansacIsDeterministicForSeed) {
  const OutlierSet set = MakeOutlierSet(22);
  const SimilarityRansacOptions options{.inlier_threshold_m = 0.05, .seed = 99};
  const StatusOr<SimilarityEstimate> a = EstimateSimilarityRansac(set.source, set.target, options);
  const StatusOr<SimilarityEstimate> b = EstimateSimilarityRansac(set.source, set.target, options);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->inlier_mask, b->inlier_mask);
  EXPECT_EQ(a->world_from_model.scale, b->world_from_model.scale);
  EXPECT_EQ(a->world_from_model.rotation.coeffs(), b->world_from_model.rotation.coeffs());
  EXPECT_EQ(a->world_from_model.translation, b->world_from_model.translation);
  EXPECT_EQ(a->rmse_m, b->rmse_m);
}

TEST(SimilarityTest, RansacTooFewInliersIsError) {
  // Every target is far from any similarity image of 4 generic points
  // except 3 of them (any 3 fit exactly): ask for 4.
  const std::vector<Eigen::Vector3d> source = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const std::vector<Eigen::Vector3d> target = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 50}};
  const StatusOr<SimilarityEstimate> estimate =
      EstimateSimilarityRansac(source, target, {.inlier_threshold_m = 0.1, .min_inliers = 4});
  ASSERT_FALSE(estimate.ok());
  EXPECT_EQ(estimate.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(estimate.status().message().find("explains 3 of 4 pairs"), std::string::npos)
      << estimate.status().message();
}

TEST(SimilarityTest, RansacWithoutOutliersEqualsLeastSquares) {
  Random random(4);
  const Sim3d truth = RandomSimilarity(random);
  const std::vector<Eigen::Vector3d> source = RandomPoints(random, 30, 5.0);
  const std::vector<Eigen::Vector3d> target = Apply(truth, source);
  const StatusOr<SimilarityEstimate> estimate = EstimateSimilarityRansac(source, target);
  ASSERT_TRUE(estimate.ok());
  EXPECT_EQ(estimate->num_inliers, 30);
  EXPECT_LT(estimate->rmse_m, 1e-9);
  EXPECT_NEAR(estimate->world_from_model.scale / truth.scale, 1.0, 1e-9);
}

TEST(SimilarityTest, TransformModelMovesCamerasLikePoints) {
  Random random(8);
  const Sim3d transform = RandomSimilarity(random);
  ColmapModel model;
  ASSERT_TRUE(model.AddCamera(1, Camera::FromHorizontalFov(640, 480, 1.0)).ok());
  std::vector<Eigen::Vector3d> centers;
  for (uint32_t id = 1; id <= 3; ++id) {
    const Rigid3d cam_from_world{
        .rotation = RandomRotation(random),
        .translation = Eigen::Vector3d(random.Normal(), random.Normal(), random.Normal())};
    centers.push_back(CameraCenter(cam_from_world));
    ColmapImage image{.image_id = id,
                      .name = "img" + std::to_string(id) + ".png",
                      .camera_id = 1,
                      .cam_from_world = cam_from_world};
    ASSERT_TRUE(model.AddImage(image).ok());
  }
  const Eigen::Vector3d point(1.0, 2.0, 3.0);
  ASSERT_TRUE(model.AddPoint3d({.point3d_id = 5, .xyz = point}).ok());
  // A point's depth in each camera scales by `scale`; its pixel is unchanged.
  std::vector<Eigen::Vector3d> in_cam_before;
  for (const auto& [id, image] : model.images)
    in_cam_before.push_back(image.cam_from_world * point);

  TransformModel(transform, model);

  EXPECT_LT((model.FindPoint3d(5)->xyz - transform * point).norm(), 1e-9);
  size_t k = 0;
  for (const auto& [id, image] : model.images) {
    EXPECT_LT((CameraCenter(image.cam_from_world) - transform * centers[k]).norm(), 1e-9);
    const Eigen::Vector3d in_cam = image.cam_from_world * model.FindPoint3d(5)->xyz;
    EXPECT_LT((in_cam - transform.scale * in_cam_before[k]).norm(), 1e-9);
    ++k;
  }
  EXPECT_TRUE(model.Validate().ok());
}

}  // namespace
}  // namespace scanplan
