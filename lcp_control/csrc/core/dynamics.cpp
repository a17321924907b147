// Forward dynamics: the only instantiation of Pinocchio's ABA (local convention, the default
// of pinocchio::aba, called directly so that the world-convention variant is not compiled),
// and the tip's J and X from its first pass.
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/jacobian.hpp>

#include "pinocchio_model.hpp"

namespace lcp {

void RigidBody::forward_dynamics(const VecRef &q, const VecRef &v, const VecRef &tau,
                                 BodyData &work, double *qddot, Mat6x *jac, Vec3 *tip) const {
  const Model &model = body_->model;
  Data &data = work.data;
  Eigen::Map<Vec>(qddot, nv_) = pinocchio::impl::abaLocalConvention(model, data, q, v, tau);
  if (jac == nullptr && tip == nullptr) return;
  // ABA's first pass computed every joint's placement in its parent, liMi, and its motion
  // subspace S from q: the world placements oMi of the tip's chain and the tip's J and X follow
  // by the steps of Pinocchio's computeFrameJacobian (LOCAL_WORLD_ALIGNED) and
  // updateFramePlacement, the same arithmetic without a kinematics pass of their own.
  const pinocchio::Frame &frame = model.frames[body_->tip];
  const pinocchio::JointIndex joint = frame.parentJoint;
  const auto &support = model.supports[joint];
  for (size_t k = 1; k < support.size(); ++k) {
    const pinocchio::JointIndex i = support[k], parent = model.parents[i];
    if (parent > 0)
      data.oMi[i] = data.oMi[parent] * data.liMi[i];
    else
      data.oMi[i] = data.liMi[i];
  }
  auto &placement = data.oMf[body_->tip];
  placement = data.oMi[joint] * frame.placement;
  if (tip) *tip = placement.translation();
  if (jac == nullptr) return;
  using JacobianPass =
      pinocchio::impl::JointJacobianLocalWorldAlignedForwardStep<double, 0, SerialJoints, Mat6x>;
  jac->setZero();
  for (size_t k = 1; k < support.size(); ++k)
    JacobianPass::run(model.joints[support[k]], data.joints[support[k]],
                      JacobianPass::ArgsType(data, placement, *jac));
}

}  // namespace lcp
