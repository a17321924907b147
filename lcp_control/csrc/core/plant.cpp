#include "plant.hpp"

#include <algorithm>
#include <string>

namespace lcp {
namespace {

void check_size(const char *name, const Vec &v, int nv) {
  if (v.size() != nv)
    throw SpecError(std::string("engine: plant field '") + name + "' has " +
                    std::to_string(v.size()) + " entries, expected nv = " + std::to_string(nv));
}

}  // namespace

Plant::Plant(const BodyArrays &body, const MotorArrays &motors, const BodyArrays *after,
             double switch_time, const DriveArrays &drive)
    : body_(body) {
  const int n = body_.nv();
  drive_ = Drive(drive, n);
  if (drive_.flexible() && body_.nq() != n)
    throw SpecError(
        "engine: a flexible drive needs nq = nv (θ − q per joint), the model has nq = " +
        std::to_string(body_.nq()) + ", nv = " + std::to_string(n));
  check_size("k_r", motors.k_r, n);
  check_size("damping", motors.damping, n);
  check_size("resistance", motors.resistance, n);
  check_size("inductance", motors.inductance, n);
  check_size("v_max", motors.v_max, n);
  k_r_ = motors.k_r;
  damping_ = motors.damping;
  inv_l_ = motors.inductance.cwiseInverse();
  v_max_ = motors.v_max;
  resistance_ = motors.resistance;
  kr_over_l_ = k_r_.cwiseProduct(inv_l_);
  r_over_l_ = motors.resistance.cwiseProduct(inv_l_);
  if (after) {
    after_ = std::make_unique<RigidBody>(*after);
    if (after_->nq() != body_.nq() || after_->nv() != n)
      throw SpecError("engine: the plant's second model (after the payload) has nq = " +
                      std::to_string(after_->nq()) + ", nv = " + std::to_string(after_->nv()) +
                      ", expected the first model's nq = " + std::to_string(body_.nq()) +
                      ", nv = " + std::to_string(n));
    switch_time_ = switch_time;
  }
}

PlantData Plant::make_data() const {
  PlantData data;
  data.body = body_.make_data();
  if (after_) data.after = after_->make_data();
  data.tau.resize(nv());
  return data;
}

void Plant::rates(double t, const VecRef &q, const double *qdot, const double *current,
                  const double *volts, const double *phi, PlantData &data, double *qddot,
                  double *di, const double *drive_state, double *drive_rate) const {
  mechanics(t, q, qdot, current, data, qddot, drive_state, drive_rate);
  circuit(volts, phi, qdot, current, di, drive_state, drive_rate);
}

void Plant::mechanics(double t, const VecRef &q, const double *qdot, const double *current,
                      PlantData &data, double *qddot, const double *drive_state, double *drive_rate,
                      Mat6x *jac, Vec3 *tip) const {
  if (drive_.flexible()) {
    flexible_mechanics(t, q, qdot, current, data, qddot, drive_state, drive_rate, jac, tip);
    return;
  }
  const int n = nv();
  Eigen::Map<const Vec> v(qdot, n), i(current, n);
  const int z = drive_.part(Drive::kBristle).offset, energy = drive_.part(Drive::kEnergy).offset;
  const double *bristle = drive_.lugre() ? drive_state + z : nullptr;
  double *bristle_rate = drive_.lugre() ? drive_rate + z : nullptr;
  double *e = drive_.energy() ? drive_rate + energy : nullptr;  // EnergyTerm order
  if (e) std::fill(e, e + Drive::kEnergyTerms, 0.0);
  data.tau = k_r_.cwiseProduct(i) - damping_.cwiseProduct(v);  // eq. (2) divided by r
  if (drive_.friction())
    for (int k = 0; k < n; ++k) {
      const FrictionForce f = drive_.friction_force(k, v[k], bristle ? bristle[k] : 0.0);
      data.tau[k] -= f.torque;  // τ_f(q̇)
      if (bristle_rate) bristle_rate[k] = f.bristle_rate;
      if (e) e[kFrictionEnergy] += f.loss;
    }
  body_at(t).forward_dynamics(q, v, data.tau, data_at(t, data), qddot, jac, tip);
  if (!e) return;
  for (int k = 0; k < n; ++k) {  // the power terms of the energy balance [W]
    e[kResistiveEnergy] += resistance_[k] * i[k] * i[k];
    e[kViscousEnergy] += damping_[k] * v[k] * v[k];
  }
}

void Plant::flexible_mechanics(double t, const VecRef &q, const double *qdot, const double *current,
                               PlantData &data, double *qddot, const double *drive_state,
                               double *drive_rate, Mat6x *jac, Vec3 *tip) const {
  const int n = nv();
  const DriveArrays &a = drive_.arrays();
  const int th = drive_.part(Drive::kTheta).offset, om = drive_.part(Drive::kThetaDot).offset;
  const int z = drive_.part(Drive::kBristle).offset, energy = drive_.part(Drive::kEnergy).offset;
  Eigen::Map<const Vec> v(qdot, n), i(current, n), theta(drive_state + th, n),
      omega(drive_state + om, n);
  double *theta_rate = drive_rate + th, *omega_rate = drive_rate + om;
  const double *bristle = drive_.lugre() ? drive_state + z : nullptr;
  double *bristle_rate = drive_.lugre() ? drive_rate + z : nullptr;
  double *e = drive_.energy() ? drive_rate + energy : nullptr;  // EnergyTerm order
  if (e) std::fill(e, e + Drive::kEnergyTerms, 0.0);
  for (int k = 0; k < n; ++k) {
    const double twist_rate = omega[k] - v[k];
    const SpringForce spring = drive_.spring_force(k, theta[k] - q[k], twist_rate);
    FrictionForce link_friction, rotor_friction;
    if (drive_.friction()) {
      const double z = bristle ? bristle[k] : 0.0;
      (drive_.motor_side(k) ? rotor_friction : link_friction) =
          drive_.friction_force(k, drive_.motor_side(k) ? omega[k] : v[k], z);
      if (bristle_rate) bristle_rate[k] = link_friction.bristle_rate + rotor_friction.bristle_rate;
    }
    data.tau[k] = spring.torque - damping_[k] * v[k] - link_friction.torque;  // link side
    theta_rate[k] = omega[k];
    omega_rate[k] =
        (k_r_[k] * i[k] - a.rotor_damping[k] * omega[k] - spring.torque - rotor_friction.torque) /
        a.rotor_inertia[k];  // rotor side
    if (!e) continue;
    e[kResistiveEnergy] += resistance_[k] * i[k] * i[k];
    e[kViscousEnergy] += damping_[k] * v[k] * v[k] + a.rotor_damping[k] * omega[k] * omega[k] +
                         a.spring_damping[k] * spring.contact * twist_rate * twist_rate;
    e[kFrictionEnergy] += link_friction.loss + rotor_friction.loss;
  }
  body_at(t).forward_dynamics(q, v, data.tau, data_at(t, data), qddot, jac, tip);
}

void Plant::circuit(const double *volts, const double *phi, const double *qdot,
                    const double *current, double *di, const double *drive_state,
                    double *drive_rate) const {
  const int n = nv();
  // the back-EMF's speed: θ̇ of a flexible drive, q̇ of the rigid gear
  const double *speed =
      drive_.flexible() ? drive_state + drive_.part(Drive::kThetaDot).offset : qdot;
  double *e =
      drive_.energy() && drive_rate ? drive_rate + drive_.part(Drive::kEnergy).offset : nullptr;
  for (int k = 0; k < n; ++k) {  // eq. (4)
    const double u = voltage(k, volts, phi);
    di[k] = u * inv_l_[k] - (kr_over_l_[k] * speed[k] + r_over_l_[k] * current[k]);
    if (e) e[kInputEnergy] += u * current[k];  // ∫ u·I_a's rate [W]
  }
}

}  // namespace lcp
