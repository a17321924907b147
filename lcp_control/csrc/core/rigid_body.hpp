// A rigid-body model rebuilt from the arrays of Pinocchio's own (model_spec.py), with its tip
// frame. The model is read-only once built, so runs on several threads may share it; each run
// brings its own BodyData (the workspace of Pinocchio's algorithms).
//
// Pinocchio stays behind this interface: only rigid_body.cpp (building the model),
// kinematics.cpp, dynamics.cpp and configuration.cpp include it, so each algorithm is
// instantiated once, and the rest of the engine compiles without Pinocchio's headers.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "types.hpp"

namespace lcp {

using RowMat4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;
using VecRef = Eigen::Ref<const Vec>;

// The arrays of model_spec.py: joint j (1-based in Pinocchio) at index j − 1.
struct BodyArrays {
  std::vector<int> joint_types;                  // JointCode
  std::vector<int> parents;                      // parent joint index (0: the world)
  std::vector<Vec3> axes;                        // unit axis of an unaligned joint
  std::vector<RowMat4> placements;               // joint placement in its parent's frame [m]
  std::vector<std::array<double, 13>> inertias;  // mass [kg], lever [m], 3×3 inertia [kg·m²]
  Vec armature;                                  // added to D's diagonal [kg·m² or kg]
  Vec3 gravity = Vec3::Zero();                   // [m/s²]
  int tip_parent = 0;
  RowMat4 tip_placement = RowMat4::Identity();
};

struct BodyModel;  // Pinocchio's Model and the tip frame (pinocchio_model.hpp)
struct BodyData;   // Pinocchio's Data
struct BodyDataDeleter {
  void operator()(BodyData *data) const;
};
using BodyDataPtr = std::unique_ptr<BodyData, BodyDataDeleter>;

class RigidBody {
 public:
  explicit RigidBody(const BodyArrays &arrays);  // rigid_body.cpp
  ~RigidBody();
  RigidBody(const RigidBody &) = delete;
  RigidBody &operator=(const RigidBody &) = delete;

  int nq() const { return nq_; }
  int nv() const { return nv_; }
  BodyDataPtr make_data() const;

  // kinematics.cpp — J (6 × nv, LOCAL_WORLD_ALIGNED: the tip's linear and angular velocity in
  // world axes) and the tip position X [m], from one forward-kinematics pass.
  void jacobian_and_tip(const VecRef &q, BodyData &data, Mat6x &jac, Vec3 &x) const;
  void jacobian(const VecRef &q, BodyData &data, Mat6x &jac) const;
  Vec3 tip_position(const VecRef &q, BodyData &data) const;

  // dynamics.cpp — q̈ of (D + armature) q̈ + C q̇ + G = τ by Pinocchio's ABA; with `jac` or
  // `tip`, the tip's J and X at q as jacobian_and_tip() gives them, read from ABA's first pass
  // (which places every joint) instead of a kinematics pass of their own.
  void forward_dynamics(const VecRef &q, const VecRef &v, const VecRef &tau, BodyData &data,
                        double *qddot, Mat6x *jac = nullptr, Vec3 *tip = nullptr) const;

  // configuration.cpp — q ⊕ v on the joint manifold, and q1 ⊖ q0 (q̇ that takes q0 to q1 in
  // unit time); exact for joints with nq ≠ nv.
  void integrate(const VecRef &q, const VecRef &v, Vec &out) const;
  void difference(const VecRef &q0, const VecRef &q1, Vec &out) const;

 private:
  std::unique_ptr<BodyModel> body_;
  int nq_ = 0, nv_ = 0;
};

}  // namespace lcp
