// A law written in Python (lcp_control/controllers/python_law.py). The engine computes the
// inputs it declares on its nominal model, as the compiled laws do (task_space_law.hpp: Ĵ, X̃,
// μ = X̃ᵀĴK̂_r⁻¹, Ĵ⁻¹(Ẋ_d + K_p X̃) through the shared damped solver), and hands them with the
// declared feedback to Python as arrays over runs: one run at a time (`evaluate`), or the runs
// of a lock-step group at once (`evaluate_many`, batch.cpp).
//
// The protocol is by name. The Python side is a factory: callback(inputs) → caller, where
// `inputs` maps each input's name to the buffer (capacity × its shape per run) the engine
// writes: the declared feedback ("x", "q", "x_dot", "q_dot", "i", "di"), "xd", "xd_dot",
// "state", the declared provided inputs ("jacobian", "error", "mu", "rate_command") with
// "near_singular", and with tags "tag" (each row's law). caller(t, n) evaluates the first n
// rows at t = LawInputs::tick_time (the grid X_d and the compiled laws' tables are sampled
// on; every row of one call shares it) and returns a dict of named outputs: "voltage"
// (n, nv) [V], "state_rate" (n, state_size), "bound" (n,) [V] and "robust_voltage" (n,) [V].
#pragma once

#include <pybind11/pytypes.h>

#include <memory>

#include "core/task_space_law.hpp"

namespace lcp {

class PythonLaw : public Law {
 public:
  // `provided`: Provided bits; `terms`: the task-space law whose terms they are (nullptr
  // without any). `batched`: the runs sharing `callback` may be evaluated together.
  // `tag`: which Python law of a shared callback this is (its row in the callback's
  // per-run parameters, python_law.py), or -1.
  PythonLaw(LawShape shape, unsigned provided, std::unique_ptr<TaskSpaceLaw> terms,
            pybind11::object callback, bool batched, long tag);
  ~PythonLaw() override;

  std::unique_ptr<LawWorkspace> make_workspace() const override;
  LawDiagnostics evaluate(const LawInputs &in, LawWorkspace &workspace, double *state_rate,
                          double *volts) const override;
  bool shares_plant_kinematics() const override;

  // The runs of one Python law instance (its callback) form a batch group when batched.
  const void *batch_group() const override { return batched_ ? callback_.ptr() : nullptr; }
  // The input buffers and the caller for up to `capacity` runs. Takes the GIL.
  std::unique_ptr<BatchWorkspace> make_batch_workspace(int capacity) const override;
  // n calls of runs whose laws share this one's callback, in one Python call; each row's
  // provided inputs come from its own law's terms. Takes the GIL for the call only.
  void evaluate_many(LawCall *const *calls, int n, BatchWorkspace &workspace) const override;

 private:
  unsigned provided_;
  std::unique_ptr<TaskSpaceLaw> terms_;
  pybind11::object callback_;
  bool batched_;
  long tag_;
};

}  // namespace lcp
