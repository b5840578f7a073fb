#pragma once
// Shared by the viewpoints tests (header only; not part of the library):
// the test camera, a ray caster that must build, and the 10 m box.
#include <memory>
#include <numbers>

#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/primitives.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/util/check.h"

namespace scanplan::viewpoints_test {

inline constexpr double kDegToRad = std::numbers::pi / 180.0;

// 640 x 480, 60 degrees across: f = 320 / tan(30 deg) = 554.26 px, so a GSD
// of 1 cm is reached at 5.5426 m.
inline Camera TestCamera() { return Camera::FromHorizontalFov(640, 480, 60.0 * kDegToRad); }

inline std::unique_ptr<RayCaster> Build(const TriangleMesh& mesh) {
  StatusOr<std::unique_ptr<RayCaster>> caster = RayCaster::Build(mesh);
  SCANPLAN_CHECK_OK(caster.status());
  return std::move(caster).value();
}

// The 10 m box standing on the ground, [0, 10]^3.
inline TriangleMesh Box() { return MakeBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 10, 10)); }

}  // namespace scanplan::viewpoints_test
