#include "scanplan/pipeline/planning_space.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "scanplan/analysis/planning_obstacles.h"
#include "scanplan/geometry/drone_pose.h"
#include "scanplan/util/log.h"
#include "scanplan/util/timer.h"

namespace scanplan {

using nlohmann::ordered_json;

StatusOr<std::unique_ptr<PlanningSpace>> PlanningSpace::Build(TriangleMesh preview,
                                                              ColmapModel model,
                                                              const PlanningSpaceOptions& o) {
  auto space = std::make_unique<PlanningSpace>();
  space->preview = std::move(preview);
  space->model = std::move(model);
  Timer timer;
  std::string stages;
  auto mark = [&](const char* stage) {
    stages += fmt::format(" {} {:.2f} s", stage, timer.ElapsedSeconds());
    timer.Restart();
  };
  // The take-off column is clear (every flight climbs it): a point that
  // would close it is an outlier.
  const PlanningObstacleOptions obstacle_options{
      .point_margin_m = o.point_margin_m,
      .clear_column = o.home,
      .column_radius_m = o.clearance_m + o.point_margin_m * std::sqrt(3.0),
      .edge_extension_m = o.edge_extension_m,
      .rise_m = o.point_rise_m};
  const TriangleMesh obstacles = PlanningObstacles(
      space->preview, ModelPointPositions(space->model, kObstacleMinTrackLength), obstacle_options);
  mark("obstacles");
  ASSIGN_OR_RETURN(space->caster, RayCaster::Build(obstacles));
  mark("bvh");
  ViewMissionOptions& mission = space->mission_options;
  mission.method = o.method;
  mission.zone.clearance_m = o.clearance_m;
  mission.tour.seed = o.seed;
  // No time limit: the round limit ends the search, so the tour does not
  // depend on the machine's speed.
  mission.tour.time_limit_s = 0.0;
  mission.max_flight_time_s = o.max_flight_time_s;
  mission.region = FlightRegion{
      .roi = FlightRegionAround(o.roi, o.hover, FlightRegionMarginM(o.clearance_m)),
      // Planning knows only the preview, not the ground truth.
      .z_min_m = std::min(space->preview.BoundingBox().min().z(), o.home.z()),
      // No flight needs to climb past the survey's altitude (clear, the
      // survey flew it) by more than the margin; the cells above would only
      // cost time.
      .z_max_m = std::min(kFlightCeilingM,
                          std::max(o.survey_height_m, space->preview.BoundingBox().max().z()) +
                              FlightRegionMarginM(o.clearance_m))};
  // Where the drone may go: space the photos saw through (a wall the
  // preview mesh lacks still blocked every line of sight), the survey's
  // altitude and above (the survey's own assumption), and the column over
  // home the drone climbed (1 m round it).
  Eigen::AlignedBox3d bounds;
  for (const Eigen::Vector2d& v : mission.region.roi.vertices) {
    bounds.extend(Eigen::Vector3d(v.x(), v.y(), mission.region.z_min_m));
    bounds.extend(Eigen::Vector3d(v.x(), v.y(), o.survey_height_m));
  }
  ASSIGN_OR_RETURN(RayFreeSpace free_space,
                   RayFreeSpace::Build(space->model, bounds, o.free_space));
  mark("free space");
  space->free_space = std::make_unique<RayFreeSpace>(std::move(free_space));
  const Eigen::Vector3d home = o.home;
  const double survey_height = o.survey_height_m;
  const RayCaster* caster = space->caster.get();
  const double sky = space->caster->bounding_box().max().z() + 10.0;
  const double reach = o.clearance_m;
  const bool above_surface = o.free_above_surface;
  space->known_free = [free = space->free_space.get(), home, survey_height, caster, sky, reach,
                       above_surface](const Eigen::Vector3d& p) {
    if (p.z() >= survey_height) return true;
    if (p.z() >= home.z() && (p - home).head<2>().norm() <= 1.0) return true;
    if (free->IsKnownFree(p)) return true;
    if (!above_surface) return false;
    for (const Eigen::Vector2d& offset :
         {Eigen::Vector2d(0, 0), Eigen::Vector2d(reach, 0), Eigen::Vector2d(-reach, 0),
          Eigen::Vector2d(0, reach), Eigen::Vector2d(0, -reach)}) {
      const Eigen::Vector2d at = p.head<2>() + offset;
      const RayHit hit =
          caster->Intersect(Eigen::Vector3d(at.x(), at.y(), sky), -Eigen::Vector3d::UnitZ());
      // Over no surface at all (beyond the model) is not known.
      if (!hit.hit ? offset.isZero() : sky - hit.distance > p.z()) return false;
    }
    return true;
  };
  ASSIGN_OR_RETURN(space->zone, FlightZone::Build(*space->caster, mission.region, o.hover,
                                                  mission.zone, space->known_free));
  mark("zone");
  LogInfo(
      "planning space ({} obstacle triangles; {} of {} free-space cells known free; {} of {} "
      "zone cells safe, {} reachable):{}",
      obstacles.triangles.size(), space->free_space->num_free_cells(),
      space->free_space->num_cells(), space->zone->num_safe_cells(),
      space->zone->grid().num_cells(), space->zone->num_reachable_cells(), stages);
  return space;
}

StatusOr<ordered_json> PredictedCoverage(const TriangleMesh& preview, const ColmapModel& model,
                                         const ViewPlan& plan, const Polygon2d& roi,
                                         const CoverageOptions& options,
                                         const PointPredicate& flyable) {
  Timer timer;
  const TriangleMesh part = CropByCentroid(preview, roi);
  ordered_json json = {{"of", "the preview mesh in the ROI, by the photos so far and the views"}};
  if (part.triangles.empty()) {
    json["covered_of_coverable"] = nullptr;
    return json;
  }
  ASSIGN_OR_RETURN(const std::unique_ptr<RayCaster> caster, RayCaster::Build(preview));
  ASSIGN_OR_RETURN(std::vector<CoverageView> views, CoverageViewsFromModel(model));
  for (const PlannedView& view : plan.views) {
    views.push_back({.camera = plan.camera,
                     .cam_from_world = CamFromWorldFromYawPitch(view.position, view.yaw_deg,
                                                                view.gimbal_pitch_deg)});
  }
  ASSIGN_OR_RETURN(const CoverageResult coverage,
                   ComputeCoverage(part, *caster, views, options, flyable));
  json["covered_of_coverable"] = coverage.covered_of_coverable;
  json["covered_area_m2"] = coverage.covered_area_m2;
  json["coverable_area_m2"] = coverage.coverable_area_m2;
  json["seen_of_coverable"] = coverage.seen_of_coverable;
  json["views"] = views.size();
  LogInfo("the views expect {:.1f} % of the preview's coverable surface covered ({:.1f} s)",
          100.0 * coverage.covered_of_coverable, timer.ElapsedSeconds());
  return json;
}

}  // namespace scanplan
