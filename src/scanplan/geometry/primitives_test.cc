#include "scanplan/geometry/primitives.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

namespace scanplan {
namespace {

// Signed volume by the divergence theorem; positive for outward triangles.
double SignedVolume(const TriangleMesh& mesh) {
  double volume = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    volume += mesh.positions[t[0]].dot(mesh.positions[t[1]].cross(mesh.positions[t[2]])) / 6.0;
  }
  return volume;
}

// Every directed edge appears once and its reverse once: closed and consistently oriented.
bool IsClosedAndOriented(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [edge, count] : directed) {
    if (count != 1 || directed.count({edge.second, edge.first}) == 0) return false;
  }
  return true;
}

TEST(PrimitivesTest, BoxVolumeAreaAndOrientation) {
  const TriangleMesh box = MakeBox({1, 2, 3}, {2, 4, 6});
  ASSERT_TRUE(box.Validate().ok());
  EXPECT_TRUE(IsClosedAndOriented(box));
  EXPECT_NEAR(SignedVolume(box), 1 * 2 * 3, 1e-12);
  EXPECT_NEAR(box.SurfaceArea(), 2 * (2 + 3 + 6), 1e-12);
  // Face order -z, +z, -y, +y, -x, +x.
  const Eigen::Vector3d expected[6] = {-Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ(),
                                       -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitY(),
                                       -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitX()};
  for (int f = 0; f < 6; ++f) {
    for (int k = 0; k < 2; ++k) {
      EXPECT_LT((box.TriangleCross(2 * f + k).normalized() - expected[f]).norm(), 1e-12) << f;
    }
  }
}

TEST(PrimitivesTest, SphereCountsAndVolume) {
  const TriangleMesh sphere =
      MakeLatLongSphere({1, 1, 1}, 64, 128, [](double, double) { return 2.0; });
  EXPECT_EQ(sphere.num_vertices(), 2u + 63 * 128);
  EXPECT_EQ(sphere.num_triangles(), 2u * 128 * 63);
  EXPECT_TRUE(IsClosedAndOriented(sphere));
  // Inscribed polyhedron: slightly less than 4/3 pi r^3 (within 0.2 %).
  const double exact = 4.0 / 3.0 * std::numbers::pi * 8.0;
  EXPECT_LT(SignedVolume(sphere), exact);
  EXPECT_GT(SignedVolume(sphere), 0.998 * exact);
}

TEST(PrimitivesTest, OctahedraKeepTheirFacesTheInradiusFromTheirCentres) {
  const std::vector<Eigen::Vector3d> centres = {{0, 0, 0}, {5, -1, 2}};
  const double inradius = 0.5;
  const TriangleMesh octahedra = MakeOctahedra(centres, inradius);
  ASSERT_TRUE(octahedra.Validate().ok());
  EXPECT_EQ(octahedra.num_vertices(), 12u);
  EXPECT_EQ(octahedra.num_triangles(), 16u);
  EXPECT_TRUE(IsClosedAndOriented(octahedra));
  // Each has its vertices a = inradius sqrt 3 out: volume 4/3 a^3.
  const double a = inradius * std::sqrt(3.0);
  EXPECT_NEAR(SignedVolume(octahedra), 2 * 4.0 / 3.0 * a * a * a, 1e-12);
  for (size_t t = 0; t < octahedra.num_triangles(); ++t) {
    const Eigen::Vector3d& centre = centres[t / 8];
    const Eigen::Vector3d normal = octahedra.TriangleCross(t).normalized();
    const Eigen::Vector3d on_face = octahedra.positions[octahedra.triangles[t][0]];
    // Outward, and the face's plane is the inradius from the centre.
    EXPECT_NEAR(normal.dot(on_face - centre), inradius, 1e-12) << t;
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR((octahedra.positions[octahedra.triangles[t][k]] - centre).norm(), a, 1e-12);
    }
  }
  EXPECT_EQ(MakeOctahedra({}, 1.0).num_triangles(), 0u);
}

TEST(PrimitivesTest, RisingOctahedraKeepTheInradiusFromTheirWholeRise) {
  const std::vector<Eigen::Vector3d> centres = {{0, 0, 0}, {5, -1, 2}};
  const double inradius = 0.5, rise = 1.5;
  const TriangleMesh risen = MakeRisingOctahedra(centres, inradius, rise);
  ASSERT_TRUE(risen.Validate().ok());
  EXPECT_EQ(risen.num_vertices(), 20u);
  EXPECT_EQ(risen.num_triangles(), 32u);
  EXPECT_TRUE(IsClosedAndOriented(risen));
  // The octahedron (4/3 a^3) plus a prism over its equator's square (side
  // a sqrt 2: area 2 a^2) rise high.
  const double a = inradius * std::sqrt(3.0);
  EXPECT_NEAR(SignedVolume(risen), 2 * (4.0 / 3.0 * a * a * a + 2 * a * a * rise), 1e-12);
  for (size_t t = 0; t < risen.num_triangles(); ++t) {
    const Eigen::Vector3d& centre = centres[t / 16];
    const Eigen::Vector3d normal = risen.TriangleCross(t).normalized();
    const Eigen::Vector3d on_face = risen.positions[risen.triangles[t][0]];
    // Every face plane keeps the inradius or more from every point of the
    // rise (the sides keep a / sqrt 2 = 1.22 inradius), and the ends' the
    // inradius exactly from their end.
    for (const double h : {0.0, 0.5, 1.0, 1.5}) {
      EXPECT_GE(normal.dot(on_face - centre - Eigen::Vector3d(0, 0, h)), inradius - 1e-12) << t;
    }
    if (std::abs(normal.z()) > 0.1) {
      const double end = normal.z() > 0 ? rise : 0.0;
      EXPECT_NEAR(normal.dot(on_face - centre - Eigen::Vector3d(0, 0, end)), inradius, 1e-12);
    }
  }
  EXPECT_EQ(MakeRisingOctahedra(centres, inradius, 0.0).triangles,
            MakeOctahedra(centres, inradius).triangles);
}

}  // namespace
}  // namespace scanplan
