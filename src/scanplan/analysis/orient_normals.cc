#include "scanplan/analysis/orient_normals.h"

#include <CGAL/Simple_cartesian.h>
#include <CGAL/mst_orient_normals.h>
#include <CGAL/property_map.h>
#include <fmt/format.h>

#include <tuple>

namespace scanplan {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Vector = Kernel::Vector_3;
// A point, its normal, and its index in the targets (the call reorders).
using Entry = std::tuple<Point, Vector, int>;

}  // namespace

StatusOr<OrientNormalsResult> OrientNormalsByPropagation(std::vector<SurfaceTarget>& targets,
                                                         int k) {
  if (k < 2) {
    return InvalidArgumentError(
        fmt::format("OrientNormalsByPropagation: k = {} must be >= 2 neighbours", k));
  }
  OrientNormalsResult result;
  if (targets.size() < static_cast<size_t>(k) + 1) {
    result.unoriented = static_cast<int>(targets.size());
    return result;
  }
  std::vector<Entry> entries;
  entries.reserve(targets.size());
  for (size_t i = 0; i < targets.size(); ++i) {
    const SurfaceTarget& t = targets[i];
    entries.emplace_back(Point(t.position.x(), t.position.y(), t.position.z()),
                         Vector(t.normal.x(), t.normal.y(), t.normal.z()), static_cast<int>(i));
  }
  const auto unoriented_begin = CGAL::mst_orient_normals(
      entries, static_cast<unsigned int>(k),
      CGAL::parameters::point_map(CGAL::Nth_of_tuple_property_map<0, Entry>())
          .normal_map(CGAL::Nth_of_tuple_property_map<1, Entry>()));
  for (auto it = entries.begin(); it != unoriented_begin; ++it) {
    SurfaceTarget& t = targets[static_cast<size_t>(std::get<2>(*it))];
    const Vector& n = std::get<1>(*it);
    const Eigen::Vector3d oriented(n.x(), n.y(), n.z());
    if (oriented.dot(t.normal) < 0.0) ++result.flipped;
    t.normal = oriented;
  }
  result.unoriented = static_cast<int>(std::distance(unoriented_begin, entries.end()));
  return result;
}

}  // namespace scanplan
