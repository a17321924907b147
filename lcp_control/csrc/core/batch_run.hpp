// One run of a batch (batch.hpp) as the engine advances it: its plant and law, its inputs on
// the stage-time grid, where it records, and how it ended. The buffers belong to the caller
// (numpy arrays that outlive the run). Not Python's Run (the experiment's built run): this is
// the engine's record of one run's simulation in a batch.
#pragma once

#include <memory>

#include "codes.hpp"
#include "law.hpp"
#include "plant.hpp"
#include "sensing.hpp"

namespace lcp {

struct RunInputs {
  // on the stage grid: tick 2k, 2k + 1, 2k + 2 are t_k, t_k + dt/2, t_k + dt of step k
  const double *xd = nullptr, *xd_dot = nullptr;  // ticks × task_dim [m], [m/s]
  const double *phi = nullptr;                    // ticks × nv [V], or nullptr
  const double *lo = nullptr, *hi = nullptr;      // divergence box of q (nq)
  Vec q0, y0;  // q(0); y's first segments at t0 (state_layout.hpp: StateLayout::initial_size)
};

// One row per sample k = 0..steps.
struct Recording {
  double *q = nullptr, *q_dot = nullptr, *current = nullptr, *state = nullptr, *voltage = nullptr,
         *x = nullptr, *bound = nullptr, *robust_voltage = nullptr;
  bool *near_singular = nullptr;
  double *drive_state = nullptr;  // Plant::drive_state_size() per row, or nullptr
};

struct Outcome {
  int samples = 0;         // rows recorded
  int failure = kRunning;  // Failure
  int index = -1;          // NonFinite bits, or the joint outside its limits
  double time = 0.0, value = 0.0;
};

struct BatchRun {
  std::shared_ptr<const Plant> plant;
  std::shared_ptr<const Law> law;
  RunInputs inputs;
  Sensing sensing;
  Recording recording;
  Outcome outcome;
};

}  // namespace lcp
