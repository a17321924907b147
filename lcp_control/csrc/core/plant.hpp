// The electric plant of one run: the true rigid body with rotor armature J_m/r², and one
// PM-DC motor per joint; from `switch_time` on, optionally a second rigid body (the same arm
// carrying a payload).
//
//   (D + J_m r⁻²) q̈ + C q̇ + G = K_b r⁻¹ I_a − (B_m r⁻² + d) q̇          eq. (2) divided by r
//   L İ_a = sat(v) − φ − R I_a − K_b r⁻¹ q̇                              eq. (4)
//
// With a Drive (drive.hpp), the joint friction τ_f(q̇) is subtracted from the right side of
// eq. (2) (LuGre's τ_f(q̇, z) with ż among the drive's states); a flexible drive replaces the
// rigid gear by Spong's spring: eq. (2) splits into the link's and the rotor's equation, coupled by
// τ_s, and the back-EMF of eq. (4) is K_b r⁻¹ θ̇.
//
// A Plant holds parameters only, so runs may share it; PlantData is one run's workspace.
#pragma once

#include <algorithm>
#include <memory>

#include "drive.hpp"
#include "rigid_body.hpp"

namespace lcp {

struct MotorArrays {  // per joint, size nv
  Vec k_r;            // K_b r⁻¹ [N·m/A or N/A]
  Vec damping;        // B_m r⁻² + d [N·m·s/rad or N·s/m]
  Vec resistance;     // R [Ω]
  Vec inductance;     // L [H]
  Vec v_max;          // voltage limit [V]
};

struct PlantData {
  BodyDataPtr body, after;
  Vec tau;
};

class Plant {
 public:
  Plant(const BodyArrays &body, const MotorArrays &motors, const BodyArrays *after = nullptr,
        double switch_time = kInf, const DriveArrays &drive = DriveArrays());

  int nq() const { return body_.nq(); }
  int nv() const { return body_.nv(); }
  const RigidBody &body() const { return body_; }
  const Drive &drive() const { return drive_; }
  // The drive's states beyond (q, q̇, I_a): the drive state of y (drive.hpp, state_layout.hpp).
  int drive_state_size() const { return drive_.state_size(); }
  PlantData make_data() const;

  // The rigid body in force at time t, and its workspace.
  const RigidBody &body_at(double t) const { return after_ && t >= switch_time_ ? *after_ : body_; }
  BodyData &data_at(double t, PlantData &data) const {
    return after_ && t >= switch_time_ ? *data.after : *data.body;
  }

  // (q̈, İ_a) at time t for q̇ = qdot, I_a = current and a commanded voltage, saturated at
  // ±v_max; φ (or nullptr) is subtracted. `drive_state` and `drive_rate` are the drive's
  // states and their rates (drive_state_size() of them; nullptr when there are none).
  // mechanics() and then circuit() of one state.
  void rates(double t, const VecRef &q, const double *qdot, const double *current,
             const double *volts, const double *phi, PlantData &data, double *qddot, double *di,
             const double *drive_state = nullptr, double *drive_rate = nullptr) const;

  // Eq. (2) with the drive: q̈ and the drive state's rates but ∫ u·I_a's. None of it depends
  // on the voltage, so the loop runs it before the law, and takes the tip's J and X (`jac`,
  // `tip`; nullptr: not wanted) from its ABA (RigidBody::forward_dynamics).
  void mechanics(double t, const VecRef &q, const double *qdot, const double *current,
                 PlantData &data, double *qddot, const double *drive_state = nullptr,
                 double *drive_rate = nullptr, Mat6x *jac = nullptr, Vec3 *tip = nullptr) const;
  // Eq. (4): İ_a under the commanded voltage, and ∫ u·I_a's rate into `drive_rate` (after
  // mechanics() of the same state wrote the other terms; nullptr: İ_a only).
  void circuit(const double *volts, const double *phi, const double *qdot, const double *current,
               double *di, const double *drive_state = nullptr, double *drive_rate = nullptr) const;

 private:
  void flexible_mechanics(double t, const VecRef &q, const double *qdot, const double *current,
                          PlantData &data, double *qddot, const double *drive_state,
                          double *drive_rate, Mat6x *jac, Vec3 *tip) const;
  // u_k = sat(v_k) − φ_k [V], the voltage across the armature circuit of eq. (4)
  double voltage(int k, const double *volts, const double *phi) const {
    double u = std::min(std::max(volts[k], -v_max_[k]), v_max_[k]);
    if (phi) u -= phi[k];
    return u;
  }

  RigidBody body_;
  std::unique_ptr<RigidBody> after_;
  double switch_time_ = kInf;
  Drive drive_;
  Vec resistance_;
  Vec k_r_, damping_, inv_l_, v_max_, kr_over_l_, r_over_l_;
};

}  // namespace lcp
