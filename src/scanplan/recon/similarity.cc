#include "scanplan/recon/similarity.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "scanplan/util/random.h"

namespace scanplan {
namespace {

using Matrix3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;

// Ratio of the second to the first singular value of the centred points
// (sqrt of the ratio of the two largest eigenvalues of their scatter
// matrix); 0 when all points coincide.
template <typename GetPoint>
double SpreadRatio(size_t n, const GetPoint& point) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) mean += point(i);
  mean /= static_cast<double>(n);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = point(i) - mean;
    scatter += d * d.transpose();
  }
  // Eigenvalues in increasing order.
  const Eigen::Vector3d eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(eigenvalues[2] > 0.0)) return 0.0;
  return std::sqrt(std::max(eigenvalues[1], 0.0) / eigenvalues[2]);
}

double SpreadRatio(std::span<const Eigen::Vector3d> points) {
  return SpreadRatio(points.size(), [&](size_t i) -> const Eigen::Vector3d& { return points[i]; });
}

// Umeyama's least-squares similarity of the columns of `source` onto those
// of `target` (same sizes, >= 3 columns, not collinear: the caller checks).
//
// Why Umeyama and not Arun, Huang and Blostein (1987): Arun takes the SVD
// H = U S V^T of the cross-covariance sum (s_i - s)(t_i - t)^T and returns
// R = V U^T, the best ORTHOGONAL matrix. When the points are planar (one
// singular value is 0, as for the camera centres of a flat survey) or noisy
// enough that the smallest singular value is tiny, the sign of the last
// singular vector pair is arbitrary or decided by noise, and V U^T can be a
// reflection (det -1): it fits a mirror image at least as well as any
// rotation, and turning it into a quaternion silently gives a wrong pose.
// Umeyama minimises over proper rotations only: with S = diag(1, 1,
// sign(det U det V)) it returns R = V S U^T (and the matching scale
// trace(D S) / var(source)), the best rotation even when the best
// orthogonal fit is a reflection. Eigen::umeyama implements exactly this.
Sim3d FitUmeyama(const Matrix3X& source, const Matrix3X& target) {
  const Eigen::Matrix4d transform = Eigen::umeyama(source, target, /*with_scaling=*/true);
  const Eigen::Matrix3d scaled_rotation = transform.topLeftCorner<3, 3>();
  // det(c R) = c^3 with det R = +1.
  const double scale = std::cbrt(scaled_rotation.determinant());
  const Eigen::Matrix3d rotation = scaled_rotation / scale;
  return Sim3d{.scale = scale,
               .rotation = Eigen::Quaterniond(rotation).normalized(),
               .translation = transform.topRightCorner<3, 1>()};
}

Matrix3X ToMatrix(std::span<const Eigen::Vector3d> points) {
  Matrix3X m(3, static_cast<Eigen::Index>(points.size()));
  for (size_t i = 0; i < points.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = points[i];
  return m;
}

Matrix3X Gather(std::span<const Eigen::Vector3d> points, const std::vector<int>& indices) {
  Matrix3X m(3, static_cast<Eigen::Index>(indices.size()));
  for (size_t k = 0; k < indices.size(); ++k) {
    m.col(static_cast<Eigen::Index>(k)) = points[static_cast<size_t>(indices[k])];
  }
  return m;
}

// The input checks EstimateSimilarity and EstimateSimilarityRansac share.
Status CheckPairs(std::span<const Eigen::Vector3d> source, std::span<const Eigen::Vector3d> target,
                  std::string_view function) {
  if (source.size() != target.size()) {
    return InvalidArgumentError(fmt::format(
        "{}: {} source points but {} target points; hint: pass one target (known position) "
        "per source (model) point, in the same order",
        function, source.size(), target.size()));
  }
  if (source.size() < 3) {
    return InvalidArgumentError(
        fmt::format("{}: {} point pairs, a similarity needs at least 3 non-collinear ones; hint: "
                    "register more images with known positions",
                    function, source.size()));
  }
  for (size_t i = 0; i < source.size(); ++i) {
    if (!source[i].allFinite() || !target[i].allFinite()) {
      return InvalidArgumentError(
          fmt::format("{}: pair {} has a non-finite coordinate (source {} {} {}, target {} {} {}); "
                      "hint: drop images without a valid position",
                      function, i, source[i].x(), source[i].y(), source[i].z(), target[i].x(),
                      target[i].y(), target[i].z()));
    }
  }
  const std::pair<std::string_view, double> ratios[] = {{"source", SpreadRatio(source)},
                                                        {"target", SpreadRatio(target)}};
  for (const auto& [name, ratio] : ratios) {
    if (ratio < kSimilarityMinSpreadRatio) {
      return InvalidArgumentError(fmt::format(
          "{}: the {} points are {} (spread across their main axis is {:.3g} of the spread "
          "along it, below {:g}), so the rotation about that axis is undetermined; hint: use "
          "cameras that are not all on one straight line",
          function, name, ratio == 0.0 ? "all equal" : "(near-)collinear", ratio,
          kSimilarityMinSpreadRatio));
    }
  }
  return OkStatus();
}

// True when the 3 points a, b, c are (near-)collinear by the same measure as
// the whole sets.
bool SampleDegenerate(std::span<const Eigen::Vector3d> points, const int sample[3]) {
  return SpreadRatio(3, [&](size_t k) -> const Eigen::Vector3d& {
           return points[static_cast<size_t>(sample[k])];
         }) < kSimilarityMinSpreadRatio;
}

// Inliers of `transform` and their sum of squared residuals.
struct Score {
  std::vector<int> inliers;
  double sum_squared = 0.0;

  bool BetterThan(const Score& other) const {
    if (inliers.size() != other.inliers.size()) return inliers.size() > other.inliers.size();
    return sum_squared < other.sum_squared;
  }
};

Score Evaluate(const Sim3d& transform, std::span<const Eigen::Vector3d> source,
               std::span<const Eigen::Vector3d> target, double threshold) {
  Score score;
  const double threshold_squared = threshold * threshold;
  for (size_t i = 0; i < source.size(); ++i) {
    const double squared = (transform * source[i] - target[i]).squaredNorm();
    if (squared <= threshold_squared) {
      score.inliers.push_back(static_cast<int>(i));
      score.sum_squared += squared;
    }
  }
  return score;
}

// Samples needed to draw one all-inlier sample of 3 with probability
// `confidence` when a fraction `inlier_ratio` of pairs are inliers.
double RequiredIterations(double inlier_ratio, double confidence) {
  const double all_inliers = inlier_ratio * inlier_ratio * inlier_ratio;
  if (all_inliers >= 1.0) return 1.0;
  if (all_inliers <= 0.0) return std::numeric_limits<double>::infinity();
  return std::ceil(std::log(1.0 - confidence) / std::log(1.0 - all_inliers));
}

}  // namespace

Status SimilarityRansacOptions::Check() const {
  if (!(std::isfinite(inlier_threshold_m) && inlier_threshold_m > 0.0)) {
    return InvalidArgumentError(fmt::format(
        "SimilarityRansacOptions::inlier_threshold_m = {} must be finite and > 0 (metres)",
        inlier_threshold_m));
  }
  if (max_iterations < 1) {
    return InvalidArgumentError(
        fmt::format("SimilarityRansacOptions::max_iterations = {} must be >= 1", max_iterations));
  }
  if (!(confidence > 0.0 && confidence < 1.0)) {
    return InvalidArgumentError(
        fmt::format("SimilarityRansacOptions::confidence = {} must be in (0, 1)", confidence));
  }
  if (min_inliers < 3) {
    return InvalidArgumentError(fmt::format(
        "SimilarityRansacOptions::min_inliers = {} must be >= 3 (a similarity needs 3 pairs)",
        min_inliers));
  }
  return OkStatus();
}

StatusOr<Sim3d> EstimateSimilarity(std::span<const Eigen::Vector3d> source,
                                   std::span<const Eigen::Vector3d> target) {
  RETURN_IF_ERROR(CheckPairs(source, target, "EstimateSimilarity"));
  return FitUmeyama(ToMatrix(source), ToMatrix(target));
}

StatusOr<SimilarityEstimate> EstimateSimilarityRansac(std::span<const Eigen::Vector3d> source,
                                                      std::span<const Eigen::Vector3d> target,
                                                      const SimilarityRansacOptions& options) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(CheckPairs(source, target, "EstimateSimilarityRansac"));
  const size_t n = source.size();

  // 1. Hypotheses from minimal samples of 3 distinct, non-degenerate pairs.
  Random random(options.seed);
  Score best;
  Sim3d best_transform;
  bool have_model = false;
  double required = static_cast<double>(options.max_iterations);
  for (int iteration = 0; iteration < options.max_iterations && iteration < required; ++iteration) {
    int sample[3];
    sample[0] = static_cast<int>(random.UniformInt(n));
    do {
      sample[1] = static_cast<int>(random.UniformInt(n));
    } while (sample[1] == sample[0]);
    do {
      sample[2] = static_cast<int>(random.UniformInt(n));
    } while (sample[2] == sample[0] || sample[2] == sample[1]);
    if (SampleDegenerate(source, sample) || SampleDegenerate(target, sample)) continue;

    const std::vector<int> indices(sample, sample + 3);
    const Sim3d transform = FitUmeyama(Gather(source, indices), Gather(target, indices));
    Score score = Evaluate(transform, source, target, options.inlier_threshold_m);
    if (!have_model || score.BetterThan(best)) {
      best = std::move(score);
      best_transform = transform;
      have_model = true;
      required = std::min(required, RequiredIterations(static_cast<double>(best.inliers.size()) /
                                                           static_cast<double>(n),
                                                       options.confidence));
    }
  }
  if (!have_model || static_cast<int>(best.inliers.size()) < 3) {
    return InvalidArgumentError(fmt::format(
        "EstimateSimilarityRansac: no similarity maps 3 non-collinear pairs within {} m of their "
        "targets in {} samples; hint: check that source[i] and target[i] are the same camera, "
        "or raise SimilarityRansacOptions::inlier_threshold_m",
        options.inlier_threshold_m, options.max_iterations));
  }

  // 2. Local refinement: least squares on the inliers, recount, repeat while
  //    the inlier set changes. The best minimal sample's 3 pairs are
  //    non-collinear and among the inliers, so every refit is well posed.
  for (int round = 0; round < 10; ++round) {
    const Sim3d refit = FitUmeyama(Gather(source, best.inliers), Gather(target, best.inliers));
    Score score = Evaluate(refit, source, target, options.inlier_threshold_m);
    if (score.inliers.size() < best.inliers.size() || score.inliers.size() < 3) break;
    const bool same = score.inliers == best.inliers;
    best = std::move(score);
    best_transform = refit;
    if (same) break;
  }

  if (static_cast<int>(best.inliers.size()) < options.min_inliers) {
    return InvalidArgumentError(fmt::format(
        "EstimateSimilarityRansac: the best similarity explains {} of {} pairs within {} m, "
        "fewer than SimilarityRansacOptions::min_inliers = {}; hint: check that source[i] and "
        "target[i] are the same camera, or raise inlier_threshold_m",
        best.inliers.size(), n, options.inlier_threshold_m, options.min_inliers));
  }

  SimilarityEstimate estimate{.world_from_model = best_transform,
                              .inlier_mask = std::vector<uint8_t>(n, 0),
                              .num_inliers = static_cast<int>(best.inliers.size())};
  for (const int i : best.inliers) {
    estimate.inlier_mask[static_cast<size_t>(i)] = 1;
    const double error =
        (best_transform * source[static_cast<size_t>(i)] - target[static_cast<size_t>(i)]).norm();
    estimate.max_error_m = std::max(estimate.max_error_m, error);
  }
  estimate.rmse_m = std::sqrt(best.sum_squared / static_cast<double>(best.inliers.size()));
  return estimate;
}

void TransformModel(const Sim3d& new_from_old, ColmapModel& model) {
  SCANPLAN_CHECK(new_from_old.scale > 0.0) << "TransformModel: scale " << new_from_old.scale;
  for (auto& [id, point] : model.points3d) point.xyz = new_from_old * point.xyz;
  for (auto& [id, image] : model.images) {
    image.cam_from_world = new_from_old.TransformCamFromWorld(image.cam_from_world);
  }
}

}  // namespace scanplan
