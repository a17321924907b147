// The closed loop of one run at one evaluation: the plant's state is measured (sensing.hpp),
// rates are estimated, the law evaluated and the plant's rates computed. The integrator
// (integrator.hpp) calls `stage` at every RK4 stage for a continuous-time law, or `sample`
// once per controller sample and `hold` at the stages between.
//
// The integrated state y = (q̇, I_a, law state, drive states, sensor states, estimator states).
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "run.hpp"

namespace lcp {

class Loop {
 public:
  Loop(Run &run, double dt);

  // y at the start: sensors at rest on the initial signals, a dirty derivative from 0.
  Vec initial_state(const Vec &q);

  // Continuous-time law: dy/dt into dy and the commanded voltage into volts, at a stage.
  // `record_x`, when given, receives the tip position (and the law's signals are recorded).
  LawOutput stage(int tick, long row, double t, const Vec &q, const double *y, double *dy,
                  double *volts, Vec3 *record_x);

  // Digital control between samples: the plant and the sensors under the held voltage.
  void hold(int tick, double t, const Vec &q, const double *y, double *dy, const double *volts,
            Vec3 *record_x);

  // Digital control at sample `row`: measure, estimate, evaluate the law once. `held` is the
  // voltage applied until now; the law's voltage goes to volts, its state rate to state_rate.
  LawOutput sample(int tick, long row, double t, const Vec &q, const double *y,
                   const double *held, double *volts, double *state_rate);

  // Take the run's law again (a new chunk's, with its own tables); the same shape.
  void rebind_law();

  bool continuous() const { return continuous_; }
  double period() const { return period_; }

 private:
  bool has_filters() const;
  const double *phi(int tick) const;
  const double *drive_state(const double *y) const { return drive_size_ ? y + drive_ : nullptr; }
  double *drive_rate(double *dy) const { return drive_size_ ? dy + drive_ : nullptr; }
  void kinematics(const Vec &q, bool jacobian, bool tip);
  void true_signals(const Vec &q, const double *y);
  void sensor_rates(const double *y, double *dy) const;
  void measure(long row, const double *y);
  void measured_signals();
  void ideal_rates(const double *qdot);
  void estimated_rates();
  LawOutput evaluate(int tick, double t, const double *y, double *state_rate, double *volts);
  void record(long row) const;

  const Run &run_;
  const Plant &plant_;
  const Law *law_;
  Sensing &sensing_;
  PlantData plant_data_;
  std::unique_ptr<LawWorkspace> law_data_;
  int nv_, nq_, td_;
  int drive_ = 0, drive_size_ = 0;  // offset and size of the drive's states in y (plant.hpp)
  Mat6x jac_;
  Vec3 x_ = Vec3::Zero();
  Vec di_, qddot_, di_scratch_, drive_scratch_;
  Signals signals_;
  // per measured signal (Measured): its true value, its measurement, its estimated rate
  std::array<Vec, 3> true_, measured_, rate_;
  std::vector<Differentiator> differentiators_;
  std::array<int, 3> estimator_state_{-1, -1, -1};  // offset in y of a dirty derivative's state
  std::array<bool, 3> rate_declared_{}, needed_{};
  bool need_tip_ = false, need_jacobian_ = false, continuous_ = true, share_ = false;
  double period_ = 0.0;
};

}  // namespace lcp
