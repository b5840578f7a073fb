#include "scanplan/pipeline/scan_coverage.h"

#include <algorithm>
#include <utility>

#include "scanplan/geometry/polygon.h"

namespace scanplan {

ScanCoverage::ScanCoverage(TriangleMesh truth_in_roi, const RayCaster& caster,
                           CoverageOptions options, FlightZone zone)
    : truth_in_roi_(std::move(truth_in_roi)),
      caster_(caster),
      options_(std::move(options)),
      zone_(std::move(zone)),
      reachable_(ReachableTest(zone_)) {}

StatusOr<std::unique_ptr<ScanCoverage>> ScanCoverage::Build(const ScanOptions& options,
                                                            const TriangleMesh& scene,
                                                            const RayCaster& caster) {
  StatusOr<FlightZone> zone =
      ScanReachZone(caster, options.roi, options.Hover(),
                    std::min(scene.BoundingBox().min().z(), options.home.z()), options.clearance_m);
  if (!zone.ok()) {
    return zone.status().WithContext(
        "the coverable test's flight zone on the ground truth (home, clearance, region)");
  }
  return std::unique_ptr<ScanCoverage>(new ScanCoverage(CropByCentroid(scene, options.roi), caster,
                                                        ScanCoverageOptions(options),
                                                        std::move(zone).value()));
}

StatusOr<CoverageResult> ScanCoverage::Measure(const std::vector<CoverageView>& views) const {
  return ComputeCoverage(truth_in_roi_, caster_, views, options_, reachable_);
}

}  // namespace scanplan
