// What the controller receives (sensing.py describes the model; the defaults are ideal sensors
// and the continuous-time law). Every measured signal — X [m], q, I_a [A] — passes a chain
//     y_m = Q(clip(s + b + n_k)),   ṡ = ω_c (y − s)  (or s = y without sensor dynamics),
// Q rounding to the resolution. Ẋ, q̇ and İ_a come from an estimator on the measured signals:
// the plant's own values (`ideal`), a dirty derivative s/(τs + 1), or a finite difference at
// the controller's rate. A digital controller samples every `sample_every` steps and holds its
// voltage (zero-order hold), optionally `delay` samples late.
#pragma once

#include <array>

#include "codes.hpp"
#include "types.hpp"

namespace lcp {

// The measured signals, in the order of the chains; each has a derived rate.
enum Measured : int { kMeasuredX = 0, kMeasuredQ = 1, kMeasuredCurrent = 2 };
inline constexpr std::array<unsigned, 3> kMeasuredBit{kX, kQ, kI};
inline constexpr std::array<unsigned, 3> kRateBit{kXDot, kQDot, kDI};

// The six signals a law may see, in the order of Signal's bits (the recording slots).
enum SignalSlot : int { kSlotX, kSlotQ, kSlotXDot, kSlotQDot, kSlotI, kSlotDI };
inline constexpr std::array<int, 3> kMeasuredSlot{kSlotX, kSlotQ, kSlotI};

struct Chain {
  int size = 0;
  Vec bias, resolution, range;
  double bandwidth = 0.0;         // ω_c [rad/s]; 0: the sensor follows its signal exactly
  const double *noise = nullptr;  // white noise already scaled by σ, one row per sample
  int filter = -1;                // offset of s in the integrated state when bandwidth > 0
  bool exact = true;              // no bias, noise, clipping or rounding

  // The measurement of `value` at sample `row`.
  void read(const double *value, long row, double *out) const;
};

// Ẋ, q̇ or İ_a at the controller's samples from the measured signal u: the dirty derivative
// s/(τs + 1) by Tustin, d_k = a d_{k−1} + b (u_k − u_{k−1}) with a = (2τ − T)/(2τ + T),
// b = 2/(2τ + T), or the finite difference (u_k − u_{k−1})/T. Both start at d_0 = 0.
class Differentiator {
 public:
  Differentiator(int estimator, double tau, double period, int size);
  const Vec &update(const Vec &u);

 private:
  int estimator_;
  double a_ = 0.0, b_ = 0.0, period_;
  bool started_ = false;
  Vec previous_, rate_;
};

struct Sensing {
  std::array<Chain, 3> chain;  // X (task rows), q, I_a
  int estimator = kIdeal;
  double tau = 0.0;                  // dirty derivative [s]
  int sample_every = 0;              // steps per controller sample; 0: the law at every RK4 stage
  int delay = 0;                     // samples between a measurement and its voltage
  bool motor_encoder = false;        // q is measured on the motor side, θ (a flexible drive)
  std::array<double *, 6> record{};  // what the law saw, by SignalSlot (nullptr: not recorded)
};

}  // namespace lcp
