#include "state_layout.hpp"

#include <stdexcept>

#include "codes.hpp"

namespace lcp {
namespace {

// Each segment's bit in a run's NonFinite failure, in Segment order.
constexpr std::array<int, kSegmentCount> kSegmentFailure{
    kBadQDot, kBadCurrent, kBadLawState, kBadDriveState, kBadSensorFilter, kBadEstimator};

}  // namespace

StateLayout::StateLayout(int nv, int law_state, int drive_state) {
  const std::array<int, 4> sizes{nv, nv, law_state, drive_state};
  int offset = 0;
  for (int s = 0; s < 4; ++s) {
    spans_[s] = Span{offset, sizes[s]};
    offset += sizes[s];
  }
  spans_[static_cast<int>(Segment::kSensorFilters)] = Span{offset, 0};
  spans_[static_cast<int>(Segment::kEstimators)] = Span{offset, 0};
}

int StateLayout::append(Segment segment, int size) {
  Span &filters = spans_[static_cast<int>(Segment::kSensorFilters)];
  Span &estimators = spans_[static_cast<int>(Segment::kEstimators)];
  if (segment == Segment::kSensorFilters) {
    if (estimators.size) throw std::logic_error("engine: sensor filters after the estimators");
    const int offset = filters.offset + filters.size;
    filters.size += size;
    estimators.offset += size;
    return offset;
  }
  if (segment != Segment::kEstimators)
    throw std::logic_error("engine: only the sensor filters and estimators grow");
  const int offset = estimators.offset + estimators.size;
  estimators.size += size;
  return offset;
}

int StateLayout::size() const {
  const Span &last = (*this)[Segment::kEstimators];
  return last.offset + last.size;
}

int StateLayout::initial_size() const {
  const Span &drive = (*this)[Segment::kDriveState];
  return drive.offset + drive.size;
}

int StateLayout::non_finite(const Vec &y) const {
  int bad = 0;
  for (int s = 0; s < kSegmentCount; ++s)
    if (spans_[s].size && !y.segment(spans_[s].offset, spans_[s].size).allFinite())
      bad |= kSegmentFailure[s];
  return bad;
}

}  // namespace lcp
