#include "drive.hpp"

#include <cmath>
#include <string>

namespace lcp {
namespace {

void check(const char *name, const Vec &v, int nv) {
  if (v.size() != nv)
    throw SpecError(std::string("engine: drive field '") + name + "' has " +
                    std::to_string(v.size()) + " entries, expected nv = " + std::to_string(nv));
}

}  // namespace

Drive::Drive(const DriveArrays &arrays, int nv)
    : arrays_(arrays), nv_(nv), friction_(arrays.coulomb.size() > 0),
      flexible_(arrays.stiffness.size() > 0), energy_(arrays.energy) {
  if (friction_) {
    check("coulomb", arrays.coulomb, nv);
    check("stiction", arrays.stiction, nv);
    check("stribeck", arrays.stribeck, nv);
    check("viscous", arrays.viscous, nv);
    check("smoothing", arrays.smoothing, nv);
  }
  if (arrays_.motor_side.size() != static_cast<size_t>(nv)) arrays_.motor_side.assign(nv, 0);
  if (flexible_) {
    check("stiffness", arrays.stiffness, nv);
    check("spring_damping", arrays.spring_damping, nv);
    check("backlash", arrays.backlash, nv);
    check("rotor_inertia", arrays.rotor_inertia, nv);
    check("rotor_damping", arrays.rotor_damping, nv);
  }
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
