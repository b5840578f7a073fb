// scanplan info PATH [--json] [--expect KIND]: what a mesh, point cloud,
// COLMAP model folder or folder of photos holds.

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <variant>

#include "command.h"
#include "scanplan/geometry/geodesy.h"
#include "scanplan/geometry/mesh.h"
#include "scanplan/geometry/mesh_stats.h"
#include "scanplan/geometry/transform.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/exif.h"
#include "scanplan/io/image_io.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/io/mesh_io.h"

namespace scanplan::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

ordered_json Vec3(const Eigen::Vector3d& v) { return ordered_json::array({v.x(), v.y(), v.z()}); }

ordered_json BoxJson(const Eigen::AlignedBox3d& box) {
  if (box.isEmpty()) return nullptr;
  return ordered_json{
      {"min", Vec3(box.min())}, {"max", Vec3(box.max())}, {"size", Vec3(box.sizes())}};
}

ordered_json StatsJson(const ValueStatistics& s) {
  return ordered_json{{"count", s.count},   {"min", s.min}, {"max", s.max},      {"mean", s.mean},
                      {"median", s.median}, {"p90", s.p90}, {"stddev", s.stddev}};
}

ordered_json MeshInfo(const TriangleMesh& mesh) {
  ordered_json textures = ordered_json::array();
  for (const Image& texture : mesh.textures) {
    textures.push_back(fmt::format("{}x{}x{}", texture.width, texture.height, texture.channels));
  }
  return ordered_json{
      {"kind", "mesh"},
      {"vertices", mesh.num_vertices()},
      {"triangles", mesh.num_triangles()},
      {"normals", mesh.has_normals()},
      {"uvs", mesh.has_uvs()},
      {"vertex_colors", mesh.has_colors()},
      {"materials", mesh.materials.size()},
      {"textures", textures},
      {"bounding_box", BoxJson(mesh.BoundingBox())},
      {"surface_area", mesh.SurfaceArea()},
      {"edge_length", StatsJson(ComputeStatistics(UniqueEdgeLengths(mesh)))},
  };
}

ordered_json PointCloudInfo(const PointCloud& cloud) {
  return ordered_json{{"kind", "point_cloud"},
                      {"points", cloud.size()},
                      {"normals", !cloud.normals.empty()},
                      {"colors", !cloud.colors.empty()},
                      {"bounding_box", BoxJson(cloud.BoundingBox())}};
}

ordered_json ModelInfo(const ColmapModel& model) {
  std::map<std::string, int> camera_models;
  for (const auto& [id, camera] : model.cameras) {
    ++camera_models[fmt::format("{} {}x{}", CameraModelName(camera.model), camera.width,
                                camera.height)];
  }
  Eigen::AlignedBox3d centers;
  for (const auto& [id, image] : model.images) centers.extend(CameraCenter(image.cam_from_world));
  Eigen::AlignedBox3d points;
  for (const auto& [id, point] : model.points3d) points.extend(point.xyz);
  return ordered_json{{"kind", "colmap_model"},
                      {"cameras", model.cameras.size()},
                      {"camera_models", camera_models},
                      {"images", model.images.size()},
                      {"points", model.points3d.size()},
                      {"observations", model.NumObservations()},
                      {"mean_track_length", model.MeanTrackLength()},
                      {"mean_observations_per_image", model.MeanObservationsPerImage()},
                      {"mean_reprojection_error_px", model.MeanReprojectionError()},
                      {"camera_centers", BoxJson(centers)},
                      {"points_bounding_box", BoxJson(points)}};
}

template <typename T>
ordered_json RangeJson(const std::vector<T>& values) {
  if (values.empty()) return nullptr;
  const auto [low, high] = std::minmax_element(values.begin(), values.end());
  return ordered_json::array({*low, *high});
}

StatusOr<ordered_json> PhotosInfo(const fs::path& dir) {
  ASSIGN_OR_RETURN(std::vector<fs::path> files, ListImageFiles(dir));
  if (files.empty()) {
    return InvalidArgumentError(
        fmt::format("{}: folder has no photos (.jpg, .jpeg, .png, .tif) and is not a COLMAP model "
                    "(cameras, images and points3D .txt or .bin)",
                    dir.string()));
  }
  std::map<std::string, int> cameras;
  std::set<std::string> sizes;
  std::vector<double> latitudes, longitudes, altitudes, focals, pitches;
  std::vector<GeodeticPoint> positions;
  for (const fs::path& file : files) {
    ASSIGN_OR_RETURN(ExifData exif, ReadExif(file));
    ++cameras[fmt::format("{} {}", exif.make, exif.model)];
    sizes.insert(fmt::format("{}x{}", exif.width_px, exif.height_px));
    if (exif.focal_length_mm) focals.push_back(*exif.focal_length_mm);
    if (exif.gimbal_pitch_deg) pitches.push_back(*exif.gimbal_pitch_deg);
    if (exif.has_gps()) {
      latitudes.push_back(*exif.latitude_deg);
      longitudes.push_back(*exif.longitude_deg);
      const double altitude = exif.altitude_m.value_or(0.0);
      if (exif.altitude_m) altitudes.push_back(altitude);
      positions.push_back(GeodeticPoint{.latitude_deg = *exif.latitude_deg,
                                        .longitude_deg = *exif.longitude_deg,
                                        .height_m = altitude});
    }
  }
  ordered_json gps = nullptr;
  if (!positions.empty()) {
    // Span in metres in a local ENU frame at the first photo.
    ASSIGN_OR_RETURN(EnuFrame frame, EnuFrame::Create(positions.front()));
    Eigen::AlignedBox3d box;
    for (const GeodeticPoint& p : positions) box.extend(frame.EnuFromGeodetic(p));
    gps = ordered_json{{"photos_with_gps", positions.size()},
                       {"latitude_deg", RangeJson(latitudes)},
                       {"longitude_deg", RangeJson(longitudes)},
                       {"altitude_m", RangeJson(altitudes)},
                       {"span_east_m", box.sizes().x()},
                       {"span_north_m", box.sizes().y()},
                       {"span_up_m", box.sizes().z()}};
  }
  return ordered_json{{"kind", "photos"},
                      {"photos", files.size()},
                      {"cameras", cameras},
                      {"image_sizes", sizes},
                      {"focal_length_mm", RangeJson(focals)},
                      {"gimbal_pitch_deg", RangeJson(pitches)},
                      {"gps", gps}};
}

bool IsImageExtension(std::string extension) {
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return extension == ".jpg" || extension == ".jpeg" || extension == ".png" ||
         extension == ".tif" || extension == ".tiff";
}

StatusOr<ordered_json> Describe(const fs::path& path, const std::string& expect) {
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (!fs::exists(status)) {
    return NotFoundError(fmt::format("{}: no such file or folder", path.string()));
  }
  if (fs::is_directory(status)) {
    if (expect == "mesh" || expect == "point_cloud") {
      return InvalidArgumentError(
          fmt::format("{}: is a folder, but a {} file is expected", path.string(), expect));
    }
    if (IsColmapModelDir(path)) {
      ASSIGN_OR_RETURN(ColmapModel model, ReadColmapModel(path));
      return ModelInfo(model);
    }
    return PhotosInfo(path);
  }
  if (IsImageExtension(path.extension().string())) {
    return InvalidArgumentError(fmt::format(
        "{}: is a single photo; give the folder of photos to describe the flight", path.string()));
  }
  ASSIGN_OR_RETURN(auto mesh_or_cloud, ReadMeshOrPointCloud(path));
  if (const auto* mesh = std::get_if<TriangleMesh>(&mesh_or_cloud)) return MeshInfo(*mesh);
  return PointCloudInfo(std::get<PointCloud>(mesh_or_cloud));
}

std::string FormatValue(const ordered_json& value) {
  if (value.is_number_float()) return fmt::format("{:.6g}", value.get<double>());
  if (value.is_string()) return value.get<std::string>();
  if (value.is_array()) {
    std::string text = "[";
    for (size_t i = 0; i < value.size(); ++i) {
      text += (i ? ", " : "") + FormatValue(value[i]);
    }
    return text + "]";
  }
  return JsonText(value);
}

// Indented "key: value" lines; objects nest.
void PrintText(const ordered_json& object, int indent) {
  for (const auto& [key, value] : object.items()) {
    if (value.is_object()) {
      std::printf("%*s%s:\n", indent, "", key.c_str());
      PrintText(value, indent + 2);
    } else {
      std::printf("%*s%s: %s\n", indent, "", key.c_str(), FormatValue(value).c_str());
    }
  }
}

}  // namespace

Command RegisterInfo(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "info", "Describe a mesh, a point cloud, a COLMAP model folder or a folder of photos");
  struct Args {
    std::string path;
    bool json = false;
    std::string expect;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("PATH", args->path,
                  "Mesh or point cloud file (PLY, OBJ, glTF/GLB, STL), COLMAP model folder, "
                  "or folder of photos")
      ->required();
  sub->add_flag("--json", args->json, "Print JSON instead of text");
  sub->add_option("--expect", args->expect,
                  "Fail unless PATH holds this kind: mesh, point_cloud, colmap_model, photos")
      ->check(CLI::IsMember({"mesh", "point_cloud", "colmap_model", "photos"}));
  return Command{
      .name = "info", .app = sub, .run = [args]() -> Status {
        ASSIGN_OR_RETURN(ordered_json description, Describe(args->path, args->expect));
        ordered_json info = {{"path", args->path}};
        info.update(description);
        const std::string kind = info["kind"].get<std::string>();
        if (!args->expect.empty() && kind != args->expect) {
          return InvalidArgumentError(fmt::format("{}: holds a {}, but --expect {} was given",
                                                  args->path, kind, args->expect));
        }
        if (args->json) {
          std::printf("%s\n", JsonText(info, 2).c_str());
        } else {
          PrintText(info, 0);
        }
        return OkStatus();
      }};
}

}  // namespace scanplan::cli
