// RK4 with a fixed step on y = (q̇, I_a, law state, sensor and estimator states) and q; q
// advances on the joint manifold (RigidBody::integrate), so joints with nq ≠ nv are exact.
// Continuous-time law: evaluated at every stage. Digital control: evaluated once per sample,
// its voltage held (zero-order hold) while RK4 integrates the plant, its state advanced at the
// samples by P̂ ← P̂ + T_s dP̂/dt (explicit Euler at the sample rate, the same for every law).
#pragma once

#include "run.hpp"

namespace lcp {

// Advance `run` from t0 for `steps` steps of dt, recording every sample; a run whose state
// becomes non-finite or whose q leaves its box (checked every `check_every` steps) stops
// there, its outcome saying why.
void integrate_run(Run &run, double t0, double dt, int steps, int check_every);

}  // namespace lcp
