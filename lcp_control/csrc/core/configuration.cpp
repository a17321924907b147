// Configurations on the joint manifold: the only instantiation of Pinocchio's integrate and
// difference.
#include <pinocchio/algorithm/joint-configuration.hpp>

#include "pinocchio_model.hpp"

namespace lcp {

void RigidBody::integrate(const VecRef &q, const VecRef &v, Vec &out) const {
  pinocchio::integrate(body_->model, q, v, out);
}

void RigidBody::difference(const VecRef &q0, const VecRef &q1, Vec &out) const {
  pinocchio::difference(body_->model, q0, q1, out);
}

}  // namespace lcp
