#include "legendre_robust_law.hpp"

#include <cmath>

#include "codes.hpp"

namespace lcp {

LegendreRobustLaw::LegendreRobustLaw(LawShape shape, TaskSpaceParameters task,
                                     LegendreRobustParameters parameters)
    : RobustLaw(std::move(shape), std::move(task), parameters.lam, parameters.beta),
      s_(std::move(parameters)) {
  if (s_.xi.cols() != this->shape().state_size)
    throw SpecError("engine: the xi table has " + std::to_string(s_.xi.cols()) +
                    " columns, expected one per term (state_size = " +
                    std::to_string(this->shape().state_size) + ")");
  if (s_.leakage < kNoLeakage || s_.leakage > kProjection)
    throw SpecError("engine: leakage code " + std::to_string(s_.leakage) +
                    ", expected one of lcp_control._engine.LEAKAGES");
}

double LegendreRobustLaw::bound(const LawInputs &in, TaskSpaceWorkspace &, double mu_norm,
                                double *state_rate) const {
  const int m = shape().state_size;
  const auto xi = s_.xi.row(in.tick);
  const Eigen::Map<const Vec> p(in.state, m);
  const double eta = p.dot(xi.transpose());  // η̂ = P̂ᵀξ (11)
  Eigen::Map<Vec> rate(state_rate, m);
  rate = (s_.gamma * mu_norm) * xi.transpose();  // (18)
  switch (s_.leakage) {
    case kSigma:
      rate -= s_.leakage_gain * p;
      break;  // σ-modification
    case kEModification:
      rate -= (s_.leakage_gain * mu_norm) * p;
      break;             // e-modification
    case kProjection: {  // keep ‖P̂‖ ≤ P_max: drop the outward part of the rate on the sphere
      const double norm_sq = p.squaredNorm(), outward = p.dot(rate);
      if (norm_sq >= s_.projection_bound * s_.projection_bound && outward > 0.0)
        rate -= (outward / norm_sq) * p;
      break;
    }
    default:
      break;
  }
  return eta;
}

// The projection's rate has no outward part on the sphere, but a finite step along it still
// leaves the ball by O(step²), so each step ends on the ball.
void LegendreRobustLaw::constrain_state(Eigen::Ref<Vec> p) const {
  if (s_.leakage != kProjection) return;
  const double norm = p.norm();
  if (norm > s_.projection_bound) p *= s_.projection_bound / norm;
}

}  // namespace lcp
