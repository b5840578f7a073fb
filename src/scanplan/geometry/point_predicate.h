#pragma once

// A yes-or-no question about a point in ENU metres: "is it known free
// space?" (flight/flight_zone.h), "may a camera be here?"
// (viewpoints/plan_views.h), "does a flight reach it?" (eval/coverage.h).
// One type, so the flight zone's test passes unchanged to all three.
// Callers run it from several OpenMP threads at once: it must be
// thread-safe and deterministic.

#include <Eigen/Core>
#include <functional>

namespace scanplan {

using PointPredicate = std::function<bool(const Eigen::Vector3d& point_in_enu)>;

}  // namespace scanplan
