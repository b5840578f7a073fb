// scanplan next --photos DIR --out DIR: from a real drone's photos to the
// next mission (pipeline/next_flight.h): COLMAP from the photos' GPS, views
// where the model has too little detail, the flights through them, and
// their files for the pilots' apps. Run again after the next flight with
// its photos in the same folder.

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_parse.h"
#include "command.h"
#include "flag_names.h"
#include "scanplan/pipeline/next_flight.h"
#include "scanplan/util/progress.h"

namespace scanplan::cli {
namespace {

// The text inputs that need parsing; the rest binds to NextFlightOptions.
struct NextInputs {
  std::string roi;
  std::string home;
  std::string altitude_ref;
  std::vector<std::string> formats;
};

Status Run(const NextInputs& args, NextFlightOptions options) {
  if (!args.roi.empty()) {
    ASSIGN_OR_RETURN(options.roi, ParseRoi(args.roi, "--roi"));
  }
  if (!args.home.empty()) {
    const size_t comma = args.home.find(',');
    if (comma == std::string::npos) {
      return InvalidArgumentError(
          fmt::format("--home {}: must be LAT,LON (two numbers, degrees)", args.home));
    }
    ASSIGN_OR_RETURN(const double lat, ParseNumber(args.home.substr(0, comma), "--home"));
    ASSIGN_OR_RETURN(const double lon, ParseNumber(args.home.substr(comma + 1), "--home"));
    const std::pair<double, double> lat_lon(lat, lon);
    if (!(std::abs(lat_lon.first) <= 90.0 && std::abs(lat_lon.second) <= 180.0)) {
      return InvalidArgumentError(fmt::format(
          "--home {}: LAT,LON in degrees (latitude in [-90, 90], longitude in [-180, 180])",
          args.home));
    }
    options.home_lat_lon = lat_lon;
  }
  if (!args.altitude_ref.empty()) {
    StatusOr<HeightReference> reference = ParseHeightReference(args.altitude_ref);
    if (!reference.ok()) return reference.status().WithContext("--altitude-ref");
    options.altitude_reference = *reference;
  }
  if (!args.formats.empty()) {
    options.formats.clear();
    for (const std::string& name : args.formats) {
      StatusOr<ExportFormat> format = ParseExportFormat(name);
      if (!format.ok()) return format.status().WithContext("--format");
      options.formats.push_back(*format);
    }
  }
  ProgressBar bar;
  ASSIGN_OR_RETURN(const NextFlightResult result, PlanNextFlight(options, bar.AsCallback()));
  for (const auto& [step, seconds] : result.seconds) {
    std::printf("%-15s %8.1f s\n", step.c_str(), seconds);
  }
  for (const auto& file : result.exported) std::printf("wrote %s\n", file.string().c_str());
  std::printf(
      "next: %d photos (%d registered, %d new) -> %d views, %d photos in %d flight%s, %.1f min, "
      "%.0f m; take-off %.6f, %.6f (%s) -> %s\n",
      result.photos, result.recon.num_registered, result.recon.num_new_images, result.views,
      result.photos_planned, result.flights, result.flights == 1 ? "" : "s", result.time_s / 60.0,
      result.length_m, result.home_geodetic.latitude_deg, result.home_geodetic.longitude_deg,
      result.home_from.c_str(), (options.out_dir / "next.md").c_str());
  return OkStatus();
}

FlagNames NextFlagNames() {
  // What the library's messages call this command's flags (flag_names.h).
  return {{"photos_dir", "--photos"},
          {"out_dir", "--out"},
          {"roi", "--roi"},
          {"target_gsd_m_per_px", "--gsd"},
          {"clearance_m", "--clearance"},
          {"home_lat_lon", "--home"},
          {"formats", "--format"},
          {"max_flight_time_s", "--max-flight-time-s"},
          {"free_space: ", ""},
          {"closing_cells", "--free-space-closing"},
          {"max_image_size", "--max-image-size"},
          {"max_num_features", "--max-features"},
          {"num_threads", "--colmap-threads"}};
}

}  // namespace

Command RegisterNext(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "next",
      "From a drone's photos (GPS in EXIF) to the next flight: reconstruct, plan views and "
      "flights, export them for the flight apps; run again after each flight");
  auto args = std::make_shared<NextInputs>();
  auto options = std::make_shared<NextFlightOptions>();
  sub->add_option("--photos", options->photos_dir, "Folder of every flight's photos so far")
      ->required();
  sub->add_option("--out", options->out_dir, "Output folder (its COLMAP database is reused)")
      ->required();
  sub->add_option("--roi", args->roi,
                  "Region to scan in the model's ENU metres (default: where the photos were "
                  "taken)");
  sub->add_option("--gsd", options->target_gsd_m_per_px, "Target GSD on the model, m/px")
      ->capture_default_str();
  sub->add_option("--clearance", options->clearance_m, "Least distance from the model, m")
      ->capture_default_str();
  sub->add_option("--home", args->home,
                  "Take-off point LAT,LON, degrees (default: the first photo's position, at its "
                  "height minus DJI's RelativeAltitude)");
  sub->add_option("--altitude-ref", args->altitude_ref,
                  "What the photos' GPS altitudes are measured from: ellipsoid or egm96 "
                  "(default: the camera's own; needed for a camera not known)");
  sub->add_option("--format", args->formats,
                  "Export formats, comma separated: plan, waypoints, kml, geojson, litchi, wpml "
                  "(default: all)")
      ->delimiter(',');
  sub->add_option("--max-flight-time-s", options->max_flight_time_s, "Battery: longest flight, s")
      ->capture_default_str();
  sub->add_option("--max-image-size", options->max_image_size,
                  "COLMAP's features: the photos' longer side scaled to this, px")
      ->capture_default_str();
  sub->add_option("--max-features", options->max_num_features, "SIFT features per photo")
      ->capture_default_str();
  sub->add_option("--free-space-closing", options->free_space.closing_cells,
                  "Known free space: closing of the photos' lines of sight, cells of 0.5 m "
                  "(bridges the gaps between rays)")
      ->capture_default_str();
  AddColmapThreadsOption(sub, &options->colmap_threads);
  sub->add_option("--seed", options->seed, "Seed of the planners")->capture_default_str();
  return {.name = "next",
          .app = sub,
          .run = NamingFlags([args, options] { return Run(*args, *options); }, NextFlagNames())};
}

}  // namespace scanplan::cli
