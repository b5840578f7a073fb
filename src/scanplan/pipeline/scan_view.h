#pragma once

// What the browser viewer of a scan shows (`scanplan view`, viewer/): the
// work folder of a scan loop (scan_loop.h) turned into one data file the
// page reads, data.js, plus photo thumbnails.
//
//   data.js    window.SCANPLAN_VIEW = {...}: the ground truth coloured by
//              the last iteration's coverage (inside the ROI; grey outside
//              it), every iteration's preview mesh, and per iteration the
//              triangles with too little detail it planned on, the
//              clusters, the views (frustums; flown or not, with their
//              photo), the flights; home, the ROI, the camera. Meshes are
//              base64 of little-endian typed arrays (viewer/README.md has
//              the field list), decimated for display above
//              max_triangles.
//   photos/    a thumbnail of every photo of a view.
//
// Frames: local ENU metres, z up, as everywhere. Reading is tolerant: an
// iteration that stopped half way shows what it has (a missing mesh, views
// or flight is left out and said in the notes).

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "scanplan/geometry/mesh.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct ScanViewOptions {
  // Meshes with more triangles are decimated for display (vertex
  // clustering) to at most this many, >= 1000.
  int max_triangles = 300000;
  // Thumbnails' width in pixels (height keeps the aspect), [16, 4096].
  int thumbnail_width_px = 320;
  // Colour the ground truth by the last iteration's coverage (recomputed
  // from its poses: seconds on the castle); false: plain grey.
  bool coverage = true;

  // OK, or INVALID_ARGUMENT naming "ScanViewOptions::field = value".
  Status Check() const;
};

struct ScanViewSummary {
  int iterations = 0;
  int meshes = 0;
  int views = 0;
  int flights = 0;
  int photos = 0;  // thumbnails written
  size_t data_bytes = 0;
  std::vector<std::string> notes;  // what was missing or decimated
  // The ground truth's coverage by the last evaluated iteration's photos,
  // as the loop measures it (pipeline/scan_coverage.h); NaN without one.
  double covered_of_coverable = std::numeric_limits<double>::quiet_NaN();
};

// Writes out_dir/data.js and out_dir/photos/ from `work_dir` (the page's
// own files are copied by the caller). Errors: INVALID_ARGUMENT for bad
// options; NOT_FOUND / INVALID_ARGUMENT naming work_dir/scan.json when it
// is not a scan work folder; a file that exists but does not read (its
// reader's error, naming it); FAILED_PRECONDITION when out_dir cannot be
// written.
StatusOr<ScanViewSummary> WriteScanView(const std::filesystem::path& work_dir,
                                        const std::filesystem::path& out_dir,
                                        const ScanViewOptions& options);

// A copy of `mesh` with at most `max_triangles` triangles for display:
// vertex clustering on a cubic grid (each cell's vertices merged into their
// mean, colour averaged, triangles that collapse dropped), the cell doubled
// from 1/1000 of the bounding box's diagonal until the count fits. Hand
// written (a few lines, linear, deterministic, display-only) because the
// project's edge-collapse simplifier (analysis/simplify.h, CGAL) drops the
// vertex colours the page shows coverage with, and is far slower on the
// 400k-triangle preview meshes. A mesh within the limit is returned as it
// is (positions, triangles, colours). `mesh` must be valid.
TriangleMesh DecimateForDisplay(const TriangleMesh& mesh, size_t max_triangles);

// Standard base64 (RFC 4648, with '=' padding) of `size` bytes.
std::string Base64(const void* data, size_t size);

}  // namespace scanplan
