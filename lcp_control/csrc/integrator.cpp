#include "integrator.hpp"

#include <vector>

#include "loop.hpp"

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
}

// Whether the run must stop at t: a non-finite state, or a joint far outside its limits.
bool diverged(Run &run, double t, const Vec &q, const Vec &y) {
  const int nv = run.plant->nv(), m = run.law->shape().state_size;
  const int base = 2 * nv + m, ny = static_cast<int>(y.size());
  int bad = 0;
  if (!q.allFinite()) bad |= kBadQ;
  if (!y.head(nv).allFinite()) bad |= kBadQDot;
  if (!y.segment(nv, nv).allFinite()) bad |= kBadCurrent;
  if (m && !y.segment(2 * nv, m).allFinite()) bad |= kBadLawState;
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

void integrate_run(Run &run, double t0, double dt, int steps, int check_every) {
  const Plant &plant = *run.plant;
  const RigidBody &body = plant.body();
  const Law &law = *run.law;
  const int nq = plant.nq(), nv = plant.nv(), m = law.shape().state_size;
  Loop loop(run, dt);
  Vec q = run.inputs.q0, qs(nq), q_next(nq);
  Vec y = loop.initial_state(q);
  const int ny = static_cast<int>(y.size());
  Vec ys(ny), k1(ny), k2(ny), k3(ny), k4(ny), qdot2(nv), qdot3(nv), step(nv), dq(nv);
  Vec volts = Vec::Zero(nv), scratch(nv), pending = Vec::Zero(m), fresh(nv);
  const int every = run.sensing.sample_every;
  HeldVoltage held(run.sensing.delay, nv);
  const double half = 0.5 * dt, sixth = dt / 6.0;
  Vec3 x;
  LawOutput out;
  int k = 0;
  for (k = 0; k <= steps; ++k) {
    const double t = t0 + dt * k;
    const int tick = 2 * k;
    if (loop.continuous()) {
      out = loop.stage(tick, k, t, q, y.data(), k1.data(), volts.data(), &x);
    } else {
      if (k % every == 0) {
        const int s = k / every;
        if (m) {
          y.segment(2 * nv, m) += loop.period() * pending;  // P̂ of this sample (Euler)
          law.constrain_state(y.segment(2 * nv, m));
        }
        out = loop.sample(tick, s, t, q, y.data(), volts.data(), fresh.data(), pending.data());
        held.push(s, fresh, volts);
      }
      loop.hold(tick, t, q, y.data(), k1.data(), volts.data(), &x);
    }
    record_sample(run, k, q, y, volts, x, out);
    if (k == steps) break;
    auto rates = [&](int stage_tick, double stage_t, const Vec &qq, const Vec &yy, Vec &dy) {
      if (loop.continuous())
        loop.stage(stage_tick, k, stage_t, qq, yy.data(), dy.data(), scratch.data(), nullptr);
      else
        loop.hold(stage_tick, stage_t, qq, yy.data(), dy.data(), volts.data(), nullptr);
    };
    ys = k1 * half + y;
    dq = y.head(nv) * half;
    body.integrate(q, dq, qs);
    rates(tick + 1, t + half, qs, ys, k2);
    qdot2 = ys.head(nv);
    ys = k2 * half + y;
    dq = qdot2 * half;
    body.integrate(q, dq, qs);
    rates(tick + 1, t + half, qs, ys, k3);
    qdot3 = ys.head(nv);
    ys = k3 * dt + y;
    dq = qdot3 * dt;
    body.integrate(q, dq, qs);
    rates(tick + 2, t + dt, qs, ys, k4);
    step = (y.head(nv) + 2.0 * (qdot2 + qdot3) + ys.head(nv)) * sixth;
    body.integrate(q, step, q_next);
    q = q_next;
    k2 += k3;
    k2 *= 2.0;
    k2 += k1;
    k2 += k4;
    k2 *= sixth;
    y += k2;
    if (m && loop.continuous()) law.constrain_state(y.segment(2 * nv, m));
    if ((k % check_every == 0 || k == steps - 1) && diverged(run, t0 + dt * (k + 1), q, y)) break;
  }
  run.outcome.samples = k + 1;
}

}  // namespace lcp
