// The drive between a motor and its joint, beyond the ideal gear of eq. (2): joint friction and
// Spong's flexible joint with backlash. Every value is on the joint side (drive.py reflects the
// motor-side parameters through the gear r: torque / r, velocity · r, stiffness / r²).
//
// Friction (per joint) on the velocity v it acts on, with the Stribeck level
//     g(v) = F_c + (F_s − F_c) e^{−(v/v_s)²},
// in one of two models (drive.py states their stability limits at dt):
//   tanh (no state): τ_f = g(v) tanh(v/v_ε) + F_v v. A joint held by |τ| < F_s creeps at the v
//     where τ_f(v) = τ, |v| ≈ v_ε atanh(|τ|/F_s) ≪ v_s.
//   LuGre (Canudas de Wit, Olsson, Åström, Lischinsky 1995), one bristle state z [rad] per
//     joint: ż = v − σ0 |v| z / g(v),  τ_f = σ0 z + σ1 ż + F_v v. At v = 0 the bristle is a
//     spring σ0 with damper σ1, so a joint held by |τ| < F_s stays at z = τ/σ0 and does not
//     creep; its power τ_f v = d/dt(σ0 z²/2) + σ0 z (v − ż) + σ1 ż v + F_v v².
//     A joint with g = 0 (F_c = F_s = 0) has only F_v v.
//
// Flexible joint (Spong 1987), θ the motor angle reflected to the link side (θ_m · r):
//     (D + armature) q̈ + C q̇ + G = τ_s − d q̇ − τ_f,link(q̇)
//     J_m r⁻² θ̈ = K_b r⁻¹ I_a − B_m r⁻² θ̇ − τ_s − τ_f,motor(θ̇)
//     τ_s = K s(δ) + D_s s'(δ) δ̇,  δ = θ − q,
// s the dead zone of width b (drive.py's dead_zone): δ − sgn(δ) b/2 for |δ| > b/2, 0 inside,
// its two corners rounded over a width w ≤ b (C³: s' rises as 6u⁵ − 15u⁴ + 10u³ over
// |δ| ∈ [b/2 − w/2, b/2 + w/2]), so that RK4 steps crossing the corner keep their order. No
// torque passes for |δ| ≤ (b − w)/2, the damper included; w = 0 is the sharp corner.
#pragma once

#include <array>
#include <utility>
#include <vector>

#include "codes.hpp"
#include "types.hpp"

namespace lcp {

struct DriveArrays {  // per joint, size nv; an empty vector: that part is absent
  Vec coulomb, stiction, stribeck, viscous, smoothing;  // F_c, F_s [N·m], v_s, v_ε [rad/s], F_v
  Vec bristle_stiffness, bristle_damping;  // LuGre σ0 [N·m/rad], σ1 [N·m·s/rad]; empty: tanh
  std::vector<int> motor_side;             // friction on θ̇ (1) or q̇ (0); both are q̇ when rigid
  Vec stiffness, spring_damping, backlash, corner;  // K [N·m/rad], D_s [N·m·s/rad], b, w [rad]
  Vec rotor_inertia, rotor_damping;                 // J_m r⁻² [kg·m²], B_m r⁻² [N·m·s/rad]
  bool energy = false;  // integrate the power terms of the energy balance as drive states

  // Each part's per-joint vectors by their names in drive.py's dict (spec.cpp reads them,
  // Drive checks their sizes).
  using Fields = std::vector<std::pair<const char *, Vec *>>;
  Fields friction_fields() {
    return {{"coulomb", &coulomb},
            {"stiction", &stiction},
            {"stribeck", &stribeck},
            {"viscous", &viscous},
            {"smoothing", &smoothing}};
  }
  Fields lugre_fields() {
    return {{"bristle_stiffness", &bristle_stiffness}, {"bristle_damping", &bristle_damping}};
  }
  Fields flexible_fields() {
    return {{"stiffness", &stiffness},         {"spring_damping", &spring_damping},
            {"backlash", &backlash},           {"corner", &corner},
            {"rotor_inertia", &rotor_inertia}, {"rotor_damping", &rotor_damping}};
  }
};

// τ_f of one joint, the rate of its bristle (LuGre; 0 for tanh) and the power it dissipates,
// τ_f v minus the bristle's stored power σ0 z ż [W].
struct FrictionForce {
  double torque = 0.0, bristle_rate = 0.0, loss = 0.0;
};

// τ_s of one joint and the contact fraction s'(δ) ∈ [0, 1] its damper acts with.
struct SpringForce {
  double torque = 0.0, contact = 1.0;
};

class Drive {
 public:
  Drive() = default;
  Drive(const DriveArrays &arrays, int nv);

  bool friction() const { return friction_; }
  bool lugre() const { return lugre_; }
  bool flexible() const { return flexible_; }
  bool energy() const { return energy_; }
  bool motor_side(int k) const { return flexible_ && arrays_.motor_side[k] != 0; }

  // The drive state (state_layout.hpp), by part: θ [rad] and θ̇ [rad/s] (flexible, nv each),
  // the bristles z [rad] (LuGre, nv), then the energy terms ∫ u·I_a, ∫ R I_a², ∫ viscous
  // and damper losses, ∫ friction losses [J] (energy; codes.hpp: EnergyTerm). An absent
  // part has size 0.
  enum Part : int { kTheta, kThetaDot, kBristle, kEnergy };
  static constexpr std::array<const char *, 4> kPartNames{"theta", "theta_dot", "bristle",
                                                          "energy"};
  const Span &part(Part p) const { return parts_[p]; }
  int state_size() const { return parts_[kEnergy].offset + parts_[kEnergy].size; }

  // g(v), the Stribeck level of joint k [N·m or N].
  double level(int k, double v) const;
  // τ_f of joint k at velocity v [rad/s or m/s] and bristle z [rad or m] (LuGre; unused by
  // tanh).
  FrictionForce friction_force(int k, double v, double z) const;
  // τ_s of joint k for the twist δ = θ − q and its rate.
  SpringForce spring_force(int k, double delta, double delta_rate) const;

  const DriveArrays &arrays() const { return arrays_; }
  static constexpr int kEnergyTerms = static_cast<int>(kEnergyTermNames.size());

 private:
  DriveArrays arrays_;
  int nv_ = 0;
  std::array<Span, 4> parts_{};
  bool friction_ = false, lugre_ = false, flexible_ = false, energy_ = false;
};

}  // namespace lcp
