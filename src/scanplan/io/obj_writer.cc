#include "scanplan/io/obj_writer.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <iterator>
#include <vector>

#include "scanplan/io/image_io.h"
#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;

bool HasWhitespace(const std::string& text) {
  return std::any_of(text.begin(), text.end(),
                     [](unsigned char c) { return std::isspace(c) != 0 || c < 32; });
}

// A file-name-safe version of a material name.
std::string FileSafe(const std::string& name) {
  std::string out;
  for (unsigned char c : name) out.push_back(std::isalnum(c) || c == '_' || c == '-' ? c : '_');
  return out;
}

}  // namespace

Status ObjWriteOptions::Check() const {
  const std::string ext = [&] {
    std::string e = texture_extension;
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
    return e;
  }();
  if (ext != ".jpg" && ext != ".jpeg" && ext != ".png") {
    return InvalidArgumentError(
        fmt::format("ObjWriteOptions::texture_extension = '{}': must be .jpg, .jpeg or .png",
                    texture_extension));
  }
  if (jpeg_quality < 1 || jpeg_quality > 100) {
    return InvalidArgumentError(
        fmt::format("ObjWriteOptions::jpeg_quality = {}: must be in [1, 100]", jpeg_quality));
  }
  for (size_t i = 0; i < comments.size(); ++i) {
    if (comments[i].find_first_of("\r\n") != std::string::npos) {
      return InvalidArgumentError(
          fmt::format("ObjWriteOptions::comments[{}] holds a line break", i));
    }
  }
  return OkStatus();
}

Status WriteObj(const TriangleMesh& mesh, const fs::path& obj_path,
                const ObjWriteOptions& options) {
  RETURN_IF_ERROR(options.Check());
  const std::string name = obj_path.string();
  if (LowerExtension(obj_path) != ".obj") {
    return InvalidArgumentError(fmt::format("{}: an OBJ file name must end in .obj", name));
  }
  RETURN_IF_ERROR(mesh.Validate().WithContext(name));
  std::vector<Material> materials = mesh.materials;
  if (materials.empty()) materials.push_back(Material{.name = "default"});
  for (size_t m = 0; m < materials.size(); ++m) {
    if (materials[m].name.empty() || HasWhitespace(materials[m].name)) {
      return InvalidArgumentError(fmt::format(
          "{}: material {} name '{}' is empty or holds whitespace; OBJ names are single tokens",
          name, m, materials[m].name));
    }
  }
  std::error_code error;
  const fs::path folder = obj_path.has_parent_path() ? obj_path.parent_path() : fs::path(".");
  fs::create_directories(folder, error);
  if (error) {
    return FailedPreconditionError(
        fmt::format("{}: cannot create the folder {}: {}", name, folder.string(), error.message()));
  }
  const std::string stem = obj_path.stem().string();

  // Textures: named after the first material that uses each.
  std::vector<std::string> texture_files(mesh.textures.size());
  for (const Material& material : materials) {
    if (material.texture >= 0 && texture_files[material.texture].empty()) {
      texture_files[material.texture] =
          stem + "_" + FileSafe(material.name) + options.texture_extension;
    }
  }
  // All files or none: a failure part-way removes what this call wrote.
  std::vector<fs::path> written;
  const auto undo = [&written](Status status) {
    std::error_code ignored;
    for (const fs::path& path : written) fs::remove(path, ignored);
    return status;
  };
  for (size_t t = 0; t < mesh.textures.size(); ++t) {
    if (texture_files[t].empty()) continue;  // no material uses it
    const Status status =
        WriteImageAtomically(mesh.textures[t], folder / texture_files[t], options.jpeg_quality);
    if (!status.ok()) return undo(status);
    written.push_back(folder / texture_files[t]);
  }

  const std::string mtl_file = stem + ".mtl";
  std::string mtl = "# scanplan material library\n";
  for (const Material& material : materials) {
    mtl += "\n";
    if (material.textureless) mtl += "# scanplan textureless\n";
    mtl += fmt::format("newmtl {}\nKa 0 0 0\nKd {} {} {}\nKs 0 0 0\nd 1\nillum 1\n", material.name,
                       material.base_color.x(), material.base_color.y(), material.base_color.z());
    if (material.texture >= 0) mtl += fmt::format("map_Kd {}\n", texture_files[material.texture]);
  }
  if (Status status = WriteFileAtomically(folder / mtl_file, mtl); !status.ok()) {
    return undo(status);
  }
  written.push_back(folder / mtl_file);

  std::string obj;
  obj.reserve(mesh.num_vertices() * 96 + mesh.num_triangles() * 48);
  auto out = std::back_inserter(obj);
  obj += "# scanplan OBJ\n";
  for (const std::string& comment : options.comments) fmt::format_to(out, "# {}\n", comment);
  fmt::format_to(out, "# {} vertices, {} triangles\nmtllib {}\n", mesh.num_vertices(),
                 mesh.num_triangles(), mtl_file);
  for (const Eigen::Vector3d& p : mesh.positions)
    fmt::format_to(out, "v {} {} {}\n", p.x(), p.y(), p.z());
  for (const Eigen::Vector2f& uv : mesh.uvs) fmt::format_to(out, "vt {} {}\n", uv.x(), uv.y());
  for (const Eigen::Vector3f& n : mesh.normals)
    fmt::format_to(out, "vn {} {} {}\n", n.x(), n.y(), n.z());
  // Triangles by material, stable.
  std::vector<std::vector<size_t>> by_material(materials.size());
  for (size_t t = 0; t < mesh.num_triangles(); ++t) {
    by_material[mesh.triangle_materials.empty() ? 0 : mesh.triangle_materials[t]].push_back(t);
  }
  for (size_t m = 0; m < materials.size(); ++m) {
    if (by_material[m].empty()) continue;
    fmt::format_to(out, "usemtl {}\n", materials[m].name);
    for (size_t t : by_material[m]) {
      obj += "f";
      for (int k = 0; k < 3; ++k) {
        const int v = mesh.triangles[t][k] + 1;
        if (mesh.has_uvs() && mesh.has_normals()) {
          fmt::format_to(out, " {}/{}/{}", v, v, v);
        } else if (mesh.has_uvs()) {
          fmt::format_to(out, " {}/{}", v, v);
        } else if (mesh.has_normals()) {
          fmt::format_to(out, " {}//{}", v, v);
        } else {
          fmt::format_to(out, " {}", v);
        }
      }
      obj += "\n";
    }
  }
  if (Status status = WriteFileAtomically(obj_path, obj); !status.ok()) return undo(status);
  return OkStatus();
}

}  // namespace scanplan
