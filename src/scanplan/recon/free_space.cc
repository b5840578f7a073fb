#include "scanplan/recon/free_space.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>

#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the free space file reader and writer assume a little-endian host");

// Barycentric coordinates below -kInsideTolerance count as outside; the small
// slack makes a point on a facet shared by two tetrahedra inside at least one
// despite rounding.
constexpr double kInsideTolerance = 1e-9;
// The grid's lists may hold at most this many entries per tetrahedron.
constexpr double kMaxEntriesPerTetrahedron = 16.0;
constexpr int kMaxGridCellsPerAxis = 1024;

double Det(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return a.dot(b.cross(c));
}

}  // namespace

StatusOr<FreeSpace> FreeSpace::FromTetrahedra(std::vector<Eigen::Vector3d> vertices,
                                              std::vector<std::array<int, 4>> tetrahedra) {
  for (size_t v = 0; v < vertices.size(); ++v) {
    if (!vertices[v].allFinite()) {
      return InvalidArgumentError(
          fmt::format("FreeSpace: vertex {} has a non-finite coordinate ({}, {}, {})", v,
                      vertices[v].x(), vertices[v].y(), vertices[v].z()));
    }
  }
  const int64_t num_vertices = static_cast<int64_t>(vertices.size());
  for (size_t t = 0; t < tetrahedra.size(); ++t) {
    for (int index : tetrahedra[t]) {
      if (index < 0 || index >= num_vertices) {
        return InvalidArgumentError(fmt::format(
            "FreeSpace: tetrahedron {} has vertex index {}, outside [0, {}) (the vertex count)", t,
            index, num_vertices));
      }
    }
  }
  FreeSpace space;
  space.vertices_ = std::move(vertices);
  space.tetrahedra_ = std::move(tetrahedra);
  double volume6 = 0.0;
  for (std::array<int, 4>& tet : space.tetrahedra_) {
    const Eigen::Vector3d& a = space.vertices_[tet[0]];
    double det =
        Det(space.vertices_[tet[1]] - a, space.vertices_[tet[2]] - a, space.vertices_[tet[3]] - a);
    if (det < 0.0) {
      std::swap(tet[2], tet[3]);
      det = -det;
    }
    volume6 += det;
    for (int index : tet) space.bounding_box_.extend(space.vertices_[index]);
  }
  space.volume_m3_ = volume6 / 6.0;
  space.BuildGrid();
  return space;
}

// The grid: cells roughly cubic, about one per tetrahedron, then coarsened
// (x 0.7 per axis) while the lists would exceed kMaxEntriesPerTetrahedron
// per tetrahedron. Each positive-volume tetrahedron is listed in every cell
// its bounding box overlaps (so a query scans only its own cell).
void FreeSpace::BuildGrid() {
  grid_size_ = Eigen::Vector3i::Zero();
  cell_begin_.clear();
  cell_tetrahedra_.clear();
  if (tetrahedra_.empty()) return;
  const Eigen::Vector3d extent = bounding_box_.sizes().cwiseMax(1e-12);
  grid_origin_ = bounding_box_.min();

  std::vector<uint32_t> listed;  // tetrahedra of positive volume
  std::vector<Eigen::AlignedBox3d> boxes;
  for (size_t t = 0; t < tetrahedra_.size(); ++t) {
    const std::array<int, 4>& tet = tetrahedra_[t];
    const Eigen::Vector3d& a = vertices_[tet[0]];
    if (Det(vertices_[tet[1]] - a, vertices_[tet[2]] - a, vertices_[tet[3]] - a) <= 0.0) continue;
    Eigen::AlignedBox3d box;
    for (int index : tet) box.extend(vertices_[index]);
    listed.push_back(static_cast<uint32_t>(t));
    boxes.push_back(box);
  }

  const double cell_edge = std::cbrt(extent.prod() / std::max<size_t>(listed.size(), 1));
  double scale = 1.0;
  Eigen::Vector3i size;
  auto cell_range = [&](const Eigen::AlignedBox3d& box, Eigen::Vector3i& low,
                        Eigen::Vector3i& high) {
    for (int axis = 0; axis < 3; ++axis) {
      low[axis] = std::clamp(static_cast<int>(std::floor((box.min()[axis] - grid_origin_[axis]) *
                                                         grid_inverse_cell_size_[axis])),
                             0, size[axis] - 1);
      high[axis] = std::clamp(static_cast<int>(std::floor((box.max()[axis] - grid_origin_[axis]) *
                                                          grid_inverse_cell_size_[axis])),
                              0, size[axis] - 1);
    }
  };
  while (true) {
    for (int axis = 0; axis < 3; ++axis) {
      size[axis] = std::clamp(static_cast<int>(std::ceil(extent[axis] / (cell_edge / scale))), 1,
                              kMaxGridCellsPerAxis);
      grid_inverse_cell_size_[axis] = size[axis] / extent[axis];
    }
    double entries = 0.0;
    for (const Eigen::AlignedBox3d& box : boxes) {
      Eigen::Vector3i low, high;
      cell_range(box, low, high);
      entries += static_cast<double>(high.x() - low.x() + 1) * (high.y() - low.y() + 1) *
                 (high.z() - low.z() + 1);
    }
    const bool small_enough = entries <= kMaxEntriesPerTetrahedron * boxes.size() + 1024.0;
    if ((small_enough && entries < 2e9) || size.maxCoeff() == 1) break;
    scale *= 0.7;
  }
  grid_size_ = size;
  const size_t num_cells = static_cast<size_t>(size.x()) * size.y() * size.z();
  cell_begin_.assign(num_cells + 1, 0);
  auto for_each_cell = [&](const Eigen::AlignedBox3d& box, auto&& visit) {
    Eigen::Vector3i low, high;
    cell_range(box, low, high);
    for (int k = low.z(); k <= high.z(); ++k) {
      for (int j = low.y(); j <= high.y(); ++j) {
        for (int i = low.x(); i <= high.x(); ++i) {
          visit((static_cast<size_t>(k) * size.y() + j) * size.x() + i);
        }
      }
    }
  };
  for (const Eigen::AlignedBox3d& box : boxes) {
    for_each_cell(box, [&](size_t cell) { ++cell_begin_[cell + 1]; });
  }
  for (size_t cell = 0; cell < num_cells; ++cell) cell_begin_[cell + 1] += cell_begin_[cell];
  cell_tetrahedra_.resize(cell_begin_[num_cells]);
  std::vector<uint32_t> fill(cell_begin_.begin(), cell_begin_.end() - 1);
  for (size_t b = 0; b < boxes.size(); ++b) {
    for_each_cell(boxes[b], [&](size_t cell) { cell_tetrahedra_[fill[cell]++] = listed[b]; });
  }
}

bool FreeSpace::InTetrahedron(int tetrahedron, const Eigen::Vector3d& p) const {
  const std::array<int, 4>& tet = tetrahedra_[tetrahedron];
  const Eigen::Vector3d& a = vertices_[tet[0]];
  const Eigen::Vector3d& b = vertices_[tet[1]];
  const Eigen::Vector3d& c = vertices_[tet[2]];
  const Eigen::Vector3d& d = vertices_[tet[3]];
  const Eigen::Vector3d ba = b - a, ca = c - a, da = d - a, pa = p - a;
  const double volume6 = Det(ba, ca, da);
  const double slack = -kInsideTolerance * volume6;
  return Det(b - p, c - p, d - p) >= slack && Det(pa, ca, da) >= slack &&
         Det(ba, pa, da) >= slack && Det(ba, ca, pa) >= slack;
}

bool FreeSpace::IsKnownFree(const Eigen::Vector3d& point_in_world) const {
  if (tetrahedra_.empty() || !point_in_world.allFinite() ||
      !bounding_box_.contains(point_in_world)) {
    return false;
  }
  size_t cell = 0;
  size_t stride = 1;
  for (int axis = 0; axis < 3; ++axis) {
    const int index =
        std::clamp(static_cast<int>(std::floor((point_in_world[axis] - grid_origin_[axis]) *
                                               grid_inverse_cell_size_[axis])),
                   0, grid_size_[axis] - 1);
    cell += stride * static_cast<size_t>(index);
    stride *= static_cast<size_t>(grid_size_[axis]);
  }
  for (uint32_t e = cell_begin_[cell]; e < cell_begin_[cell + 1]; ++e) {
    if (InTetrahedron(static_cast<int>(cell_tetrahedra_[e]), point_in_world)) return true;
  }
  return false;
}

std::vector<uint8_t> FreeSpace::IsKnownFreeBatch(std::span<const Eigen::Vector3d> points) const {
  std::vector<uint8_t> free(points.size(), 0);
  const int64_t n = static_cast<int64_t>(points.size());
#pragma omp parallel for schedule(static) if (n > 4096)
  for (int64_t i = 0; i < n; ++i) free[i] = IsKnownFree(points[i]) ? 1 : 0;
  return free;
}

// ---- file format

namespace {

constexpr std::string_view kComment =
    "comment scanplan known free space: free tetrahedra of the preview mesh";

template <typename T>
void AppendRaw(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

template <typename T>
T ReadRaw(const uint8_t* data) {
  T value;
  std::memcpy(&value, data, sizeof(T));
  return value;
}

// Parses "element <name> <count>"; false when the line is not that.
bool ParseElement(std::string_view line, std::string_view name, uint64_t& count) {
  const std::string prefix = fmt::format("element {} ", name);
  if (line.substr(0, prefix.size()) != prefix) return false;
  const std::string_view number = line.substr(prefix.size());
  if (number.empty()) return false;
  const auto [end, error] = std::from_chars(number.data(), number.data() + number.size(), count);
  return error == std::errc() && end == number.data() + number.size();
}

}  // namespace

Status WriteFreeSpace(const FreeSpace& free_space, const std::filesystem::path& path) {
  const std::vector<Eigen::Vector3d>& vertices = free_space.vertices();
  const std::vector<std::array<int, 4>>& tetrahedra = free_space.tetrahedra();
  std::string content = fmt::format(
      "ply\nformat binary_little_endian 1.0\n{}\nelement vertex {}\nproperty double x\n"
      "property double y\nproperty double z\nelement tetrahedron {}\n"
      "property list uchar int vertex_indices\nend_header\n",
      kComment, vertices.size(), tetrahedra.size());
  content.reserve(content.size() + vertices.size() * 24 + tetrahedra.size() * 17);
  for (const Eigen::Vector3d& v : vertices) {
    for (int axis = 0; axis < 3; ++axis) AppendRaw<double>(content, v[axis]);
  }
  for (const std::array<int, 4>& tet : tetrahedra) {
    AppendRaw<uint8_t>(content, 4);
    for (int index : tet) AppendRaw<int32_t>(content, index);
  }
  return WriteFileAtomically(path, content);
}

StatusOr<FreeSpace> ReadFreeSpace(const std::filesystem::path& path) {
  ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, ReadFileBytes(path, "free space PLY"));
  const std::string file = path.string();
  // Header: the expected lines in order, comments allowed anywhere after "ply".
  const std::string_view expected[] = {
      "ply",
      "format binary_little_endian 1.0",
      "element vertex",  // + count
      "property double x",
      "property double y",
      "property double z",
      "element tetrahedron",  // + count
      "property list uchar int vertex_indices",
      "end_header",
  };
  uint64_t num_vertices = 0, num_tetrahedra = 0;
  size_t offset = 0;
  int line_number = 0;
  size_t next = 0;
  while (next < std::size(expected)) {
    const uint8_t* begin = bytes.data() + offset;
    const uint8_t* newline =
        static_cast<const uint8_t*>(std::memchr(begin, '\n', bytes.size() - offset));
    if (newline == nullptr || offset >= bytes.size()) {
      return DataLossError(fmt::format(
          "{}: the header ends after line {} without '{}'; is this a scanplan free space file?",
          file, line_number, expected[next]));
    }
    std::string_view line(reinterpret_cast<const char*>(begin), newline - begin);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    offset = static_cast<size_t>(newline - bytes.data()) + 1;
    ++line_number;
    if (next > 0 && (line == "comment" || line.substr(0, 8) == "comment ")) continue;
    bool good = false;
    if (next == 2) {
      good = ParseElement(line, "vertex", num_vertices);
    } else if (next == 6) {
      good = ParseElement(line, "tetrahedron", num_tetrahedra);
    } else {
      good = line == expected[next];
    }
    if (!good) {
      return DataLossError(fmt::format(
          "{}: header line {} is '{}', expected '{}{}' (a scanplan free space file: binary "
          "PLY with double x, y, z vertices and int tetrahedra)",
          file, line_number, line.substr(0, 80), expected[next],
          next == 2 || next == 6 ? " <count>" : ""));
    }
    ++next;
  }
  const uint64_t body = bytes.size() - offset;
  constexpr uint64_t kVertexBytes = 24, kTetrahedronBytes = 17;
  if (num_vertices > body / kVertexBytes ||
      num_tetrahedra > (body - num_vertices * kVertexBytes) / kTetrahedronBytes ||
      num_vertices * kVertexBytes + num_tetrahedra * kTetrahedronBytes != body) {
    const long double expected_bytes = static_cast<long double>(num_vertices) * kVertexBytes +
                                       static_cast<long double>(num_tetrahedra) * kTetrahedronBytes;
    return DataLossError(fmt::format(
        "{}: the body has {} bytes, but {} vertices and {} tetrahedra need {:.0f}; the file is "
        "{}",
        file, body, num_vertices, num_tetrahedra, static_cast<double>(expected_bytes),
        static_cast<long double>(body) < expected_bytes ? "truncated" : "followed by extra bytes"));
  }
  if (num_vertices > static_cast<uint64_t>(std::numeric_limits<int32_t>::max())) {
    return DataLossError(
        fmt::format("{}: {} vertices are more than an int index can address", file, num_vertices));
  }
  std::vector<Eigen::Vector3d> vertices(num_vertices);
  const uint8_t* data = bytes.data() + offset;
  for (uint64_t v = 0; v < num_vertices; ++v, data += kVertexBytes) {
    for (int axis = 0; axis < 3; ++axis) vertices[v][axis] = ReadRaw<double>(data + 8 * axis);
    if (!vertices[v].allFinite()) {
      return DataLossError(fmt::format("{}: vertex {} has a non-finite coordinate", file, v));
    }
  }
  std::vector<std::array<int, 4>> tetrahedra(num_tetrahedra);
  for (uint64_t t = 0; t < num_tetrahedra; ++t, data += kTetrahedronBytes) {
    if (data[0] != 4) {
      return DataLossError(
          fmt::format("{}: tetrahedron {} lists {} vertex indices, expected 4", file, t, data[0]));
    }
    for (int k = 0; k < 4; ++k) {
      const int32_t index = ReadRaw<int32_t>(data + 1 + 4 * k);
      if (index < 0 || static_cast<uint64_t>(index) >= num_vertices) {
        return DataLossError(fmt::format(
            "{}: tetrahedron {} has vertex index {}, outside [0, {}) (the vertex count)", file, t,
            index, num_vertices));
      }
      tetrahedra[t][k] = index;
    }
  }
  StatusOr<FreeSpace> space = FreeSpace::FromTetrahedra(std::move(vertices), std::move(tetrahedra));
  if (!space.ok()) return DataLossError(fmt::format("{}: {}", file, space.status().message()));
  return space;
}

}  // namespace scanplan
