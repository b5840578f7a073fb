#include "scanplan/pipeline/scan_view.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <unordered_map>
#include <variant>

#include "scanplan/analysis/deficiency.h"
#include "scanplan/eval/coverage.h"
#include "scanplan/eval/figures.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/image_io.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/io/mission.h"
#include "scanplan/pipeline/scan_coverage.h"
#include "scanplan/pipeline/scan_options.h"
#include "scanplan/pipeline/scan_steps.h"
#include "scanplan/util/file_util.h"
#include "scanplan/viewpoints/view_plan.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

// Flight colours: matplotlib's tab10 without its orange, which the viewer
// gives the triangles with too little detail.
constexpr std::array<const char*, 9> kFlightColours = {"#1f77b4", "#2ca02c", "#d62728",
                                                       "#9467bd", "#8c564b", "#e377c2",
                                                       "#7f7f7f", "#bcbd22", "#17becf"};
const Eigen::Vector3f kOutsideRoiGrey(0.72f, 0.72f, 0.70f);

std::string Hex(const Eigen::Vector3f& rgb) {
  auto byte = [](float v) {
    return static_cast<int>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255));
  };
  return fmt::format("#{:02x}{:02x}{:02x}", byte(rgb.x()), byte(rgb.y()), byte(rgb.z()));
}

ordered_json Vec(const Eigen::Vector3d& v) {
  // 1 mm is plenty for display and keeps data.js small.
  auto mm = [](double x) { return std::round(x * 1000.0) / 1000.0; };
  return ordered_json::array({mm(v.x()), mm(v.y()), mm(v.z())});
}

// The scan's options (scan.json), the scene as recorded or its copy in the
// work folder when the folder was moved.
StatusOr<ScanOptions> ReadScanFile(const fs::path& work_dir) {
  ASSIGN_OR_RETURN(ScanOptions scan, ReadScanOptions(work_dir));
  if (!fs::exists(scan.scene)) scan.scene = work_dir / "scene" / scan.scene.filename();
  return scan;
}

// Positions, indices and colours of a display mesh as base64 typed arrays.
ordered_json MeshJson(const std::string& id, const std::string& name, const std::string& kind,
                      std::optional<int> iteration, const TriangleMesh& mesh,
                      size_t original_triangles) {
  std::vector<float> positions;
  positions.reserve(mesh.num_vertices() * 3);
  for (const Eigen::Vector3d& p : mesh.positions) {
    positions.insert(positions.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()),
                                       static_cast<float>(p.z())});
  }
  std::vector<uint32_t> indices;
  indices.reserve(mesh.num_triangles() * 3);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    indices.insert(indices.end(), {static_cast<uint32_t>(t.x()), static_cast<uint32_t>(t.y()),
                                   static_cast<uint32_t>(t.z())});
  }
  ordered_json json;
  json["id"] = id;
  json["name"] = name;
  json["kind"] = kind;
  json["iteration"] = iteration ? ordered_json(*iteration) : ordered_json(nullptr);
  json["num_vertices"] = mesh.num_vertices();
  json["num_triangles"] = mesh.num_triangles();
  json["decimated_from"] = original_triangles != mesh.num_triangles()
                               ? ordered_json(original_triangles)
                               : ordered_json(nullptr);
  // x86 and ARM are little-endian, as the page's typed arrays expect.
  json["positions"] = Base64(positions.data(), positions.size() * sizeof(float));
  json["indices"] = Base64(indices.data(), indices.size() * sizeof(uint32_t));
  if (mesh.has_colors()) {
    std::vector<uint8_t> colors;
    colors.reserve(mesh.num_vertices() * 3);
    for (const Eigen::Vector3f& c : mesh.colors) {
      for (int k = 0; k < 3; ++k) {
        colors.push_back(static_cast<uint8_t>(std::lround(std::clamp(c[k], 0.0f, 1.0f) * 255)));
      }
    }
    json["colors"] = Base64(colors.data(), colors.size());
  } else {
    json["colors"] = nullptr;
  }
  return json;
}

// Every triangle of `mesh` as its own three vertices, coloured `color(t)`.
template <typename ColorOf>
void AppendSoup(const TriangleMesh& mesh, const std::vector<size_t>& triangles, ColorOf color,
                TriangleMesh* soup) {
  for (size_t t : triangles) {
    const int base = static_cast<int>(soup->positions.size());
    for (int k = 0; k < 3; ++k) {
      soup->positions.push_back(mesh.positions[mesh.triangles[t][k]]);
      soup->colors.push_back(color(t));
    }
    soup->triangles.emplace_back(base, base + 1, base + 2);
  }
}

bool CentroidInRoi(const TriangleMesh& mesh, size_t t, const Polygon2d& roi) {
  const Eigen::Vector3i& tri = mesh.triangles[t];
  const Eigen::Vector3d c =
      (mesh.positions[tri[0]] + mesh.positions[tri[1]] + mesh.positions[tri[2]]) / 3.0;
  return Contains(roi, c.head<2>());
}

// The truth for display: inside the ROI coloured by the coverage of every
// photo of `poses` (the loop's figure, scan_coverage.h), grey outside the ROI; or all
// grey without coverage.
StatusOr<TriangleMesh> TruthForDisplay(const TriangleMesh& scene, const ScanOptions& scan,
                                       const std::optional<fs::path>& poses,
                                       const std::optional<fs::path>& eval,
                                       ScanViewSummary* summary) {
  std::vector<size_t> inside, outside;
  for (size_t t = 0; t < scene.num_triangles(); ++t) {
    (scan.roi.size() >= 3 && !CentroidInRoi(scene, t, scan.roi) ? outside : inside).push_back(t);
  }
  TriangleMesh soup;
  if (!poses || !eval || inside.empty()) {
    summary->notes.push_back("ground truth shown grey: no coverage to colour it by");
    inside.insert(inside.end(), outside.begin(), outside.end());
    std::sort(inside.begin(), inside.end());
    AppendSoup(
        scene, inside, [](size_t) { return kOutsideRoiGrey; }, &soup);
    return soup;
  }
  // The loop's own figure (pipeline/scan_coverage.h), reachable test
  // included: the viewer shows the number the report gives.
  ASSIGN_OR_RETURN(const ColmapModel model, ReadColmapModel(*poses));
  ASSIGN_OR_RETURN(const std::vector<CoverageView> views, CoverageViewsFromModel(model));
  ASSIGN_OR_RETURN(const std::unique_ptr<RayCaster> caster, RayCaster::Build(scene));
  ASSIGN_OR_RETURN(const std::unique_ptr<ScanCoverage> measure,
                   ScanCoverage::Build(scan, scene, *caster));
  ASSIGN_OR_RETURN(const CoverageResult coverage, measure->Measure(views));
  summary->covered_of_coverable = coverage.covered_of_coverable;
  const TriangleMesh& part = measure->truth_in_roi();
  ASSIGN_OR_RETURN(const TriangleMesh labelled, ColorByCoverage(part, coverage));
  std::vector<size_t> all_part(part.num_triangles());
  for (size_t t = 0; t < all_part.size(); ++t) all_part[t] = t;
  AppendSoup(
      part, all_part,
      [&](size_t t) {
        return CoverageLabelColor(static_cast<CoverageLabel>(labelled.triangle_materials[t]));
      },
      &soup);
  AppendSoup(
      scene, outside, [](size_t) { return kOutsideRoiGrey; }, &soup);
  return soup;
}

// A photo's thumbnail, `width` pixels wide (box filter).
Image Thumbnail(const Image& photo, int width) {
  if (photo.width <= width) return photo;
  const int height = std::max(
      1, static_cast<int>(std::lround(static_cast<double>(photo.height) * width / photo.width)));
  Image small(width, height, photo.channels);
  for (int y = 0; y < height; ++y) {
    const int y0 = y * photo.height / height,
              y1 = std::max(y0 + 1, (y + 1) * photo.height / height);
    for (int x = 0; x < width; ++x) {
      const int x0 = x * photo.width / width, x1 = std::max(x0 + 1, (x + 1) * photo.width / width);
      for (int c = 0; c < photo.channels; ++c) {
        int sum = 0;
        for (int yy = y0; yy < y1; ++yy) {
          for (int xx = x0; xx < x1; ++xx) sum += photo.at(xx, yy, c);
        }
        small.at(x, y, c) = static_cast<uint8_t>(sum / ((y1 - y0) * (x1 - x0)));
      }
    }
  }
  return small;
}

// The photo a fly step rendered for flight f, waypoint w (sim/fly.cc's
// names), if it exists.
std::optional<fs::path> PhotoOf(const fs::path& images, int iteration, size_t f, size_t w) {
  for (const char* extension : {"jpg", "png"}) {
    const fs::path path =
        images / fmt::format("i{:02d}_f{:02d}_w{:04d}.{}", iteration, f, w, extension);
    if (fs::exists(path)) return path;
  }
  return std::nullopt;
}

}  // namespace

Status ScanViewOptions::Check() const {
  if (max_triangles < 1000) {
    return InvalidArgumentError(
        fmt::format("ScanViewOptions::max_triangles = {} must be >= 1000", max_triangles));
  }
  if (thumbnail_width_px < 16 || thumbnail_width_px > 4096) {
    return InvalidArgumentError(fmt::format(
        "ScanViewOptions::thumbnail_width_px = {} is outside [16, 4096]", thumbnail_width_px));
  }
  return OkStatus();
}

std::string Base64(const void* data, size_t size) {
  // Hand written: 15 lines, and no chosen library exposes one (Boost's is
  // an implementation detail of Beast).
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* bytes = static_cast<const uint8_t*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (size_t i = 0; i < size; i += 3) {
    const uint32_t n = (uint32_t{bytes[i]} << 16) |
                       (i + 1 < size ? uint32_t{bytes[i + 1]} << 8 : 0) |
                       (i + 2 < size ? uint32_t{bytes[i + 2]} : 0);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < size ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < size ? kAlphabet[n & 63] : '=';
  }
  return out;
}

TriangleMesh DecimateForDisplay(const TriangleMesh& mesh, size_t max_triangles) {
  if (mesh.num_triangles() <= max_triangles) {
    TriangleMesh copy;
    copy.positions = mesh.positions;
    copy.triangles = mesh.triangles;
    copy.colors = mesh.colors;
    return copy;
  }
  const Eigen::AlignedBox3d box = mesh.BoundingBox();
  double cell = std::max(box.diagonal().norm() / 1000.0, 1e-6);
  for (;; cell *= 2.0) {
    // Cells in order of first appearance: deterministic.
    std::unordered_map<uint64_t, int> cell_of_key;
    std::vector<int> cell_of_vertex(mesh.num_vertices());
    std::vector<Eigen::Vector3d> sum;
    std::vector<Eigen::Vector3f> color_sum;
    std::vector<int> count;
    for (size_t v = 0; v < mesh.num_vertices(); ++v) {
      const Eigen::Vector3d q = (mesh.positions[v] - box.min()) / cell;
      const uint64_t key = (static_cast<uint64_t>(q.x()) << 42) |
                           (static_cast<uint64_t>(q.y()) << 21) | static_cast<uint64_t>(q.z());
      const auto [it, added] = cell_of_key.try_emplace(key, static_cast<int>(sum.size()));
      if (added) {
        sum.push_back(Eigen::Vector3d::Zero());
        color_sum.push_back(Eigen::Vector3f::Zero());
        count.push_back(0);
      }
      cell_of_vertex[v] = it->second;
      sum[it->second] += mesh.positions[v];
      if (mesh.has_colors()) color_sum[it->second] += mesh.colors[v];
      ++count[it->second];
    }
    std::vector<Eigen::Vector3i> triangles;
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const Eigen::Vector3i c(cell_of_vertex[t[0]], cell_of_vertex[t[1]], cell_of_vertex[t[2]]);
      if (c[0] != c[1] && c[1] != c[2] && c[0] != c[2]) triangles.push_back(c);
    }
    if (triangles.size() > max_triangles) continue;
    TriangleMesh out;
    out.triangles = std::move(triangles);
    for (size_t c = 0; c < sum.size(); ++c) {
      out.positions.push_back(sum[c] / count[c]);
      if (mesh.has_colors()) out.colors.push_back(color_sum[c] / static_cast<float>(count[c]));
    }
    return out;
  }
}

StatusOr<ScanViewSummary> WriteScanView(const fs::path& work_dir, const fs::path& out_dir,
                                        const ScanViewOptions& options) {
  RETURN_IF_ERROR(options.Check());
  ASSIGN_OR_RETURN(const ScanOptions scan, ReadScanFile(work_dir));
  ScanViewSummary summary;
  std::vector<int> iterations;
  for (int it = 0; fs::is_directory(ScanIterationDir(work_dir, it)); ++it) iterations.push_back(it);
  summary.iterations = static_cast<int>(iterations.size());

  ordered_json data;
  data["format"] = "scanplan-view";
  data["version"] = 1;
  data["title"] = fmt::format("{} scan: {}", scan.scene.stem().string(),
                              fs::absolute(work_dir).lexically_normal().filename().string());
  data["frame"] = "local ENU metres, z up";
  ordered_json roi = ordered_json::array();
  for (const Eigen::Vector2d& p : scan.roi.vertices) roi.push_back({p.x(), p.y()});
  data["roi"] = scan.roi.size() >= 3 ? roi : ordered_json(nullptr);
  data["home"] = Vec(scan.home);
  data["camera"] = {{"width", scan.camera.width},
                    {"height", scan.camera.height},
                    {"fx", scan.camera.FocalLengthX()},
                    {"fy", scan.camera.FocalLengthY()}};
  const size_t max_triangles = static_cast<size_t>(options.max_triangles);
  ordered_json meshes = ordered_json::array();

  // The truth, coloured by the coverage after the last iteration with poses.
  if (fs::exists(scan.scene)) {
    ASSIGN_OR_RETURN(const TriangleMesh scene,
                     ReadMesh(scan.scene, MeshReadOptions{.skip_textures = true}));
    std::optional<fs::path> poses, eval;
    for (auto it = iterations.rbegin(); it != iterations.rend(); ++it) {
      const fs::path dir = ScanIterationDir(work_dir, *it);
      if (fs::exists(dir / "poses" / "images.txt") && fs::exists(dir / "eval.json")) {
        poses = dir / "poses";
        eval = dir / "eval.json";
        break;
      }
    }
    if (!options.coverage) poses.reset();
    ASSIGN_OR_RETURN(const TriangleMesh truth, TruthForDisplay(scene, scan, poses, eval, &summary));
    const TriangleMesh shown = DecimateForDisplay(truth, max_triangles);
    meshes.push_back(MeshJson("truth",
                              poses ? fmt::format("Ground truth ({:.1f} % covered after {})",
                                                  100.0 * summary.covered_of_coverable,
                                                  poses->parent_path().filename().string())
                                    : "Ground truth",
                              "truth", std::nullopt, shown, truth.num_triangles()));
    data["covered_of_coverable"] =
        poses ? ordered_json(summary.covered_of_coverable) : ordered_json(nullptr);
    data["coverage_legend"] = ordered_json::array(
        {{{"label", "covered (2+ views at the GSD)"},
          {"color", Hex(CoverageLabelColor(CoverageLabel::kCovered))}},
         {{"label", "seen by one view"}, {"color", Hex(CoverageLabelColor(CoverageLabel::kSeen))}},
         {{"label", "coverable, unseen"},
          {"color", Hex(CoverageLabelColor(CoverageLabel::kUnseen))}},
         {{"label", "not coverable"},
          {"color", Hex(CoverageLabelColor(CoverageLabel::kUncoverable))}},
         {{"label", "outside the ROI"}, {"color", Hex(kOutsideRoiGrey)}}});
  } else {
    summary.notes.push_back(fmt::format("no ground truth ({} is missing)", scan.scene.string()));
    data["coverage_legend"] = nullptr;
  }

  ordered_json iteration_list = ordered_json::array();
  std::optional<TriangleMesh> previous_preview;  // what iteration it's views were planned on
  for (int it : iterations) {
    const fs::path dir = ScanIterationDir(work_dir, it);
    ordered_json entry;
    entry["index"] = it;
    entry["name"] = it == 0 ? std::string("Survey") : fmt::format("Iteration {}", it);

    // Views and clusters (planned on the previous iteration's model).
    ordered_json views = ordered_json::array(), clusters = ordered_json::array();
    std::optional<ViewPlan> plan;
    if (fs::exists(dir / "views.json")) {
      ASSIGN_OR_RETURN(plan, ReadViewPlan(dir / "views.json"));
      if (plan->report.contains("clusters") && plan->report.at("clusters").is_array()) {
        for (const ordered_json& c : plan->report.at("clusters")) {
          FieldReader r(c, "clusters[]", (dir / "views.json").string());
          ordered_json cluster = {{"id", r.Int("id", -1)},
                                  {"centroid", Vec(r.Vector3("centroid"))},
                                  {"normal", Vec(r.Vector3("normal"))},
                                  {"look_at", Vec(r.Vector3("look_at"))},
                                  {"area_m2", r.Number("area_m2", 0.0)},
                                  {"views", r.Int("views", 0)}};
          RETURN_IF_ERROR(r.status());
          clusters.push_back(std::move(cluster));
        }
      }
    }
    // The flights, and which views they photographed (and where the photo is).
    ordered_json flights = ordered_json::array();
    std::map<int, std::string> photo_of_view;
    std::map<int, bool> flown;
    if (fs::exists(dir / "mission.json")) {
      ASSIGN_OR_RETURN(const Mission mission, ReadMission(dir / "mission.json"));
      for (size_t f = 0; f < mission.flights.size(); ++f) {
        ordered_json points = ordered_json::array({Vec(mission.home_in_enu)});
        const std::vector<Waypoint>& waypoints = mission.flights[f].waypoints;
        for (size_t w = 0; w < waypoints.size(); ++w) {
          points.push_back(Vec(waypoints[w].position_in_enu));
          if (!waypoints[w].capture || waypoints[w].view_id < 0) continue;
          flown[waypoints[w].view_id] = true;
          const std::optional<fs::path> photo = PhotoOf(dir / "flight" / "images", it, f, w);
          if (!photo) continue;
          const std::string name = fmt::format("photos/{}.jpg", photo->stem().string());
          ASSIGN_OR_RETURN(const Image image, ReadImage(*photo));
          RETURN_IF_ERROR(
              WriteImageAtomically(Thumbnail(image, options.thumbnail_width_px), out_dir / name));
          photo_of_view[waypoints[w].view_id] = name;
          ++summary.photos;
        }
        points.push_back(Vec(mission.home_in_enu));
        flights.push_back({{"index", f + 1},
                           {"color", kFlightColours[f % kFlightColours.size()]},
                           {"points", std::move(points)}});
      }
    } else {
      summary.notes.push_back(fmt::format("{}: no mission", dir.filename().string()));
    }
    if (plan) {
      for (const PlannedView& v : plan->views) {
        const double distance = (v.look_at - v.position).norm();
        const auto photo = photo_of_view.find(v.id);
        views.push_back({{"id", v.id},
                         {"cluster", v.cluster},
                         {"position", Vec(v.position)},
                         {"look_at", Vec(v.look_at)},
                         {"yaw_deg", std::round(v.yaw_deg * 100.0) / 100.0},
                         {"pitch_deg", std::round(v.gimbal_pitch_deg * 100.0) / 100.0},
                         {"gsd_m_per_px", plan->camera.GsdAtDistance(distance)},
                         {"distance_m", std::round(distance * 1000.0) / 1000.0},
                         {"flown", flown.contains(v.id)},
                         {"photo", photo != photo_of_view.end() ? ordered_json(photo->second)
                                                                : ordered_json(nullptr)}});
      }
    }
    // The triangles with too little detail on the model the views were
    // planned on (the previous iteration's preview; the classification's
    // detail rule, without the textureless test, which needs the photos).
    entry["deficient"] = nullptr;
    if (plan && previous_preview) {
      ASSIGN_OR_RETURN(const DeficiencyResult deficiency,
                       FindDeficientSurface(*previous_preview, {}, DeficiencyOptions{}));
      std::vector<char> flagged(previous_preview->num_triangles(), 0);
      for (size_t t = 0; t < deficiency.classes.size(); ++t) {
        if (deficiency.classes[t] != SurfaceClass::kDetailed)
          flagged[deficiency.source_triangle[t]] = 1;
      }
      std::vector<float> soup;
      size_t count = 0;
      for (size_t t = 0; t < flagged.size(); ++t) {
        if (!flagged[t]) continue;
        ++count;
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector3d& p = previous_preview->positions[previous_preview->triangles[t][k]];
          soup.insert(soup.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()),
                                   static_cast<float>(p.z())});
        }
      }
      entry["deficient"] = {{"num_triangles", count},
                            {"positions", Base64(soup.data(), soup.size() * sizeof(float))}};
    }
    entry["clusters"] = std::move(clusters);
    entry["views"] = std::move(views);
    entry["flights"] = std::move(flights);
    summary.views += static_cast<int>(entry["views"].size());
    summary.flights += static_cast<int>(entry["flights"].size());
    iteration_list.push_back(std::move(entry));

    // This iteration's preview mesh: a layer, and what the next plans on.
    previous_preview.reset();
    const fs::path preview_path = dir / "recon" / "preview_mesh.ply";
    if (fs::exists(preview_path)) {
      ASSIGN_OR_RETURN(auto preview,
                       ReadMeshOrPointCloud(preview_path, MeshReadOptions{.skip_textures = true}));
      if (std::holds_alternative<TriangleMesh>(preview)) {
        TriangleMesh& mesh = std::get<TriangleMesh>(preview);
        const TriangleMesh shown = DecimateForDisplay(mesh, max_triangles);
        if (shown.num_triangles() != mesh.num_triangles()) {
          summary.notes.push_back(
              fmt::format("{}: preview mesh decimated for display from {} to {} triangles",
                          dir.filename().string(), mesh.num_triangles(), shown.num_triangles()));
        }
        meshes.push_back(MeshJson(
            fmt::format("preview{:02d}", it),
            fmt::format("Preview mesh after {}",
                        it == 0 ? std::string("the survey") : fmt::format("iteration {}", it)),
            "preview", it, shown, mesh.num_triangles()));
        previous_preview = std::move(mesh);
      } else {
        summary.notes.push_back(
            fmt::format("{}: the preview is a point cloud, not shown", dir.filename().string()));
      }
    }
  }
  data["meshes"] = std::move(meshes);
  data["iterations"] = std::move(iteration_list);
  summary.meshes = static_cast<int>(data["meshes"].size());
  const std::string js = "window.SCANPLAN_VIEW = " + JsonText(data) + ";\n";
  summary.data_bytes = js.size();
  RETURN_IF_ERROR(WriteFileAtomically(out_dir / "data.js", js));
  return summary;
}

}  // namespace scanplan
