#include "scanplan/sim/scene_builder.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <unordered_map>

namespace scanplan {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

int CeilDiv(double length, double cell) {
  if (!(cell < kInf) || length <= cell) return 1;
  return std::max(1, static_cast<int>(std::ceil(length / cell - 1e-9)));
}

// An orthonormal (e1, e2) in the plane with unit normal n; e2 points up for
// vertical planes, so t is "up" on walls.
std::pair<Eigen::Vector3d, Eigen::Vector3d> PlaneFrame(const Eigen::Vector3d& n) {
  Eigen::Vector3d e1 = std::abs(n.z()) < 0.9 ? Eigen::Vector3d::UnitZ().cross(n).normalized()
                                             : Eigen::Vector3d::UnitX();
  e1 = (e1 - n * n.dot(e1)).normalized();
  return {e1, n.cross(e1)};
}

// Key of a position for welding: its exact bits (-0 taken as +0).
struct PositionKey {
  std::array<uint64_t, 3> bits;
  bool operator==(const PositionKey& other) const { return bits == other.bits; }
};
struct PositionKeyHash {
  size_t operator()(const PositionKey& key) const {
    uint64_t h = key.bits[0] * 0x9E3779B97F4A7C15ull;
    h ^= key.bits[1] + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2);
    h ^= key.bits[2] + 0x85157AF5ull + (h << 6) + (h >> 2);
    return static_cast<size_t>(h);
  }
};
PositionKey KeyOf(const Eigen::Vector3d& p) {
  PositionKey key;
  for (int k = 0; k < 3; ++k) {
    const double value = p[k] + 0.0;
    std::memcpy(&key.bits[k], &value, sizeof(double));
  }
  return key;
}

uint64_t EdgeKey(int a, int b) {
  const auto lo = static_cast<uint32_t>(std::min(a, b)), hi = static_cast<uint32_t>(std::max(a, b));
  return (static_cast<uint64_t>(lo) << 32) | hi;
}

// Geometry being subdivided: attribute vertices (position, chart coordinates)
// and for each the id of its welded position.
struct WorkMesh {
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector2d> st;
  std::vector<int> chart;
  std::vector<int> geo;  // per vertex
  std::vector<Eigen::Vector3d> geo_positions;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<int> triangle_chart;
};

// Red-green refinement: every pass marks the (welded) edges longer than
// max_edge and splits each triangle by the number of marked edges:
//
//   1 marked:  a-b split at m         -> (a, m, c), (m, b, c)
//   2 marked:  a-b at m1, b-c at m2   -> (m1, b, m2) and the quad
//              (a, m1, m2, c) split on its shorter diagonal
//   3 marked:  all three at midpoints -> four similar triangles
//
// Midpoints are shared through the welded edge, so neighbouring charts split
// alike and the mesh stays closed; the midpoint position is computed from
// the welded end points in a fixed order, so it is bitwise the same for
// every chart.
void Subdivide(WorkMesh& mesh, double max_edge) {
  if (!(max_edge > 0.0)) return;
  for (int pass = 0; pass < 64; ++pass) {
    std::unordered_map<uint64_t, int> geo_mid;   // welded edge -> new welded id (only long ones)
    std::unordered_map<uint64_t, int> attr_mid;  // vertex edge -> new vertex
    auto is_long = [&](int a, int b) {
      const int ga = mesh.geo[a], gb = mesh.geo[b];
      return (mesh.geo_positions[ga] - mesh.geo_positions[gb]).norm() > max_edge;
    };
    auto midpoint = [&](int a, int b) {
      const uint64_t key = EdgeKey(a, b);
      if (auto it = attr_mid.find(key); it != attr_mid.end()) return it->second;
      const int ga = mesh.geo[a], gb = mesh.geo[b];
      const uint64_t geo_key = EdgeKey(ga, gb);
      int g;
      if (auto it = geo_mid.find(geo_key); it != geo_mid.end()) {
        g = it->second;
      } else {
        const int lo = std::min(ga, gb), hi = std::max(ga, gb);
        g = static_cast<int>(mesh.geo_positions.size());
        mesh.geo_positions.push_back(0.5 * (mesh.geo_positions[lo] + mesh.geo_positions[hi]));
        geo_mid.emplace(geo_key, g);
      }
      const int v = static_cast<int>(mesh.positions.size());
      mesh.positions.push_back(mesh.geo_positions[g]);
      mesh.st.push_back(0.5 * (mesh.st[a] + mesh.st[b]));
      mesh.chart.push_back(mesh.chart[a]);
      mesh.geo.push_back(g);
      attr_mid.emplace(key, v);
      return v;
    };
    auto length = [&](int a, int b) { return (mesh.positions[a] - mesh.positions[b]).norm(); };
    std::vector<Eigen::Vector3i> triangles;
    std::vector<int> triangle_chart;
    triangles.reserve(mesh.triangles.size() * 2);
    bool any = false;
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      const Eigen::Vector3i tri = mesh.triangles[t];
      const int chart = mesh.triangle_chart[t];
      const std::array<bool, 3> mark = {is_long(tri[0], tri[1]), is_long(tri[1], tri[2]),
                                        is_long(tri[2], tri[0])};
      const int count = mark[0] + mark[1] + mark[2];
      auto emit = [&](int a, int b, int c) {
        triangles.emplace_back(a, b, c);
        triangle_chart.push_back(chart);
      };
      if (count == 0) {
        emit(tri[0], tri[1], tri[2]);
        continue;
      }
      any = true;
      if (count == 3) {
        const int a = tri[0], b = tri[1], c = tri[2];
        const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
        emit(a, ab, ca);
        emit(ab, b, bc);
        emit(ca, bc, c);
        emit(ab, bc, ca);
      } else if (count == 1) {
        int r = mark[0] ? 0 : mark[1] ? 1 : 2;  // rotate: marked edge = (a, b)
        const int a = tri[r], b = tri[(r + 1) % 3], c = tri[(r + 2) % 3];
        const int m = midpoint(a, b);
        emit(a, m, c);
        emit(m, b, c);
      } else {
        int r = !mark[2] ? 0 : !mark[0] ? 1 : 2;  // rotate: unmarked edge = (c, a)
        const int a = tri[r], b = tri[(r + 1) % 3], c = tri[(r + 2) % 3];
        const int m1 = midpoint(a, b), m2 = midpoint(b, c);
        emit(m1, b, m2);
        if (length(a, m2) <= length(m1, c)) {
          emit(a, m1, m2);
          emit(a, m2, c);
        } else {
          emit(a, m1, c);
          emit(m1, m2, c);
        }
      }
    }
    mesh.triangles = std::move(triangles);
    mesh.triangle_chart = std::move(triangle_chart);
    if (!any) return;
  }
}

// One chart's rectangle in an atlas page.
struct ChartPlacement {
  int page = -1;
  int x = 0, y = 0, width = 0, height = 0;  // texels, including padding
  double texel = 0.0;
  Eigen::Vector2d st_min = Eigen::Vector2d::Zero();
  Eigen::Vector2d st_max = Eigen::Vector2d::Zero();
};

}  // namespace

Status SceneBuildOptions::Check() const {
  if (!std::isfinite(max_edge_m) || max_edge_m < 0.0) {
    return InvalidArgumentError(fmt::format(
        "SceneBuildOptions::max_edge_m = {}: must be > 0 (metres), or 0 for no subdivision",
        max_edge_m));
  }
  if (max_edge_m > 0.0 && max_edge_m < 0.05) {
    return InvalidArgumentError(fmt::format(
        "SceneBuildOptions::max_edge_m = {}: must be at least 0.05 m (or 0); smaller edges "
        "make scenes of millions of triangles",
        max_edge_m));
  }
  if (!(texel_size_m > 0.0 && texel_size_m <= 1.0)) {
    return InvalidArgumentError(fmt::format(
        "SceneBuildOptions::texel_size_m = {}: must be in (0, 1] metres per texel", texel_size_m));
  }
  if (atlas_size_px < 64 || atlas_size_px > 16384) {
    return InvalidArgumentError(fmt::format(
        "SceneBuildOptions::atlas_size_px = {}: must be in [64, 16384]", atlas_size_px));
  }
  if (chart_padding_px < 0 || chart_padding_px > 64) {
    return InvalidArgumentError(fmt::format(
        "SceneBuildOptions::chart_padding_px = {}: must be in [0, 64]", chart_padding_px));
  }
  if (!std::isfinite(hidden_below_z_m)) {
    return InvalidArgumentError(
        fmt::format("SceneBuildOptions::hidden_below_z_m = {}: must be finite", hidden_below_z_m));
  }
  return OkStatus();
}

Eigen::Vector3d Placement::Rotate(const Eigen::Vector3d& local) const {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  return Eigen::Vector3d(c * local.x() - s * local.y(), s * local.x() + c * local.y(), local.z());
}

Eigen::Vector3d Placement::operator*(const Eigen::Vector3d& local) const {
  return origin + Rotate(local);
}

Status WallSpec::Check() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(length_m) || !positive(height_m) || !positive(thickness_m)) {
    return InvalidArgumentError(
        fmt::format("WallSpec: length_m = {}, height_m = {}, thickness_m = {}: all must be > 0",
                    length_m, height_m, thickness_m));
  }
  for (size_t i = 0; i < windows.size(); ++i) {
    const RectOpening& w = windows[i];
    if (!(w.x0_m > 0.0 && w.x0_m < w.x1_m && w.x1_m < length_m && w.z0_m > 0.0 && w.z0_m < w.z1_m &&
          w.z1_m < height_m)) {
      return InvalidArgumentError(fmt::format(
          "WallSpec::windows[{}] = x [{}, {}], z [{}, {}]: must lie strictly inside the wall "
          "(x in (0, {}), z in (0, {})) with x0 < x1 and z0 < z1",
          i, w.x0_m, w.x1_m, w.z0_m, w.z1_m, length_m, height_m));
    }
  }
  if (arch) {
    const ArchOpening& a = *arch;
    const double r = a.width_m / 2;
    if (!(a.width_m > 0.0 && a.center_x_m - r > 0.0 && a.center_x_m + r < length_m &&
          a.bottom_z_m >= 0.0 && a.bottom_z_m < a.spring_z_m && a.spring_z_m + r < height_m)) {
      return InvalidArgumentError(fmt::format(
          "WallSpec::arch: centre x {}, width {}, spring {}, bottom {}: the opening must lie "
          "inside the wall (length {}, height {}), with 0 <= bottom < spring and the crown "
          "spring + width/2 below the top",
          a.center_x_m, a.width_m, a.spring_z_m, a.bottom_z_m, length_m, height_m));
    }
    for (size_t i = 0; i < windows.size(); ++i) {
      if (windows[i].x1_m > a.center_x_m - r && windows[i].x0_m < a.center_x_m + r) {
        return InvalidArgumentError(fmt::format(
            "WallSpec::windows[{}]: overlaps the arch's x span [{}, {}]; put windows beside it", i,
            a.center_x_m - r, a.center_x_m + r));
      }
    }
  }
  if (crenellation) {
    const Crenellation& c = *crenellation;
    if (!positive(c.merlon_width_m) || !positive(c.gap_width_m) || !positive(c.height_m) ||
        c.merlon_width_m > length_m) {
      return InvalidArgumentError(fmt::format(
          "WallSpec::crenellation: merlon_width_m = {}, gap_width_m = {}, height_m = {}: all "
          "must be > 0 and a merlon no longer than the wall ({})",
          c.merlon_width_m, c.gap_width_m, c.height_m, length_m));
    }
  }
  return OkStatus();
}

std::vector<double> Breakpoints(double low, double high, std::vector<double> required,
                                double max_gap) {
  required.push_back(low);
  required.push_back(high);
  std::sort(required.begin(), required.end());
  std::vector<double> unique;
  for (double x : required) {
    if (x < low || x > high) continue;
    if (unique.empty() || x - unique.back() > 1e-9) unique.push_back(x);
  }
  std::vector<double> out;
  for (size_t i = 0; i + 1 < unique.size(); ++i) {
    const int n = CeilDiv(unique[i + 1] - unique[i], max_gap);
    for (int k = 0; k < n; ++k) out.push_back(unique[i] + (unique[i + 1] - unique[i]) * k / n);
  }
  out.push_back(unique.back());
  return out;
}

SceneBuilder::SceneBuilder(SceneBuildOptions options) : options_(std::move(options)) {}

StatusOr<int> SceneBuilder::AddStyle(const SurfaceStyle& style) {
  RETURN_IF_ERROR(style.Check());
  for (const SurfaceStyle& s : styles_) {
    if (s.name == style.name) {
      return InvalidArgumentError(fmt::format("style '{}' is already defined", style.name));
    }
  }
  styles_.push_back(style);
  return static_cast<int>(styles_.size()) - 1;
}

int SceneBuilder::Part(std::string_view name) {
  for (size_t i = 0; i < part_names_.size(); ++i) {
    if (part_names_[i] == name) return static_cast<int>(i);
  }
  part_names_.emplace_back(name);
  return static_cast<int>(part_names_.size()) - 1;
}

double SceneBuilder::GridCell() const {
  return options_.max_edge_m > 0.0 ? options_.max_edge_m / std::sqrt(2.0) : kInf;
}

int SceneBuilder::NewChart(SurfaceRef surface) {
  SCANPLAN_CHECK(surface.style >= 0 && surface.style < static_cast<int>(styles_.size()))
      << "unknown style " << surface.style;
  SCANPLAN_CHECK(surface.part >= 0 && surface.part < static_cast<int>(part_names_.size()))
      << "unknown part " << surface.part;
  charts_.push_back(Chart{.style = surface.style, .part = surface.part});
  return static_cast<int>(charts_.size()) - 1;
}

int SceneBuilder::AddVertex(int chart, const Eigen::Vector3d& position, const Eigen::Vector2d& st) {
  positions_.push_back(position);
  st_.push_back(st);
  vertex_chart_.push_back(chart);
  return static_cast<int>(positions_.size()) - 1;
}

void SceneBuilder::AddTriangle(int chart, int a, int b, int c) {
  triangles_.emplace_back(a, b, c);
  triangle_chart_.push_back(chart);
}

void SceneBuilder::AddQuad(int chart, int a, int b, int c, int d) {
  if ((positions_[a] - positions_[c]).norm() <= (positions_[b] - positions_[d]).norm()) {
    AddTriangle(chart, a, b, c);
    AddTriangle(chart, a, c, d);
  } else {
    AddTriangle(chart, a, b, d);
    AddTriangle(chart, b, c, d);
  }
}

void SceneBuilder::AddPlanarPolygon(const std::vector<Eigen::Vector3d>& corners,
                                    SurfaceRef surface) {
  SCANPLAN_CHECK(corners.size() >= 3) << corners.size();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // Newell's method
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < corners.size(); ++i) {
    normal += corners[i].cross(corners[(i + 1) % corners.size()]);
    centroid += corners[i];
  }
  centroid /= static_cast<double>(corners.size());
  SCANPLAN_CHECK(normal.norm() > 0.0) << "degenerate polygon";
  const auto [e1, e2] = PlaneFrame(normal.normalized());
  const int chart = NewChart(surface);
  // e1 and e2 captured by name: clang 14 cannot capture structured bindings.
  auto vertex = [&, e1 = e1, e2 = e2](const Eigen::Vector3d& p) {
    return AddVertex(chart, p, Eigen::Vector2d((p - corners[0]).dot(e1), (p - corners[0]).dot(e2)));
  };
  std::vector<int> ids;
  for (const Eigen::Vector3d& p : corners) ids.push_back(vertex(p));
  if (ids.size() == 3) {
    AddTriangle(chart, ids[0], ids[1], ids[2]);
  } else if (ids.size() == 4) {
    AddQuad(chart, ids[0], ids[1], ids[2], ids[3]);
  } else {
    const int c = vertex(centroid);
    for (size_t i = 0; i < ids.size(); ++i)
      AddTriangle(chart, c, ids[i], ids[(i + 1) % ids.size()]);
  }
}

void SceneBuilder::ExtrudeRegion(const Region& region, const Eigen::Vector3d& origin,
                                 const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                                 double thickness, SurfaceRef surface) {
  const Eigen::Vector3d w = u.cross(v);
  const int layers = CeilDiv(thickness, GridCell());
  const size_t n = region.vertices.size();
  // Every position once, so shared corners are bitwise equal in every chart.
  std::vector<Eigen::Vector3d> points((layers + 1) * n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d base = origin + region.vertices[i].x() * u + region.vertices[i].y() * v;
    for (int l = 0; l <= layers; ++l) points[l * n + i] = base + (thickness * l / layers) * w;
  }
  // Faces: layer 0 looks along -w (cells reversed), the last layer along +w.
  for (int face = 0; face < 2; ++face) {
    const int layer = face == 0 ? 0 : layers;
    const int chart = NewChart(surface);
    std::vector<int> ids(n, -1);
    auto id = [&](int i) {
      if (ids[i] < 0) ids[i] = AddVertex(chart, points[layer * n + i], region.vertices[i]);
      return ids[i];
    };
    for (const std::vector<int>& cell : region.cells) {
      std::vector<int> c;
      for (int i : cell) c.push_back(id(i));
      if (face == 0) std::reverse(c.begin(), c.end());
      if (c.size() == 4) {
        AddQuad(chart, c[0], c[1], c[2], c[3]);
      } else {
        for (size_t k = 1; k + 1 < c.size(); ++k) AddTriangle(chart, c[0], c[k], c[k + 1]);
      }
    }
  }
  // Sides: each boundary edge (used by one cell), in the direction its cell
  // runs it, gives a strip whose outward normal is (b - a) x w.
  std::map<std::pair<int, int>, int> uses;
  for (const std::vector<int>& cell : region.cells) {
    for (size_t k = 0; k < cell.size(); ++k) {
      const int a = cell[k], b = cell[(k + 1) % cell.size()];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  for (const std::vector<int>& cell : region.cells) {
    for (size_t k = 0; k < cell.size(); ++k) {
      const int a = cell[k], b = cell[(k + 1) % cell.size()];
      if (uses[{std::min(a, b), std::max(a, b)}] != 1) continue;
      const double length = (region.vertices[b] - region.vertices[a]).norm();
      const int chart = NewChart(surface);
      std::vector<int> ia, ib;
      for (int l = 0; l <= layers; ++l) {
        const double s = thickness * l / layers;
        ia.push_back(AddVertex(chart, points[l * n + a], Eigen::Vector2d(s, 0.0)));
        ib.push_back(AddVertex(chart, points[l * n + b], Eigen::Vector2d(s, length)));
      }
      for (int l = 0; l < layers; ++l) AddQuad(chart, ia[l], ib[l], ib[l + 1], ia[l + 1]);
    }
  }
}

void SceneBuilder::AddBox(const Placement& placement, const Eigen::Vector3d& size,
                          SurfaceRef surface) {
  SCANPLAN_CHECK(size.minCoeff() > 0.0) << size.transpose();
  const std::vector<double> xs = Breakpoints(-size.x() / 2, size.x() / 2, {}, GridCell());
  const std::vector<double> ys = Breakpoints(-size.y() / 2, size.y() / 2, {}, GridCell());
  Region region;
  for (double y : ys) {
    for (double x : xs) region.vertices.emplace_back(x, y);
  }
  const int nx = static_cast<int>(xs.size());
  for (int j = 0; j + 1 < static_cast<int>(ys.size()); ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      region.cells.push_back({j * nx + i, j * nx + i + 1, (j + 1) * nx + i + 1, (j + 1) * nx + i});
    }
  }
  ExtrudeRegion(region, placement.origin, placement.Rotate(Eigen::Vector3d::UnitX()),
                placement.Rotate(Eigen::Vector3d::UnitY()), size.z(), surface);
}

Status SceneBuilder::AddWall(const Placement& placement, const WallSpec& spec, SurfaceRef surface) {
  RETURN_IF_ERROR(spec.Check());
  const double length = spec.length_m, height = spec.height_m;
  const double cell = GridCell();
  // Columns: the wall's ends, window jambs, merlon edges and arch samples.
  std::vector<double> x_required;
  std::vector<std::pair<double, double>> merlons;
  for (const RectOpening& w : spec.windows) {
    x_required.push_back(w.x0_m);
    x_required.push_back(w.x1_m);
  }
  if (spec.crenellation) {
    const Crenellation& c = *spec.crenellation;
    const double period = c.merlon_width_m + c.gap_width_m;
    const int count = static_cast<int>(std::floor((length + c.gap_width_m) / period + 1e-9));
    const double start = (length - (count * period - c.gap_width_m)) / 2;
    for (int k = 0; k < count; ++k) {
      merlons.emplace_back(start + k * period, start + k * period + c.merlon_width_m);
      x_required.push_back(merlons.back().first);
      x_required.push_back(merlons.back().second);
    }
  }
  double xc = 0.0, r = 0.0;
  if (spec.arch) {
    xc = spec.arch->center_x_m;
    r = spec.arch->width_m / 2;
    const int segments = std::max(8, CeilDiv(kPi * r, std::min(cell, r / 2)));
    for (int k = 0; k <= segments; ++k) x_required.push_back(xc - r * std::cos(kPi * k / segments));
  }
  const std::vector<double> xs = Breakpoints(0.0, length, x_required, cell);
  // Rows, as levels; inside the arch span the levels from the spring line up
  // to the first hard level above the crown are bent onto the arch.
  std::vector<double> z_hard = {height};
  for (const RectOpening& w : spec.windows) {
    z_hard.push_back(w.z0_m);
    z_hard.push_back(w.z1_m);
  }
  double spring = 0.0, bottom = 0.0, top_of_bend = height;
  if (spec.arch) {
    spring = spec.arch->spring_z_m;
    bottom = spec.arch->bottom_z_m;
    for (double z : z_hard) {
      if (z > spring + r + 1e-6) top_of_bend = std::min(top_of_bend, z);
    }
    z_hard.push_back(spring);
    z_hard.push_back(bottom);
  }
  const double top = spec.crenellation ? height + spec.crenellation->height_m : height;
  if (spec.crenellation) z_hard.push_back(top);
  const std::vector<double> levels = Breakpoints(0.0, top, z_hard, cell);
  auto z_of = [&](double level, double x) {
    if (spec.arch && std::abs(x - xc) < r && level >= spring - 1e-12 && level < top_of_bend) {
      const double arch_z = spring + std::sqrt(std::max(0.0, r * r - (x - xc) * (x - xc)));
      return arch_z + (level - spring) / (top_of_bend - spring) * (top_of_bend - arch_z);
    }
    return level;
  };
  auto solid = [&](double x, double level) {
    if (level > height) {
      for (const auto& [m0, m1] : merlons) {
        if (x > m0 && x < m1) return true;
      }
      return false;
    }
    if (spec.arch && std::abs(x - xc) < r && level > bottom && level < spring) return false;
    for (const RectOpening& w : spec.windows) {
      if (x > w.x0_m && x < w.x1_m && level > w.z0_m && level < w.z1_m) return false;
    }
    return true;
  };
  Region region;
  const int nx = static_cast<int>(xs.size()), nz = static_cast<int>(levels.size());
  std::vector<int> ids(static_cast<size_t>(nx) * nz, -1);
  auto id = [&](int i, int j) {
    int& slot = ids[static_cast<size_t>(j) * nx + i];
    if (slot < 0) {
      slot = static_cast<int>(region.vertices.size());
      region.vertices.emplace_back(xs[i], z_of(levels[j], xs[i]));
    }
    return slot;
  };
  for (int j = 0; j + 1 < nz; ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      if (!solid(0.5 * (xs[i] + xs[i + 1]), 0.5 * (levels[j] + levels[j + 1]))) continue;
      region.cells.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  // (x, z) plane extruded along x cross z = -y, from the +y face.
  ExtrudeRegion(region, placement * Eigen::Vector3d(0.0, spec.thickness_m / 2, 0.0),
                placement.Rotate(Eigen::Vector3d::UnitX()),
                placement.Rotate(Eigen::Vector3d::UnitZ()), spec.thickness_m, surface);
  return OkStatus();
}

void SceneBuilder::AddGableRoof(const Placement& placement, double length_m, double width_m,
                                double height_m, SurfaceRef surface) {
  SCANPLAN_CHECK(length_m > 0 && width_m > 0 && height_m > 0);
  Region region;
  region.vertices = {{-width_m / 2, 0.0}, {width_m / 2, 0.0}, {0.0, height_m}};
  region.cells = {{0, 1, 2}};
  // (y, z) plane extruded along y cross z = +x.
  ExtrudeRegion(region, placement * Eigen::Vector3d(-length_m / 2, 0.0, 0.0),
                placement.Rotate(Eigen::Vector3d::UnitY()),
                placement.Rotate(Eigen::Vector3d::UnitZ()), length_m, surface);
}

void SceneBuilder::AddCylinder(const Placement& placement, double radius_m, double height_m,
                               SurfaceRef surface) {
  SCANPLAN_CHECK(radius_m > 0 && height_m > 0);
  const int segments = std::max(12, CeilDiv(2 * kPi * radius_m, GridCell()));
  const int rows = CeilDiv(height_m, GridCell());
  std::vector<Eigen::Vector3d> ring((rows + 1) * segments);
  for (int l = 0; l <= rows; ++l) {
    for (int k = 0; k < segments; ++k) {
      const double angle = 2 * kPi * k / segments;
      ring[l * segments + k] =
          placement * Eigen::Vector3d(radius_m * std::cos(angle), radius_m * std::sin(angle),
                                      height_m * l / rows);
    }
  }
  const int side = NewChart(surface);
  std::vector<int> ids;
  for (int l = 0; l <= rows; ++l) {
    for (int k = 0; k <= segments; ++k) {
      ids.push_back(
          AddVertex(side, ring[l * segments + k % segments],
                    Eigen::Vector2d(radius_m * 2 * kPi * k / segments, height_m * l / rows)));
    }
  }
  for (int l = 0; l < rows; ++l) {
    for (int k = 0; k < segments; ++k) {
      const int a = l * (segments + 1) + k, d = (l + 1) * (segments + 1) + k;
      AddQuad(side, ids[a], ids[a + 1], ids[d + 1], ids[d]);
    }
  }
  for (int cap = 0; cap < 2; ++cap) {
    const int l = cap == 0 ? 0 : rows;
    const int chart = NewChart(surface);
    auto st = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector3d local = placement.Rotate(Eigen::Vector3d::UnitX());
      const Eigen::Vector3d d = p - placement.origin;
      return Eigen::Vector2d(d.dot(local), d.dot(Eigen::Vector3d::UnitZ().cross(local)));
    };
    const Eigen::Vector3d center = placement * Eigen::Vector3d(0.0, 0.0, height_m * l / rows);
    const int c = AddVertex(chart, center, st(center));
    std::vector<int> rim;
    for (int k = 0; k < segments; ++k) {
      rim.push_back(AddVertex(chart, ring[l * segments + k], st(ring[l * segments + k])));
    }
    for (int k = 0; k < segments; ++k) {
      if (cap == 0) {
        AddTriangle(chart, c, rim[(k + 1) % segments], rim[k]);
      } else {
        AddTriangle(chart, c, rim[k], rim[(k + 1) % segments]);
      }
    }
  }
}

void SceneBuilder::AddCone(const Placement& placement, double radius_m, double height_m,
                           SurfaceRef surface) {
  SCANPLAN_CHECK(radius_m > 0 && height_m > 0);
  const double slant = std::hypot(radius_m, height_m);
  const int segments = std::max(12, CeilDiv(2 * kPi * radius_m, GridCell()));
  const int rows = CeilDiv(slant, GridCell());
  const Eigen::Vector3d apex = placement * Eigen::Vector3d(0.0, 0.0, height_m);
  // ring[l][k]: l = 0 at the base; the apex is separate.
  std::vector<Eigen::Vector3d> ring(rows * segments);
  for (int l = 0; l < rows; ++l) {
    const double f = static_cast<double>(l) / rows;
    for (int k = 0; k < segments; ++k) {
      const double angle = 2 * kPi * k / segments;
      ring[l * segments + k] =
          placement * Eigen::Vector3d(radius_m * (1 - f) * std::cos(angle),
                                      radius_m * (1 - f) * std::sin(angle), height_m * f);
    }
  }
  // Unrolled mantle: a sector of radius `slant` around the apex.
  const int side = NewChart(surface);
  auto unrolled = [&](int l, int k) {
    const double rho = slant * (1.0 - static_cast<double>(l) / rows);
    const double psi = 2 * kPi * k / segments * radius_m / slant;
    return Eigen::Vector2d(rho * std::cos(psi), rho * std::sin(psi));
  };
  std::vector<int> ids;
  for (int l = 0; l < rows; ++l) {
    for (int k = 0; k <= segments; ++k) {
      ids.push_back(AddVertex(side, ring[l * segments + k % segments], unrolled(l, k)));
    }
  }
  const int tip = AddVertex(side, apex, Eigen::Vector2d::Zero());
  for (int l = 0; l + 1 < rows; ++l) {
    for (int k = 0; k < segments; ++k) {
      const int a = l * (segments + 1) + k, d = (l + 1) * (segments + 1) + k;
      AddQuad(side, ids[a], ids[a + 1], ids[d + 1], ids[d]);
    }
  }
  for (int k = 0; k < segments; ++k) {
    const int a = (rows - 1) * (segments + 1) + k;
    AddTriangle(side, ids[a], ids[a + 1], tip);
  }
  const int base = NewChart(surface);
  auto st = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = p - placement.origin;
    return Eigen::Vector2d(d.x(), d.y());
  };
  const int c = AddVertex(base, placement.origin, st(placement.origin));
  std::vector<int> rim;
  for (int k = 0; k < segments; ++k) rim.push_back(AddVertex(base, ring[k], st(ring[k])));
  for (int k = 0; k < segments; ++k) AddTriangle(base, c, rim[(k + 1) % segments], rim[k]);
}

void SceneBuilder::AddPyramid(const Placement& placement, double size_x_m, double size_y_m,
                              double height_m, SurfaceRef surface) {
  SCANPLAN_CHECK(size_x_m > 0 && size_y_m > 0 && height_m > 0);
  const double hx = size_x_m / 2, hy = size_y_m / 2;
  const std::array<Eigen::Vector3d, 4> corners = {
      placement * Eigen::Vector3d(-hx, -hy, 0), placement * Eigen::Vector3d(hx, -hy, 0),
      placement * Eigen::Vector3d(hx, hy, 0), placement * Eigen::Vector3d(-hx, hy, 0)};
  const Eigen::Vector3d apex = placement * Eigen::Vector3d(0, 0, height_m);
  for (int k = 0; k < 4; ++k) AddPlanarPolygon({corners[k], corners[(k + 1) % 4], apex}, surface);
  AddPlanarPolygon({corners[0], corners[3], corners[2], corners[1]}, surface);
}

void SceneBuilder::AddHeightfieldSlab(const Eigen::Vector2d& min_xy, const Eigen::Vector2d& max_xy,
                                      double bottom_z_m,
                                      const std::function<double(double, double)>& height,
                                      double tile_m, SurfaceRef top, SurfaceRef side) {
  SCANPLAN_CHECK(max_xy.x() > min_xy.x() && max_xy.y() > min_xy.y() && tile_m > 0);
  const double cell = std::min(GridCell(), tile_m);
  const int nx = CeilDiv(max_xy.x() - min_xy.x(), cell),
            ny = CeilDiv(max_xy.y() - min_xy.y(), cell);
  auto gx = [&](int i) { return min_xy.x() + (max_xy.x() - min_xy.x()) * i / nx; };
  auto gy = [&](int j) { return min_xy.y() + (max_xy.y() - min_xy.y()) * j / ny; };
  std::vector<Eigen::Vector3d> upper((nx + 1) * (ny + 1)), lower((nx + 1) * (ny + 1));
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const double z = height(gx(i), gy(j));
      SCANPLAN_CHECK(std::isfinite(z) && z > bottom_z_m) << "height " << z << " at " << gx(i);
      upper[j * (nx + 1) + i] = Eigen::Vector3d(gx(i), gy(j), z);
      lower[j * (nx + 1) + i] = Eigen::Vector3d(gx(i), gy(j), bottom_z_m);
    }
  }
  const int tile_cells = std::max(1, static_cast<int>(std::floor(tile_m / cell)));
  for (int tj = 0; tj < ny; tj += tile_cells) {
    for (int ti = 0; ti < nx; ti += tile_cells) {
      const int i1 = std::min(nx, ti + tile_cells), j1 = std::min(ny, tj + tile_cells);
      for (int face = 0; face < 2; ++face) {
        const std::vector<Eigen::Vector3d>& grid = face == 0 ? upper : lower;
        const int chart = NewChart(top);
        std::vector<int> ids;
        for (int j = tj; j <= j1; ++j) {
          for (int i = ti; i <= i1; ++i) {
            const Eigen::Vector3d& p = grid[j * (nx + 1) + i];
            ids.push_back(AddVertex(chart, p, Eigen::Vector2d(p.x(), p.y())));
          }
        }
        const int w = i1 - ti + 1;
        for (int j = 0; j < j1 - tj; ++j) {
          for (int i = 0; i < i1 - ti; ++i) {
            const int a = ids[j * w + i], b = ids[j * w + i + 1], c = ids[(j + 1) * w + i + 1],
                      d = ids[(j + 1) * w + i];
            if (face == 0) {
              AddQuad(chart, a, b, c, d);
            } else {
              AddQuad(chart, a, d, c, b);
            }
          }
        }
      }
    }
  }
  // Four sides, walked counter-clockwise seen from above: (bottom a, bottom
  // b, top b, top a) faces outwards.
  std::vector<int> boundary;  // grid indices around the rim, counter-clockwise
  for (int i = 0; i < nx; ++i) boundary.push_back(i);
  for (int j = 0; j < ny; ++j) boundary.push_back(j * (nx + 1) + nx);
  for (int i = nx; i > 0; --i) boundary.push_back(ny * (nx + 1) + i);
  for (int j = ny; j > 0; --j) boundary.push_back(j * (nx + 1));
  const std::array<int, 4> side_length = {nx, ny, nx, ny};
  size_t at = 0;
  for (int s = 0; s < 4; ++s) {
    const int chart = NewChart(side);
    double along = 0.0;
    for (int k = 0; k < side_length[s]; ++k, ++at) {
      const int g0 = boundary[at], g1 = boundary[(at + 1) % boundary.size()];
      const double step = (upper[g1] - upper[g0]).head<2>().norm();
      const int b0 = AddVertex(chart, lower[g0], Eigen::Vector2d(along, bottom_z_m));
      const int b1 = AddVertex(chart, lower[g1], Eigen::Vector2d(along + step, bottom_z_m));
      const int t1 = AddVertex(chart, upper[g1], Eigen::Vector2d(along + step, upper[g1].z()));
      const int t0 = AddVertex(chart, upper[g0], Eigen::Vector2d(along, upper[g0].z()));
      AddQuad(chart, b0, b1, t1, t0);
      along += step;
    }
  }
}

Status SceneBuilder::AddLoft(const std::vector<std::vector<Eigen::Vector3d>>& sections,
                             SurfaceRef hull, SurfaceRef deck) {
  if (sections.size() < 2) {
    return InvalidArgumentError(
        fmt::format("AddLoft: {} sections given, at least 2 needed", sections.size()));
  }
  const size_t m = sections[0].size();
  for (size_t i = 0; i < sections.size(); ++i) {
    if (sections[i].size() != m || m < 3) {
      return InvalidArgumentError(fmt::format(
          "AddLoft: section {} has {} points, section 0 has {}; all need the same number >= 3", i,
          sections[i].size(), m));
    }
    for (size_t j = 0; j < m; ++j) {
      if (!sections[i][j].allFinite()) {
        return InvalidArgumentError(
            fmt::format("AddLoft: section {} point {} is not finite", i, j));
      }
    }
  }
  const size_t k = sections.size();
  const size_t first_triangle = triangles_.size();
  // Hull chart: s = distance along the section centroids, t = arc length.
  const int hull_chart = NewChart(hull);
  std::vector<std::vector<int>> ids(k);
  double s = 0.0;
  Eigen::Vector3d previous_centroid = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < k; ++i) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : sections[i]) centroid += p;
    centroid /= static_cast<double>(m);
    if (i > 0) s += (centroid - previous_centroid).norm();
    previous_centroid = centroid;
    double t = 0.0;
    for (size_t j = 0; j < m; ++j) {
      if (j > 0) t += (sections[i][j] - sections[i][j - 1]).norm();
      ids[i].push_back(AddVertex(hull_chart, sections[i][j], Eigen::Vector2d(s, t)));
    }
  }
  for (size_t i = 0; i + 1 < k; ++i) {
    for (size_t j = 0; j + 1 < m; ++j) {
      AddQuad(hull_chart, ids[i][j], ids[i + 1][j], ids[i + 1][j + 1], ids[i][j + 1]);
    }
  }
  const int deck_chart = NewChart(deck);
  auto deck_vertex = [&](const Eigen::Vector3d& p) {
    return AddVertex(deck_chart, p, Eigen::Vector2d(p.x(), p.y()));
  };
  std::vector<int> port, starboard;
  for (size_t i = 0; i < k; ++i) {
    port.push_back(deck_vertex(sections[i][0]));
    starboard.push_back(deck_vertex(sections[i][m - 1]));
  }
  for (size_t i = 0; i + 1 < k; ++i) {
    AddQuad(deck_chart, port[i + 1], port[i], starboard[i], starboard[i + 1]);
  }
  // End caps, fanned from the centroid.
  for (int end = 0; end < 2; ++end) {
    const std::vector<Eigen::Vector3d>& section = end == 0 ? sections.front() : sections.back();
    Eigen::Vector3d normal = Eigen::Vector3d::Zero(), centroid = Eigen::Vector3d::Zero();
    for (size_t j = 0; j < m; ++j) {
      normal += section[j].cross(section[(j + 1) % m]);
      centroid += section[j];
    }
    centroid /= static_cast<double>(m);
    const auto [e1, e2] =
        PlaneFrame(normal.norm() > 0 ? normal.normalized() : Eigen::Vector3d::UnitX());
    const int chart = NewChart(hull);
    auto st = [&, e1 = e1, e2 = e2](const Eigen::Vector3d& p) {  // clang 14: see AddPlanarPolygon
      return Eigen::Vector2d((p - centroid).dot(e1), (p - centroid).dot(e2));
    };
    const int c = AddVertex(chart, centroid, st(centroid));
    std::vector<int> rim;
    for (const Eigen::Vector3d& p : section) rim.push_back(AddVertex(chart, p, st(p)));
    for (size_t j = 0; j < m; ++j) {
      const int a = rim[j], b = rim[(j + 1) % m];
      if (end == 0) {
        AddTriangle(chart, c, a, b);
      } else {
        AddTriangle(chart, c, b, a);
      }
    }
  }
  double volume = 0.0;
  for (size_t t = first_triangle; t < triangles_.size(); ++t) {
    const Eigen::Vector3i& tri = triangles_[t];
    volume += positions_[tri[0]].dot(positions_[tri[1]].cross(positions_[tri[2]])) / 6.0;
  }
  if (volume < 0.0) {
    for (size_t t = first_triangle; t < triangles_.size(); ++t) {
      std::swap(triangles_[t][1], triangles_[t][2]);
    }
  }
  return OkStatus();
}

StatusOr<BuiltScene> SceneBuilder::Build(const std::vector<std::string>& textureless_parts) const {
  RETURN_IF_ERROR(options_.Check());
  if (triangles_.empty()) return InvalidArgumentError("SceneBuilder::Build: no primitives added");
  std::vector<bool> plain_part(part_names_.size(), false);
  for (const std::string& name : textureless_parts) {
    const auto it = std::find(part_names_.begin(), part_names_.end(), name);
    if (it == part_names_.end()) {
      std::string known;
      for (const std::string& p : part_names_) known += (known.empty() ? "" : ", ") + p;
      return InvalidArgumentError(
          fmt::format("textureless part '{}' does not exist; parts are: {}", name, known));
    }
    plain_part[it - part_names_.begin()] = true;
  }

  // 1. Weld and subdivide.
  WorkMesh work{.positions = positions_,
                .st = st_,
                .chart = vertex_chart_,
                .geo = {},
                .geo_positions = {},
                .triangles = triangles_,
                .triangle_chart = triangle_chart_};
  {
    std::unordered_map<PositionKey, int, PositionKeyHash> welded;
    work.geo.reserve(work.positions.size());
    for (const Eigen::Vector3d& p : work.positions) {
      const auto [it, inserted] =
          welded.emplace(KeyOf(p), static_cast<int>(work.geo_positions.size()));
      if (inserted) work.geo_positions.push_back(p);
      work.geo.push_back(it->second);
    }
  }
  Subdivide(work, options_.max_edge_m);

  // 2. Per chart: extent and whether it is hidden.
  const size_t num_charts = charts_.size();
  std::vector<Eigen::Vector2d> st_min(num_charts, Eigen::Vector2d::Constant(kInf));
  std::vector<Eigen::Vector2d> st_max(num_charts, Eigen::Vector2d::Constant(-kInf));
  std::vector<bool> used(num_charts, false), hidden(num_charts, true);
  for (size_t t = 0; t < work.triangles.size(); ++t) {
    const int chart = work.triangle_chart[t];
    const Eigen::Vector3i& tri = work.triangles[t];
    used[chart] = true;
    const Eigen::Vector3d cross = (work.positions[tri[1]] - work.positions[tri[0]])
                                      .cross(work.positions[tri[2]] - work.positions[tri[0]]);
    const double norm = cross.norm();
    if (!(norm > 0.0 && cross.z() / norm < -0.99)) hidden[chart] = false;
    for (int k = 0; k < 3; ++k) {
      if (work.positions[tri[k]].z() > options_.hidden_below_z_m + 1e-9) hidden[chart] = false;
      st_min[chart] = st_min[chart].cwiseMin(work.st[tri[k]]);
      st_max[chart] = st_max[chart].cwiseMax(work.st[tri[k]]);
    }
  }

  // 3. Materials: "hidden", one plain material per textureless part, and one
  // textured material per (style, atlas page).
  BuiltScene built;
  TriangleMesh& mesh = built.mesh;
  std::vector<int> chart_material(num_charts, -1);
  std::vector<ChartPlacement> placement(num_charts);
  int hidden_material = -1;
  std::vector<int> plain_material(part_names_.size(), -1);
  for (size_t c = 0; c < num_charts; ++c) {
    if (!used[c]) continue;
    if (hidden[c]) {
      if (hidden_material < 0) {
        hidden_material = static_cast<int>(mesh.materials.size());
        mesh.materials.push_back(Material{.name = "hidden", .base_color = {0.5f, 0.5f, 0.5f}});
      }
      chart_material[c] = hidden_material;
    } else if (plain_part[charts_[c].part]) {
      int& material = plain_material[charts_[c].part];
      if (material < 0) {
        material = static_cast<int>(mesh.materials.size());
        const std::string name = "plain_" + part_names_[charts_[c].part];
        mesh.materials.push_back(
            Material{.name = name, .base_color = {0.92f, 0.92f, 0.92f}, .textureless = true});
        built.textureless_materials.push_back(name);
      }
      chart_material[c] = material;
    }
  }
  const int page_size = options_.atlas_size_px, pad = options_.chart_padding_px;
  struct Page {
    int style;
    int width;
    int height;
  };
  std::vector<Page> pages;
  std::vector<int> page_material;
  for (size_t style = 0; style < styles_.size(); ++style) {
    const double texel =
        styles_[style].texel_size_m > 0 ? styles_[style].texel_size_m : options_.texel_size_m;
    std::vector<int> members;
    for (size_t c = 0; c < num_charts; ++c) {
      if (!used[c] || chart_material[c] >= 0 || charts_[c].style != static_cast<int>(style))
        continue;
      ChartPlacement& p = placement[c];
      p.st_min = st_min[c];
      p.st_max = st_max[c];
      const Eigen::Vector2d extent = p.st_max - p.st_min;
      p.texel = std::max(
          {texel, extent.x() / (page_size - 2 * pad - 2), extent.y() / (page_size - 2 * pad - 2)});
      p.width = static_cast<int>(std::ceil(extent.x() / p.texel)) + 1 + 2 * pad;
      p.height = static_cast<int>(std::ceil(extent.y() / p.texel)) + 1 + 2 * pad;
      members.push_back(static_cast<int>(c));
    }
    if (members.empty()) continue;
    std::stable_sort(members.begin(), members.end(), [&](int a, int b) {
      return std::make_pair(placement[a].height, placement[a].width) >
             std::make_pair(placement[b].height, placement[b].width);
    });
    // Skyline packing (bottom-left): charts by decreasing height, each where
    // its top ends lowest (then leftmost) on the skyline of what is placed;
    // a new page when it would pass the page height. Small styles get a
    // narrower page (about square for their area) so no page is mostly empty.
    int64_t area = 0;
    int widest = 0;
    for (int c : members) {
      area += static_cast<int64_t>(placement[c].width) * placement[c].height;
      widest = std::max(widest, placement[c].width);
    }
    const int width = std::min(
        page_size,
        std::max(widest,
                 (static_cast<int>(std::sqrt(1.15 * static_cast<double>(area))) + 63) / 64 * 64));
    struct Segment {
      int x, y, width;
    };
    std::vector<Segment> skyline;
    int page = -1;
    for (int c : members) {
      ChartPlacement& p = placement[c];
      int best_x = -1, best_y = 0;
      for (int attempt = 0; attempt < 2 && best_x < 0; ++attempt) {
        if (page < 0 || attempt == 1) {
          page = static_cast<int>(pages.size());
          pages.push_back(Page{.style = static_cast<int>(style), .width = width, .height = 0});
          const int index_in_style =
              static_cast<int>(std::count_if(
                  pages.begin(), pages.end(),
                  [&](const Page& q) { return q.style == static_cast<int>(style); })) -
              1;
          page_material.push_back(static_cast<int>(mesh.materials.size()));
          mesh.materials.push_back(Material{
              .name = fmt::format("{}_{}", styles_[style].name, index_in_style), .texture = page});
          skyline = {Segment{.x = 0, .y = 0, .width = width}};
        }
        for (size_t i = 0; i < skyline.size(); ++i) {
          const int x = skyline[i].x;
          if (x + p.width > width) break;
          int y = 0;
          for (size_t j = i; j < skyline.size() && skyline[j].x < x + p.width; ++j)
            y = std::max(y, skyline[j].y);
          if (y + p.height > page_size) continue;
          if (best_x < 0 || y + p.height < best_y + p.height ||
              (y + p.height == best_y + p.height && x < best_x)) {
            best_x = x;
            best_y = y;
          }
        }
      }
      SCANPLAN_CHECK(best_x >= 0) << "chart " << c << " does not fit an empty page";
      p.page = page;
      p.x = best_x;
      p.y = best_y;
      // Raise the skyline over [best_x, best_x + width).
      std::vector<Segment> next;
      const int x0 = best_x, x1 = best_x + p.width;
      for (const Segment& seg : skyline) {
        if (seg.x + seg.width <= x0) {
          next.push_back(seg);
        } else if (seg.x < x0) {
          next.push_back(Segment{.x = seg.x, .y = seg.y, .width = x0 - seg.x});
        }
      }
      next.push_back(Segment{.x = x0, .y = best_y + p.height, .width = p.width});
      for (const Segment& seg : skyline) {
        if (seg.x >= x1) {
          next.push_back(seg);
        } else if (seg.x + seg.width > x1) {
          next.push_back(Segment{.x = x1, .y = seg.y, .width = seg.x + seg.width - x1});
        }
      }
      // Merge neighbours of equal height.
      skyline.clear();
      for (const Segment& seg : next) {
        if (!skyline.empty() && skyline.back().y == seg.y &&
            skyline.back().x + skyline.back().width == seg.x) {
          skyline.back().width += seg.width;
        } else {
          skyline.push_back(seg);
        }
      }
      pages[page].height = std::max(pages[page].height, best_y + p.height);
      chart_material[c] = page_material[page];
    }
  }

  // 4. Render the pages.
  for (const Page& page : pages) {
    const int height = (page.height + 7) / 8 * 8;
    mesh.textures.emplace_back(page.width, height, 3, 128);
    built.texture_pixels += static_cast<int64_t>(page.width) * height;
  }
  for (size_t c = 0; c < num_charts; ++c) {
    const ChartPlacement& p = placement[c];
    if (p.page < 0) continue;
    const SurfaceStyle& style = styles_[charts_[c].style];
    const uint64_t seed = HashCombine(HashCombine(options_.seed, charts_[c].style), c);
    // Texel (x, y) of the rectangle shows s = s_min + (x - pad + 0.5) texel,
    // t = t_max - (y - pad + 0.5) texel.
    const Image patch =
        RenderStylePatch(style, p.st_min.x() - pad * p.texel, p.st_max.y() + pad * p.texel, p.texel,
                         p.width, p.height, seed);
    Image& target = mesh.textures[p.page];
    for (int y = 0; y < p.height; ++y) {
      std::memcpy(&target.pixels[(static_cast<size_t>(p.y + y) * target.width + p.x) * 3],
                  &patch.pixels[static_cast<size_t>(y) * p.width * 3],
                  static_cast<size_t>(p.width) * 3);
    }
  }

  // 5. Vertices with UVs (OpenGL convention: v = 0 at the bottom row), and
  // triangles grouped by material.
  mesh.positions = work.positions;
  mesh.uvs.resize(work.positions.size(), Eigen::Vector2f::Zero());
  for (size_t v = 0; v < work.positions.size(); ++v) {
    const ChartPlacement& p = placement[work.chart[v]];
    if (p.page < 0) continue;
    const Image& page = mesh.textures[p.page];
    const double column = p.x + pad + (work.st[v].x() - p.st_min.x()) / p.texel;
    const double row = p.y + pad + (p.st_max.y() - work.st[v].y()) / p.texel;
    mesh.uvs[v] = Eigen::Vector2f(static_cast<float>(column / page.width),
                                  static_cast<float>(1.0 - row / page.height));
  }
  std::vector<size_t> order(work.triangles.size());
  for (size_t t = 0; t < order.size(); ++t) order[t] = t;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return chart_material[work.triangle_chart[a]] < chart_material[work.triangle_chart[b]];
  });
  for (size_t t : order) {
    mesh.triangles.push_back(work.triangles[t]);
    mesh.triangle_materials.push_back(chart_material[work.triangle_chart[t]]);
    built.triangle_parts.push_back(charts_[work.triangle_chart[t]].part);
  }
  built.part_names = part_names_;
  mesh.ComputeVertexNormals();
  built.num_charts = static_cast<int>(std::count(used.begin(), used.end(), true));
  RETURN_IF_ERROR(mesh.Validate().WithContext("SceneBuilder::Build"));
  return built;
}

}  // namespace scanplan
