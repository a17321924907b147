// The proposed law, the engine side of Python's LegendreRobustLaw: eq. (19) with the
// uncertainty bound estimated online as a series of orthogonal functions ξ(t),
//
//   η̂ = P̂ᵀ ξ(t)                                                       eq. (11)
//   dP̂/dt = γ ‖μ‖ ξ(t)                                                eq. (18)
//
// and the leakage extensions of eq. (18): σ-modification − σ P̂, e-modification − σ_e ‖μ‖ P̂,
// or projection onto ‖P̂‖ ≤ P_max.
//
// The law takes any basis, not only Legendre's: Python tabulates ξ at every stage tick (the
// Legendre polynomials by default, or any lcp_control.bases.Basis: Chebyshev, Fourier, ...),
// and this law reads the table, whatever functions it holds.
#pragma once

#include "task_space_law.hpp"

namespace lcp {

struct LegendreRobustParameters {
  double gamma = 0.0, lam = 1e-4, beta = 0.0;  // γ; λ, β [1/s] of u_r's boundary layer
  Mat xi;                                      // ξ at every stage tick, ticks × m
  int leakage = 0;                             // Leakage
  double leakage_gain = 0.0;                   // σ [1/s] or σ_e
  double projection_bound = 0.0;               // P_max
};

class LegendreRobustLaw : public RobustLaw {
 public:
  LegendreRobustLaw(LawShape shape, TaskSpaceParameters task, LegendreRobustParameters parameters);

  void constrain_state(Eigen::Ref<Vec> state) const override;
  long covered_ticks() const override { return static_cast<long>(s_.xi.rows()); }

 protected:
  double bound(const LawInputs &in, TaskSpaceWorkspace &workspace, double mu_norm,
               double *state_rate) const override;

 private:
  const LegendreRobustParameters s_;
};

}  // namespace lcp
