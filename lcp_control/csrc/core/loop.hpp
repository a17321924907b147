// The closed loop of one run at one evaluation: the plant's state is measured (sensing.hpp),
// rates are estimated, the law evaluated and the plant's rates computed. The integrator
// (integrator.hpp) calls `stage_inputs`, evaluates the law, and calls `stage_rates` at every
// RK4 stage of a continuous-time law; under digital control it calls `sample_inputs` once per
// controller sample and `hold` at every RK4 stage.
//
// The integrated state y is laid out by the loop's StateLayout (state_layout.hpp).
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "batch_run.hpp"
#include "state_layout.hpp"

namespace lcp {

class Loop {
 public:
  Loop(BatchRun &run, double t0, double dt);

  // y at the start: sensors at rest on the initial signals, a dirty derivative from 0.
  Vec initial_state(const Vec &q);

  // Continuous-time law, one RK4 stage in two halves around the law's evaluation:
  // `stage_inputs` measures the state and gives the law's inputs (its sensor and estimator
  // rates go into dy); `stage_rates` takes the law's voltage and writes the plant's rates into
  // dy. `record` (the stage of a recorded sample) asks for the tip position and the law's
  // signals to be kept; the tip goes to *record_x.
  const LawInputs &stage_inputs(int tick, long row, double t, const Vec &q, const double *y,
                                double *dy, bool record);
  void stage_rates(int tick, long row, double t, const Vec &q, const double *y, double *dy,
                   const double *volts, Vec3 *record_x);

  // Digital control between samples: the plant and the sensors under the held voltage.
  void hold(int tick, double t, const Vec &q, const double *y, double *dy, const double *volts,
            Vec3 *record_x);

  // Digital control at sample `row`: measure and estimate; the law's inputs for its one
  // evaluation of the sample. `held` is the voltage applied until now.
  const LawInputs &sample_inputs(int tick, long row, double t, const Vec &q, const double *y,
                                 const double *held);

  // The workspace the law evaluates in.
  LawWorkspace &law_workspace() { return *law_data_; }
  // Where each segment of y lies (complete once initial_state has run).
  const StateLayout &layout() const { return layout_; }

  // Take the run's law again (a new chunk's, with its own tables); the same shape.
  void rebind_law();
  // The run's tick of the chunk's tick 0 (2 × its first step), for LawInputs::tick_time.
  void start_chunk(long first_tick) { first_tick_ = first_tick; }

  bool continuous() const { return continuous_; }
  double period() const { return period_; }

 private:
  bool has_filters() const;
  const double *phi(int tick) const;
  // The plant's mechanics at y into dy (q̈, the drive state's rates), with the tip's J and X
  // into jac_ and x_ as asked; then its circuit under `volts` (İ_a, ∫ u·I_a's rate).
  void mechanics(double t, const Vec &q, const double *y, double *dy, bool jacobian, bool tip);
  void circuit(int tick, const double *y, const double *volts, double *dy) const;
  bool has_drive_state() const { return layout_[Segment::kDriveState].size > 0; }
  const double *drive_state(const double *y) const {
    return has_drive_state() ? layout_.at(y, Segment::kDriveState) : nullptr;
  }
  double *drive_rate(double *dy) const {
    return has_drive_state() ? layout_.at(dy, Segment::kDriveState) : nullptr;
  }
  void kinematics(const Vec &q, bool jacobian, bool tip);
  void true_signals(const Vec &q, const double *y);
  void sensor_rates(const double *y, double *dy) const;
  void measure(long row, const double *y);
  void measured_signals();
  void ideal_rates(const double *qdot);
  void estimated_rates();
  const LawInputs &law_inputs(int tick, double t, const double *y);
  void record(long row) const;

  const BatchRun &run_;
  const Plant &plant_;
  const Law *law_;
  Sensing &sensing_;
  PlantData plant_data_;
  std::unique_ptr<LawWorkspace> law_data_;
  int nv_, nq_, td_;
  StateLayout layout_;
  Mat6x jac_;
  Vec3 x_ = Vec3::Zero();
  Vec di_, di_scratch_;
  Signals signals_;
  LawInputs inputs_;
  // per measured signal (Measured): its true value, its measurement, its estimated rate
  std::array<Vec, 3> true_, measured_, rate_;
  std::vector<Differentiator> differentiators_;
  std::array<int, 3> estimator_state_{-1, -1, -1};  // offset in y of a dirty derivative's state
                                                    // (in the estimator states)
  std::array<bool, 3> rate_declared_{}, needed_{};
  bool need_tip_ = false, need_jacobian_ = false, continuous_ = true, share_ = false;
  double period_ = 0.0, t0_ = 0.0, dt_ = 0.0;
  long first_tick_ = 0;
};

}  // namespace lcp
