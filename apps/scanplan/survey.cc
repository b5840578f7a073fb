// scanplan survey: the initial safe overhead flight (thesis 2.2) over a
// region of interest, written as a mission file (io/mission.h).

#include "scanplan/mission/survey.h"

#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "cli_parse.h"
#include "command.h"
#include "flag_names.h"
#include "scanplan/io/mission.h"

namespace scanplan::cli {

namespace {

FlagNames SurveyFlagNames() {
  // What the library's messages call this command's flags (flag_names.h).
  return {
      {"front_overlap", "--front-overlap"},
      {"side_overlap", "--side-overlap"},
      {"ground_height_m", "--ground-height"},
      {"margin_footprints", "--margin"},
      {"max_altitude_m", "--max-altitude"},
      {"min_altitude_m", "--min-altitude"},
      {"max_photos", "--max-photos"},
      {"oblique_pitch_deg", "--oblique-pitch"},
      {"orbit_pitch_deg", "--orbit-pitch"},
      {"orbit_radius_m", "--orbit-radius"},
      {"speed_mps", "--speed"},
      {"sweep_heading_deg", "--sweep-heading"},
      {"altitude_m", "--altitude"},
      {"gsd_m_per_px", "--gsd"},
  };
}

}  // namespace

Command RegisterSurvey(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "survey",
      "Plan the initial safe survey: a nadir lawn-mower over the ROI at the height that gives "
      "the GSD, optionally oblique passes and an orbit. Safe only if the altitude is above "
      "everything in and around the ROI");
  struct Args {
    std::string roi;
    std::string camera;
    std::string home;
    std::string out = "mission.json";
    double altitude_m = 0, gsd_m_per_px = 0, sweep_heading_deg = 0;
    double orbit_radius_m = 0, orbit_pitch_deg = 0;
    SurveyOptions options;
    CLI::Option* altitude = nullptr;
    CLI::Option* gsd = nullptr;
    CLI::Option* sweep = nullptr;
    CLI::Option* oblique_pitch = nullptr;
    CLI::Option* orbit_radius = nullptr;
    CLI::Option* orbit_pitch = nullptr;
  };
  auto args = std::make_shared<Args>();
  SurveyOptions& o = args->options;
  sub->add_option("--roi", args->roi,
                  "Region of interest in local ENU metres: \"x1,y1;x2,y2;...\", "
                  "\"rect:xmin,ymin,xmax,ymax\" or \"@FILE\" (one \"x y\" per line, or a GeoJSON "
                  "Polygon)")
      ->required();
  sub->add_option("--camera", args->camera,
                  "Camera: a preset (" + CameraPresetNames() +
                      ") or MODEL,W,H,params... with COLMAP model names")
      ->required();
  args->altitude = sub->add_option("--altitude", args->altitude_m,
                                   "Flight height above the ground, metres (or give --gsd)");
  args->gsd = sub->add_option("--gsd", args->gsd_m_per_px,
                              "Ground sample distance, metres per pixel (or give --altitude)");
  sub->add_option("--front-overlap", o.front_overlap,
                  "Overlap of consecutive photos along a line, (0, 1)")
      ->capture_default_str();
  sub->add_option("--side-overlap", o.side_overlap, "Overlap of neighbouring lines, (0, 1)")
      ->capture_default_str();
  sub->add_option("--home", args->home,
                  "Take-off and landing point x,y,z in ENU metres (default 0,0,GROUND_HEIGHT)");
  sub->add_option("--ground-height", o.ground_height_m, "Height of the ground plane, metres")
      ->capture_default_str();
  args->sweep = sub->add_option(
      "--sweep-heading", args->sweep_heading_deg,
      "Heading of the flight lines, degrees clockwise from north (default: the ROI's narrowest "
      "direction)");
  sub->add_option("--margin", o.margin_footprints,
                  "Reach beyond the ROI as a fraction of the footprint, [0, 2]")
      ->capture_default_str();
  sub->add_flag("--oblique", o.oblique, "Add four oblique passes looking N, E, S and W");
  args->oblique_pitch = sub->add_option("--oblique-pitch", o.oblique_pitch_deg,
                                        "Gimbal pitch of the oblique passes, degrees in "
                                        "[-90, -10] (implies --oblique)")
                            ->capture_default_str();
  sub->add_flag("--orbit", o.orbit, "Add an orbit around the ROI centroid, aimed at it");
  args->orbit_radius = sub->add_option("--orbit-radius", args->orbit_radius_m,
                                       "Orbit radius, metres (default: encloses the ROI)");
  args->orbit_pitch = sub->add_option("--orbit-pitch", args->orbit_pitch_deg,
                                      "Orbit gimbal pitch, degrees (default: aimed at the "
                                      "centroid on the ground)");
  sub->add_option("--speed", o.speed_mps, "Flight speed, metres per second")->capture_default_str();
  sub->add_option("--min-altitude", o.min_altitude_m, "Lowest allowed altitude, metres")
      ->capture_default_str();
  sub->add_option("--max-altitude", o.max_altitude_m, "Highest allowed altitude, metres")
      ->capture_default_str();
  sub->add_option("--max-photos", o.max_photos, "Refuse to plan more photos than this")
      ->capture_default_str();
  sub->add_option("--out", args->out, "Mission file to write")->capture_default_str();

  return Command{
      .name = "survey",
      .app = sub,
      .run = NamingFlags(
          [args]() -> Status {
            SurveyOptions options = args->options;
            if (args->altitude->count() > 0) options.altitude_m = args->altitude_m;
            if (args->gsd->count() > 0) options.gsd_m_per_px = args->gsd_m_per_px;
            if (args->sweep->count() > 0) options.sweep_heading_deg = args->sweep_heading_deg;
            if (args->oblique_pitch->count() > 0) options.oblique = true;
            if (args->orbit_radius->count() > 0) {
              options.orbit_radius_m = args->orbit_radius_m;
            }
            if (args->orbit_pitch->count() > 0) {
              options.orbit_pitch_deg = args->orbit_pitch_deg;
            }
            RETURN_IF_ERROR(options.Check());
            ASSIGN_OR_RETURN(const Polygon2d roi, ParseRoi(args->roi, "--roi"));
            ASSIGN_OR_RETURN(const Camera camera, ParseCamera(args->camera, "--camera"));
            Eigen::Vector3d home(0.0, 0.0, options.ground_height_m);
            if (!args->home.empty()) {
              ASSIGN_OR_RETURN(home, ParseVector3(args->home, "--home"));
            }
            ASSIGN_OR_RETURN(const Mission mission, PlanSurvey(roi, camera, home, options));
            RETURN_IF_ERROR(WriteMission(mission, args->out));
            const auto& s = mission.metadata["survey"];
            std::printf(
                "%s\n",
                fmt::format("wrote {}: {} photos ({} nadir on {} lines, {} oblique, {} "
                            "orbit) in {} flights at {:.2f} m above ground (GSD {:.4f} "
                            "m/px), path {:.1f} m",
                            args->out, s["num_photos"].get<size_t>(),
                            s["num_nadir_photos"].get<size_t>(), s["num_lines"].get<size_t>(),
                            s["num_oblique_photos"].get<size_t>(),
                            s["num_orbit_photos"].get<size_t>(), s["num_flights"].get<size_t>(),
                            s["altitude_m"].get<double>(), s["gsd_m_per_px"].get<double>(),
                            s["path_length_m"].get<double>())
                    .c_str());
            return OkStatus();
          },
          SurveyFlagNames())};
}

}  // namespace scanplan::cli
