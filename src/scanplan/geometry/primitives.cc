#include "scanplan/geometry/primitives.h"

#include <cmath>
#include <numbers>

#include "scanplan/util/check.h"

namespace scanplan {

TriangleMesh MakeBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  SCANPLAN_CHECK((min.array() <= max.array()).all())
      << "min " << min.transpose() << " max " << max.transpose();
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.positions.emplace_back(i & 1 ? max.x() : min.x(), i & 2 ? max.y() : min.y(),
                                i & 4 ? max.z() : min.z());
  }
  mesh.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 5}, {0, 5, 4},
                    {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return mesh;
}

TriangleMesh MakeLatLongSphere(const Eigen::Vector3d& center, int num_lat, int num_lon,
                               const std::function<double(double theta, double phi)>& radius) {
  SCANPLAN_CHECK(num_lat >= 2 && num_lon >= 3) << num_lat << " x " << num_lon;
  constexpr double kPi = std::numbers::pi;
  TriangleMesh mesh;
  auto add = [&](double theta, double phi) {
    const double r = radius(theta, phi);
    mesh.positions.push_back(center + r * Eigen::Vector3d(std::sin(theta) * std::cos(phi),
                                                          std::sin(theta) * std::sin(phi),
                                                          std::cos(theta)));
  };
  add(0.0, 0.0);
  for (int i = 1; i < num_lat; ++i) {
    for (int j = 0; j < num_lon; ++j) add(kPi * i / num_lat, 2.0 * kPi * j / num_lon);
  }
  add(kPi, 0.0);
  const int south = static_cast<int>(mesh.positions.size()) - 1;
  auto ring = [&](int i, int j) { return 1 + (i - 1) * num_lon + (j % num_lon); };
  //  north pole
  //   /  |  \        each band between rings i and i + 1 is a strip of quads,
  //  ring 1 ...      split into two triangles; the caps are fans.
  for (int j = 0; j < num_lon; ++j) mesh.triangles.emplace_back(0, ring(1, j), ring(1, j + 1));
  for (int i = 1; i < num_lat - 1; ++i) {
    for (int j = 0; j < num_lon; ++j) {
      mesh.triangles.emplace_back(ring(i, j), ring(i + 1, j), ring(i + 1, j + 1));
      mesh.triangles.emplace_back(ring(i, j), ring(i + 1, j + 1), ring(i, j + 1));
    }
  }
  for (int j = 0; j < num_lon; ++j) {
    mesh.triangles.emplace_back(ring(num_lat - 1, j), south, ring(num_lat - 1, j + 1));
  }
  return mesh;
}

TriangleMesh MakeOctahedra(std::span<const Eigen::Vector3d> centres, double inradius) {
  SCANPLAN_CHECK(std::isfinite(inradius) && inradius > 0) << "inradius " << inradius;
  // A face's plane x + y + z = a lies a / sqrt 3 from the centre.
  const double a = inradius * std::sqrt(3.0);
  const Eigen::Vector3d offsets[6] = {{a, 0, 0},  {-a, 0, 0}, {0, a, 0},
                                      {0, -a, 0}, {0, 0, a},  {0, 0, -a}};
  // Counter-clockwise seen from outside: +x, +y, +z is face (0, 2, 4).
  const Eigen::Vector3i faces[8] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                    {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  TriangleMesh mesh;
  mesh.positions.reserve(6 * centres.size());
  mesh.triangles.reserve(8 * centres.size());
  for (size_t i = 0; i < centres.size(); ++i) {
    const int first = static_cast<int>(6 * i);
    for (const Eigen::Vector3d& offset : offsets) mesh.positions.push_back(centres[i] + offset);
    for (const Eigen::Vector3i& face : faces) {
      mesh.triangles.push_back(face + Eigen::Vector3i::Constant(first));
    }
  }
  return mesh;
}

TriangleMesh MakeRisingOctahedra(std::span<const Eigen::Vector3d> centres, double inradius,
                                 double rise) {
  SCANPLAN_CHECK(std::isfinite(rise) && rise >= 0) << "rise " << rise;
  if (rise == 0.0) return MakeOctahedra(centres, inradius);
  SCANPLAN_CHECK(std::isfinite(inradius) && inradius > 0) << "inradius " << inradius;
  const double a = inradius * std::sqrt(3.0);
  // 0-3: +x, -x, +y, -y at the centre; 4-7 the same rise higher; 8 the top
  // apex, 9 the bottom one.
  const Eigen::Vector3d up(0, 0, rise);
  const Eigen::Vector3d ring[4] = {{a, 0, 0}, {-a, 0, 0}, {0, a, 0}, {0, -a, 0}};
  // Counter-clockwise around z: (+x, +y), (+y, -x), (-x, -y), (-y, +x).
  const int quadrants[4][2] = {{0, 2}, {2, 1}, {1, 3}, {3, 0}};
  TriangleMesh mesh;
  mesh.positions.reserve(10 * centres.size());
  mesh.triangles.reserve(16 * centres.size());
  for (size_t i = 0; i < centres.size(); ++i) {
    const int b = static_cast<int>(10 * i);
    for (const Eigen::Vector3d& r : ring) mesh.positions.push_back(centres[i] + r);
    for (const Eigen::Vector3d& r : ring) mesh.positions.push_back(centres[i] + r + up);
    mesh.positions.push_back(centres[i] + up + Eigen::Vector3d(0, 0, a));
    mesh.positions.push_back(centres[i] - Eigen::Vector3d(0, 0, a));
    for (const auto& [u, v] : quadrants) {
      mesh.triangles.emplace_back(b + 4 + u, b + 4 + v, b + 8);  // top
      mesh.triangles.emplace_back(b + v, b + u, b + 9);          // bottom
      mesh.triangles.emplace_back(b + u, b + v, b + 4 + v);      // side
      mesh.triangles.emplace_back(b + u, b + 4 + v, b + 4 + u);
    }
  }
  return mesh;
}

}  // namespace scanplan
