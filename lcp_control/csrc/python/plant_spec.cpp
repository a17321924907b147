#include "python/spec.hpp"

#include <string>
#include <vector>

#include "python/fields.hpp"

namespace py = pybind11;

namespace lcp {

// The drive dict of drive.py: friction (all five or none; with LuGre's two bristle fields or
// without), flexibility (all six or none).
namespace {

DriveArrays read_drive(const py::dict &spec, py::ssize_t nv) {
  const char *where = "plant['drive']";
  DriveArrays d;
  if (spec.contains("coulomb")) {
    for (auto &[name, v] : d.friction_fields()) *v = vector(spec, where, name, nv);
    d.motor_side = value<std::vector<int>>(spec, where, "motor_side");
    if (spec.contains("bristle_stiffness"))
      for (auto &[name, v] : d.lugre_fields()) *v = vector(spec, where, name, nv);
  }
  if (spec.contains("stiffness"))
    for (auto &[name, v] : d.flexible_fields()) *v = vector(spec, where, name, nv);
  if (spec.contains("energy")) d.energy = value<bool>(spec, where, "energy");
  return d;
}

}  // namespace

std::shared_ptr<Plant> read_plant(const py::dict &spec) {
  const BodyArrays body = read_body(entry(spec, "plant", "body").cast<py::dict>(), "plant['body']");
  const auto nv = static_cast<py::ssize_t>(body.armature.size());
  MotorArrays motors;
  motors.k_r = vector(spec, "plant", "k_r", nv);
  motors.damping = vector(spec, "plant", "damping", nv);
  motors.resistance = vector(spec, "plant", "resistance", nv);
  motors.inductance = vector(spec, "plant", "inductance", nv);
  motors.v_max = vector(spec, "plant", "v_max", nv);
  const DriveArrays drive = spec.contains("drive") && !spec["drive"].is_none()
                                ? read_drive(spec["drive"].cast<py::dict>(), nv)
                                : DriveArrays();
  if (spec.contains("after") && !spec["after"].is_none()) {
    const BodyArrays after = read_body(spec["after"].cast<py::dict>(), "plant['after']");
    return std::make_shared<Plant>(body, motors, &after,
                                   value<double>(spec, "plant", "switch_time"), drive);
  }
  return std::make_shared<Plant>(body, motors, nullptr, kInf, drive);
}

}  // namespace lcp
