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

void record_sample(const Run &run, long k, const Vec &q, const Vec &y, const Vec &volts,
                   const Vec3 &x, const LawOutput &out) {
  const Recording &rec = run.recording;
  const int nq = static_cast<int>(q.size()), nv = run.plant->nv();
  const int m = run.law->shape().state_size;
  Eigen::Map<Vec>(rec.q + k * nq, nq) = q;
  Eigen::Map<Vec>(rec.q_dot + k * nv, nv) = y.head(nv);
  Eigen::Map<Vec>(rec.current + k * nv, nv) = y.segment(nv, nv);
  if (m) Eigen::Map<Vec>(rec.state + k * m, m) = y.segment(2 * nv, m);
  Eigen::Map<Vec>(rec.voltage + k * nv, nv) = volts;
  Eigen::Map<Vec3>(rec.x + 3 * k) = x;
  rec.bound[k] = out.bound;
  rec.robust_voltage[k] = out.robust_voltage;
  rec.near_singular[k] = out.near_singular;
  const int ne = run.plant->extra_size();
  if (ne) Eigen::Map<Vec>(rec.plant_state + k * ne, ne) = y.segment(2 * nv + m, ne);
}

// Whether the run must stop at t: a non-finite state, or a joint far outside its limits.
bool diverged(Run &run, double t, const Vec &q, const Vec &y) {
  const int nv = run.plant->nv(), m = run.law->shape().state_size;
  const int ne = run.plant->extra_size();
  const int base = 2 * nv + m + ne, ny = static_cast<int>(y.size());
  int bad = 0;
  if (!q.allFinite()) bad |= kBadQ;
  if (!y.head(nv).allFinite()) bad |= kBadQDot;
  if (!y.segment(nv, nv).allFinite()) bad |= kBadCurrent;
  if (m && !y.segment(2 * nv, m).allFinite()) bad |= kBadLawState;
  if (ne && !y.segment(2 * nv + m, ne).allFinite()) bad |= kBadQDot;  // θ, θ̇ or the energies
  if (ny > base && !y.tail(ny - base).allFinite()) bad |= kBadSensorState;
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
  State(Run &run, double dt)
      : loop(run, dt), held(run.sensing.delay, run.plant->nv()) {}
  Loop loop;
  HeldVoltage held;
  Vec q, qs, q_next, y, ys, k1, k2, k3, k4, qdot2, qdot3, step, dq;
  Vec volts, scratch, pending, fresh;
  Vec3 x = Vec3::Zero();
  LawOutput out;
};

Integration::Integration(Run run, double t0, double dt, int steps, int check_every)
    : run_(std::move(run)), t0_(t0), dt_(dt), steps_(steps), check_every_(check_every),
      s_(std::make_unique<State>(run_, dt)) {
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
}

Integration::~Integration() = default;

int Integration::advance(int end) {
  State &s = *s_;
  Loop &loop = s.loop;
  if (stopped_) return 0;
  loop.rebind_law();  // a chunk may bring the law again, with its own tables
  const Plant &plant = *run_.plant;
  const RigidBody &body = plant.body();
  const Law &law = *run_.law;
  const int nv = plant.nv(), m = law.shape().state_size;
  const int every = run_.sensing.sample_every;
  const int begin = k_;
  const double half = 0.5 * dt_, sixth = dt_ / 6.0;
  Vec &q = s.q, &y = s.y, &k1 = s.k1, &k2 = s.k2, &k3 = s.k3, &k4 = s.k4, &ys = s.ys;
  int rows = 0;
  for (; k_ <= end; ++k_) {
    const int k = k_;
    if (k == end && end < steps_) break;  // the next chunk evaluates this sample
    const double t = t0_ + dt_ * k;
    const int tick = 2 * (k - begin);
    const long row = k - begin;
    if (loop.continuous()) {
      s.out = loop.stage(tick, row, t, q, y.data(), k1.data(), s.volts.data(), &s.x);
    } else {
      if (k % every == 0) {
        const int sample = k / every;
        if (m) {
          y.segment(2 * nv, m) += loop.period() * s.pending;  // P̂ of this sample (Euler)
          law.constrain_state(y.segment(2 * nv, m));
        }
        s.out = loop.sample(tick, sample - begin / every, t, q, y.data(), s.volts.data(),
                            s.fresh.data(), s.pending.data());
        s.held.push(sample, s.fresh, s.volts);
      }
      loop.hold(tick, t, q, y.data(), k1.data(), s.volts.data(), &s.x);
    }
    record_sample(run_, row, q, y, s.volts, s.x, s.out);
    rows = static_cast<int>(row) + 1;
    if (k == steps_) {
      stopped_ = true;
      break;
    }
    auto rates = [&](int stage_tick, double stage_t, const Vec &qq, const Vec &yy, Vec &dy) {
      if (loop.continuous())
        loop.stage(stage_tick, row, stage_t, qq, yy.data(), dy.data(), s.scratch.data(), nullptr);
      else
        loop.hold(stage_tick, stage_t, qq, yy.data(), dy.data(), s.volts.data(), nullptr);
    };
    ys = k1 * half + y;
    s.dq = y.head(nv) * half;
    body.integrate(q, s.dq, s.qs);
    rates(tick + 1, t + half, s.qs, ys, k2);
    s.qdot2 = ys.head(nv);
    ys = k2 * half + y;
    s.dq = s.qdot2 * half;
    body.integrate(q, s.dq, s.qs);
    rates(tick + 1, t + half, s.qs, ys, k3);
    s.qdot3 = ys.head(nv);
    ys = k3 * dt_ + y;
    s.dq = s.qdot3 * dt_;
    body.integrate(q, s.dq, s.qs);
    rates(tick + 2, t + dt_, s.qs, ys, k4);
    s.step = (y.head(nv) + 2.0 * (s.qdot2 + s.qdot3) + ys.head(nv)) * sixth;
    body.integrate(q, s.step, s.q_next);
    q = s.q_next;
    k2 += k3;
    k2 *= 2.0;
    k2 += k1;
    k2 += k4;
    k2 *= sixth;
    y += k2;
    if (m && loop.continuous()) law.constrain_state(y.segment(2 * nv, m));
    if ((k % check_every_ == 0 || k == steps_ - 1) && diverged(run_, t0_ + dt_ * (k + 1), q, y)) {
      stopped_ = true;
      ++k_;
      break;
    }
  }
  run_.outcome.samples += rows;
  return rows;
}

}  // namespace lcp
