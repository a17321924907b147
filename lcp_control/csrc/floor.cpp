// The compiled floor of one RK4 step (benchmarks/step_cost.py): at each of 4 stages, the
// Pinocchio calls the loop makes, on given states: the tip's J and X (one kinematics pass) and
// ABA.
#include "floor.hpp"

#include <chrono>

namespace lcp {

double floor_seconds(const RigidBody &body, const Mat &q, const Mat &v, const Mat &tau) {
  auto data = body.make_data();
  Mat6x jac(6, body.nv());
  Vec3 x;
  Vec qddot(body.nv());
  const auto start = std::chrono::steady_clock::now();
  for (Eigen::Index k = 0; k < q.rows(); ++k) {
    const Vec qk = q.row(k).transpose(), vk = v.row(k).transpose(), tk = tau.row(k).transpose();
    for (int stage = 0; stage < 4; ++stage) {
      body.jacobian_and_tip(qk, *data, jac, x);
      body.forward_dynamics(qk, vk, tk, *data, qddot.data());
    }
  }
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
  return elapsed.count();
}

}  // namespace lcp
