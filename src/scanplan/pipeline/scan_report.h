#pragma once

// The scan loop's report for people: report.md in the work folder with the
// per-iteration figures, the thesis-style table of seconds per step per
// iteration, the baselines side by side when they were flown, and PNG
// figures in figures/ rendered by the simulator's renderer:
//   coverage_survey.png          the ground truth coloured by coverage after the survey
//   coverage_final_{se,nw,top}.png  ... after the last iteration, three viewpoints
//   flights_{top,oblique}.png    every iteration's flights over the scene
//   coverage_vs_iteration.png    covered / single-view / seen against iteration
// Colours: covered green, seen by one view (or no baseline) yellow, unseen
// red, uncoverable grey (eval/figures.h).

#include <filesystem>

#include "scanplan/pipeline/scan_coverage.h"
#include "scanplan/pipeline/scan_options.h"
#include "scanplan/pipeline/scan_steps.h"
#include "scanplan/sim/renderer.h"
#include "scanplan/util/status.h"

namespace scanplan {

// Writes report.md and figures/ for `result` into `work` (a folder RunScan
// filled), reading the missions and poses of its iterations. `renderer`
// renders the ground truth (options.scene), `coverage` measures it. Files are written atomically;
// an existing report is replaced. Errors: a missing or unreadable file of
// the work folder (named), a figure's rendering error.
Status WriteScanReport(const ScanOptions& options, const ScanResult& result,
                       const std::filesystem::path& work, const Renderer& renderer,
                       const ScanCoverage& coverage);

}  // namespace scanplan
