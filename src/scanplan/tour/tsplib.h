#pragma once

// TSPLIB 95 instances (Reinelt, "TSPLIB - A traveling salesman problem
// library", ORSA J. Computing 3(4), 1991; the format and distance functions
// of TSPLIB95_DOC.pdf in shared/data/tsplib), so the tour solvers (tsp.h)
// can be measured against proven optima.
//
// Read: symmetric TSP files (TYPE : TSP) with
//   EDGE_WEIGHT_TYPE EUC_2D   d = nint(sqrt(dx^2 + dy^2)), nint(x) = (int)(x + 0.5)
//                    CEIL_2D  d = ceil(sqrt(dx^2 + dy^2))
//                    ATT      r = sqrt((dx^2 + dy^2) / 10), t = nint(r),
//                             d = t + 1 if t < r else t (pseudo-Euclidean)
//                    GEO      x = latitude, y = longitude as DDD.MM (degrees,
//                             minutes); PI = 3.141592, RRR = 6378.388 km;
//                             rad = PI * (deg + 5 * min / 3) / 180 with
//                             deg = the integer part (truncated toward zero)
//                             and min = x - deg; q1 = cos(lon_i - lon_j),
//                             q2 = cos(lat_i - lat_j), q3 = cos(lat_i + lat_j),
//                             d = (int)(RRR * acos(0.5 ((1 + q1) q2 - (1 - q1) q3)) + 1)
//                    EXPLICIT with EDGE_WEIGHT_FORMAT FULL_MATRIX, UPPER_ROW,
//                             LOWER_ROW, UPPER_DIAG_ROW, LOWER_DIAG_ROW (and
//                             their column forms UPPER_COL, LOWER_COL,
//                             UPPER_DIAG_COL, LOWER_DIAG_COL, which are the
//                             transposed row forms of a symmetric matrix)
// GEO's degrees: the document writes deg = nint(x), but TSPLIB's published
// GEO optima (and its FAQ) are computed with the integer part; the two
// differ for minutes >= 50 (burma14's optimum 3323 holds only with the
// integer part), so the integer part is used.
//
// Keywords NAME, TYPE, COMMENT, DIMENSION, EDGE_WEIGHT_TYPE,
// EDGE_WEIGHT_FORMAT, NODE_COORD_TYPE (TWOD_COORDS or NO_COORDS),
// DISPLAY_DATA_TYPE, sections NODE_COORD_SECTION, EDGE_WEIGHT_SECTION,
// DISPLAY_DATA_SECTION (skipped) and EOF (optional) are understood; ":" may
// have spaces around it or none. Tours (.opt.tour, TYPE : TOUR): a
// TOUR_SECTION of 1-based node ids ending with -1.
//
// Errors: NOT_FOUND for a missing file, INVALID_ARGUMENT for a folder, a FIFO
// or a device; DATA_LOSS for malformed content (unknown keyword, a bad
// number, a missing section, a wrong count, a duplicate id, a DIMENSION or
// coordinate beyond the bounds below), INVALID_ARGUMENT for a well-formed
// file of a kind not supported here (TYPE ATSP, EDGE_WEIGHT_TYPE MAN_2D,
// ...) or a weight beyond the bound. Every message
// names the file and line ("att48.tsp:12: ...") and says what is expected.
// Thread-safe: pure functions; the distance matrix is filled with OpenMP
// (each entry independently, so the result does not depend on threads).

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "scanplan/tour/tsp.h"
#include "scanplan/util/status.h"

namespace scanplan {

enum class TsplibEdgeWeightType { kEuc2d, kCeil2d, kAtt, kGeo, kExplicit };

// "EUC_2D", "CEIL_2D", "ATT", "GEO", "EXPLICIT".
std::string_view TsplibEdgeWeightTypeName(TsplibEdgeWeightType type);

// One TSPLIB instance, nodes numbered 0..n-1 (TSPLIB id - 1).
struct TsplibInstance {
  std::string name;     // NAME, or empty
  std::string comment;  // COMMENT lines joined with "; ", or empty
  TsplibEdgeWeightType edge_weight_type = TsplibEdgeWeightType::kEuc2d;
  // NODE_COORD_SECTION (x, y) in the file's units (GEO: DDD.MM); empty for
  // EXPLICIT instances.
  std::vector<Eigen::Vector2d> coordinates;
  // n x n integer distances (stored as double), symmetric, zero diagonal
  // (EXPLICIT diagonal entries in the file are ignored).
  CostMatrix costs;
};

// The TSPLIB distance between two coordinate pairs; `type` must not be
// kExplicit (a CHECK).
double TsplibDistance(TsplibEdgeWeightType type, const Eigen::Vector2d& a,
                      const Eigen::Vector2d& b);

// Bounds of what ParseTsplib accepts, each named in its error: the cost
// matrix is dense (n^2 doubles: 800 MB at the limit, so a 70-byte header
// cannot ask for 80 GB), and coordinates and weights keep every distance
// and tour length an exact integer in a double.
inline constexpr int kMaxTsplibDimension = 10000;
inline constexpr double kMaxTsplibCoordinate = 1e8;
inline constexpr double kMaxTsplibWeight = 1e9;

// Parses the text of a .tsp file; `file_name` is used in messages only.
StatusOr<TsplibInstance> ParseTsplib(std::string_view text, std::string_view file_name);
// Reads a .tsp file (NOT_FOUND when missing).
StatusOr<TsplibInstance> ReadTsplib(const std::filesystem::path& path);

// Parses the text of a .tour file: the 0-based node order of its first tour.
// Checks that every id is in 1..DIMENSION and appears once, and that all
// DIMENSION ids are present; without a DIMENSION line (rd100.opt.tour has
// none) the k ids must be 1..k.
StatusOr<std::vector<int>> ParseTsplibTour(std::string_view text, std::string_view file_name);
// Reads a .tour file (NOT_FOUND when missing).
StatusOr<std::vector<int>> ReadTsplibTour(const std::filesystem::path& path);

// Reads shared/data/tsplib/optimal_values.txt: lines "name dimension
// edge_weight_type optimal_length" ('#' starts a comment line; blank lines
// skipped). Returns name -> optimal length. NOT_FOUND when missing,
// DATA_LOSS naming file:line for a malformed line or a repeated name.
StatusOr<std::map<std::string, double>> ReadTsplibOptimalValues(const std::filesystem::path& path);

}  // namespace scanplan
