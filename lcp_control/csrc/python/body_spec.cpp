#include "python/spec.hpp"

#include <string>
#include <vector>

#include "python/fields.hpp"

namespace py = pybind11;

namespace lcp {

BodyArrays read_body(const py::dict &spec, const char *where) {
  BodyArrays body;
  body.joint_types = value<std::vector<int>>(spec, where, "joint_types");
  body.parents = value<std::vector<int>>(spec, where, "parents");
  const auto n = static_cast<py::ssize_t>(body.joint_types.size());
  if (static_cast<py::ssize_t>(body.parents.size()) != n)
    throw SpecError(std::string("engine: ") + where + " has " + std::to_string(n) +
                    " joint types and " + std::to_string(body.parents.size()) + " parents");
  RowArray axes = array(spec, where, "axes", {n, 3});
  RowArray placements = array(spec, where, "placements", {n, 4, 4});
  RowArray inertias = array(spec, where, "inertias", {n, 13});
  for (py::ssize_t j = 0; j < n; ++j) {
    body.axes.emplace_back(Eigen::Map<const Vec3>(axes.data() + 3 * j));
    body.placements.emplace_back(Eigen::Map<const RowMat4>(placements.data() + 16 * j));
    std::array<double, 13> in;
    std::copy(inertias.data() + 13 * j, inertias.data() + 13 * (j + 1), in.begin());
    body.inertias.push_back(in);
  }
  RowArray armature = array(spec, where, "armature", {-1});
  body.armature = Eigen::Map<const Vec>(armature.data(), armature.size());
  body.gravity = vector(spec, where, "gravity", 3);
  body.tip_parent = value<int>(spec, where, "tip_parent");
  RowArray tip = array(spec, where, "tip_placement", {4, 4});
  body.tip_placement = Eigen::Map<const RowMat4>(tip.data());
  return body;
}

}  // namespace lcp
