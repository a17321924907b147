// The voltage-based task-space law of eq. (9), with u_r = 0, and the terms every robust
// variant shares:
//
//   v = K̂_r Ĵ⁻¹ (Ẋ_d + K_p X̃) + u_r,   X̃ = X_d − X                          eq. (9)
//   u_r = ŷ η / (‖ŷ‖ + λ e^{−βt}),  ŷ = η μᵀ,  μ = X̃ᵀ Ĵ K̂_r⁻¹               eq. (15)
//
// Ĵ, X̃, Ĵ⁻¹(Ẋ_d + K_p X̃) and μ are computed once per evaluation here; a robust law adds
// its u_r for its own bound η (legendre_robust_law.hpp, conventional_robust_law.hpp).
#pragma once

#include <memory>

#include "law.hpp"
#include "linalg.hpp"
#include "rigid_body.hpp"

namespace lcp {

struct TaskSpaceParameters {
  std::shared_ptr<const RigidBody> nominal;  // the controller's kinematics (eq. 9's Ĵ)
  bool shares_plant_kinematics = false;      // the plant's J may stand in for the nominal one
  double jacobian_scale = 1.0;               // Ĵ = jacobian_scale · J_nominal
  double damping = 1e-3;                     // δ of the damped inverse [m]
  double singular_threshold = 1e-2;          // σ_min below which Ĵ is near-singular [m]
  Mat kp;                                    // K_p [1/s], task_dim × task_dim
  Vec k_r_hat;                               // K̂_r = K̂_b r̂⁻¹ (diagonal)
  double posture_gain = 0.0;                 // k₀ [1/s] of the null-space posture term
  Vec posture;                               // q_rest (nq)
};

struct TaskSpaceWorkspace : LawWorkspace {
  BodyDataPtr nominal;
  Mat jac;  // Ĵ, task_dim × nv
  Mat6x jac6;
  Vec error, w, qdot_cmd, mu, pull;
  SolveWorkspace solve;
};

class TaskSpaceLaw : public Law {
 public:
  TaskSpaceLaw(LawShape shape, TaskSpaceParameters parameters);

  std::unique_ptr<LawWorkspace> make_workspace() const override;
  LawDiagnostics evaluate(const LawInputs &in, LawWorkspace &workspace, double *state_rate,
                          double *volts) const override;
  bool shares_plant_kinematics() const override { return p_.shares_plant_kinematics; }

  // The terms of eq. (9) at `in` into the workspace: Ĵ (jac), X̃ (error) and
  // Ĵ⁻¹(Ẋ_d + K_p X̃) (qdot_cmd, with the null-space posture term of a redundant arm); with
  // `mu`, μ = X̃ᵀ Ĵ K̂_r⁻¹ too. Returns whether Ĵ was near-singular.
  bool terms(const LawInputs &in, TaskSpaceWorkspace &workspace, bool mu) const;

 protected:
  void compute_mu(TaskSpaceWorkspace &workspace) const;  // μ of eq. (15) from jac and error
  // The robust term after the nominal voltage: u_r added to volts (size nv), with μ
  // (workspace.mu) and ‖μ‖ computed; u_r = 0 here.
  virtual void add_robust_term(const LawInputs &in, TaskSpaceWorkspace &workspace,
                               double *state_rate, double *volts,
                               LawDiagnostics &diagnostics) const;
  // Sets up the workspace fields of eq. (9); derived laws add theirs.
  void init_workspace(TaskSpaceWorkspace &workspace) const;

  const TaskSpaceParameters p_;
  bool redundant_ = false;
  Vec k_r_hat_inv_;
};

// Eq. (15) for a bound η the derived law gives: u_r = η² μᵀ / (|η| ‖μ‖ + λ e^{−βt}).
class RobustLaw : public TaskSpaceLaw {
 public:
  RobustLaw(LawShape shape, TaskSpaceParameters parameters, double lam, double beta);

 protected:
  // η at this evaluation [V]; writes the law's state rate.
  virtual double bound(const LawInputs &in, TaskSpaceWorkspace &workspace, double mu_norm,
                       double *state_rate) const = 0;

 private:
  void add_robust_term(const LawInputs &in, TaskSpaceWorkspace &workspace, double *state_rate,
                       double *volts, LawDiagnostics &diagnostics) const final;
  double lam_, beta_;  // boundary layer λ e^{−βt}: λ > 0, β ≥ 0 [1/s]
};

}  // namespace lcp
