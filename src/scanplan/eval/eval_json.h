#pragma once

// The figures of eval/coverage.h and eval/recon_metrics.h as JSON objects,
// the one layout `scanplan eval --json`, the scan loop's iteration reports
// and its Markdown report all read. Field names say their units (_m, _m2,
// fractions in [0, 1] unless named _pct).

#include <nlohmann/json.hpp>
#include <vector>

#include "scanplan/eval/coverage.h"
#include "scanplan/eval/recon_metrics.h"
#include "scanplan/geometry/mesh_stats.h"

namespace scanplan {

// {"count", "min", "max", "mean", "median", "p90", "stddev"}.
nlohmann::ordered_json ValueStatisticsJson(const ValueStatistics& stats);

// The options that define the figure (GSD, tolerance, incidence,
// triangulation angle, clearance, coverable distance) and every count,
// area and fraction of `result` (not the per-sample vectors).
nlohmann::ordered_json CoverageJson(const CoverageResult& result, const CoverageOptions& options);

// [{"material", "samples", "coverable_samples", "covered_samples",
// "coverable_area_m2", "covered_area_m2", "covered_of_coverable"}, ...].
nlohmann::ordered_json MaterialCoverageJson(const std::vector<MaterialCoverage>& rows);

// Points or mesh samples, truth samples and area, accuracy and
// completeness-distance statistics, and per threshold completeness,
// precision and F-score.
nlohmann::ordered_json ReconMetricsJson(const ReconMetrics& metrics);

}  // namespace scanplan
