#pragma once

// From a real drone's photos to the next mission in one step (`scanplan
// next`): COLMAP from the photos' GPS (recon/reconstruct.h, structure from
// motion georeferenced on the EXIF positions), view planning on its preview
// mesh where the photos leave too little detail (viewpoints/plan_views.h),
// the flight through the views (mission/view_mission.h) and its export to
// the pilots' apps (mission/export.h), with a short report. Run again after
// the next flight, with its photos added to the same folder, it extends the
// same COLMAP database (only the new photos are extracted and matched).
//
// The output folder:
//   database.db         COLMAP's, kept between runs
//   recon/              sparse/, preview_mesh.ply, free_space.ply, report.json
//   views.json          the views planned on it
//   mission.json        the flights through them; carries the ENU frame's
//                       origin (WGS84, ellipsoidal height) and the take-off
//   export/next*.EXT    one file per flight (or per mission) and format;
//                       the folder is replaced each run, so no stale flight
//                       of an earlier plan stays beside the new ones
//   next.json, next.md  the report: photos, flights, minutes, batteries
//
// Heights: the photos' GPS altitudes become ellipsoidal once, in recon
// (their camera's reference, or altitude_reference); the frame and
// mission.json are ellipsoidal; each export converts to mean sea level
// (EGM96) once.

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "scanplan/geometry/geodesy.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/io/exif.h"
#include "scanplan/mission/export.h"
#include "scanplan/recon/ray_free_space.h"
#include "scanplan/recon/reconstruct.h"
#include "scanplan/util/progress.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct NextFlightOptions {
  std::filesystem::path photos_dir;  // every flight's photos so far (JPEG with GPS)
  std::filesystem::path out_dir;
  // What is scanned, ENU metres of the model's frame; unset: the bounding
  // rectangle of the registered photos' positions (where the drone flew).
  std::optional<Polygon2d> roi;
  double target_gsd_m_per_px = 0.02;  // > 0
  double clearance_m = 2.0;           // r, metres, > 0
  // The take-off point (WGS84 degrees); unset: the first photo's (by time
  // taken, then name) position, at its GPS height minus DJI's
  // RelativeAltitude, or on the model's ground below it without one.
  std::optional<std::pair<double, double>> home_lat_lon;
  // The photos' GPS altitude reference, for a camera not known to
  // GpsAltitudeReferenceOf (or to override it).
  std::optional<HeightReference> altitude_reference;
  std::vector<ExportFormat> formats = {ExportFormat::kPlan,   ExportFormat::kWaypoints,
                                       ExportFormat::kKml,    ExportFormat::kGeoJson,
                                       ExportFormat::kLitchi, ExportFormat::kWpml};
  double max_flight_time_s = 1200.0;  // one battery, seconds, > 0
  // Known free space below the photos: their lines of sight
  // (recon/ray_free_space.h), eroded 1 m from anything unseen.
  RayFreeSpaceOptions free_space{.erosion_cells = 2};
  // COLMAP's feature extraction: the photos' longer side scaled to this,
  // pixels, >= 100; features per photo, >= 100.
  int max_image_size = 1600;
  int max_num_features = 4096;
  // Threads of every COLMAP step, >= 1 or -1 (all cores): 1 gives the same
  // model, so the same mission, from the same photos every run
  // (ReconOptions::colmap).
  int colmap_threads = 1;
  uint64_t seed = 1;

  // OK, or INVALID_ARGUMENT naming "NextFlightOptions::field = value" (or
  // the ReconOptions field these set).
  Status Check() const;
};

struct NextFlightResult {
  ReconReport recon;
  int photos = 0;  // in the folder
  // Where the flights start: ENU metres, WGS84, and how it was found.
  Eigen::Vector3d home = Eigen::Vector3d::Zero();
  GeodeticPoint home_geodetic;
  std::string home_from;
  Polygon2d roi;
  int views = 0;           // planned
  int photos_planned = 0;  // flown by the mission
  int flights = 0;         // batteries
  double length_m = 0.0;
  double time_s = 0.0;
  // The preview's coverage the views expect, and now (the photos so far).
  double predicted_covered_of_coverable = 0.0;
  std::vector<std::filesystem::path> exported;
  std::vector<std::pair<std::string, double>> seconds;  // per step
};

// Runs the step into options.out_dir. Errors (each naming the photo, folder
// or option): options.Check(); fewer than two photos; a photo without GPS
// or of another camera, a camera whose altitude reference is not known
// (Reconstruct's); an ROI holding no reconstructed point; a home from
// which no view fits a battery; the planners' and exporters' own errors.
StatusOr<NextFlightResult> PlanNextFlight(const NextFlightOptions& options,
                                          const ProgressCallback& progress = nullptr);

}  // namespace scanplan
