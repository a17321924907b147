#include "drive.hpp"

#include <cmath>
#include <string>

namespace lcp {
namespace {

void check(const DriveArrays::Fields &fields, int nv) {
  for (const auto &[name, v] : fields)
    if (v->size() != nv)
      throw SpecError(std::string("engine: drive field '") + name + "' has " +
                      std::to_string(v->size()) + " entries, expected nv = " +
                      std::to_string(nv));
}

}  // namespace

Drive::Drive(const DriveArrays &arrays, int nv)
    : arrays_(arrays), nv_(nv), friction_(arrays.coulomb.size() > 0),
      flexible_(arrays.stiffness.size() > 0), energy_(arrays.energy) {
  if (friction_) check(arrays_.friction_fields(), nv);
  if (flexible_) check(arrays_.flexible_fields(), nv);
  if (arrays_.motor_side.size() != static_cast<size_t>(nv)) arrays_.motor_side.assign(nv, 0);
}

double Drive::friction_torque(int k, double v) const {
  const DriveArrays &a = arrays_;
  const double s = v / a.stribeck[k];
  const double level = a.coulomb[k] + (a.stiction[k] - a.coulomb[k]) * std::exp(-s * s);
  return level * std::tanh(v / a.smoothing[k]) + a.viscous[k] * v;
}

double Drive::spring_torque(int k, double delta, double delta_rate, bool *contact) const {
  const double half = 0.5 * arrays_.backlash[k];
  double twist = delta;  // dz_b(δ)
  if (half > 0.0) {
    if (delta > half)
      twist = delta - half;
    else if (delta < -half)
      twist = delta + half;
    else {
      *contact = false;
      return 0.0;
    }
  }
  *contact = true;
  return arrays_.stiffness[k] * twist + arrays_.spring_damping[k] * delta_rate;
}

}  // namespace lcp
