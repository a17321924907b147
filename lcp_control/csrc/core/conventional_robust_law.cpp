#include "conventional_robust_law.hpp"

#include <cmath>

#include "linalg.hpp"

namespace lcp {

ConventionalRobustLaw::ConventionalRobustLaw(LawShape shape, TaskSpaceParameters task,
                                             ConventionalRobustParameters conventional)
    : RobustLaw(std::move(shape), std::move(task), conventional.lam, conventional.beta),
      c_(std::move(conventional)) {
  if (c_.k_r_true.size() != this->shape().nv)
    throw SpecError("engine: k_r_true has " + std::to_string(c_.k_r_true.size()) +
                    " entries, expected nv = " + std::to_string(this->shape().nv));
}

std::unique_ptr<LawWorkspace> ConventionalRobustLaw::make_workspace() const {
  auto ws = std::make_unique<ConventionalRobustWorkspace>();
  init_workspace(*ws);
  if (c_.truth) {
    ws->truth = c_.truth->make_data();
    ws->jac_true6.resize(6, shape().nv);
  }
  return ws;
}

double ConventionalRobustLaw::bound(const LawInputs &in, TaskSpaceWorkspace &workspace, double,
                                    double *) const {
  auto &ws = static_cast<ConventionalRobustWorkspace &>(workspace);
  const Signals &s = *in.signals;
  const int td = shape().task_dim();
  const Mat inv_hat = inverse_or_pseudo_inverse(ws.jac);
  Mat mismatch;
  if (c_.truth) {  // other kinematics: K_r J⁻¹ − K̂_r Ĵ⁻¹ with the true J at the measured q
    c_.truth->jacobian(s.q, *ws.truth, ws.jac_true6);
    Mat jac_true(td, shape().nv);
    for (int r = 0; r < td; ++r) jac_true.row(r) = ws.jac_true6.row(shape().rows[r]);
    mismatch = c_.k_r_true.asDiagonal() * inverse_or_pseudo_inverse(jac_true) -
               Mat(p_.k_r_hat.asDiagonal() * inv_hat);
  } else {
    const Vec gap = c_.k_r_true * c_.jacobian_ratio - p_.k_r_hat;
    mismatch = gap.asDiagonal() * inv_hat;
  }
  const double gap = c_.spectral_norm ? spectral_norm(mismatch) : mismatch.norm();
  return c_.r_norm * s.i.norm() + c_.l_norm * s.di.norm() + gap * s.x_dot.norm() +
         c_.disturbance_bound;  // eq. (8)
}

}  // namespace lcp
