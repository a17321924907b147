// The compiled floor of one RK4 step (benchmarks/step_cost.py), a benchmark-only module that is
// not shipped: at each of 4 stages, the Pinocchio calls a loop must make on given states: the
// tip's J and X and ABA, either as two passes (a kinematics pass for J and X, then ABA) or as
// the engine makes them, J and X read from ABA's first pass (RigidBody::forward_dynamics).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <chrono>

#include "core/rigid_body.hpp"
#include "python/spec.hpp"

namespace py = pybind11;

namespace lcp {
namespace {

// Wall time [s] of 4 stages of (tip J + X + ABA) at every row of q, v, tau.
double floor_seconds(const RigidBody &body, const Mat &q, const Mat &v, const Mat &tau,
                     bool one_pass) {
  auto data = body.make_data();
  Mat6x jac(6, body.nv());
  Vec3 x;
  Vec qddot(body.nv());
  const auto start = std::chrono::steady_clock::now();
  for (Eigen::Index k = 0; k < q.rows(); ++k) {
    const Vec qk = q.row(k).transpose(), vk = v.row(k).transpose(), tk = tau.row(k).transpose();
    for (int stage = 0; stage < 4; ++stage) {
      if (one_pass) {
        body.forward_dynamics(qk, vk, tk, *data, qddot.data(), &jac, &x);
        continue;
      }
      body.jacobian_and_tip(qk, *data, jac, x);
      body.forward_dynamics(qk, vk, tk, *data, qddot.data());
    }
  }
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
  return elapsed.count();
}

}  // namespace
}  // namespace lcp

PYBIND11_MODULE(_floor, m) {
  m.doc() = "The compiled floor of an RK4 step of lcp-control's engine (benchmarks only).";
  m.def(
      "floor_seconds",
      [](const py::dict &body_spec, const lcp::Mat &q, const lcp::Mat &v, const lcp::Mat &tau,
         bool one_pass) {
        const lcp::RigidBody body(lcp::read_body(body_spec, "body"));
        if (q.cols() != body.nq() || v.cols() != body.nv() || tau.cols() != body.nv() ||
            v.rows() != q.rows() || tau.rows() != q.rows())
          throw std::invalid_argument("floor_seconds: q (n × nq), v and tau (n × nv) expected");
        py::gil_scoped_release release;
        return lcp::floor_seconds(body, q, v, tau, one_pass);
      },
      py::arg("body"), py::arg("q"), py::arg("v"), py::arg("tau"), py::arg("one_pass") = true,
      "Wall time [s] of 4 × (tip J + X + ABA) per row of q, v, tau, in C++, on the model of the "
      "body dict (model_spec.py): J and X from ABA's first pass (one_pass), or from a "
      "kinematics pass of their own.");
}
