#include "drive.hpp"

#include <cmath>
#include <string>

namespace lcp {
namespace {

void check(const DriveArrays::Fields &fields, int nv) {
  for (const auto &[name, v] : fields)
    if (v->size() != nv)
      throw SpecError(std::string("engine: drive field '") + name + "' has " +
                      std::to_string(v->size()) + " entries, expected nv = " + std::to_string(nv));
}

}  // namespace

Drive::Drive(const DriveArrays &arrays, int nv)
    : arrays_(arrays),
      nv_(nv),
      friction_(arrays.coulomb.size() > 0),
      lugre_(arrays.bristle_stiffness.size() > 0),
      flexible_(arrays.stiffness.size() > 0),
      energy_(arrays.energy) {
  if (lugre_ && !friction_)
    throw SpecError(
        "engine: drive fields 'bristle_stiffness', 'bristle_damping' (LuGre) "
        "need the friction fields 'coulomb', 'stiction', ...");
  if (friction_) check(arrays_.friction_fields(), nv);
  if (lugre_) check(arrays_.lugre_fields(), nv);
  if (flexible_) check(arrays_.flexible_fields(), nv);
  if (arrays_.motor_side.size() != static_cast<size_t>(nv)) arrays_.motor_side.assign(nv, 0);
  const std::array<int, 4> sizes{flexible_ ? nv : 0, flexible_ ? nv : 0, lugre_ ? nv : 0,
                                 energy_ ? kEnergyTerms : 0};
  int offset = 0;
  for (int p = 0; p < 4; ++p) {
    parts_[p] = Span{offset, sizes[p]};
    offset += sizes[p];
  }
}

double Drive::level(int k, double v) const {
  const DriveArrays &a = arrays_;
  const double s = v / a.stribeck[k];
  return a.coulomb[k] + (a.stiction[k] - a.coulomb[k]) * std::exp(-s * s);
}

FrictionForce Drive::friction_force(int k, double v, double z) const {
  const DriveArrays &a = arrays_;
  FrictionForce f;
  if (!lugre_) {  // τ_f = g(v) tanh(v/v_ε) + F_v v
    f.torque = level(k, v) * std::tanh(v / a.smoothing[k]) + a.viscous[k] * v;
    f.loss = f.torque * v;
    return f;
  }
  const double g = level(k, v), sigma0 = a.bristle_stiffness[k];
  if (g > 0.0) f.bristle_rate = v - sigma0 * std::abs(v) * z / g;  // ż = v − σ0 |v| z / g(v)
  const double elastic = sigma0 * z;
  f.torque = elastic + a.bristle_damping[k] * f.bristle_rate + a.viscous[k] * v;
  f.loss = f.torque * v - elastic * f.bristle_rate;  // τ_f v − d/dt(σ0 z²/2)
  return f;
}

SpringForce Drive::spring_force(int k, double delta, double delta_rate) const {
  const double half = 0.5 * arrays_.backlash[k], width = arrays_.corner[k];
  const double size = std::abs(delta);
  double stretch = delta;  // s(δ), the dead zone with its corners rounded
  SpringForce out;
  if (half > 0.0) {
    const double start = half - 0.5 * width;
    if (size <= start) {
      out.contact = 0.0;
      return out;  // inside the dead zone: no torque, the damper included
    }
    if (size >= half + 0.5 * width) {
      stretch = std::copysign(size - half, delta);
    } else {  // the corner: s' = 6u⁵ − 15u⁴ + 10u³, s = w (u⁶ − 3u⁵ + 5u⁴/2)
      const double u = (size - start) / width, u3 = u * u * u;
      out.contact = u3 * (10.0 + u * (-15.0 + 6.0 * u));
      stretch = std::copysign(width * u3 * u * (2.5 + u * (-3.0 + u)), delta);
    }
  }
  out.torque =
      arrays_.stiffness[k] * stretch + arrays_.spring_damping[k] * out.contact * delta_rate;
  return out;
}

}  // namespace lcp
