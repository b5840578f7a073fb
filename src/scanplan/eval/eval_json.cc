#include "scanplan/eval/eval_json.h"

namespace scanplan {

using nlohmann::ordered_json;

ordered_json ValueStatisticsJson(const ValueStatistics& s) {
  return ordered_json{{"count", s.count},   {"min", s.min}, {"max", s.max},      {"mean", s.mean},
                      {"median", s.median}, {"p90", s.p90}, {"stddev", s.stddev}};
}

ordered_json CoverageJson(const CoverageResult& result, const CoverageOptions& options) {
  return ordered_json{
      {"gsd_m_per_px", options.target_gsd_m_per_px},
      {"gsd_tolerance", options.gsd_tolerance},
      {"max_incidence_deg", options.max_incidence_deg},
      {"min_triangulation_angle_deg", options.min_triangulation_angle_deg},
      {"clearance_m", options.clearance_m},
      {"coverable_distance_m", result.coverable_distance_m},
      {"samples", result.num_samples},
      {"coverable_samples", result.num_coverable},
      {"seen_samples", result.num_seen},
      {"covered_samples", result.num_covered},
      {"single_view_samples", result.num_single_view},
      {"coverable_only_by_views_samples", result.num_coverable_only_by_views},
      {"total_area_m2", result.total_area_m2},
      {"coverable_area_m2", result.coverable_area_m2},
      {"covered_area_m2", result.covered_area_m2},
      {"covered_of_coverable", result.covered_of_coverable},
      {"covered_of_total", result.covered_of_total},
      {"single_view_of_coverable", result.single_view_of_coverable},
      {"seen_of_coverable", result.seen_of_coverable},
  };
}

ordered_json MaterialCoverageJson(const std::vector<MaterialCoverage>& rows) {
  ordered_json json = ordered_json::array();
  for (const MaterialCoverage& row : rows) {
    json.push_back({{"material", row.material},
                    {"samples", row.num_samples},
                    {"coverable_samples", row.num_coverable},
                    {"covered_samples", row.num_covered},
                    {"coverable_area_m2", row.coverable_area_m2},
                    {"covered_area_m2", row.covered_area_m2},
                    {"covered_of_coverable", row.covered_of_coverable}});
  }
  return json;
}

ordered_json ReconMetricsJson(const ReconMetrics& m) {
  ordered_json thresholds = ordered_json::array();
  for (size_t k = 0; k < m.thresholds_m.size(); ++k) {
    thresholds.push_back({{"threshold_m", m.thresholds_m[k]},
                          {"completeness", m.completeness[k]},
                          {"precision", m.precision[k]},
                          {"f_score", m.f_score[k]}});
  }
  return ordered_json{
      {"reconstruction_points", m.num_reconstruction_points},
      {"truth_samples", m.num_truth_samples},
      {"truth_area_m2", m.truth_area_m2},
      {"accuracy_m", ValueStatisticsJson(m.accuracy_m)},
      {"completeness_distance_m", ValueStatisticsJson(m.completeness_distance_m)},
      {"thresholds", thresholds},
  };
}

}  // namespace scanplan
