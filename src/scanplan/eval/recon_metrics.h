#pragma once

// Reconstruction quality against a ground-truth mesh, in the style of Tanks
// and Temples (Knapitsch et al. 2017) and Smith et al. 2018 (DESIGN.md,
// "What is measured"):
//
//   accuracy      distance from each reconstructed point (sparse points, a
//                 point cloud, or area samples of a reconstructed mesh) to
//                 the ground-truth surface (RayCaster::ClosestPoint, exact
//                 point-to-triangle distance); its mean, median, 90th
//                 percentile, standard deviation and count.
//   completeness  for each threshold t, the fraction of ground-truth area
//                 samples within t of the reconstruction: of the nearest
//                 reconstructed point (KD-tree, geometry/point_kd_tree.h)
//                 for points, of the reconstructed SURFACE (ClosestPoint
//                 on a ray caster of it) for a mesh, so a mesh is not
//                 penalised by the spacing of samples drawn on it.
//   precision     for each t, the fraction of reconstructed points (or mesh
//                 samples) within t of the ground truth; with completeness
//                 it gives the F-score 2 P R / (P + R) (0 when both are 0).
//
// No alignment is done here: the reconstruction must already be in the
// ground truth's frame (scanplan's recon georeferences to ENU; with known
// poses it is there from the start). Units are the mesh's (metres).
// Deterministic for a seed (area samples are seeded), for any thread count.
// Thread safety: the functions only read their arguments.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "scanplan/geometry/mesh.h"
#include "scanplan/geometry/mesh_stats.h"
#include "scanplan/geometry/sampling.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct ReconMetricsOptions {
  // Distance thresholds of completeness and precision, metres; strictly
  // ascending, each > 0 and finite, at least one.
  std::vector<double> thresholds_m = {0.02, 0.05, 0.1, 0.2};
  // Area samples of the ground truth (completeness) and of a reconstructed
  // mesh (accuracy): 100 per m^2 (0.1 m spacing) by default, at most 5
  // million. Its Check() rules apply.
  SurfaceSamplingOptions sampling = {.density_per_m2 = 100.0, .max_count = 5'000'000};

  // OK, or INVALID_ARGUMENT naming "ReconMetricsOptions::field = value" and
  // the rule it breaks.
  Status Check() const;
};

struct ReconMetrics {
  // Distances reconstruction -> ground truth, metres.
  ValueStatistics accuracy_m;
  // The thresholds used and, per threshold, completeness, precision and
  // F-score (fractions in [0, 1]).
  std::vector<double> thresholds_m;
  std::vector<double> completeness;
  std::vector<double> precision;
  std::vector<double> f_score;
  // Distances ground truth -> reconstruction of every ground-truth sample,
  // metres (their statistics, and the values for figures).
  ValueStatistics completeness_distance_m;
  std::vector<double> truth_distances_m;
  // Per reconstructed point (or mesh sample): its distance to the truth.
  std::vector<double> reconstruction_distances_m;
  int64_t num_truth_samples = 0;
  int64_t num_reconstruction_points = 0;  // points, or samples of the reconstructed mesh
  double truth_area_m2 = 0.0;
};

// Accuracy and completeness of reconstructed points against `truth`.
// Errors (INVALID_ARGUMENT): options.Check(); a truth mesh without
// triangles or area; no points ("reconstruction has no points"); a
// non-finite point ("point 12 is not finite"); and RayCaster::Build's.
StatusOr<ReconMetrics> EvaluatePoints(const TriangleMesh& truth,
                                      std::span<const Eigen::Vector3d> points,
                                      const ReconMetricsOptions& options);

// Accuracy and completeness of a reconstructed mesh against `truth`: its
// area samples (options.sampling, seed + 1 so they differ from the truth's)
// give accuracy and precision, its surface gives completeness.
// Errors (INVALID_ARGUMENT): as EvaluatePoints, and a reconstruction without
// triangles or area ("reconstructed mesh has no surface").
StatusOr<ReconMetrics> EvaluateMesh(const TriangleMesh& truth, const TriangleMesh& reconstruction,
                                    const ReconMetricsOptions& options);

}  // namespace scanplan
