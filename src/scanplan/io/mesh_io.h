#pragma once

// Reading triangle meshes and point clouds, and writing them as PLY.
//
// Formats. PLY (ascii, binary little and big endian) is read by scanplan's
// own reader; every other format (OBJ+MTL, glTF/GLB, STL, OFF, FBX, DAE, ...:
// whatever Assimp 5.2 knows) through Assimp. Why PLY is not Assimp's: on
// Assimp 5.2 a truncated binary PLY segfaults, a wrong element count, a bad
// header, a face index out of range and a NaN vertex are all silently
// accepted (vertices dropped or zeroed), and coordinates are narrowed to
// float, which costs ~0.5 m on UTM-sized values. The own reader checks all of
// that and keeps doubles as doubles. The Brighton Beach cloud (235,099 points,
// binary float xyz + uchar rgb, 3.5 MB) reads in 0.07-0.09 s on the shared
// 2-core build machine under load, where Assimp took 0.14 s (Release).
//
// What comes back (geometry/mesh.h):
//  - positions as stored (units and frame unchanged), in double; with
//    Assimp, every node's transform is applied and all meshes of the scene are
//    merged into one TriangleMesh, one Material per Assimp material and
//    triangle_materials saying which (materials no triangle uses, such as the
//    default one Assimp adds to every glTF, are dropped); a mirroring
//    transform flips the winding back to counter-clockwise.
//  - polygons triangulated (PLY: as fans; Assimp: aiProcess_Triangulate).
//    Points and lines in a scene are dropped (kept as vertices only).
//  - normals, per-vertex colours (PLY red/green/blue: integer types divided
//    by their maximum, float types as stored) and UVs when the file has them.
//  - Assimp's aiProcess_JoinIdenticalVertices merges only vertices equal in
//    EVERY attribute (position, normal, uv, colour), so UV seams survive; an
//    OBJ's per-corner vertices become shared ones. PLY vertices are kept as
//    stored.
//  - textures: OBJ map_Kd (relative to the MTL file), glTF/GLB embedded images
//    (decoded with stb) and external images (relative to the .gltf), PLY
//    "comment TextureFile <name>" (MeshLab); the material's base colour
//    (glTF baseColorFactor, else OBJ Kd; Assimp's own default material of a
//    file without materials is white).
//
// UV convention. TriangleMesh::uvs are OpenGL style: v = 0 is the BOTTOM
// image row (row = (1 - v) * height). What Assimp 5.2 gives, checked on
// files made in the tests: glTF/GLB texcoords (spec: v = 0 at the TOP) are
// flipped by Assimp to v' = 1 - v, i.e. already OpenGL style; OBJ vt are
// passed through, and OBJ is OpenGL style by convention; PLY uvs (own reader)
// are taken as stored, OpenGL style as MeshLab writes them. So ReadMesh returns
// the documented convention for every format without a flip of its own.
//
// The head scan (shared/data/models/headscan/LeePerrySmith.glb) is a
// non-conforming glTF: its TEXCOORD_0 holds OpenGL-style values (raw v of
// vertex 0 is 0.808; Assimp hands over 0.192; the three.js example maps
// Map-COL.jpg with flipY = true). Read as a spec glTF the face comes out
// upside down: sampled at the mesh's lips (front, y = 0.3..0.5) the texture
// gives skin, at the eyebrows (y = 1.9..2.1) forehead skin. Read it with
//   ReadMesh(glb, {.texture_path = dir / "Map-COL.jpg", .flip_texture_v = true})
// and the lips sample red, the eyebrows dark, the forehead light skin, as in
// preview_render.png (test HeadScanMapsLipsAndEyebrows).
//
// Thread safety: all functions may run concurrently on different files.
// Assimp's log goes to scanplan's log at debug level (set up once).

#include <filesystem>
#include <string>
#include <variant>
#include <vector>

#include "scanplan/geometry/mesh.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct MeshReadOptions {
  // Colour map to use when the file has none, or to override the file's: it
  // becomes the only texture, every material (one "texture" material when the
  // file has none) uses it, and base colours are reset to white since the map
  // is the colour. Needs a mesh with UVs. Empty = use the file's textures.
  // Example: the head scan GLB, which carries no image; Map-COL.jpg is separate.
  std::filesystem::path texture_path;
  // Replace every v by 1 - v after the format's own convention is applied:
  // for files that break their format's UV convention (the head scan GLB).
  bool flip_texture_v = false;
  // When a texture the file refers to is missing or undecodable: false = fail
  // with NOT_FOUND / DATA_LOSS naming the material and the image; true = log a
  // warning and leave that material untextured.
  bool ignore_missing_textures = false;
  // Geometry only: texture images are neither read nor decoded (materials
  // keep their base colours, texture -1), which is faster for work that
  // never looks at colour (view and flight planning). Not with texture_path.
  bool skip_textures = false;

  // OK, or INVALID_ARGUMENT when texture_path names a folder or is given
  // with skip_textures. (A missing
  // texture_path is reported by ReadMesh as NOT_FOUND.)
  Status Check() const;
};

// Reads the triangle mesh at `path` (format by extension, case-insensitive).
// Errors, each message naming the file:
//  - NOT_FOUND: no such file (or texture); INVALID_ARGUMENT: a folder, an
//    unknown extension, invalid options, texture_path on a mesh without UVs,
//    a file with vertices but no faces ("is a point cloud (N points, no
//    faces)"; use ReadPointCloud) or with nothing ("is empty");
//  - DATA_LOSS: a malformed or truncated file (PLY: the header line or the
//    element that is wrong; Assimp: its error string), a face index out of
//    range, a non-finite coordinate ("vertex 12 has a non-finite coordinate").
StatusOr<TriangleMesh> ReadMesh(const std::filesystem::path& path,
                                const MeshReadOptions& options = {});

// Reads the points of `path`: a PLY with vertices only, or any mesh's
// vertices (faces, uvs and textures dropped; normals and colours kept).
// A file without vertices is INVALID_ARGUMENT "is empty"; other errors as
// ReadMesh. Non-finite coordinates are DATA_LOSS naming the point index.
StatusOr<PointCloud> ReadPointCloud(const std::filesystem::path& path);

// A file that may hold either: a TriangleMesh when it has at least one
// triangle, else a PointCloud (options are then unused). Errors as ReadMesh,
// except that a file with vertices but no faces is the point cloud.
StatusOr<std::variant<TriangleMesh, PointCloud>> ReadMeshOrPointCloud(
    const std::filesystem::path& path, const MeshReadOptions& options = {});

struct PlyWriteOptions {
  // true: binary_little_endian 1.0 (compact, fast); false: ascii 1.0 (readable,
  // larger; numbers printed in their shortest exact form, so lossless too).
  bool binary = true;
  // Extra "comment <text>" header lines (provenance, CRS). Each must be free
  // of line breaks.
  std::vector<std::string> comments;

  // OK, or INVALID_ARGUMENT naming the comment that holds a line break.
  Status Check() const;
};

// Writes `mesh` as PLY: element vertex with `double x, y, z` (double keeps
// UTM-sized coordinates exact; MeshLab, CloudCompare, Open3D, Blender and
// Assimp read double properties), then when present `float nx, ny, nz`,
// `uchar red, green, blue` (colour * 255, rounded, clamped) and
// `float texture_u, texture_v` (MeshLab's names; Assimp reads them too; OpenGL
// convention as in memory); element face with
// `property list uchar int vertex_indices`. Materials and textures are not
// written. A mesh without triangles is written with 0 faces.
// Errors: INVALID_ARGUMENT when options.Check() or mesh.Validate() fails
// (DATA_LOSS for non-finite coordinates); NOT_FOUND when the folder is
// missing; FAILED_PRECONDITION when the file cannot be written.
Status WritePly(const TriangleMesh& mesh, const std::filesystem::path& path,
                const PlyWriteOptions& options = {});

// Writes `cloud` as a vertex-only PLY, properties as for a mesh.
Status WritePly(const PointCloud& cloud, const std::filesystem::path& path,
                const PlyWriteOptions& options = {});

}  // namespace scanplan
