#pragma once

// The comparisons after the loop (a second driver over the step executor):
//   baseline_qgc/   what a QGroundControl user flies: the survey plus a
//                   Structure Scan with as many photos as the loop took,
//                   flown and reported with an iteration's figures
//                   (iteration -1); sweep.json: its coverage with 1-4 times
//                   the rings, from the planned poses;
//   baseline_pro/   the strong baseline, what a professional flies without
//                   scanplan at the target GSD with the same camera: a nadir
//                   grid and four 45 degree oblique passes (DJI Smart
//                   Oblique, Pix4D's double grid) following the surface at
//                   the GSD's distance, and the structure-scan rings at that
//                   distance, swept in density until it covers as much as
//                   the loop or takes 4 times its photos (sweep.json, from
//                   the planned poses: the simulator flies a waypoint's pose
//                   exactly);
//   thesis/         the loop again with the thesis's choices from the same
//                   survey, its own work folder.
// A comparison that fails is reported in the result, not returned: the
// loop's figures stand without it.

#include "scanplan/pipeline/scan_steps.h"
#include "scanplan/util/status.h"

namespace scanplan {

// The two baselines into loop.result() (baseline_qgc, its sweep, the
// strong sweep; their errors in baseline_error and baseline_pro_error).
// Returns only CANCELLED (options.after_step stopped the run).
Status RunBaselines(ScanSteps& loop);

// The thesis method's loop into loop.work()/thesis (loop.result().thesis,
// or thesis_error). Returns only CANCELLED or a failure to copy the survey
// in.
Status RunThesisComparison(ScanSteps& loop);

}  // namespace scanplan
