// Forward dynamics: the only instantiation of Pinocchio's ABA. The world convention is called
// directly (pinocchio::aba dispatches at run time, which would compile both conventions); its
// first pass computes data.oMi and data.J, from which the tip's Jacobian and position follow
// without a second kinematics pass.
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/frames.hpp>

#include "pinocchio_model.hpp"

namespace lcp {

void RigidBody::forward_dynamics(const VecRef &q, const VecRef &v, const VecRef &tau,
                                 BodyData &work, double *qddot, Mat6x *jac, Vec3 *x) const {
  const Model &model = body_->model;
  Eigen::Map<Vec>(qddot, nv_) = pinocchio::impl::abaWorldConvention(model, work.data, q, v, tau);
  if (jac) {
    jac->setZero();
    pinocchio::getFrameJacobian(model, work.data, body_->tip, pinocchio::LOCAL_WORLD_ALIGNED,
                                *jac);
  }
  if (x) *x = (work.data.oMi[model.frames[body_->tip].parentJoint] *
               model.frames[body_->tip].placement).translation();
}

}  // namespace lcp
