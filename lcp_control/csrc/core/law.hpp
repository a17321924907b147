// What a voltage law is to the engine: it declares its feedback and its state, and maps one
// evaluation's inputs to motor voltages, its state rate and diagnostics. A Law holds
// parameters only (runs may share one); each run brings the law's workspace. It is the
// compiled side of Python's Law, which builds one per run; Python sees it as
// lcp_control._engine.CompiledLaw.
#pragma once

#include <memory>
#include <vector>

#include "types.hpp"

namespace lcp {

// The signals of one evaluation: the law's declared ones, NaN elsewhere, so a law reading a
// signal it did not declare poisons its own output.
struct Signals {
  Vec x, q, x_dot, q_dot, i, di;
};

struct LawShape {
  unsigned feedback = 0;  // Signal bits
  int nq = 0, nv = 0, state_size = 0;
  std::vector<int> rows;  // task axes among (x, y, z)
  int task_dim() const { return static_cast<int>(rows.size()); }
};

struct LawInputs {
  double t = 0.0;  // [s]
  int tick = 0;    // index of t on the run's stage-time grid (tabulated functions of time)
  // t on the grid X_d, Ẋ_d and tabulated functions of time are sampled on, t₀ + tick·dt/2
  // (time_grid.py: tick_times, the run's ticks counted from its start) [s]
  double tick_time = 0.0;
  const double *xd = nullptr, *xd_dot = nullptr;  // X_d [m], Ẋ_d [m/s] (task rows)
  const Signals *signals = nullptr;
  const Mat6x *plant_jacobian = nullptr;  // the plant's tip J of this stage, when shared
  const double *state = nullptr;          // the law's state (state_size)
};

// What a law reports of one evaluation besides its voltages and state rate (which it writes
// to the caller's buffers): the recorded bound, ‖u_r‖ and singularity flag, and whether the
// voltage is finite. Python's LawOutput is the whole return value, voltages included.
struct LawDiagnostics {
  double bound = kNaN;           // η̂ or η used by u_r [V]
  double robust_voltage = kNaN;  // ‖u_r‖ [V]
  bool near_singular = false;
  bool non_finite = false;  // the voltage is not finite: the run stops there (a Python law's)
};

struct LawWorkspace {
  virtual ~LawWorkspace() = default;
};

// What a law shares between the runs it evaluates together (Law::evaluate_many), made once
// per lock-step group and worker (batch.cpp).
struct BatchWorkspace {
  virtual ~BatchWorkspace() = default;
};

// One evaluation a run waits for (integrator.hpp): its inputs and workspace, where the law
// writes its voltages (nv) and state rate (state_size), and what it returned.
class Law;
struct LawCall {
  const Law *law = nullptr;  // the run's law
  const LawInputs *in = nullptr;
  LawWorkspace *workspace = nullptr;
  double *volts = nullptr, *state_rate = nullptr;
  LawDiagnostics diagnostics;
};

class Law {
 public:
  explicit Law(LawShape shape) : shape_(std::move(shape)) {}
  virtual ~Law() = default;

  const LawShape &shape() const { return shape_; }
  virtual std::unique_ptr<LawWorkspace> make_workspace() const = 0;

  // Voltages v [V] (nv) and the state rate (state_size) at one evaluation.
  virtual LawDiagnostics evaluate(const LawInputs &in, LawWorkspace &workspace, double *state_rate,
                                  double *volts) const = 0;
  void evaluate(LawCall &call) const {
    call.diagnostics = evaluate(*call.in, *call.workspace, call.state_rate, call.volts);
  }

  // After each step of the state: keep it in its admissible set (the projection extension).
  virtual void constrain_state(Eigen::Ref<Vec> /*state*/) const {}
  // Whether the law may take the plant's tip Jacobian (its nominal kinematics are the plant's).
  virtual bool shares_plant_kinematics() const { return false; }
  // Stage ticks the law's tabulated functions of time cover (ξ); -1: any.
  virtual long covered_ticks() const { return -1; }

  // What the thread pool needs (batch.cpp). Runs whose laws give the same non-null group
  // (and share their controller's sample rate) advance in lock-step, and evaluate_many
  // evaluates them in one call; nullptr: every run is evaluated alone, by evaluate().
  virtual const void *batch_group() const { return nullptr; }
  // The workspace of evaluate_many for up to `capacity` calls.
  virtual std::unique_ptr<BatchWorkspace> make_batch_workspace(int /*capacity*/) const {
    return std::make_unique<BatchWorkspace>();
  }
  // The n calls of runs in this law's batch group (calls[r]->law may be another law of the
  // group), at one time: each call's volts, state_rate and diagnostics filled.
  virtual void evaluate_many(LawCall *const *calls, int n, BatchWorkspace & /*workspace*/) const {
    for (int r = 0; r < n; ++r) calls[r]->law->evaluate(*calls[r]);
  }

 private:
  LawShape shape_;
};

}  // namespace lcp
