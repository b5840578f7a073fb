#pragma once

// The automatic scan loop (thesis abstract and chapter 4): survey, fly,
// reconstruct, plan views, plan the flight, fly again, until nothing is left
// to photograph or the iterations run out. In the simulator every flight is
// checked against the ground truth and its photos rendered from it.
//
// The work folder, one sub-folder per iteration (00 is the survey):
//   scan.json                 the options and scene it was started with
//   photos/                   every photo so far (what COLMAP reads)
//   database.db               COLMAP's, reused so only new photos are matched
//   iter_NN/views.json        (NN >= 1) views planned on iteration NN-1's model
//   iter_NN/mission.json      the survey (00) or the flight through the views
//   iter_NN/flight/           flight_report.json, images/, sparse/ (true poses)
//   iter_NN/poses/            true poses of every photo so far (COLMAP TXT)
//   iter_NN/recon/            sparse/, preview_mesh.ply, free_space.ply, report.json
//   iter_NN/report.json       the iteration's figures and seconds per step
//   report.json               every iteration, and the table of times
// Every file is written atomically and each step is skipped when its output
// exists, so a run killed at any point resumes from the last completed step
// with the same command. A folder started with other options or another
// scene is refused, never mixed.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/mission/survey.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct ScanOptions {
  // Ground-truth scene mesh (ENU metres) the simulator flies in.
  std::filesystem::path scene;
  // Where the drone may fly and what is scanned (x, y), and the take-off
  // point (on the ground, outside the scene).
  Polygon2d roi;
  Eigen::Vector3d home = Eigen::Vector3d::Zero();
  // The camera of every photo.
  Camera camera;
  // The initial survey (altitude or GSD, overlaps).
  SurveyOptions survey;
  // Ground sample distance wanted on the model, metres per pixel, > 0.
  double target_gsd_m_per_px = 0.02;
  // r: the least distance of the drone from the model while planning, m.
  double clearance_m = 2.0;
  // Iterations after the survey, >= 0.
  int max_iterations = 3;
  // "default" or "thesis" (the thesis's choices for views and flights).
  std::string method = "default";
  // Longest flight one battery allows, s.
  double max_flight_time_s = 1200.0;
  uint64_t seed = 1;

  // OK, or INVALID_ARGUMENT naming "ScanOptions::field = value".
  Status Check() const;
};

struct ScanStepTime {
  int iteration = 0;
  std::string step;  // survey, views, plan, fly, recon
  double seconds = 0.0;
  bool resumed = false;  // done by an earlier run, not timed now
};

struct ScanResult {
  int iterations = 0;  // after the survey
  int photos = 0;
  std::vector<ScanStepTime> times;
  // Why the loop stopped: "no views", "max iterations".
  std::string stopped;
};

// Runs (or resumes) the loop in `work_dir`. Errors: options.Check(); a
// scene that does not load; a work folder started with other options
// (FAILED_PRECONDITION naming scan.json; nothing in it is touched); any
// step's own error (a flight that violates the clearance against the ground
// truth is FAILED_PRECONDITION naming its report).
StatusOr<ScanResult> RunScan(const ScanOptions& options, const std::filesystem::path& work_dir);

}  // namespace scanplan
