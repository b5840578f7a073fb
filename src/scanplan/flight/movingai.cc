#include "scanplan/flight/movingai.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <string_view>

#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

// Splits a line into whitespace-separated fields.
std::vector<std::string_view> Fields(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const size_t begin = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > begin) fields.push_back(line.substr(begin, i - begin));
  }
  return fields;
}

template <typename T>
bool Parse(std::string_view text, T& value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end == text.data() + text.size();
}

// Reads the file's lines: CheckRegularFile's errors (a FIFO or a device
// would block or never end).
StatusOr<std::vector<std::string>> ReadLines(const std::filesystem::path& path,
                                             std::string_view what) {
  ASSIGN_OR_RETURN(const std::string text, ReadTextFile(path, what));
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(std::move(line));
  return lines;
}

Status LineError(const std::filesystem::path& path, size_t line_index, std::string_view what) {
  return DataLossError(fmt::format("{}:{}: {}", path.string(), line_index + 1, what));
}

}  // namespace

StatusOr<VoxelGrid> ReadMovingAiMap(const std::filesystem::path& path) {
  ASSIGN_OR_RETURN(const std::vector<std::string> lines, ReadLines(path, "Moving AI .3dmap"));
  size_t l = 0;
  while (l < lines.size() && Fields(lines[l]).empty()) ++l;
  if (l == lines.size()) {
    return DataLossError(
        fmt::format("{}: empty file; a .3dmap starts with \"voxel W H D\"", path.string()));
  }
  const std::vector<std::string_view> header = Fields(lines[l]);
  Eigen::Vector3i dims;
  if (header.size() != 4 || header[0] != "voxel" || !Parse(header[1], dims.x()) ||
      !Parse(header[2], dims.y()) || !Parse(header[3], dims.z())) {
    return LineError(path, l,
                     fmt::format("expected the header \"voxel W H D\", found \"{}\"", lines[l]));
  }
  if ((dims.array() < 1).any() || int64_t{dims.x()} * dims.y() * dims.z() > kMaxMovingAiCells) {
    return LineError(
        path, l,
        fmt::format("map size {} x {} x {}: each must be >= 1 and the product at "
                    "most {} cells (a search needs about 17 bytes a cell: {:.1f} GB "
                    "for this map)",
                    dims.x(), dims.y(), dims.z(), kMaxMovingAiCells,
                    17e-9 * std::max<double>(1.0, double(dims.x()) * dims.y() * dims.z())));
  }
  ASSIGN_OR_RETURN(VoxelGrid grid,
                   VoxelGrid::Create(dims, Eigen::Vector3d::Constant(-0.5), 1.0, VoxelGrid::kFree));
  for (++l; l < lines.size(); ++l) {
    const std::vector<std::string_view> fields = Fields(lines[l]);
    if (fields.empty()) continue;
    Eigen::Vector3i cell;
    if (fields.size() != 3 || !Parse(fields[0], cell.x()) || !Parse(fields[1], cell.y()) ||
        !Parse(fields[2], cell.z())) {
      return LineError(
          path, l,
          fmt::format("expected a blocked voxel \"x y z\" (3 integers), found \"{}\"", lines[l]));
    }
    if (!grid.InBounds(cell)) {
      return LineError(path, l,
                       fmt::format("voxel ({}, {}, {}) is outside the map's {} x {} x {}", cell.x(),
                                   cell.y(), cell.z(), dims.x(), dims.y(), dims.z()));
    }
    grid.set_label(cell, VoxelGrid::kBlocked);
  }
  return grid;
}

StatusOr<MovingAiScenario> ReadMovingAiScenario(const std::filesystem::path& path) {
  ASSIGN_OR_RETURN(const std::vector<std::string> lines,
                   ReadLines(path, "Moving AI .3dscen scenario"));
  MovingAiScenario scenario;
  int header_lines = 0;  // "version 1", then the map name
  for (size_t l = 0; l < lines.size(); ++l) {
    const std::vector<std::string_view> fields = Fields(lines[l]);
    if (fields.empty()) continue;
    if (header_lines == 0) {
      if (fields.size() != 2 || fields[0] != "version" || fields[1] != "1") {
        return LineError(path, l,
                         fmt::format("expected \"version 1\", found \"{}\" (is this a .3dscen "
                                     "file?)",
                                     lines[l]));
      }
      ++header_lines;
      continue;
    }
    if (header_lines == 1) {
      if (fields.size() != 1) {
        return LineError(path, l,
                         fmt::format("expected the map's file name, found \"{}\"", lines[l]));
      }
      scenario.map_name = std::string(fields[0]);
      ++header_lines;
      continue;
    }
    MovingAiQuery query;
    query.line = static_cast<int>(l + 1);
    const bool parsed = fields.size() == 8 && Parse(fields[0], query.start.x()) &&
                        Parse(fields[1], query.start.y()) && Parse(fields[2], query.start.z()) &&
                        Parse(fields[3], query.goal.x()) && Parse(fields[4], query.goal.y()) &&
                        Parse(fields[5], query.goal.z()) && Parse(fields[6], query.optimal_cost) &&
                        Parse(fields[7], query.heuristic_ratio);
    if (!parsed) {
      return LineError(path, l,
                       fmt::format("expected \"sx sy sz gx gy gz optimal_cost heuristic_ratio\" "
                                   "(6 integers, 2 numbers), found \"{}\"",
                                   lines[l]));
    }
    if ((query.start.array() < 0).any() || (query.goal.array() < 0).any()) {
      return LineError(path, l, "a coordinate is negative; voxel coordinates are 0-based");
    }
    if (!std::isfinite(query.optimal_cost) || query.optimal_cost < 0) {
      return LineError(
          path, l, fmt::format("optimal_cost = {} must be finite and >= 0", query.optimal_cost));
    }
    scenario.queries.push_back(query);
  }
  if (header_lines < 2) {
    return DataLossError(fmt::format(
        "{}: the file ends before its header (\"version 1\" and the map name)", path.string()));
  }
  return scenario;
}

}  // namespace scanplan
