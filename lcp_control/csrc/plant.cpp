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
             double switch_time)
    : body_(body) {
  const int n = body_.nv();
  check_size("k_r", motors.k_r, n);
  check_size("damping", motors.damping, n);
  check_size("resistance", motors.resistance, n);
  check_size("inductance", motors.inductance, n);
  check_size("v_max", motors.v_max, n);
  k_r_ = motors.k_r;
  damping_ = motors.damping;
  inv_l_ = motors.inductance.cwiseInverse();
  v_max_ = motors.v_max;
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
                  double *di) const {
  const int n = nv();
  Eigen::Map<const Vec> v(qdot, n), i(current, n), cmd(volts, n);
  data.tau = k_r_.cwiseProduct(i) - damping_.cwiseProduct(v);  // eq. (2) divided by r
  body_at(t).forward_dynamics(q, v, data.tau, data_at(t, data), qddot);
  for (int k = 0; k < n; ++k) {  // eq. (4)
    double u = std::min(std::max(cmd[k], -v_max_[k]), v_max_[k]);
    if (phi) u -= phi[k];
    di[k] = u * inv_l_[k] - (kr_over_l_[k] * v[k] + r_over_l_[k] * i[k]);
  }
}

}  // namespace lcp
