#pragma once

// A scan's coverage figure, in one place: the loop's eval.json, the
// baselines, the report's figures and the viewer all measure with this, so
// they give the same number. What is measured is the ground truth inside
// the ROI (CropByCentroid), occluded by the whole scene, at the scan's GSD,
// clearance, sample spacing and seed (ScanCoverageOptions); a surface only
// positions no flight from home reaches could see is not coverable.

#include <memory>
#include <vector>

#include "scanplan/eval/coverage.h"
#include "scanplan/flight/flight_zone.h"
#include "scanplan/geometry/mesh.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/pipeline/scan_options.h"
#include "scanplan/util/status.h"

namespace scanplan {

class ScanCoverage {
 public:
  // `scene` is the whole ground truth and `caster` its ray caster; both
  // must outlive this. Errors: the reach zone's (ScanReachZone: the home,
  // clearance and region of `options`), named as such.
  static StatusOr<std::unique_ptr<ScanCoverage>> Build(const ScanOptions& options,
                                                       const TriangleMesh& scene,
                                                       const RayCaster& caster);

  // The coverage of the ground truth in the ROI by `views`. Errors:
  // ComputeCoverage's.
  StatusOr<CoverageResult> Measure(const std::vector<CoverageView>& views) const;

  // The part measured: the ground truth's triangles inside the ROI.
  const TriangleMesh& truth_in_roi() const { return truth_in_roi_; }
  const CoverageOptions& options() const { return options_; }
  // Whether a flight from home reaches a position (the coverable test).
  const PointPredicate& reachable() const { return reachable_; }

 private:
  ScanCoverage(TriangleMesh truth_in_roi, const RayCaster& caster, CoverageOptions options,
               FlightZone zone);

  TriangleMesh truth_in_roi_;
  const RayCaster& caster_;
  CoverageOptions options_;
  FlightZone zone_;
  PointPredicate reachable_;  // into zone_
};

}  // namespace scanplan
