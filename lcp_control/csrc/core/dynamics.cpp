// Forward dynamics: the only instantiation of Pinocchio's ABA (local convention, the default
// of pinocchio::aba, called directly so that the world-convention variant is not compiled).
#include <pinocchio/algorithm/aba.hpp>

#include "pinocchio_model.hpp"

namespace lcp {

void RigidBody::forward_dynamics(const VecRef &q, const VecRef &v, const VecRef &tau,
                                 BodyData &work, double *qddot) const {
  Eigen::Map<Vec>(qddot, nv_) =
      pinocchio::impl::abaLocalConvention(body_->model, work.data, q, v, tau);
}

}  // namespace lcp
