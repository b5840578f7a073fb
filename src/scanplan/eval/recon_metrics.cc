#include "scanplan/eval/recon_metrics.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "scanplan/geometry/point_kd_tree.h"
#include "scanplan/geometry/raycaster.h"

namespace scanplan {
namespace {

Status CheckSurface(const TriangleMesh& mesh, const char* what) {
  RETURN_IF_ERROR(mesh.Validate().WithContext(what));
  if (mesh.triangles.empty() || !(mesh.SurfaceArea() > 0.0)) {
    return InvalidArgumentError(
        fmt::format("{} has no surface (no triangle with area); give a triangle mesh", what));
  }
  return OkStatus();
}

// ClosestPoint distance from each query to the caster's mesh, in input order.
std::vector<double> DistancesToSurface(const RayCaster& caster,
                                       std::span<const Eigen::Vector3d> queries) {
  const std::vector<ClosestPointResult> closest = caster.ClosestPointBatch(queries);
  std::vector<double> distances(closest.size());
  for (size_t i = 0; i < closest.size(); ++i) {
    SCANPLAN_CHECK(closest[i].found) << "closest point of finite query " << i << " not found";
    distances[i] = closest[i].distance;
  }
  return distances;
}

std::vector<Eigen::Vector3d> Positions(const std::vector<SurfaceSample>& samples) {
  std::vector<Eigen::Vector3d> positions;
  positions.reserve(samples.size());
  for (const SurfaceSample& s : samples) positions.push_back(s.position);
  return positions;
}

// Fraction of `distances` at most t, for each threshold.
std::vector<double> FractionsWithin(const std::vector<double>& distances,
                                    const std::vector<double>& thresholds) {
  std::vector<double> sorted = distances;
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> fractions;
  for (const double t : thresholds) {
    const auto within = std::upper_bound(sorted.begin(), sorted.end(), t) - sorted.begin();
    fractions.push_back(
        sorted.empty() ? 0.0 : static_cast<double>(within) / static_cast<double>(sorted.size()));
  }
  return fractions;
}

// Fills everything from the two distance lists.
ReconMetrics Summarise(std::vector<double> reconstruction_distances,
                       std::vector<double> truth_distances, double truth_area_m2,
                       const ReconMetricsOptions& options) {
  ReconMetrics metrics;
  metrics.thresholds_m = options.thresholds_m;
  metrics.accuracy_m = ComputeStatistics(reconstruction_distances);
  metrics.completeness_distance_m = ComputeStatistics(truth_distances);
  metrics.completeness = FractionsWithin(truth_distances, options.thresholds_m);
  metrics.precision = FractionsWithin(reconstruction_distances, options.thresholds_m);
  for (size_t k = 0; k < options.thresholds_m.size(); ++k) {
    const double p = metrics.precision[k];
    const double r = metrics.completeness[k];
    metrics.f_score.push_back(p + r > 0.0 ? 2.0 * p * r / (p + r) : 0.0);
  }
  metrics.num_truth_samples = static_cast<int64_t>(truth_distances.size());
  metrics.num_reconstruction_points = static_cast<int64_t>(reconstruction_distances.size());
  metrics.truth_area_m2 = truth_area_m2;
  metrics.reconstruction_distances_m = std::move(reconstruction_distances);
  metrics.truth_distances_m = std::move(truth_distances);
  return metrics;
}

}  // namespace

Status ReconMetricsOptions::Check() const {
  if (thresholds_m.empty()) {
    return InvalidArgumentError(
        "ReconMetricsOptions::thresholds_m is empty; give at least one distance, e.g. 0.05 m");
  }
  for (size_t k = 0; k < thresholds_m.size(); ++k) {
    const double t = thresholds_m[k];
    if (!(t > 0.0) || !std::isfinite(t)) {
      return InvalidArgumentError(fmt::format(
          "ReconMetricsOptions::thresholds_m[{}] = {} must be > 0 and finite (metres)", k, t));
    }
    if (k > 0 && !(t > thresholds_m[k - 1])) {
      return InvalidArgumentError(
          fmt::format("ReconMetricsOptions::thresholds_m[{}] = {} must be greater than the one "
                      "before it ({}): give them in ascending order",
                      k, t, thresholds_m[k - 1]));
    }
  }
  if (Status sampling_status = sampling.Check(); !sampling_status.ok()) {
    return InvalidArgumentError("ReconMetricsOptions::sampling: " + sampling_status.message());
  }
  return OkStatus();
}

StatusOr<ReconMetrics> EvaluatePoints(const TriangleMesh& truth,
                                      std::span<const Eigen::Vector3d> points,
                                      const ReconMetricsOptions& options) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(CheckSurface(truth, "ground-truth mesh"));
  if (points.empty()) {
    return InvalidArgumentError(
        "EvaluatePoints: reconstruction has no points; give a model or cloud with points");
  }
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      return InvalidArgumentError(fmt::format("EvaluatePoints: point {} is not finite", i));
    }
  }
  ASSIGN_OR_RETURN(std::unique_ptr<RayCaster> truth_caster, RayCaster::Build(truth));
  std::vector<double> accuracy = DistancesToSurface(*truth_caster, points);

  // Completeness: nearest reconstructed point of each truth sample.
  const std::vector<Eigen::Vector3d> truth_samples =
      Positions(SampleSurface(truth, options.sampling));
  const std::vector<Eigen::Vector3d> cloud_points(points.begin(), points.end());
  const Vector3dCloud cloud{.points = &cloud_points};
  PointKdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kPointKdTreeLeafSize));
  std::vector<double> completeness(truth_samples.size());
  const int64_t n = static_cast<int64_t>(truth_samples.size());
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) {
    uint32_t index = 0;
    double squared = 0.0;
    tree.knnSearch(truth_samples[i].data(), 1, &index, &squared);
    // The exact distance from the point found (nanoflann's squared sum
    // rounds differently).
    completeness[i] = (cloud_points[index] - truth_samples[i]).norm();
  }
  return Summarise(std::move(accuracy), std::move(completeness), truth.SurfaceArea(), options);
}

StatusOr<ReconMetrics> EvaluateMesh(const TriangleMesh& truth, const TriangleMesh& reconstruction,
                                    const ReconMetricsOptions& options) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(CheckSurface(truth, "ground-truth mesh"));
  RETURN_IF_ERROR(CheckSurface(reconstruction, "reconstructed mesh"));
  ASSIGN_OR_RETURN(std::unique_ptr<RayCaster> truth_caster, RayCaster::Build(truth));
  ASSIGN_OR_RETURN(std::unique_ptr<RayCaster> reconstruction_caster,
                   RayCaster::Build(reconstruction));
  SurfaceSamplingOptions reconstruction_sampling = options.sampling;
  reconstruction_sampling.seed = options.sampling.seed + 1;
  const std::vector<Eigen::Vector3d> reconstruction_samples =
      Positions(SampleSurface(reconstruction, reconstruction_sampling));
  const std::vector<Eigen::Vector3d> truth_samples =
      Positions(SampleSurface(truth, options.sampling));
  return Summarise(DistancesToSurface(*truth_caster, reconstruction_samples),
                   DistancesToSurface(*reconstruction_caster, truth_samples), truth.SurfaceArea(),
                   options);
}

}  // namespace scanplan
