#include "task_space_law.hpp"

#include <cmath>

#include "linalg.hpp"

namespace lcp {

TaskSpaceLaw::TaskSpaceLaw(LawShape shape, TaskSpaceParameters parameters)
    : Law(std::move(shape)), p_(std::move(parameters)) {
  redundant_ = this->shape().nv > this->shape().task_dim() && p_.posture_gain > 0.0;
  k_r_hat_inv_ = p_.k_r_hat.cwiseInverse();
}

void TaskSpaceLaw::init_workspace(TaskSpaceWorkspace &ws) const {
  const int td = shape().task_dim(), nv = shape().nv;
  ws.nominal = p_.nominal->make_data();
  ws.jac.resize(td, nv);
  ws.jac6.resize(6, nv);
  ws.error.resize(td);
  ws.w.resize(td);
  ws.qdot_cmd.resize(nv);
  ws.mu.resize(nv);
  ws.pull.resize(nv);
}

std::unique_ptr<LawWorkspace> TaskSpaceLaw::make_workspace() const {
  auto ws = std::make_unique<TaskSpaceWorkspace>();
  init_workspace(*ws);
  return ws;
}

void TaskSpaceLaw::add_robust_term(const LawInputs &, TaskSpaceWorkspace &, double *, double *,
                                   LawDiagnostics &) const {}

RobustLaw::RobustLaw(LawShape shape, TaskSpaceParameters parameters, double lam, double beta)
    : TaskSpaceLaw(std::move(shape), std::move(parameters)), lam_(lam), beta_(beta) {}

void RobustLaw::add_robust_term(const LawInputs &in, TaskSpaceWorkspace &ws, double *state_rate,
                                double *volts, LawDiagnostics &diagnostics) const {
  compute_mu(ws);
  const double mu_norm = std::sqrt(ws.mu.squaredNorm());  // μ = X̃ᵀ Ĵ K̂_r⁻¹
  const double eta = bound(in, ws, mu_norm, state_rate);
  const double layer = lam_ * std::exp(-beta_ * in.t);
  const double gain = eta * eta / (std::abs(eta) * mu_norm + layer);  // ŷη/(‖ŷ‖+λe^{−βt})
  Eigen::Map<Vec>(volts, shape().nv) += gain * ws.mu;                 // eq. (15)
  diagnostics.bound = eta;
  diagnostics.robust_voltage = gain * mu_norm;
}

void TaskSpaceLaw::compute_mu(TaskSpaceWorkspace &ws) const {
  ws.mu.noalias() = ws.jac.transpose() * ws.error;
  ws.mu.array() *= k_r_hat_inv_.array();
}

bool TaskSpaceLaw::terms(const LawInputs &in, TaskSpaceWorkspace &ws, bool mu) const {
  const Signals &s = *in.signals;
  const std::vector<int> &rows = shape().rows;
  const int td = shape().task_dim();
  // Ĵ: the plant's tip Jacobian of the stage when shared, else the nominal model's at q
  const Mat6x *source = in.plant_jacobian;
  if (source == nullptr) {
    p_.nominal->jacobian(s.q, *ws.nominal, ws.jac6);
    source = &ws.jac6;
  }
  for (int r = 0; r < td; ++r) ws.jac.row(r) = source->row(rows[r]);
  if (p_.jacobian_scale != 1.0) ws.jac *= p_.jacobian_scale;
  for (int r = 0; r < td; ++r) ws.error[r] = in.xd[r] - s.x[r];  // X̃ = X_d − X
  ws.w.noalias() = p_.kp * ws.error;
  ws.w += Eigen::Map<const Vec>(in.xd_dot, td);
  const bool near_singular = damped_solve(ws.jac, ws.w, p_.damping, p_.singular_threshold, ws.solve,
                                          ws.qdot_cmd);  // Ĵ⁻¹ (Ẋ_d + K_p X̃)
  if (redundant_) {  // null-space posture term (I − Ĵ⁺Ĵ) k₀ (q_rest ⊖ q)
    p_.nominal->difference(s.q, p_.posture, ws.pull);
    ws.pull *= p_.posture_gain;
    ws.qdot_cmd += ws.pull - pseudo_inverse(ws.jac) * (ws.jac * ws.pull);
  }
  if (mu) compute_mu(ws);
  return near_singular;
}

LawDiagnostics TaskSpaceLaw::evaluate(const LawInputs &in, LawWorkspace &workspace,
                                      double *state_rate, double *volts) const {
  auto &ws = static_cast<TaskSpaceWorkspace &>(workspace);
  LawDiagnostics diagnostics;
  diagnostics.near_singular = terms(in, ws, false);
  Eigen::Map<Vec> v(volts, shape().nv);
  v = p_.k_r_hat.cwiseProduct(ws.qdot_cmd);  // eq. (9) with u_r = 0
  add_robust_term(in, ws, state_rate, volts, diagnostics);
  return diagnostics;
}

}  // namespace lcp
