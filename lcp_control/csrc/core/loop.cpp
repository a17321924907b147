#include "loop.hpp"

#include <algorithm>
#include <string>

namespace lcp {

Loop::Loop(BatchRun &run, double t0, double dt)
    : run_(run),
      plant_(*run.plant),
      law_(run.law.get()),
      sensing_(run.sensing),
      plant_data_(plant_.make_data()),
      law_data_(law_->make_workspace()),
      nv_(plant_.nv()),
      nq_(plant_.nq()),
      td_(law_->shape().task_dim()),
      layout_(nv_, law_->shape().state_size, plant_.drive_state_size()),
      jac_(6, nv_),
      di_(Vec::Zero(nv_)),
      di_scratch_(nv_) {
  const unsigned f = law_->shape().feedback;
  signals_.x = Vec::Constant(td_, kNaN);
  signals_.q = Vec::Constant(nq_, kNaN);
  signals_.x_dot = Vec::Constant(td_, kNaN);
  signals_.q_dot = Vec::Constant(nv_, kNaN);
  signals_.i = Vec::Constant(nv_, kNaN);
  signals_.di = Vec::Constant(nv_, kNaN);
  const bool ideal = sensing_.estimator == kIdeal;
  for (int k = 0; k < 3; ++k) {
    const int n = sensing_.chain[k].size;
    rate_declared_[k] = (f & kRateBit[k]) != 0;
    needed_[k] = (f & kMeasuredBit[k]) || (rate_declared_[k] && !ideal);
    true_[k].resize(n);
    measured_[k].resize(n);
    rate_[k] = Vec::Zero(n);
  }
  // the law may reuse the plant's Jacobian only where it measures q exactly
  const Chain &joints = sensing_.chain[kMeasuredQ];
  share_ = law_->shares_plant_kinematics() && joints.exact && joints.bandwidth == 0.0 &&
           !sensing_.motor_encoder;
  need_jacobian_ = share_ || ((f & kXDot) && ideal);
  continuous_ = sensing_.sample_every == 0;
  period_ = dt * std::max(sensing_.sample_every, 1);
  t0_ = t0;
  dt_ = dt;
  for (int k = 0; k < 3; ++k)
    differentiators_.emplace_back(sensing_.estimator, sensing_.tau, period_,
                                  sensing_.chain[k].size);
}

void Loop::rebind_law() {
  if (run_.law.get() == law_) return;
  law_ = run_.law.get();
  law_data_ = law_->make_workspace();
}

Vec Loop::initial_state(const Vec &q) {
  layout_ = StateLayout(nv_, law_->shape().state_size, plant_.drive_state_size());
  const int base = layout_.initial_size();
  if (run_.inputs.y0.size() != base)
    throw SpecError("engine: y0 has " + std::to_string(run_.inputs.y0.size()) +
                    " entries, expected " + std::to_string(base) +
                    " (q_dot, current, law state, drive state)");
  for (Chain &chain : sensing_.chain)
    chain.filter = chain.bandwidth > 0.0 ? layout_.append(Segment::kSensorFilters, chain.size) : -1;
  need_tip_ = needed_[kMeasuredX] || sensing_.chain[kMeasuredX].filter >= 0;
  for (int k = 0; k < 3; ++k) {
    estimator_state_[k] = -1;
    if (continuous_ && rate_declared_[k] && sensing_.estimator == kDirty)
      estimator_state_[k] = layout_.append(Segment::kEstimators, sensing_.chain[k].size);
  }
  Vec y(layout_.size());
  y.head(base) = run_.inputs.y0;
  kinematics(q, false, need_tip_);
  true_signals(q, y.data());
  for (int k = 0; k < 3; ++k) {
    const Chain &chain = sensing_.chain[k];
    if (chain.filter >= 0) y.segment(chain.filter, chain.size) = true_[k];
  }
  measure(0, y.data());
  for (int k = 0; k < 3; ++k)
    if (estimator_state_[k] >= 0)
      y.segment(estimator_state_[k], measured_[k].size()) = measured_[k];
  return y;
}

const LawInputs &Loop::stage_inputs(int tick, long row, double t, const Vec &q, const double *y,
                                    double *dy, bool record) {
  const unsigned f = law_->shape().feedback;
  mechanics(t, q, y, dy, need_jacobian_, need_tip_ || record);  // J, X from its ABA
  true_signals(q, y);
  sensor_rates(y, dy);
  measure(row, y);
  measured_signals();
  if (sensing_.estimator == kIdeal) {
    ideal_rates(layout_.at(y, Segment::kQDot));
    if (f & kDI) signals_.di = di_;  // İ_a of the previous stage
  } else {                           // dirty derivative s/(τs + 1) as a state z: d = (u − z)/τ = ż
    for (int k = 0; k < 3; ++k) {
      if (estimator_state_[k] < 0) continue;
      const int n = static_cast<int>(measured_[k].size());
      Eigen::Map<const Vec> z(y + estimator_state_[k], n);
      rate_[k] = (measured_[k] - z) / sensing_.tau;
      Eigen::Map<Vec>(dy + estimator_state_[k], n) = rate_[k];
    }
    estimated_rates();
  }
  return law_inputs(tick, t, y);
}

void Loop::stage_rates(int tick, long row, double t, const Vec &q, const double *y, double *dy,
                       const double *volts, Vec3 *record_x) {
  const unsigned f = law_->shape().feedback;
  circuit(tick, y, volts, dy);
  if ((f & kDI) && sensing_.estimator == kIdeal)
    di_ = Eigen::Map<const Vec>(layout_.at(dy, Segment::kCurrent), nv_);
  if (record_x) {
    *record_x = x_;
    record(row);
  }
}

void Loop::hold(int tick, double t, const Vec &q, const double *y, double *dy, const double *volts,
                Vec3 *record_x) {
  const bool filters = has_filters();
  mechanics(t, q, y, dy, false,
            (filters && sensing_.chain[kMeasuredX].filter >= 0) || record_x != nullptr);
  if (filters) {
    true_signals(q, y);
    sensor_rates(y, dy);
  }
  const Span &law_state = layout_[Segment::kLawState];
  std::fill(dy + law_state.offset, dy + law_state.offset + law_state.size,
            0.0);  // P̂ changes at the samples only
  circuit(tick, y, volts, dy);
  if (record_x) *record_x = x_;
}

const LawInputs &Loop::sample_inputs(int tick, long row, double t, const Vec &q, const double *y,
                                     const double *held) {
  const unsigned f = law_->shape().feedback;
  kinematics(q, need_jacobian_, need_tip_);
  true_signals(q, y);
  measure(row, y);
  measured_signals();
  if (sensing_.estimator == kIdeal) {
    ideal_rates(layout_.at(y, Segment::kQDot));
    if (f & kDI) {  // İ_a(t⁻): the plant's rate under the voltage held until now
      plant_.circuit(held, phi(tick), layout_.at(y, Segment::kQDot),
                     layout_.at(y, Segment::kCurrent), di_scratch_.data(), drive_state(y));
      signals_.di = di_scratch_;
    }
  } else {
    for (int k = 0; k < 3; ++k)
      if (rate_declared_[k]) rate_[k] = differentiators_[k].update(measured_[k]);
    estimated_rates();
  }
  record(row);
  return law_inputs(tick, t, y);
}

bool Loop::has_filters() const {
  return std::any_of(sensing_.chain.begin(), sensing_.chain.end(),
                     [](const Chain &c) { return c.filter >= 0; });
}

void Loop::mechanics(double t, const Vec &q, const double *y, double *dy, bool jacobian, bool tip) {
  plant_.mechanics(t, q, layout_.at(y, Segment::kQDot), layout_.at(y, Segment::kCurrent),
                   plant_data_, layout_.at(dy, Segment::kQDot), drive_state(y), drive_rate(dy),
                   jacobian ? &jac_ : nullptr, tip ? &x_ : nullptr);
}

void Loop::circuit(int tick, const double *y, const double *volts, double *dy) const {
  plant_.circuit(volts, phi(tick), layout_.at(y, Segment::kQDot), layout_.at(y, Segment::kCurrent),
                 layout_.at(dy, Segment::kCurrent), drive_state(y), drive_rate(dy));
}

const double *Loop::phi(int tick) const {
  return run_.inputs.phi ? run_.inputs.phi + static_cast<long>(tick) * nv_ : nullptr;
}

void Loop::kinematics(const Vec &q, bool jacobian, bool tip) {
  const RigidBody &body = plant_.body();
  if (jacobian)
    body.jacobian_and_tip(q, *plant_data_.body, jac_, x_);
  else if (tip)
    x_ = body.tip_position(q, *plant_data_.body);
}

void Loop::true_signals(const Vec &q, const double *y) {
  const std::vector<int> &rows = law_->shape().rows;
  for (int r = 0; r < td_; ++r) true_[kMeasuredX][r] = x_[rows[r]];
  if (sensing_.motor_encoder && plant_.drive().flexible())  // θ, the motor encoder's angle
    true_[kMeasuredQ] =
        Eigen::Map<const Vec>(drive_state(y) + plant_.drive().part(Drive::kTheta).offset, nq_);
  else
    true_[kMeasuredQ] = q;
  true_[kMeasuredCurrent] = Eigen::Map<const Vec>(layout_.at(y, Segment::kCurrent), nv_);
}

void Loop::sensor_rates(const double *y, double *dy) const {
  for (int k = 0; k < 3; ++k) {
    const Chain &chain = sensing_.chain[k];
    if (chain.filter < 0) continue;
    for (int c = 0; c < chain.size; ++c)
      dy[chain.filter + c] = chain.bandwidth * (true_[k][c] - y[chain.filter + c]);
  }
}

void Loop::measure(long row, const double *y) {
  for (int k = 0; k < 3; ++k) {
    const Chain &chain = sensing_.chain[k];
    if (!needed_[k] && !sensing_.record[kMeasuredSlot[k]]) continue;
    const double *source = chain.filter >= 0 ? y + chain.filter : true_[k].data();
    chain.read(source, row, measured_[k].data());
  }
}

void Loop::measured_signals() {
  const unsigned f = law_->shape().feedback;
  if (f & kX) signals_.x = measured_[kMeasuredX];
  if (f & kQ) signals_.q = measured_[kMeasuredQ];
  if (f & kI) signals_.i = measured_[kMeasuredCurrent];
}

void Loop::ideal_rates(const double *qdot) {
  const unsigned f = law_->shape().feedback;
  if (f & kXDot) {  // Ẋ = J q̇
    const Eigen::Map<const Vec> v(qdot, nv_);
    const std::vector<int> &rows = law_->shape().rows;
    for (int r = 0; r < td_; ++r) signals_.x_dot[r] = jac_.row(rows[r]).dot(v);
  }
  if (f & kQDot) signals_.q_dot = Eigen::Map<const Vec>(qdot, nv_);
}

void Loop::estimated_rates() {
  if (rate_declared_[kMeasuredX]) signals_.x_dot = rate_[kMeasuredX];
  if (rate_declared_[kMeasuredQ]) signals_.q_dot = rate_[kMeasuredQ];
  if (rate_declared_[kMeasuredCurrent]) signals_.di = rate_[kMeasuredCurrent];
}

const LawInputs &Loop::law_inputs(int tick, double t, const double *y) {
  inputs_.t = t;
  inputs_.tick = tick;
  inputs_.tick_time = t0_ + 0.5 * dt_ * static_cast<double>(first_tick_ + tick);
  inputs_.xd = run_.inputs.xd + static_cast<long>(tick) * td_;
  inputs_.xd_dot = run_.inputs.xd_dot + static_cast<long>(tick) * td_;
  inputs_.signals = &signals_;
  inputs_.plant_jacobian = share_ ? &jac_ : nullptr;
  inputs_.state = layout_.at(y, Segment::kLawState);
  return inputs_;
}

void Loop::record(long row) const {
  const std::array<const Vec *, 6> seen{&signals_.x,     &signals_.q, &signals_.x_dot,
                                        &signals_.q_dot, &signals_.i, &signals_.di};
  for (int s = 0; s < 6; ++s) {
    if (!sensing_.record[s]) continue;
    const auto n = seen[s]->size();
    std::copy(seen[s]->data(), seen[s]->data() + n, sensing_.record[s] + row * n);
  }
}

}  // namespace lcp
