#include "sensing.hpp"

#include <algorithm>
#include <cmath>

namespace lcp {

void Chain::read(const double *value, long row, double *out) const {
  for (int c = 0; c < size; ++c) {
    double u = value[c];
    if (!exact) {
      u += bias[c];
      if (noise) u += noise[row * size + c];
      u = std::min(std::max(u, -range[c]), range[c]);
      if (resolution[c] > 0.0) u = resolution[c] * std::nearbyint(u / resolution[c]);
    }
    out[c] = u;
  }
}

Differentiator::Differentiator(int estimator, double tau, double period, int size)
    : estimator_(estimator), period_(period), previous_(Vec::Zero(size)), rate_(Vec::Zero(size)) {
  a_ = (2.0 * tau - period) / (2.0 * tau + period);
  b_ = 2.0 / (2.0 * tau + period);
}

const Vec &Differentiator::update(const Vec &u) {
  if (!started_) {
    previous_ = u;
    started_ = true;
  }
  if (estimator_ == kDirty)
    rate_ = a_ * rate_ + b_ * (u - previous_);
  else
    rate_ = (u - previous_) / period_;
  previous_ = u;
  return rate_;
}

}  // namespace lcp
