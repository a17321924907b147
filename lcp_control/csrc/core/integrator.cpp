#include "integrator.hpp"

#include <vector>

namespace lcp {
namespace {

// The voltages of the last delay + 1 samples: a sample's voltage is applied `delay` samples
// after it was computed, zero until then.
class HeldVoltage {
 public:
  HeldVoltage(int delay, int nv) : delay_(delay), queue_(delay + 1, Vec::Zero(nv)) {}
  void push(long sample, const Vec &fresh, Vec &applied) {
    queue_[sample % (delay_ + 1)] = fresh;
    if (sample >= delay_) applied = queue_[(sample - delay_) % (delay_ + 1)];
  }

 private:
  int delay_;
  std::vector<Vec> queue_;
};

void record_sample(const BatchRun &run, const StateLayout &layout, long k, const Vec &q,
                   const Vec &y, const Vec &volts, const Vec3 &x,
                   const LawDiagnostics &diagnostics) {
  const Recording &rec = run.recording;
  const auto row = [&](double *buffer, Segment segment) {
    const int n = layout[segment].size;
    if (n) Eigen::Map<Vec>(buffer + k * n, n) = layout.of(y, segment);
  };
  const int nq = static_cast<int>(q.size()), nv = static_cast<int>(volts.size());
  Eigen::Map<Vec>(rec.q + k * nq, nq) = q;
  row(rec.q_dot, Segment::kQDot);
  row(rec.current, Segment::kCurrent);
  row(rec.state, Segment::kLawState);
  Eigen::Map<Vec>(rec.voltage + k * nv, nv) = volts;
  Eigen::Map<Vec3>(rec.x + 3 * k) = x;
  rec.bound[k] = diagnostics.bound;
  rec.robust_voltage[k] = diagnostics.robust_voltage;
  rec.near_singular[k] = diagnostics.near_singular;
  row(rec.drive_state, Segment::kDriveState);
}

// Whether the run must stop at t: a non-finite state (named by its segment), or a joint far
// outside its limits.
bool diverged(BatchRun &run, const StateLayout &layout, double t, const Vec &q, const Vec &y) {
  const int bad = (q.allFinite() ? 0 : kBadQ) | layout.non_finite(y);
  Outcome &outcome = run.outcome;
  if (bad) {
    outcome.failure = kNonFinite;
    outcome.index = bad;
    outcome.time = t;
    return true;
  }
  for (int j = 0; j < q.size(); ++j) {
    if (q[j] < run.inputs.lo[j] || q[j] > run.inputs.hi[j]) {
      outcome.failure = kOutsideLimits;
      outcome.index = j;
      outcome.value = q[j];
      outcome.time = t;
      return true;
    }
  }
  return false;
}

}  // namespace

// Everything the loop carries from one step, and one chunk, to the next.
struct Integration::State {
  State(BatchRun &run, double t0, double dt)
      : loop(run, t0, dt), held(run.sensing.delay, run.plant->nv()) {}
  Loop loop;
  HeldVoltage held;
  Vec q, qs, q_next, y, ys, k1, k2, k3, k4, qdot2, qdot3, step, dq;
  Vec volts, scratch, pending, fresh;
  Vec3 x = Vec3::Zero();
  LawDiagnostics diagnostics;
  LawCall call;
  double t = 0.0;  // of the step
  int tick = 0;
  long row = 0;
};

Integration::Integration(BatchRun run, double t0, double dt, int steps, int check_every)
    : run_(std::move(run)),
      t0_(t0),
      dt_(dt),
      steps_(steps),
      check_every_(check_every),
      s_(std::make_unique<State>(run_, t0, dt)) {
  const int nq = run_.plant->nq(), nv = run_.plant->nv(), m = run_.law->shape().state_size;
  State &s = *s_;
  s.q = run_.inputs.q0;
  s.qs.resize(nq);
  s.q_next.resize(nq);
  s.y = s.loop.initial_state(s.q);
  const auto ny = s.y.size();
  for (Vec *v : {&s.ys, &s.k1, &s.k2, &s.k3, &s.k4}) v->resize(ny);
  for (Vec *v : {&s.qdot2, &s.qdot3, &s.step, &s.dq, &s.scratch, &s.fresh}) v->resize(nv);
  s.volts = Vec::Zero(nv);
  s.pending = Vec::Zero(m);
  // a run that starts from a non-finite state stops at once, the segment named
  stopped_ = diverged(run_, s.loop.layout(), t0_, s.q, s.y);
}

Integration::~Integration() = default;

int Integration::advance(int end) {
  const Law &law = *run_.law;
  while (LawCall *call = next(end)) law.evaluate(*call);
  return finish_chunk();
}

void Integration::begin_chunk() {
  s_->loop.rebind_law();  // a chunk may bring the law again, with its own tables
  s_->call.workspace = &s_->loop.law_workspace();
  s_->call.law = run_.law.get();
  s_->loop.start_chunk(2L * k_);
  begin_ = k_;
  rows_ = 0;
  in_chunk_ = true;
}

int Integration::finish_chunk() {
  in_chunk_ = false;
  run_.outcome.samples += rows_;
  return rows_;
}

bool Integration::stop_on_voltage() {
  if (!s_->call.diagnostics.non_finite) return false;
  run_.outcome.failure = kNonFinite;
  run_.outcome.index = kBadVoltage;
  run_.outcome.time = s_->call.in->t;
  stopped_ = true;
  phase_ = Phase::kStep;
  return true;
}

// Stage `stage` (2, 3 or 4) of RK4 from the rates of the one before: its point
// (q ⊕ c·q̇, y + c·k), the law's inputs there. Stage 4 is at t + dt, the others at t + dt/2.
LawCall *Integration::stage_call(int stage) {
  State &s = *s_;
  const StateLayout &layout = s.loop.layout();
  const double c = stage == 4 ? dt_ : 0.5 * dt_;
  const Vec &rate = stage == 2 ? s.k1 : stage == 3 ? s.k2 : s.k3;
  Vec &dy = stage == 2 ? s.k2 : stage == 3 ? s.k3 : s.k4;
  if (stage == 2)
    s.dq = layout.of(s.y, Segment::kQDot) * c;
  else
    s.dq = (stage == 3 ? s.qdot2 : s.qdot3) * c;
  s.ys = rate * c + s.y;
  run_.plant->body().integrate(s.q, s.dq, s.qs);
  s.call.in = &s.loop.stage_inputs(s.tick + (stage == 4 ? 2 : 1), s.row, s.t + c, s.qs, s.ys.data(),
                                   dy.data(), false);
  s.call.volts = s.scratch.data();
  s.call.state_rate = layout.at(dy.data(), Segment::kLawState);
  return &s.call;
}

LawCall *Integration::next(int end) {
  State &s = *s_;
  Loop &loop = s.loop;
  const StateLayout &layout = loop.layout();
  if (!in_chunk_) begin_chunk();
  for (;;) {
    switch (phase_) {
      case Phase::kStep: {
        if (stopped_ || k_ > end || (k_ == end && end < steps_))
          return nullptr;  // the next chunk evaluates step `end`
        s.t = t0_ + dt_ * k_;
        s.tick = 2 * (k_ - begin_);
        s.row = k_ - begin_;
        if (loop.continuous()) {
          s.call.in = &loop.stage_inputs(s.tick, s.row, s.t, s.q, s.y.data(), s.k1.data(), true);
          s.call.volts = s.volts.data();
          s.call.state_rate = layout.at(s.k1.data(), Segment::kLawState);
          phase_ = Phase::kStage1;
          return &s.call;
        }
        const int every = run_.sensing.sample_every;
        if (k_ % every == 0) {
          if (layout[Segment::kLawState].size) {
            auto law_state = layout.of(s.y, Segment::kLawState);
            law_state += loop.period() * s.pending;  // P̂ of this sample (Euler)
            run_.law->constrain_state(law_state);
          }
          s.call.in = &loop.sample_inputs(s.tick, k_ / every - begin_ / every, s.t, s.q, s.y.data(),
                                          s.volts.data());
          s.call.volts = s.fresh.data();
          s.call.state_rate = s.pending.data();
          phase_ = Phase::kSample;
          return &s.call;
        }
        hold_step();
        break;
      }
      case Phase::kSample:
        if (stop_on_voltage()) return nullptr;
        s.diagnostics = s.call.diagnostics;
        s.held.push(k_ / run_.sensing.sample_every, s.fresh, s.volts);
        hold_step();
        break;
      case Phase::kStage1:
        if (stop_on_voltage()) return nullptr;
        s.diagnostics = s.call.diagnostics;
        loop.stage_rates(s.tick, s.row, s.t, s.q, s.y.data(), s.k1.data(), s.volts.data(), &s.x);
        record_sample(run_, layout, s.row, s.q, s.y, s.volts, s.x, s.diagnostics);
        rows_ = static_cast<int>(s.row) + 1;
        if (k_ == steps_) {
          stopped_ = true;
          phase_ = Phase::kStep;
          return nullptr;
        }
        phase_ = Phase::kStage2;
        return stage_call(2);
      case Phase::kStage2:
        if (stop_on_voltage()) return nullptr;
        loop.stage_rates(s.tick + 1, s.row, s.t + 0.5 * dt_, s.qs, s.ys.data(), s.k2.data(),
                         s.scratch.data(), nullptr);
        s.qdot2 = layout.of(s.ys, Segment::kQDot);
        phase_ = Phase::kStage3;
        return stage_call(3);
      case Phase::kStage3:
        if (stop_on_voltage()) return nullptr;
        loop.stage_rates(s.tick + 1, s.row, s.t + 0.5 * dt_, s.qs, s.ys.data(), s.k3.data(),
                         s.scratch.data(), nullptr);
        s.qdot3 = layout.of(s.ys, Segment::kQDot);
        phase_ = Phase::kStage4;
        return stage_call(4);
      case Phase::kStage4:
        if (stop_on_voltage()) return nullptr;
        loop.stage_rates(s.tick + 2, s.row, s.t + dt_, s.qs, s.ys.data(), s.k4.data(),
                         s.scratch.data(), nullptr);
        finish_step();
        break;
    }
  }
}

// A step of digital control: RK4 under the held voltage, the sample recorded at its start.
void Integration::hold_step() {
  State &s = *s_;
  Loop &loop = s.loop;
  const RigidBody &body = run_.plant->body();
  const StateLayout &layout = loop.layout();
  const double half = 0.5 * dt_;
  loop.hold(s.tick, s.t, s.q, s.y.data(), s.k1.data(), s.volts.data(), &s.x);
  record_sample(run_, layout, s.row, s.q, s.y, s.volts, s.x, s.diagnostics);
  rows_ = static_cast<int>(s.row) + 1;
  if (k_ == steps_) {
    stopped_ = true;
    phase_ = Phase::kStep;
    return;
  }
  s.ys = s.k1 * half + s.y;
  s.dq = layout.of(s.y, Segment::kQDot) * half;
  body.integrate(s.q, s.dq, s.qs);
  loop.hold(s.tick + 1, s.t + half, s.qs, s.ys.data(), s.k2.data(), s.volts.data(), nullptr);
  s.qdot2 = layout.of(s.ys, Segment::kQDot);
  s.ys = s.k2 * half + s.y;
  s.dq = s.qdot2 * half;
  body.integrate(s.q, s.dq, s.qs);
  loop.hold(s.tick + 1, s.t + half, s.qs, s.ys.data(), s.k3.data(), s.volts.data(), nullptr);
  s.qdot3 = layout.of(s.ys, Segment::kQDot);
  s.ys = s.k3 * dt_ + s.y;
  s.dq = s.qdot3 * dt_;
  body.integrate(s.q, s.dq, s.qs);
  loop.hold(s.tick + 2, s.t + dt_, s.qs, s.ys.data(), s.k4.data(), s.volts.data(), nullptr);
  finish_step();
}

void Integration::finish_step() {
  State &s = *s_;
  const StateLayout &layout = s.loop.layout();
  const int k = k_;
  phase_ = Phase::kStep;
  if (stopped_) return;  // the final sample, recorded
  const double sixth = dt_ / 6.0;
  s.step = (layout.of(s.y, Segment::kQDot) + 2.0 * (s.qdot2 + s.qdot3) +
            layout.of(s.ys, Segment::kQDot)) *
           sixth;
  run_.plant->body().integrate(s.q, s.step, s.q_next);
  s.q = s.q_next;
  s.k2 += s.k3;
  s.k2 *= 2.0;
  s.k2 += s.k1;
  s.k2 += s.k4;
  s.k2 *= sixth;
  s.y += s.k2;
  if (layout[Segment::kLawState].size && s.loop.continuous())
    run_.law->constrain_state(layout.of(s.y, Segment::kLawState));
  ++k_;
  if ((k % check_every_ == 0 || k == steps_ - 1) &&
      diverged(run_, layout, t0_ + dt_ * (k + 1), s.q, s.y))
    stopped_ = true;
}

}  // namespace lcp
