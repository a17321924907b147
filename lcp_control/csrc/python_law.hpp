// The adapter for a law written in Python for one run (controllers/controller.py:
// Controller.law): the engine calls it back at every evaluation, holding the GIL for the call,
// with exactly the declared feedback.
#pragma once

#include <pybind11/pytypes.h>

#include "law.hpp"

namespace lcp {

class PythonLaw : public Law {
 public:
  PythonLaw(LawShape shape, pybind11::object callback);
  ~PythonLaw() override;

  int kind() const override;
  std::unique_ptr<LawWorkspace> make_workspace() const override;
  LawOutput evaluate(const LawInputs &in, LawWorkspace &workspace, double *state_rate,
                     double *volts) const override;

 private:
  pybind11::object callback_;  // (tick, t, xd, xd_dot, x, q, x_dot, q_dot, i, di, state)
};

}  // namespace lcp
