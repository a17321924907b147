// The drive between a motor and its joint, beyond the ideal gear of eq. (2): joint friction and
// Spong's flexible joint with backlash. Every value is on the joint side (drive.py reflects the
// motor-side parameters through the gear r: torque / r, velocity · r, stiffness / r²).
//
// Friction (per joint), regularised so that a fixed-step RK4 integrates it (drive.py states
// the scale v_ε and its stability limit at dt):
//     τ_f(v) = (F_c + (F_s − F_c) e^{−(v/v_s)²}) tanh(v/v_ε) + F_v v
// A joint held by |τ| < F_s creeps at the v where τ_f(v) = τ, |v| ≈ v_ε atanh(|τ|/F_s) ≪ v_s.
//
// Flexible joint (Spong 1987), θ the motor angle reflected to the link side (θ_m · r):
//     (D + armature) q̈ + C q̇ + G = τ_s − d q̇ − τ_f,link(q̇)
//     J_m r⁻² θ̈ = K_b r⁻¹ I_a − B_m r⁻² θ̇ − τ_s − τ_f,motor(θ̇)
//     τ_s = K dz_b(θ − q) + D_s (θ̇ − q̇) [in contact],  dz_b(δ) = δ − sgn(δ) b/2 for |δ| > b/2,
//     0 inside the dead zone |δ| ≤ b/2 (no torque passes, the damper included).
#pragma once

#include <array>
#include <utility>
#include <vector>

#include "types.hpp"

namespace lcp {

struct DriveArrays {  // per joint, size nv; an empty vector: that part is absent
  Vec coulomb, stiction, stribeck, viscous, smoothing;  // F_c, F_s [N·m], v_s, v_ε [rad/s], F_v
  std::vector<int> motor_side;  // friction on θ̇ (1) or q̇ (0); both are q̇ when rigid
  Vec stiffness, spring_damping, backlash;  // K [N·m/rad], D_s [N·m·s/rad], b [rad]
  Vec rotor_inertia, rotor_damping;         // J_m r⁻² [kg·m²], B_m r⁻² [N·m·s/rad]
  bool energy = false;  // integrate the power terms as four extra states

  // Each part's per-joint vectors by their names in drive.py's dict (spec.cpp reads them,
  // Drive checks their sizes).
  using Fields = std::array<std::pair<const char *, Vec *>, 5>;
  Fields friction_fields() {
    return {{{"coulomb", &coulomb}, {"stiction", &stiction}, {"stribeck", &stribeck},
             {"viscous", &viscous}, {"smoothing", &smoothing}}};
  }
  Fields flexible_fields() {
    return {{{"stiffness", &stiffness}, {"spring_damping", &spring_damping},
             {"backlash", &backlash}, {"rotor_inertia", &rotor_inertia},
             {"rotor_damping", &rotor_damping}}};
  }
};

class Drive {
 public:
  Drive() = default;
  Drive(const DriveArrays &arrays, int nv);

  bool friction() const { return friction_; }
  bool flexible() const { return flexible_; }
  bool energy() const { return energy_; }
  bool motor_side(int k) const { return flexible_ && arrays_.motor_side[k] != 0; }
  // Extra plant states after the law state: θ, θ̇ (flexible), then ∫ u·I_a, ∫ R I_a²,
  // ∫ viscous and damper losses, ∫ friction losses [J] (energy).
  int extra_size() const { return (flexible_ ? 2 * nv_ : 0) + (energy_ ? kEnergyTerms : 0); }
  int energy_offset() const { return flexible_ ? 2 * nv_ : 0; }

  // τ_f of joint k at velocity v [N·m or N].
  double friction_torque(int k, double v) const;
  // τ_s of joint k for the twist δ = θ − q and its rate; `contact` says whether |δ| > b/2.
  double spring_torque(int k, double delta, double delta_rate, bool *contact) const;

  const DriveArrays &arrays() const { return arrays_; }
  static constexpr int kEnergyTerms = 4;

 private:
  DriveArrays arrays_;
  int nv_ = 0;
  bool friction_ = false, flexible_ = false, energy_ = false;
};

}  // namespace lcp
