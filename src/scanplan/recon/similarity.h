#pragma once

// Georeferencing: the similarity transform (scale, rotation, translation)
// that maps a reconstruction in an arbitrary frame onto known positions of
// the same cameras (simulator truth, or EXIF GPS in local ENU metres), and
// its application to a whole COLMAP model.
//
// Full SfM (`colmap mapper`) fixes the model only up to a similarity; the
// camera centres it estimates and the positions the cameras are known to
// have had are corresponding point sets, and the least-squares similarity
// between them (Umeyama, "Least-squares estimation of transformation
// parameters between two point patterns", IEEE PAMI 13(4), 1991) puts the
// model in the ENU frame. Wrongly registered images and GPS glitches are
// gross outliers, so the robust entry point runs it inside RANSAC (Fischler
// and Bolles 1981) and refits on the inliers.
//
// Thread safety: pure functions of their arguments (TransformModel mutates
// only the model it is given).

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "scanplan/geometry/transform.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct SimilarityRansacOptions {
  // A pair is an inlier when |world_from_model * source - target| is at most
  // this, metres, > 0. 2 m suits EXIF GPS of consumer drones (1-3 m
  // horizontal error); use ~0.05 m for RTK or simulator truth.
  double inlier_threshold_m = 2.0;
  // Most RANSAC samples drawn, >= 1 (degenerate samples count too, so the
  // loop always ends). The adaptive bound usually stops far earlier: 30 %
  // outliers need ~20 samples at confidence 0.999.
  int max_iterations = 1000;
  // Probability, in (0, 1), of having drawn at least one all-inlier sample
  // when the loop stops early (the adaptive stopping rule).
  double confidence = 0.999;
  // Fewest inliers, >= 3, the best model must explain; fewer is an error.
  int min_inliers = 3;
  // Seed of the sampler (util/random.h): the same seed and inputs give the
  // same estimate.
  uint64_t seed = 1;

  // OK, or INVALID_ARGUMENT "SimilarityRansacOptions::field = value ..."
  // naming the first bad field and the rule it breaks.
  Status Check() const;
};

struct SimilarityEstimate {
  // Maps source (model) points onto target (world) points: target ~
  // world_from_model * source.
  Sim3d world_from_model;
  // Per input pair, 1 = inlier of world_from_model.
  std::vector<uint8_t> inlier_mask;
  int num_inliers = 0;
  // Root mean square of |world_from_model * source - target| over the
  // inliers, metres (target units).
  double rmse_m = 0;
  // Largest such residual over the inliers, metres.
  double max_error_m = 0;
};

// The point sets are "(near-)collinear" when the second singular value of
// the centred points is below this fraction of the first: their spread
// across their main axis is less than 1 cm per 100 m along it, so the
// rotation about that axis is not determined (a single straight flight line
// needs some lateral or vertical spread).
inline constexpr double kSimilarityMinSpreadRatio = 1e-4;

// The similarity T minimising sum_i |T * source[i] - target[i]|^2 (Umeyama
// 1991, through Eigen::umeyama), always with a proper rotation (det +1) and
// scale > 0. Units: target's (metres for ENU). Exact for exact data;
// deterministic.
// Errors (INVALID_ARGUMENT, naming the reason and a hint): fewer than 3
// pairs, different sizes, a non-finite coordinate (naming the index), or
// source or target points that are all equal or (near-)collinear (see
// kSimilarityMinSpreadRatio).
StatusOr<Sim3d> EstimateSimilarity(std::span<const Eigen::Vector3d> source,
                                   std::span<const Eigen::Vector3d> target);

// EstimateSimilarity made robust to gross outliers: RANSAC over minimal
// samples of 3 pairs (samples that are (near-)collinear in source or target
// are skipped), scored by the number of inliers within
// options.inlier_threshold_m (ties: the smaller sum of squared inlier
// residuals), stopped adaptively at options.confidence; the best model is
// then refitted by least squares on its inliers, and the inliers recomputed,
// until the inlier set stops changing (at most 10 rounds; a refit that
// explains fewer pairs is discarded). Deterministic for a given seed.
// Errors (INVALID_ARGUMENT): options.Check(); the input errors of
// EstimateSimilarity (the whole sets are checked for collinearity, so
// inliers are never all collinear by construction of the samples); fewer
// than options.min_inliers inliers (the message gives the best count and
// suggests a larger threshold or checking the pair correspondence).
StatusOr<SimilarityEstimate> EstimateSimilarityRansac(std::span<const Eigen::Vector3d> source,
                                                      std::span<const Eigen::Vector3d> target,
                                                      const SimilarityRansacOptions& options = {});

// Re-expresses `model` in the frame world' = new_from_old * world: every 3D
// point becomes new_from_old * xyz and every image pose
// new_from_old.TransformCamFromWorld(cam_from_world), so camera centres move
// exactly as points do and projections (hence reprojection errors) are
// unchanged. Cameras and tracks are untouched. The scale must be > 0 (a
// Sim3d invariant; CHECK-fails otherwise).
void TransformModel(const Sim3d& new_from_old, ColmapModel& model);

}  // namespace scanplan
