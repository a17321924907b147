// The tip's Jacobian and position: the only instantiation of Pinocchio's kinematics.
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>

#include "pinocchio_model.hpp"

namespace lcp {

void RigidBody::jacobian(const VecRef &q, BodyData &work, Mat6x &jac) const {
  jac.setZero();
  pinocchio::computeFrameJacobian(body_->model, work.data, q, body_->tip,
                                  pinocchio::LOCAL_WORLD_ALIGNED, jac);
}

void RigidBody::jacobian_and_tip(const VecRef &q, BodyData &work, Mat6x &jac, Vec3 &x) const {
  jacobian(q, work, jac);
  x = pinocchio::updateFramePlacement(body_->model, work.data, body_->tip).translation();
}

Vec3 RigidBody::tip_position(const VecRef &q, BodyData &work) const {
  pinocchio::forwardKinematics(body_->model, work.data, q);
  return pinocchio::updateFramePlacement(body_->model, work.data, body_->tip).translation();
}

}  // namespace lcp
