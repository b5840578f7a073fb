// scanplan export --mission M --origin LAT,LON,H_AMSL --format FORMAT
//                 [--firmware px4|ardupilot] --out PATH:
// the mission as files the flight apps load (mission/export.h).

#include "scanplan/mission/export.h"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "cli_parse.h"
#include "command.h"
#include "flag_names.h"
#include "scanplan/geometry/geodesy.h"
#include "scanplan/io/mission.h"
#include "scanplan/util/file_util.h"

namespace scanplan::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

struct ExportArgs {
  std::string mission;
  std::string origin;
  std::string format;
  std::string firmware;  // default: px4 for plan, ardupilot for waypoints
  std::string gimbal_range;
  std::string out;
  ExportOptions options;
};

Status Run(const ExportArgs& args) {
  ExportOptions options = args.options;
  ASSIGN_OR_RETURN(options.format, ParseExportFormat(args.format));
  if (!args.firmware.empty()) {
    ASSIGN_OR_RETURN(options.firmware, ParseFirmware(args.firmware));
  } else {
    options.firmware =
        options.format == ExportFormat::kWaypoints ? Firmware::kArduPilot : Firmware::kPx4;
  }
  if (!args.gimbal_range.empty()) {
    ASSIGN_OR_RETURN(const auto range, ParseRange(args.gimbal_range, "--gimbal-range"));
    options.gimbal_min_pitch_deg = range.first;
    options.gimbal_max_pitch_deg = range.second;
  }

  const std::string_view extension = ExportExtension(options.format);
  const fs::path out(args.out);
  if (out.extension() != extension) {
    return InvalidArgumentError(
        fmt::format("--out {}: a {} export is a {} file; use --out {}", args.out,
                    ExportFormatName(options.format), extension,
                    (out.parent_path() / out.stem()).string() + std::string(extension)));
  }
  ASSIGN_OR_RETURN(const Mission mission, ReadMission(args.mission));

  if (!args.origin.empty()) {
    ASSIGN_OR_RETURN(const Eigen::Vector3d origin, ParseVector3(args.origin, "--origin"));
    options.origin = ExportOrigin{
        .latitude_deg = origin.x(), .longitude_deg = origin.y(), .height_amsl_m = origin.z()};
  } else if (mission.origin) {
    // The mission's own anchor (ellipsoidal) as AMSL.
    const GeodeticPoint& own = *mission.origin;
    ASSIGN_OR_RETURN(const double amsl,
                     AmslFromEllipsoidalM(own.latitude_deg, own.longitude_deg, own.height_m));
    options.origin = ExportOrigin{.latitude_deg = own.latitude_deg,
                                  .longitude_deg = own.longitude_deg,
                                  .height_amsl_m = amsl};
  } else {
    return InvalidArgumentError(fmt::format(
        "--origin LAT,LON,H_AMSL is needed: {} has no origin (where its local frame's (0, 0, 0) "
        "is on the globe)",
        args.mission));
  }

  ordered_json provenance;
  provenance["generator"] = std::string("scanplan ") + SCANPLAN_VERSION;
  provenance["command"] = fmt::format(
      "scanplan export --mission {} --origin {},{},{} --format {} --firmware {} "
      "--settle {} --photo-time {} --transit-hold {} --gimbal-range {},{}",
      args.mission, options.origin.latitude_deg, options.origin.longitude_deg,
      options.origin.height_amsl_m, ExportFormatName(options.format),
      FirmwareName(options.firmware), options.settle_s, options.photo_s, options.transit_hold_s,
      options.gimbal_min_pitch_deg, options.gimbal_max_pitch_deg);
  provenance["mission"] = fs::path(args.mission).filename().string();
  if (mission.metadata.contains("generator")) {
    provenance["mission_generator"] = mission.metadata.at("generator");
  }
  options.provenance = std::move(provenance);

  ASSIGN_OR_RETURN(const ExportResult result, ExportMission(mission, out.stem().string(), options));
  const std::vector<ExportedFile>& files = result.files;
  // The whole set replaces an earlier export of this name and format: no
  // stale flight file of a larger earlier mission is left to be flown.
  std::vector<NamedFile> set;
  for (const ExportedFile& file : files) set.push_back({.name = file.name, .bytes = file.bytes});
  const fs::path folder = out.has_parent_path() ? out.parent_path() : fs::path(".");
  const std::string stem = out.stem().string();
  ASSIGN_OR_RETURN(const std::vector<std::string> removed,
                   ReplaceFileSet(folder, set, [&](std::string_view name) {
                     return IsExportFileName(name, stem, options.format);
                   }));
  for (const ExportedFile& file : files) {
    std::printf("wrote %s (%zu bytes)\n", (folder / file.name).string().c_str(), file.bytes.size());
  }
  for (const std::string& name : removed) {
    std::printf("removed %s (a file of an earlier export this one replaces)\n",
                (folder / name).string().c_str());
  }
  std::printf("%s: %zu flight(s), %zu waypoints, %zu photos -> %zu %s file(s)\n",
              args.mission.c_str(), mission.flights.size(), mission.NumWaypoints(),
              mission.NumCaptures(), files.size(),
              std::string(ExportFormatName(options.format)).c_str());
  for (const std::string& note : result.notes) std::printf("note: %s\n", note.c_str());
  return OkStatus();
}

FlagNames ExportFlagNames() {
  // What the library's messages call this command's flags (flag_names.h).
  return {{"photo_s", "--photo-time"},
          {"settle_s", "--settle"},
          {"transit_hold_s", "--transit-hold"},
          {"gimbal pitch range", "--gimbal-range"},
          {"litchi_max_waypoints", "--litchi-max-waypoints"}};
}

}  // namespace

Command RegisterExport(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "export",
      "Write a mission for a flight app: QGroundControl .plan, Mission Planner waypoints, Google "
      "Earth KML, GeoJSON, Litchi CSV or DJI WPML KMZ; one file per flight where the format "
      "holds one flight");
  auto args = std::make_shared<ExportArgs>();
  ExportOptions& o = args->options;
  sub->add_option("--mission", args->mission, "mission.json to export")->required();
  sub->add_option("--origin", args->origin,
                  "Where the mission's ENU (0, 0, 0) is: LAT,LON,H_AMSL (degrees, metres above "
                  "mean sea level); default: the mission's own origin");
  sub->add_option("--format", args->format, "plan | waypoints | kml | geojson | litchi | wpml")
      ->required();
  sub->add_option("--firmware", args->firmware,
                  "px4 | ardupilot: the command set of plan and waypoints (default: px4 for plan, "
                  "ardupilot for waypoints)");
  sub->add_option("--out", args->out,
                  "The file to write (with the format's extension); several flights or Litchi "
                  "parts add -01, -02, ... / -part1, ... to its name")
      ->required();
  sub->add_option("--settle", o.settle_s, "Hover before each photo, s (plus the waypoint's hold)")
      ->capture_default_str();
  sub->add_option("--photo-time", o.photo_s, "Hover after each photo, s")->capture_default_str();
  sub->add_option("--transit-hold", o.transit_hold_s,
                  "Hold at each transit waypoint, s (> 0: stop at every turn, no corner cutting)")
      ->capture_default_str();
  sub->add_option("--gimbal-range", args->gimbal_range,
                  "The gimbal's pitch range MIN,MAX in degrees (default -90,30)");
  return {.name = "export",
          .app = sub,
          .run = NamingFlags([args] { return Run(*args); }, ExportFlagNames())};
}

}  // namespace scanplan::cli
