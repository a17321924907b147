// The integrated state of one run, y, by named segments (q, on the joint manifold, apart):
//
//   y = (q̇, I_a, law state, drive state, sensor filters, estimator states)
//
// q̇ [rad/s or m/s] and I_a [A], nv each; the law's state (LawShape::state_size); the drive's
// states (drive.hpp: θ, θ̇, z, energy terms); the first-order filters s of the sensors with a
// bandwidth (sensing.hpp), one per measured signal; the dirty derivatives' states of a
// continuous-time law, one per estimated rate. The first four segments are the run's y0
// (from Python); the loop appends the last two (Loop::initial_state). Every reader of y —
// the integrator, the loop, the parsing and the recording — goes through this layout.
#pragma once

#include <array>

#include "types.hpp"

namespace lcp {

enum class Segment : int { kQDot, kCurrent, kLawState, kDriveState, kSensorFilters, kEstimators };
inline constexpr int kSegmentCount = 6;

class StateLayout {
 public:
  StateLayout() = default;
  // y0's segments: q̇ and I_a (nv each), the law's and the drive's states.
  StateLayout(int nv, int law_state, int drive_state);

  // `size` entries more in the sensor filters or the estimator states (the filters first,
  // then the estimators: y's last two segments); returns their offset in y.
  int append(Segment segment, int size);

  const Span &operator[](Segment segment) const { return spans_[static_cast<int>(segment)]; }
  int size() const;          // of y
  int initial_size() const;  // of y0: through the drive state

  // The entries of `segment` in y (a vector, or a pointer to its first entry).
  template <typename Y>
  auto of(Y &y, Segment segment) const {
    const Span &span = (*this)[segment];
    return y.segment(span.offset, span.size);
  }
  const double *at(const double *y, Segment segment) const { return y + (*this)[segment].offset; }
  double *at(double *y, Segment segment) const { return y + (*this)[segment].offset; }

  // The NonFinite bits (codes.hpp) of the segments of y that hold a non-finite entry.
  int non_finite(const Vec &y) const;

 private:
  std::array<Span, kSegmentCount> spans_{};
};

}  // namespace lcp
