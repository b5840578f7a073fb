#pragma once

// What planning on a reconstruction knows of where the drone may go, built
// once and shared by view planning and the flight planner: the preview
// mesh and the model's points as obstacles (analysis/planning_obstacles.h),
// the flight region round the ROI, the known free space (the lines of
// sight of the model's photos, recon/ray_free_space.h; the survey altitude
// and above; the column over home the drone climbed), and the flight zone
// over them from the hover point. The scan loop and `scanplan next` plan on
// the same space.

#include <Eigen/Core>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "scanplan/eval/coverage.h"
#include "scanplan/flight/flight_zone.h"
#include "scanplan/geometry/mesh.h"
#include "scanplan/geometry/point_predicate.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/mission/view_mission.h"
#include "scanplan/recon/ray_free_space.h"
#include "scanplan/util/status.h"
#include "scanplan/viewpoints/view_plan.h"

namespace scanplan {

struct PlanningSpaceOptions {
  Polygon2d roi;  // what is scanned (x, y), ENU metres
  // The take-off point (on the ground) and the hover over it where flights
  // start and end.
  Eigen::Vector3d home = Eigen::Vector3d::Zero();
  Eigen::Vector3d hover = Eigen::Vector3d::Zero();
  // ENU z of the flight that took the model's photos (the survey's lines):
  // clear at and above it; no planned flight climbs past it by more than
  // the region's margin.
  double survey_height_m = 0.0;
  double clearance_m = 2.0;  // r, metres, > 0
  // The obstacles' points (PlanningObstacleOptions): margin, edges, rise.
  double point_margin_m = 0.5;
  double edge_extension_m = 1.5;
  double point_rise_m = 1.5;
  RayFreeSpaceOptions free_space{.erosion_cells = 2};
  // Also known free: whatever lies over the highest surface of the
  // obstacles within clearance_m around it (a 2.5-D assumption: what nadir
  // photos saw from above). For a real flight's few photos, whose lines of
  // sight alone leave the air between them unknown; the zone still keeps
  // the clearance from every obstacle. The simulator's loop leaves it off.
  bool free_above_surface = false;
  // The flight planner's: method, battery, tour seed.
  FlightPlanMethod method = FlightPlanMethod::kDefault;
  double max_flight_time_s = 1200.0;
  uint64_t seed = 1;
};

struct PlanningSpace {
  TriangleMesh preview;
  ColmapModel model;
  std::unique_ptr<RayCaster> caster;  // over the obstacles
  std::unique_ptr<RayFreeSpace> free_space;
  PointPredicate known_free;  // into free_space
  ViewMissionOptions mission_options;
  std::optional<FlightZone> zone;  // from the hover point; into caster

  // Builds the space on `preview` and `model` (their photos' lines of
  // sight). Errors: RayCaster's, RayFreeSpace::Build's, FlightZone::Build's
  // (a hover inside geometry or unknown space, a region too large).
  static StatusOr<std::unique_ptr<PlanningSpace>> Build(TriangleMesh preview, ColmapModel model,
                                                        const PlanningSpaceOptions& options);
};

// views.json's "predicted": the coverage of `preview` inside `roi` by the
// photos of `model` and the views of `plan`, by the same coverage test as
// the ground truth's (`flyable`, when given, as the coverable test's reach). Errors:
// ComputeCoverage's.
StatusOr<nlohmann::ordered_json> PredictedCoverage(const TriangleMesh& preview,
                                                   const ColmapModel& model, const ViewPlan& plan,
                                                   const Polygon2d& roi,
                                                   const CoverageOptions& options,
                                                   const PointPredicate& flyable);

}  // namespace scanplan
