#pragma once

// Readers for the Moving AI 3D voxel benchmark (Brewer & Sturtevant,
// "Benchmarks for Pathfinding in 3D Voxel Space", SoCS 2018;
// ../shared/data/movingai/, formats in ../shared/data/README.md):
//   MAP.3dmap         "voxel W H D", then one "x y z" per BLOCKED voxel (0-based)
//   MAP.3dmap.3dscen  "version 1", the map's file name, then one query per
//                     line: "sx sy sz gx gy gz optimal_cost heuristic_ratio"
// The optimal costs follow VoxelGrid's move rule (26-connected, 1 / sqrt2 /
// sqrt3, no corner cutting) and have 8 decimals: compare with a relative
// tolerance of about 1e-6.
//
// Errors: NOT_FOUND for a missing file, INVALID_ARGUMENT for a folder, a FIFO
// or a device (CheckRegularFile); DATA_LOSS for a
// malformed file, its message "<path>:<line>: <what is wrong>". Blank lines
// are skipped; anything else that is not the expected numbers is an error.
// Thread-safe (no shared state).

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "scanplan/flight/voxel_grid.h"
#include "scanplan/util/status.h"

namespace scanplan {

// The grid of a .3dmap: dims W x H x D, resolution 1, origin (-0.5, -0.5,
// -0.5) so that cell (x, y, z)'s centre is the world point (x, y, z); the
// listed voxels VoxelGrid::kBlocked, the rest kFree. A voxel listed twice is
// accepted. Errors as in the file comment, CheckRegularFile's, and
// DATA_LOSS for a voxel outside W x H x D or a header with a dimension < 1 or
// more than kMaxMovingAiCells cells.
StatusOr<VoxelGrid> ReadMovingAiMap(const std::filesystem::path& path);
// The largest map read: 2^27 cells (the maps of ../shared/data have under
// 8 million), so a 70-byte header cannot ask for tens of GB: a PathSearcher
// on a map this size holds about 2.3 GB.
inline constexpr int64_t kMaxMovingAiCells = int64_t{1} << 27;

struct MovingAiQuery {
  Eigen::Vector3i start = Eigen::Vector3i::Zero();
  Eigen::Vector3i goal = Eigen::Vector3i::Zero();
  double optimal_cost = 0.0;     // in cells (the benchmark's unit)
  double heuristic_ratio = 0.0;  // optimal_cost / octile distance, as the file states
  int line = 0;                  // 1-based line in the .3dscen file, for messages
};

struct MovingAiScenario {
  std::string map_name;  // the second line, e.g. "Simple.3dmap"
  std::vector<MovingAiQuery> queries;
};

// Reads a .3dscen file. Coordinates are not checked against a map here (the
// caller knows the grid). Errors as in the file comment; DATA_LOSS also for
// a missing or different "version 1" line, a negative coordinate or a
// negative or non-finite cost.
StatusOr<MovingAiScenario> ReadMovingAiScenario(const std::filesystem::path& path);

}  // namespace scanplan
