// The conventional robust law, the engine side of Python's ConventionalRobustLaw: eq. (15)
// with the known bound of eq. (8),
//
//   η = ‖R‖ ‖I_a‖ + ‖L‖ ‖İ_a‖ + ‖K_r J⁻¹ − K̂_r Ĵ⁻¹‖ ‖Ẋ‖ + φ̄,
//
// ‖R‖ and ‖L‖ the largest diagonal entries, the matrix norm Frobenius (or, as an option, the
// spectral norm: the tight induced bound). J⁻¹ = (s_hat / s_true)
// Ĵ⁻¹ for a scaled Ĵ, so one inverse suffices; with other true kinematics, the true J at the
// measured q is inverted.
#pragma once

#include "task_space_law.hpp"

namespace lcp {

struct ConventionalRobustParameters {
  double lam = 1e-4, beta = 0.0;
  double r_norm = 0.0, l_norm = 0.0;       // ‖R‖ [Ω], ‖L‖ [H]
  double disturbance_bound = 0.0;          // φ̄ [V]
  double jacobian_ratio = 1.0;             // s_hat / s_true
  bool spectral_norm = false;              // ‖K_r J⁻¹ − K̂_r Ĵ⁻¹‖: spectral instead of Frobenius
  Vec k_r_true;                            // K_b r⁻¹ of the true motors
  std::shared_ptr<const RigidBody> truth;  // the true kinematics, when not a scale of Ĵ's
};

struct ConventionalRobustWorkspace : TaskSpaceWorkspace {
  BodyDataPtr truth;
  Mat6x jac_true6;
};

class ConventionalRobustLaw : public RobustLaw {
 public:
  ConventionalRobustLaw(LawShape shape, TaskSpaceParameters task,
                        ConventionalRobustParameters conventional);

  std::unique_ptr<LawWorkspace> make_workspace() const override;

 protected:
  double bound(const LawInputs &in, TaskSpaceWorkspace &workspace, double mu_norm,
               double *state_rate) const override;

 private:
  const ConventionalRobustParameters c_;
};

}  // namespace lcp
