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
//   iter_NN/views.json        (NN >= 1) views planned on iteration NN-1's model, only
//                             where its flight zone reaches (default method)
//   iter_NN/mission.json      the survey (00) or the flight through the views
//   iter_NN/flight/           flight_report.json, images/, sparse/ (true poses)
//   iter_NN/poses/            true poses of every photo so far (COLMAP TXT)
//   iter_NN/recon/            sparse/, preview_mesh.ply, free_space.ply, report.json
//   iter_NN/eval.json         coverage of the ground truth by every photo so far
//   iter_NN/report.json       the iteration's figures (flight, coverage, model)
//   scene/                    with --kind: the bundled scene, written once
//   times.json                seconds of every completed step and stage
//   report.json               every iteration, and the table of times
//   baseline_qgc/, baseline_pro/, thesis/
//                             the comparisons (pipeline/scan_compare.h)
//   report.md, figures/       the report: tables and rendered figures
//
// The pieces: the options and scan.json (scan_options.h), the step
// executor that owns the folder (scan_steps.h), the coverage figure
// (scan_coverage.h), this loop driver, the comparisons (scan_compare.h)
// and the report (scan_report.h).
//
// Stopping. After each iteration's reconstruction the loop stops when the
// simulator's coverage of the ground truth (eval/coverage.h, at the target
// GSD) reaches target_coverage, when the iteration newly covered less than
// min_coverage_gain of the coverable surface, when view planning finds
// nothing left to photograph, or after max_iterations. The coverage tests
// use the ground truth, which only the simulator has; on a real site the
// last two rules remain.
// Every file is written atomically and each step is skipped when its output
// exists, so a run killed at any point resumes from the last completed step
// with the same command. A folder started with other options or another
// scene is refused, never mixed.

#include <filesystem>

#include "scanplan/pipeline/scan_options.h"
#include "scanplan/pipeline/scan_steps.h"
#include "scanplan/util/status.h"

namespace scanplan {

// Creates `work` and records `options` in its scan.json; a folder started
// before is resumed only with options it may resume with (CheckResumable:
// FAILED_PRECONDITION naming scan.json, nothing in it touched). Errors:
// ReadScanOptions' for a damaged scan.json.
Status PrepareScanFolder(const ScanOptions& options, const std::filesystem::path& work);

// The loop driver over `steps`: the survey, then iterations of views, plan,
// fly, evaluate, recon and report until the stopping rule (steps.result():
// per_iteration, photos, stopped). Errors: any step's own.
Status RunScanLoop(ScanSteps& steps);

// work/report.json: every iteration's figures, the stopping reason, the
// QGroundControl-like baseline's figures and the table of times.
Status WriteScanResult(const ScanResult& result, const std::filesystem::path& work);

// Runs (or resumes) a scan in `work`: the loop, then the comparisons the
// options ask for, then the report. Errors: options.Check(); a scene that
// does not load; an ROI with none of the scene's structure in it or a home
// under or inside geometry (INVALID_ARGUMENT; both checked before anything
// is written); PrepareScanFolder's; any step's own error (a flight that
// violates the clearance against the ground truth is FAILED_PRECONDITION
// naming its report).
StatusOr<ScanResult> RunScan(const ScanOptions& options, const std::filesystem::path& work);

}  // namespace scanplan
