// RK4 with a fixed step on y (state_layout.hpp: q̇, I_a, law state, drive state, sensor filters,
// estimator states) and q; q advances on the joint manifold (RigidBody::integrate), so joints
// with nq ≠ nv are exact.
// Continuous-time law: evaluated at every stage. Digital control: evaluated once per sample,
// its voltage held (zero-order hold) while RK4 integrates the plant, its state advanced at the
// samples by P̂ ← P̂ + T_s dP̂/dt (explicit Euler at the sample rate, the same for every law).
//
// A run advances chunk by chunk. Each chunk brings its own tables (X_d, Ẋ_d, φ, the law's ξ,
// the sensors' noise) on its own stage ticks 0..2(end − begin), and its own recording rows, so
// a run of any length needs the memory of one chunk. The state carried from chunk to chunk is
// the whole state of the loop (q, y, the held voltages, the sensors and estimators), so a run
// cut into chunks is the same run, sample for sample, as the run in one piece.
#pragma once

#include <memory>
#include <vector>

#include "batch_run.hpp"
#include "loop.hpp"

namespace lcp {

class Integration {
 public:
  // `run` holds the first chunk's tables; `steps` is the whole run's length.
  Integration(BatchRun run, double t0, double dt, int steps, int check_every);
  ~Integration();

  BatchRun &run() { return run_; }
  // The steps from where the run stands to end − 1, with the tables now in run(), recording
  // the sample at the start of each (local rows from 0) and, at end == steps, the final
  // sample. Returns the rows recorded. A run whose state becomes non-finite or whose q leaves its
  // box (checked every `check_every` steps) stops there, its outcome saying why.
  int advance(int end);

  // advance() in the hands of the caller, for laws that evaluate many runs at once: the next
  // law evaluation the run waits for before step `end`, or nullptr when the chunk is done.
  // The caller evaluates it (fills call->volts, ->state_rate and ->diagnostics) and asks
  // again; the steps in between are the same arithmetic as advance(). Then finish_chunk()
  // gives the rows.
  LawCall *next(int end);
  int finish_chunk();

  bool stopped() const { return stopped_; }

 private:
  // Where a step is, between the law's evaluations: before it, after the law at RK4 stage
  // 1..4 of a continuous-time law, or after a digital controller's sample.
  enum class Phase { kStep, kStage1, kStage2, kStage3, kStage4, kSample };
  struct State;
  void begin_chunk();
  LawCall *stage_call(int stage);  // the law's evaluation at RK4 stage `stage` (2..4)
  void hold_step();                // the RK4 stages of a step under a held voltage
  void finish_step();              // q, y after the step; the divergence check
  bool stop_on_voltage();          // a non-finite voltage of the law stops the run

  BatchRun run_;
  double t0_, dt_;
  int steps_, check_every_, k_ = 0;
  bool stopped_ = false, in_chunk_ = false;
  Phase phase_ = Phase::kStep;
  int begin_ = 0, rows_ = 0;
  std::unique_ptr<State> s_;
};

}  // namespace lcp
