// The compiled closed loop of lcp-control: B runs of (electric plant + voltage law) by RK4.
//
// Python builds every object from Pinocchio's own model (lcp_control/engine.py packs a
// pin.Model into arrays; this file rebuilds the same pinocchio::Model from them, header-only,
// so no binary interface to the pin wheel is involved). The physics and the laws live here
// once; ElectricPlant.rates, Controller.voltage and Simulator.run all call into this file.
//
//   plant   (D + J_m r⁻²) q̈ + C q̇ + G = K_b r⁻¹ I_a − (B_m r⁻² + d) q̇          eq. (2) / r
//           L İ_a = sat(v) − φ − R I_a − K_b r⁻¹ q̇                                 eq. (4)
//   law     v = K̂_r Ĵ⁻¹ (Ẋ_d + K_p X̃) + u_r,  X̃ = X_d − X                         eq. (9)
//           u_r = ŷ η / (‖ŷ‖ + λe^{−βt}),  ŷ = η μᵀ,  μ = X̃ᵀ Ĵ K̂_r⁻¹             eq. (15)
//           η = P̂ᵀ ξ(t), dP̂/dt = γ ‖μ‖ ξ(t)                              eq. (11), (18)
//           (extensions: σ-modification − σ P̂, e-modification − σ_e ‖μ‖ P̂, or
//           projection onto ‖P̂‖ ≤ P_max)
//           or η of eq. (8) from R, L, K_b r⁻¹, J, I_a, İ_a, Ẋ.
//
// Units SI; positions and Jacobians in the world frame of the URDF root.

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace py = pybind11;
namespace pin = pinocchio;

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
using Mat6x = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using RowArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Feedback signals, as bits of a controller's declared feedback (controller.py's table).
enum Signal : unsigned { kX = 1, kQ = 2, kXDot = 4, kQDot = 8, kI = 16, kDI = 32 };

// Joint kinds a serial arm's URDF gives Pinocchio (engine.py: _JOINT_CODES).
enum JointCode {
  kRX, kRY, kRZ, kPX, kPY, kPZ, kRevoluteUnaligned, kPrismaticUnaligned,
  kRUBX, kRUBY, kRUBZ, kRevoluteUnboundedUnaligned
};

const double *data_of(const RowArray &a) { return a.data(); }

RowArray as_array(const py::handle &obj) { return RowArray::ensure(obj); }

RowArray field(const py::dict &spec, const char *name, py::ssize_t size) {
  RowArray a = as_array(spec[name]);
  if (!a || a.size() != size)
    throw std::invalid_argument(std::string("engine: field '") + name + "' has the wrong size");
  return a;
}

pin::SE3 placement(const double *h) {  // 4×4 homogeneous matrix, row-major
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rotation(r, c) = h[4 * r + c];
    translation[r] = h[4 * r + 3];
  }
  return pin::SE3(rotation, translation);
}

// ---------------------------------------------------------------------------------------------
// A rigid-body model rebuilt from Pinocchio's own (engine.py: model_spec), with its tip frame.
struct RigidBody {
  pin::Model model;
  std::unique_ptr<pin::Data> data;
  pin::FrameIndex tip = 0;

  explicit RigidBody(const py::dict &spec) {
    auto types = spec["joint_types"].cast<std::vector<int>>();
    auto parents = spec["parents"].cast<std::vector<int>>();
    const py::ssize_t n = static_cast<py::ssize_t>(types.size());
    RowArray axes = field(spec, "axes", 3 * n);
    RowArray placements = field(spec, "placements", 16 * n);
    RowArray inertias = field(spec, "inertias", 13 * n);
    RowArray gravity = field(spec, "gravity", 3);
    for (py::ssize_t j = 0; j < n; ++j) {
      const Eigen::Vector3d axis(data_of(axes) + 3 * j);
      const pin::SE3 joint_placement = placement(data_of(placements) + 16 * j);
      const auto parent = static_cast<pin::JointIndex>(parents[j]);
      const std::string name = "j" + std::to_string(j + 1);
      pin::JointIndex id = 0;
      switch (types[j]) {
        case kRX: id = model.addJoint(parent, pin::JointModelRX(), joint_placement, name); break;
        case kRY: id = model.addJoint(parent, pin::JointModelRY(), joint_placement, name); break;
        case kRZ: id = model.addJoint(parent, pin::JointModelRZ(), joint_placement, name); break;
        case kPX: id = model.addJoint(parent, pin::JointModelPX(), joint_placement, name); break;
        case kPY: id = model.addJoint(parent, pin::JointModelPY(), joint_placement, name); break;
        case kPZ: id = model.addJoint(parent, pin::JointModelPZ(), joint_placement, name); break;
        case kRevoluteUnaligned:
          id = model.addJoint(parent, pin::JointModelRevoluteUnaligned(axis), joint_placement, name);
          break;
        case kPrismaticUnaligned:
          id = model.addJoint(parent, pin::JointModelPrismaticUnaligned(axis), joint_placement,
                              name);
          break;
        case kRUBX: id = model.addJoint(parent, pin::JointModelRUBX(), joint_placement, name); break;
        case kRUBY: id = model.addJoint(parent, pin::JointModelRUBY(), joint_placement, name); break;
        case kRUBZ: id = model.addJoint(parent, pin::JointModelRUBZ(), joint_placement, name); break;
        case kRevoluteUnboundedUnaligned:
          id = model.addJoint(parent, pin::JointModelRevoluteUnboundedUnaligned(axis),
                              joint_placement, name);
          break;
        default: throw std::invalid_argument("engine: unknown joint code");
      }
      const double *in = data_of(inertias) + 13 * j;  // mass, lever (3), inertia (3×3)
      Eigen::Matrix3d rotational;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) rotational(r, c) = in[4 + 3 * r + c];
      model.appendBodyToJoint(
          id, pin::Inertia(in[0], Eigen::Vector3d(in[1], in[2], in[3]), rotational),
          pin::SE3::Identity());
    }
    RowArray armature = field(spec, "armature", model.nv);
    model.armature = Eigen::Map<const Vec>(data_of(armature), model.nv);
    model.gravity.linear(Eigen::Map<const Eigen::Vector3d>(data_of(gravity)));
    RowArray tip_placement = field(spec, "tip_placement", 16);
    const auto tip_parent = spec["tip_parent"].cast<pin::JointIndex>();
    if (tip_parent >= static_cast<pin::JointIndex>(model.njoints))
      throw std::invalid_argument("engine: tip frame on a joint the model does not have");
    tip = model.addFrame(
        pin::Frame("tip", tip_parent, placement(data_of(tip_placement)), pin::OP_FRAME));
    data = std::make_unique<pin::Data>(model);
  }

  // J (6 × nv, LOCAL_WORLD_ALIGNED) and the tip position from one kinematics pass.
  void jacobian_and_tip(const Vec &q, Mat6x &jac, Eigen::Vector3d &x) {
    jac.setZero();
    pin::computeFrameJacobian(model, *data, q, tip, pin::LOCAL_WORLD_ALIGNED, jac);
    x = pin::updateFramePlacement(model, *data, tip).translation();
  }

  Eigen::Vector3d tip_position(const Vec &q) {
    pin::forwardKinematics(model, *data, q);
    return pin::updateFramePlacement(model, *data, tip).translation();
  }
};

// ---------------------------------------------------------------------------------------------
// The one damped least-squares solver of the toolkit, and the singularity test of eq. (9).

double smallest_singular_value(const Mat &jac) {
  const Mat gram = jac.rows() <= jac.cols() ? Mat(jac * jac.transpose())
                                            : Mat(jac.transpose() * jac);
  Eigen::SelfAdjointEigenSolver<Mat> eig(gram, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(eig.eigenvalues()[0], 0.0));
}

// x with J x ≈ w. A square J whose smallest singular value is ≥ threshold is inverted exactly
// (LU, as eq. (9) writes Ĵ⁻¹); a certificate σ_min ≥ |det J| / ‖J‖_F^{n−1} settles most calls.
// Otherwise the damped inverse Jᵀ (J Jᵀ + δ² I)⁻¹ w: minimum-norm for a redundant arm, the
// least-squares fit of the reachable axes for one with fewer joints than task axes.
// `lu` is the caller's workspace (reused between calls without allocating); x receives the solution.
void damped_solve(const Mat &jac, const Vec &w, double damping, double threshold,
                  Eigen::PartialPivLU<Mat> &lu, Vec &x, bool &near_singular) {
  const Eigen::Index n = jac.rows();
  if (n == jac.cols()) {
    lu.compute(jac);
    double det = 1.0;
    for (Eigen::Index k = 0; k < n; ++k) det *= lu.matrixLU()(k, k);
    det = std::abs(det);
    if (det > 0.0) {
      x = lu.solve(w);
      const double frobenius_sq = jac.squaredNorm();
      const double scale = n == 3 ? frobenius_sq : std::pow(frobenius_sq, 0.5 * (n - 1));
      if (det >= threshold * scale || smallest_singular_value(jac) >= threshold) {
        near_singular = false;
        return;
      }
    }
  }
  Mat gram = jac * jac.transpose();
  double smin;
  if (jac.rows() <= jac.cols()) {
    Eigen::SelfAdjointEigenSolver<Mat> eig(gram, Eigen::EigenvaluesOnly);
    smin = std::sqrt(std::max(eig.eigenvalues()[0], 0.0));
  } else {
    smin = smallest_singular_value(jac);
  }
  const double delta = std::max(damping, 1e-12);
  gram.diagonal().array() += delta * delta;
  near_singular = smin < threshold;
  x = jac.transpose() * gram.partialPivLu().solve(w);
}

// Moore–Penrose pseudo-inverse by SVD, singular values below 1e-15 σ_max dropped (NumPy's rule).
Mat pseudo_inverse(const Mat &jac) {
  Eigen::JacobiSVD<Mat> svd(jac, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Vec &s = svd.singularValues();
  const double cutoff = 1e-15 * (s.size() ? s.maxCoeff() : 0.0);
  Vec inv = s;
  for (Eigen::Index k = 0; k < s.size(); ++k) inv[k] = s[k] > cutoff ? 1.0 / s[k] : 0.0;
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

// ---------------------------------------------------------------------------------------------
// The electric plant of one run: true rigid body with rotor armature J_m/r², motors; from
// `switch_time` on, optionally a second rigid body (the same arm carrying a payload).
struct Plant {
  RigidBody body;
  std::unique_ptr<RigidBody> after;  // the model from switch_time on (same kinematics)
  double switch_time = std::numeric_limits<double>::infinity();
  Vec k_r, damping, resistance, inv_l, v_max, kr_over_l, r_over_l;
  Vec tau;  // workspace (a plant belongs to one run, so to one thread at a time)
  int nq, nv;

  Plant(const py::dict &spec)
      : body(spec["body"].cast<py::dict>()), nq(body.model.nq), nv(body.model.nv) {
    auto vec = [&](const char *name) {
      RowArray a = field(spec, name, nv);
      return Vec(Eigen::Map<const Vec>(data_of(a), nv));
    };
    k_r = vec("k_r");
    damping = vec("damping");
    resistance = vec("resistance");
    inv_l = vec("inductance").cwiseInverse();
    v_max = vec("v_max");
    kr_over_l = k_r.cwiseProduct(inv_l);
    r_over_l = resistance.cwiseProduct(inv_l);
    tau.resize(nv);
    if (spec.contains("after") && !spec["after"].is_none()) {
      after = std::make_unique<RigidBody>(spec["after"].cast<py::dict>());
      if (after->model.nq != nq || after->model.nv != nv)
        throw std::invalid_argument("engine: the plant's second model has other sizes");
      switch_time = spec["switch_time"].cast<double>();
    }
  }

  // (q̈, İ_a) at time t for z = (q̇, I_a) and a commanded voltage (saturated at ±v_max), φ
  // subtracted.
  void rates(double t, const Vec &q, const double *qdot, const double *current,
             const double *volts, const double *phi, double *qddot, double *di) {
    Eigen::Map<const Vec> v(qdot, nv), i(current, nv), cmd(volts, nv);
    RigidBody &rigid = (after && t >= switch_time) ? *after : body;
    tau = k_r.cwiseProduct(i) - damping.cwiseProduct(v);  // eq. (2) divided by r
    Eigen::Map<Vec>(qddot, nv) = pin::aba(rigid.model, *rigid.data, q, v, tau);
    for (int k = 0; k < nv; ++k) {  // eq. (4)
      double u = std::min(std::max(cmd[k], -v_max[k]), v_max[k]);
      if (phi) u -= phi[k];
      di[k] = u * inv_l[k] - (kr_over_l[k] * v[k] + r_over_l[k] * i[k]);
    }
  }
};

// ---------------------------------------------------------------------------------------------
// What a law sees at one evaluation: only its declared signals; the others are NaN, so a law
// reading a signal it did not declare poisons its own output.
struct Signals {
  Vec x, q, x_dot, q_dot, i, di;
};

struct LawOutput {
  double bound = kNaN;         // η̂ or η used by u_r [V]
  double robust_voltage = kNaN;  // ‖u_r‖ [V]
  bool near_singular = false;
};

enum LawKind { kNoRobust = 0, kSeries = 1, kConventional = 2, kPython = 3 };
// Adaptation of P̂ (eq. 18), and the leakage extensions of the paper's law.
enum Leakage { kNoLeakage = 0, kSigma = 1, kEModification = 2, kProjection = 3 };

struct Law {
  int kind;
  unsigned feedback;
  int nv, nq, state_size;
  std::vector<int> rows;  // task axes among (x, y, z)
  // the controller's model (eq. 9): Ĵ = jacobian_scale J_nominal, K̂_r. In a run whose nominal
  // kinematics are the plant's, the engine hands the law the plant's Jacobian of the stage
  // instead, so the tip kinematics are computed once per stage.
  std::unique_ptr<RigidBody> nominal;
  bool shares_plant_kinematics = false;
  double jacobian_scale = 1.0, damping = 1e-3, threshold = 1e-2;
  Mat kp;
  Vec k_r_hat, k_r_hat_inv;
  double posture_gain = 0.0;
  Vec posture;
  bool redundant = false;
  // robust term (eq. 15) and adaptation (eq. 18)
  double gamma = 0.0, lam = 1e-4, beta = 0.0;
  Mat xi;  // ξ at every stage time, ticks × m
  int leakage = kNoLeakage;
  double leakage_gain = 0.0, projection_bound = 0.0;  // σ [1/s] or σ_e; P_max
  // eq. (8)
  double r_norm = 0.0, l_norm = 0.0, disturbance_bound = 0.0, jacobian_ratio = 1.0;
  Vec k_r_true;
  // the true kinematics, when they differ from the nominal ones by more than a scale: eq. (8)
  // then inverts the true J at the measured q
  std::unique_ptr<RigidBody> truth;
  Mat6x jac_true6;
  py::object callback;  // kPython: a Controller written for one run, through its adapter
  // workspace of one evaluation (a law belongs to one run, so to one thread at a time)
  Mat jac, inv_hat;
  Mat6x jac6;
  Vec error, w, qdot_cmd, mu, pull;
  Eigen::PartialPivLU<Mat> lu;

  explicit Law(const py::dict &spec) {
    kind = spec["kind"].cast<int>();
    feedback = spec["feedback"].cast<unsigned>();
    nq = spec["nq"].cast<int>();
    nv = spec["nv"].cast<int>();
    state_size = spec["state_size"].cast<int>();
    rows = spec["rows"].cast<std::vector<int>>();
    if (kind == kPython) {
      callback = spec["callback"];
      return;
    }
    nominal = std::make_unique<RigidBody>(spec["nominal"].cast<py::dict>());
    shares_plant_kinematics = spec["shares_plant_kinematics"].cast<bool>();
    jacobian_scale = spec["jacobian_scale"].cast<double>();
    damping = spec["damping"].cast<double>();
    threshold = spec["singular_threshold"].cast<double>();
    const int td = static_cast<int>(rows.size());
    RowArray kp_arr = field(spec, "kp", td * td);
    kp = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        data_of(kp_arr), td, td);
    RowArray kr = field(spec, "k_r_hat", nv);
    k_r_hat = Eigen::Map<const Vec>(data_of(kr), nv);
    k_r_hat_inv = k_r_hat.cwiseInverse();
    posture_gain = spec["posture_gain"].cast<double>();
    RowArray posture_arr = field(spec, "posture", nq);
    posture = Eigen::Map<const Vec>(data_of(posture_arr), nq);
    redundant = nv > td && posture_gain > 0.0;
    jac.resize(td, nv);
    jac6.resize(6, nv);
    error.resize(td);
    w.resize(td);
    qdot_cmd.resize(nv);
    mu.resize(nv);
    pull.resize(nv);
    if (kind == kSeries) {
      gamma = spec["gamma"].cast<double>();
      lam = spec["lam"].cast<double>();
      beta = spec["beta"].cast<double>();
      RowArray table = as_array(spec["xi"]);
      if (table.ndim() != 2 || table.shape(1) != state_size)
        throw std::invalid_argument("engine: xi table must be ticks × terms");
      xi = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                          Eigen::RowMajor>>(data_of(table), table.shape(0),
                                                            table.shape(1));
      if (spec.contains("leakage")) {
        leakage = spec["leakage"].cast<int>();
        leakage_gain = spec["leakage_gain"].cast<double>();
        projection_bound = spec["projection_bound"].cast<double>();
        if (leakage < kNoLeakage || leakage > kProjection)
          throw std::invalid_argument("engine: unknown leakage");
      }
    } else if (kind == kConventional) {
      lam = spec["lam"].cast<double>();
      beta = spec["beta"].cast<double>();
      r_norm = spec["r_norm"].cast<double>();
      l_norm = spec["l_norm"].cast<double>();
      disturbance_bound = spec["disturbance_bound"].cast<double>();
      jacobian_ratio = spec["jacobian_ratio"].cast<double>();
      RowArray kt = field(spec, "k_r_true", nv);
      k_r_true = Eigen::Map<const Vec>(data_of(kt), nv);
      if (spec.contains("true_body") && !spec["true_body"].is_none()) {
        truth = std::make_unique<RigidBody>(spec["true_body"].cast<py::dict>());
        jac_true6.resize(6, nv);
      }
    }
  }
};

// Eq. (9)–(19) at one evaluation. `jac_plant` is the plant's tip Jacobian of this stage when it
// was computed (the kinematics pass is shared when the nominal kinematics are the plant's).
// Writes v (nv) and the state rate; returns the diagnostics.
LawOutput evaluate_law(Law &law, const pin::Model &topology, int tick, double t, const double *xd,
                       const double *xd_dot, const Signals &s, const Mat6x *jac_plant,
                       const double *state, double *state_rate, double *volts) {
  LawOutput out;
  const int td = static_cast<int>(law.rows.size());
  if (law.kind == kPython) {
    py::gil_scoped_acquire gil;
    const unsigned f = law.feedback;
    auto wrap = [f](const Vec &v, unsigned bit) -> py::object {
      if (!(f & bit)) return py::none();
      return py::array_t<double>(v.size(), v.data());
    };
    py::array_t<double> st(law.state_size, state);
    py::tuple r = law.callback(tick, t, py::array_t<double>(td, xd),
                               py::array_t<double>(td, xd_dot), wrap(s.x, kX), wrap(s.q, kQ),
                               wrap(s.x_dot, kXDot), wrap(s.q_dot, kQDot), wrap(s.i, kI),
                               wrap(s.di, kDI), st);
    RowArray v = RowArray::ensure(r[0]);
    if (!v || v.size() != law.nv)
      throw std::invalid_argument("controller.voltage must return nv voltages");
    std::copy(v.data(), v.data() + law.nv, volts);
    if (law.state_size) {
      RowArray rate = RowArray::ensure(r[1]);
      std::copy(rate.data(), rate.data() + law.state_size, state_rate);
    }
    out.bound = r[2].cast<double>();
    out.robust_voltage = r[3].cast<double>();
    out.near_singular = r[4].cast<bool>();
    return out;
  }
  // --- the task-space terms, once for every law: Ĵ, X̃, Ĵ⁻¹(Ẋ_d + K_p X̃), μ ---------------------
  const Mat6x *source = jac_plant;
  if (source == nullptr) {
    law.jac6.setZero();
    pin::computeFrameJacobian(law.nominal->model, *law.nominal->data, s.q, law.nominal->tip,
                              pin::LOCAL_WORLD_ALIGNED, law.jac6);
    source = &law.jac6;
  }
  Mat &jac = law.jac;
  for (int r = 0; r < td; ++r) jac.row(r) = source->row(law.rows[r]);
  if (law.jacobian_scale != 1.0) jac *= law.jacobian_scale;
  Vec &error = law.error;
  for (int r = 0; r < td; ++r) error[r] = xd[r] - s.x[r];  // X̃ = X_d − X
  law.w.noalias() = law.kp * error;
  law.w += Eigen::Map<const Vec>(xd_dot, td);
  Vec &qdot_cmd = law.qdot_cmd;
  damped_solve(jac, law.w, law.damping, law.threshold, law.lu, qdot_cmd, out.near_singular);
  if (law.redundant) {  // null-space posture term (I − Ĵ⁺Ĵ) k₀ (q_rest ⊖ q)
    Vec &pull = law.pull;
    pin::difference(topology, s.q, law.posture, pull);
    pull *= law.posture_gain;
    qdot_cmd += pull - pseudo_inverse(jac) * (jac * pull);
  }
  Eigen::Map<Vec> v(volts, law.nv);
  v = law.k_r_hat.cwiseProduct(qdot_cmd);
  if (law.kind == kNoRobust) return out;
  Vec &mu = law.mu;
  mu.noalias() = jac.transpose() * error;
  mu.array() *= law.k_r_hat_inv.array();
  const double mu_norm = std::sqrt(mu.squaredNorm());  // μ = X̃ᵀ Ĵ K̂_r⁻¹
  double eta;
  if (law.kind == kSeries) {
    const auto xi = law.xi.row(tick);
    const Eigen::Map<const Vec> p(state, law.state_size);
    eta = p.dot(xi.transpose());  // η̂ = P̂ᵀξ (11)
    Eigen::Map<Vec> rate(state_rate, law.state_size);
    rate = (law.gamma * mu_norm) * xi.transpose();  // (18)
    switch (law.leakage) {
      case kSigma: rate -= law.leakage_gain * p; break;             // σ-modification
      case kEModification: rate -= (law.leakage_gain * mu_norm) * p; break;  // e-modification
      case kProjection: {  // keep ‖P̂‖ ≤ P_max: drop the outward part of the rate on the sphere
        const double norm_sq = p.squaredNorm(), outward = p.dot(rate);
        if (norm_sq >= law.projection_bound * law.projection_bound && outward > 0.0)
          rate -= (outward / norm_sq) * p;
        break;
      }
      default: break;
    }
  } else {  // eq. (8); J⁻¹ = (s_hat / s_true) Ĵ⁻¹, so one inverse suffices for a scaled Ĵ
    auto inverse = [](const Mat &m) {
      if (m.rows() == m.cols()) {
        Eigen::PartialPivLU<Mat> lu(m);
        Mat inv = lu.inverse();
        if (lu.determinant() != 0.0 && inv.allFinite()) return inv;
      }
      return pseudo_inverse(m);
    };
    const Mat inv_hat = inverse(jac);
    Mat mismatch;
    if (law.truth) {  // other kinematics: K_r J⁻¹ − K̂_r Ĵ⁻¹ with the true J at the measured q
      law.jac_true6.setZero();
      pin::computeFrameJacobian(law.truth->model, *law.truth->data, s.q, law.truth->tip,
                                pin::LOCAL_WORLD_ALIGNED, law.jac_true6);
      Mat jac_true(td, law.nv);
      for (int r = 0; r < td; ++r) jac_true.row(r) = law.jac_true6.row(law.rows[r]);
      mismatch = law.k_r_true.asDiagonal() * inverse(jac_true) -
                 Mat(law.k_r_hat.asDiagonal() * inv_hat);
    } else {
      const Vec gap = law.k_r_true * law.jacobian_ratio - law.k_r_hat;
      mismatch = gap.asDiagonal() * inv_hat;
    }
    eta = law.r_norm * s.i.norm() + law.l_norm * s.di.norm() +
          mismatch.norm() * s.x_dot.norm() + law.disturbance_bound;
  }
  const double layer = law.lam * std::exp(-law.beta * t);
  const double gain = eta * eta / (std::abs(eta) * mu_norm + layer);  // ŷη/(‖ŷ‖+λe^{−βt})
  v += gain * mu;
  out.bound = eta;
  out.robust_voltage = gain * mu_norm;
  return out;
}

}  // namespace

namespace {

// ---------------------------------------------------------------------------------------------
// What the controller receives (sensing.py describes the model; the defaults are ideal sensors
// and the continuous-time law). Every measured signal — X [m], q, I_a [A] — passes a chain
//     y_m = Q(clip(s + b + n_k)),   ṡ = ω_c (y − s)  (or s = y without sensor dynamics),
// Q rounding to the resolution. Ẋ, q̇ and İ_a come from an estimator on the measured signals:
// the plant's own values (`ideal`), a dirty derivative s/(τs + 1), or a finite difference at
// the controller's rate. A digital controller samples every `sample_every` steps, holds its
// voltage (zero-order hold), optionally `delay` samples late.
enum Estimator { kIdeal = 0, kDirty = 1, kDifference = 2 };

struct Chain {
  int size = 0;
  Vec bias, resolution, range;
  double bandwidth = 0.0;         // ω_c [rad/s]; 0: the sensor follows its signal exactly
  const double *noise = nullptr;  // white noise already scaled by σ, rows × size
  py::ssize_t rows = 0;
  int filter = -1;                // offset of s in the integrated state when bandwidth > 0
  bool exact = true;              // no bias, noise, clipping or rounding

  void read(const double *value, py::ssize_t row, double *out) const {
    for (int c = 0; c < size; ++c) {
      double u = value[c];
      if (!exact) {
        u += bias[c];
        if (noise) u += noise[row * size + c];
        u = std::min(std::max(u, -range[c]), range[c]);
        if (resolution[c] > 0.0) u = resolution[c] * std::nearbyint(u / resolution[c]);
      }
      out[c] = u;
    }
  }
};

// Ẋ, q̇ or İ_a at the controller's samples from the measured signal u: the dirty derivative
// s/(τs + 1) by Tustin, d_k = a d_{k−1} + b (u_k − u_{k−1}) with a = (2τ − T)/(2τ + T),
// b = 2/(2τ + T), or the finite difference (u_k − u_{k−1})/T. Both start at d_0 = 0.
struct Differentiator {
  int kind = kDirty;
  double a = 0.0, b = 0.0, period = 0.0;
  bool started = false;
  Vec previous, rate;

  Differentiator(int kind_, double tau, double period_, int size)
      : kind(kind_), period(period_), previous(Vec::Zero(size)), rate(Vec::Zero(size)) {
    a = (2.0 * tau - period) / (2.0 * tau + period);
    b = 2.0 / (2.0 * tau + period);
  }

  const Vec &update(const Vec &u) {
    if (!started) {
      previous = u;
      started = true;
    }
    if (kind == kDirty)
      rate = a * rate + b * (u - previous);
    else
      rate = (u - previous) / period;
    previous = u;
    return rate;
  }
};

struct Sensing {
  Chain chain[3];  // X (task rows), q, I_a
  int estimator = kIdeal;
  double tau = 0.0;      // dirty derivative [s]
  int sample_every = 0;  // steps per controller sample; 0: the law at every RK4 stage
  int delay = 0;         // samples between a measurement and its voltage
  double *record[6] = {nullptr, nullptr, nullptr, nullptr, nullptr, nullptr};  // as Signal bits
};

// One run of a batch: its plant and law, its inputs on the stage-time grid, where it records.
template <typename T>
T *buffer(const py::dict &run, const char *name, py::ssize_t size) {
  // The engine keeps the pointer: the array must be the caller's own, C-contiguous and of the
  // exact type, never a converted temporary.
  py::object obj = run[name];
  if (!py::isinstance<py::array_t<T, py::array::c_style>>(obj))
    throw std::invalid_argument(std::string("engine: run buffer '") + name +
                                "' must be a C-contiguous array of the engine's type");
  auto a = obj.cast<py::array_t<T, py::array::c_style>>();
  if (a.size() != size || !(a.flags() & py::array::c_style))
    throw std::invalid_argument(std::string("engine: run buffer '") + name + "' has the wrong size");
  return a.mutable_data();
}

struct Run {
  std::shared_ptr<Plant> plant;
  std::shared_ptr<Law> law;
  py::dict owner;  // keeps the arrays below alive
  const double *xd, *xd_dot, *phi, *lo, *hi;
  Vec q0, y0;
  Sensing sensing;
  double *rec_q, *rec_qdot, *rec_current, *rec_state, *rec_voltage, *rec_x, *rec_bound, *rec_robust;
  bool *rec_near_singular;
  // outcome
  int samples = 0;
  int fail_kind = 0;  // 0 none; 1 non-finite (fail_index: bits q, q̇, I_a, state, sensors); 2 box
  int fail_index = -1;
  double fail_time = 0.0, fail_value = 0.0;
};

class Loop {
 public:
  Loop(Run &run, double dt)
      : run_(run), plant_(*run.plant), law_(*run.law), sensing_(run.sensing), nv_(plant_.nv),
        nq_(plant_.nq), td_(static_cast<int>(law_.rows.size())), jac_(6, nv_),
        di_(Vec::Zero(nv_)), qddot_(nv_), di_scratch_(nv_) {
    const unsigned f = law_.feedback;
    signals_.x = Vec::Constant(td_, kNaN);
    signals_.q = Vec::Constant(nq_, kNaN);
    signals_.x_dot = Vec::Constant(td_, kNaN);
    signals_.q_dot = Vec::Constant(nv_, kNaN);
    signals_.i = Vec::Constant(nv_, kNaN);
    signals_.di = Vec::Constant(nv_, kNaN);
    const bool ideal = sensing_.estimator == kIdeal;
    for (int k = 0; k < 3; ++k) {
      derived_[k] = (f & kDerivedBit[k]) != 0;
      need_[k] = (f & kBaseBit[k]) || (derived_[k] && !ideal);
      true_[k].resize(sensing_.chain[k].size);
      meas_[k].resize(sensing_.chain[k].size);
      rate_[k] = Vec::Zero(sensing_.chain[k].size);
    }
    // the law may reuse the plant's Jacobian only where it measures q exactly
    share_ = law_.shares_plant_kinematics && law_.kind != kPython &&
             sensing_.chain[1].exact && sensing_.chain[1].bandwidth == 0.0;
    need_jacobian_ = share_ || ((f & kXDot) && ideal);
    continuous_ = sensing_.sample_every == 0;
    period_ = dt * std::max(sensing_.sample_every, 1);
    for (int k = 0; k < 3; ++k)
      differentiators_.emplace_back(sensing_.estimator, sensing_.tau, period_,
                                    sensing_.chain[k].size);
  }

  // The integrated state y = (q̇, I_a, controller state, sensor states, estimator states) at the
  // start: sensors at rest on the initial signals, a dirty derivative starting from 0.
  Vec initial_state(const Vec &q) {
    const int base = static_cast<int>(run_.y0.size());
    int extra = 0;
    for (int k = 0; k < 3; ++k) {
      Chain &chain = sensing_.chain[k];
      chain.filter = chain.bandwidth > 0.0 ? base + extra : -1;
      if (chain.filter >= 0) extra += chain.size;
    }
    need_tip_ = need_[0] || sensing_.chain[0].filter >= 0;
    for (int k = 0; k < 3; ++k) {
      state_[k] = -1;
      if (continuous_ && derived_[k] && sensing_.estimator == kDirty) {
        state_[k] = base + extra;
        extra += sensing_.chain[k].size;
      }
    }
    Vec y(base + extra);
    y.head(base) = run_.y0;
    kinematics(q, false, need_tip_);
    true_signals(q, y.data());
    for (int k = 0; k < 3; ++k) {
      const Chain &chain = sensing_.chain[k];
      if (chain.filter >= 0) y.segment(chain.filter, chain.size) = true_[k];
    }
    measure(0, y.data());
    for (int k = 0; k < 3; ++k)
      if (state_[k] >= 0) y.segment(state_[k], meas_[k].size()) = meas_[k];
    return y;
  }

  // Continuous-time law: d/dt of y into dy and the commanded voltage into volts, at a stage.
  LawOutput stage(int tick, py::ssize_t row, double t, const Vec &q, const double *y, double *dy,
                  double *volts, Eigen::Vector3d *x_record) {
    const unsigned f = law_.feedback;
    kinematics(q, need_jacobian_, need_tip_ || x_record != nullptr);
    true_signals(q, y);
    sensor_rates(y, dy);
    measure(row, y);
    base_signals();
    const double *qdot = y, *current = y + nv_;
    if (sensing_.estimator == kIdeal) {
      ideal_rates(qdot);
      if (f & kDI) signals_.di = di_;  // İ_a of the previous stage
    } else {  // dirty derivative s/(τs + 1) as a state z: d = (u − z)/τ = ż
      for (int k = 0; k < 3; ++k) {
        if (state_[k] < 0) continue;
        const int n = static_cast<int>(meas_[k].size());
        Eigen::Map<const Vec> z(y + state_[k], n);
        rate_[k] = (meas_[k] - z) / sensing_.tau;
        Eigen::Map<Vec>(dy + state_[k], n) = rate_[k];
      }
      derived_signals();
    }
    const LawOutput out = evaluate(tick, t, y, dy + 2 * nv_, volts);
    plant_.rates(t, q, qdot, current, volts, phi(tick), dy, dy + nv_);
    if ((f & kDI) && sensing_.estimator == kIdeal) di_ = Eigen::Map<const Vec>(dy + nv_, nv_);
    if (x_record) {
      *x_record = x_;
      record(row);
    }
    return out;
  }

  // Digital control between samples: the plant and the sensors under the held voltage.
  void hold(int tick, double t, const Vec &q, const double *y, double *dy, const double *volts,
            Eigen::Vector3d *x_record) {
    const bool filters = has_filters();
    kinematics(q, false, (filters && sensing_.chain[0].filter >= 0) || x_record != nullptr);
    if (filters) {
      true_signals(q, y);
      sensor_rates(y, dy);
    }
    const int m = law_.state_size;
    if (m) Eigen::Map<Vec>(dy + 2 * nv_, m).setZero();  // P̂ changes at the samples only
    plant_.rates(t, q, y, y + nv_, volts, phi(tick), dy, dy + nv_);
    if (x_record) *x_record = x_;
  }

  // Digital control at sample `row`: measure, estimate, evaluate the law once. `held` is the
  // voltage applied up to now; the law's voltage goes to volts, its state rate to state_rate.
  LawOutput sample(int tick, py::ssize_t row, double t, const Vec &q, const double *y,
                   const double *held, double *volts, double *state_rate) {
    const unsigned f = law_.feedback;
    kinematics(q, need_jacobian_, need_tip_);
    true_signals(q, y);
    measure(row, y);
    base_signals();
    if (sensing_.estimator == kIdeal) {
      ideal_rates(y);
      if (f & kDI) {  // İ_a(t⁻): the plant's rate under the voltage held until now
        plant_.rates(t, q, y, y + nv_, held, phi(tick), qddot_.data(), di_scratch_.data());
        signals_.di = di_scratch_;
      }
    } else {
      for (int k = 0; k < 3; ++k)
        if (derived_[k]) rate_[k] = differentiators_[k].update(meas_[k]);
      derived_signals();
    }
    const LawOutput out = evaluate(tick, t, y, state_rate, volts);
    record(row);
    return out;
  }

  bool continuous() const { return continuous_; }
  double period() const { return period_; }

 private:
  static constexpr unsigned kBaseBit[3] = {kX, kQ, kI};
  static constexpr unsigned kDerivedBit[3] = {kXDot, kQDot, kDI};

  bool has_filters() const {
    return sensing_.chain[0].filter >= 0 || sensing_.chain[1].filter >= 0 ||
           sensing_.chain[2].filter >= 0;
  }

  const double *phi(int tick) const { return run_.phi ? run_.phi + tick * nv_ : nullptr; }

  void kinematics(const Vec &q, bool jacobian, bool tip) {
    if (jacobian) {
      plant_.body.jacobian_and_tip(q, jac_, x_);
    } else if (tip) {
      x_ = plant_.body.tip_position(q);
    }
  }

  void true_signals(const Vec &q, const double *y) {
    for (int r = 0; r < td_; ++r) true_[0][r] = x_[law_.rows[r]];
    true_[1] = q;
    true_[2] = Eigen::Map<const Vec>(y + nv_, nv_);
  }

  void sensor_rates(const double *y, double *dy) const {
    for (int k = 0; k < 3; ++k) {
      const Chain &chain = sensing_.chain[k];
      if (chain.filter < 0) continue;
      for (int c = 0; c < chain.size; ++c)
        dy[chain.filter + c] = chain.bandwidth * (true_[k][c] - y[chain.filter + c]);
    }
  }

  void measure(py::ssize_t row, const double *y) {
    for (int k = 0; k < 3; ++k) {
      const Chain &chain = sensing_.chain[k];
      if (!need_[k] && !sensing_.record[kSlot[k]]) continue;
      const double *source = chain.filter >= 0 ? y + chain.filter : true_[k].data();
      chain.read(source, row, meas_[k].data());
    }
  }

  void base_signals() {
    const unsigned f = law_.feedback;
    if (f & kX) signals_.x = meas_[0];
    if (f & kQ) signals_.q = meas_[1];
    if (f & kI) signals_.i = meas_[2];
  }

  void ideal_rates(const double *qdot) {
    const unsigned f = law_.feedback;
    if (f & kXDot) {
      const Eigen::Map<const Vec> v(qdot, nv_);
      for (int r = 0; r < td_; ++r) signals_.x_dot[r] = jac_.row(law_.rows[r]).dot(v);
    }
    if (f & kQDot) signals_.q_dot = Eigen::Map<const Vec>(qdot, nv_);
  }

  void derived_signals() {
    if (derived_[0]) signals_.x_dot = rate_[0];
    if (derived_[1]) signals_.q_dot = rate_[1];
    if (derived_[2]) signals_.di = rate_[2];
  }

  LawOutput evaluate(int tick, double t, const double *y, double *state_rate, double *volts) {
    return evaluate_law(law_, plant_.body.model, tick, t, run_.xd + tick * td_,
                        run_.xd_dot + tick * td_, signals_,
                        share_ ? &jac_ : nullptr, y + 2 * nv_, state_rate,
                        volts);
  }

  // what the law saw at sample `row` (NaN for what it did not declare)
  void record(py::ssize_t row) const {
    const Vec *seen[6] = {&signals_.x, &signals_.q, &signals_.x_dot, &signals_.q_dot,
                          &signals_.i, &signals_.di};
    for (int s = 0; s < 6; ++s) {
      if (!sensing_.record[s]) continue;
      const auto n = seen[s]->size();
      std::copy(seen[s]->data(), seen[s]->data() + n, sensing_.record[s] + row * n);
    }
  }

  static constexpr int kSlot[3] = {0, 1, 4};  // record slots of X, q, I_a

  Run &run_;
  Plant &plant_;
  Law &law_;
  Sensing &sensing_;
  int nv_, nq_, td_;
  Mat6x jac_;
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero();
  Vec di_, qddot_, di_scratch_;
  Signals signals_;
  Vec true_[3], meas_[3], rate_[3];
  std::vector<Differentiator> differentiators_;
  int state_[3] = {-1, -1, -1};
  bool derived_[3] = {false, false, false}, need_[3] = {false, false, false};
  bool need_tip_ = false, need_jacobian_ = false, continuous_ = true, share_ = false;
  double period_ = 0.0;
};

// The projection extension keeps ‖P̂‖ ≤ P_max: its rate has no outward part on the sphere, but
// a finite step along it still leaves the ball by O(step²), so each step ends on the ball.
template <typename Segment>
void project(const Law &law, Segment p) {
  if (law.kind != kSeries || law.leakage != kProjection) return;
  const double norm = p.norm();
  if (norm > law.projection_bound) p *= law.projection_bound / norm;
}

// RK4 with a fixed step on y = (q̇, I_a, controller state, sensor and estimator states) and q;
// q advances on the joint manifold with pinocchio::integrate, so joints with nq ≠ nv are exact.
// Continuous-time law: evaluated at every stage. Digital control: evaluated once per sample,
// its voltage held (zero-order hold) while RK4 integrates the plant, its state advanced at the
// samples by P̂ ← P̂ + T_s dP̂/dt (explicit Euler at the sample rate, the same for every law).
void integrate_run(Run &run, double t0, double dt, int steps, int check_every) {
  Plant &plant = *run.plant;
  const pin::Model &model = plant.body.model;
  const int nq = plant.nq, nv = plant.nv, m = run.law->state_size;
  Loop loop(run, dt);
  Vec q = run.q0, qs(nq), q_next(nq);
  Vec y = loop.initial_state(q);
  const int ny = static_cast<int>(y.size()), base = 2 * nv + m;
  Vec ys(ny), k1(ny), k2(ny), k3(ny), k4(ny), qdot2(nv), qdot3(nv), step(nv);
  Vec volts = Vec::Zero(nv), scratch(nv), pending = Vec::Zero(m), fresh(nv);
  const int every = run.sensing.sample_every, delay = run.sensing.delay;
  std::vector<Vec> queue(delay + 1, Vec::Zero(nv));  // voltages of the last delay + 1 samples
  const double half = 0.5 * dt, sixth = dt / 6.0;
  Eigen::Vector3d x;
  LawOutput out;
  int k = 0;
  for (k = 0; k <= steps; ++k) {
    const double t = t0 + dt * k;
    const int tick = 2 * k;
    if (loop.continuous()) {
      out = loop.stage(tick, k, t, q, y.data(), k1.data(), volts.data(), &x);
    } else {
      if (k % every == 0) {
        const int s = k / every;
        if (m) {
          y.segment(2 * nv, m) += loop.period() * pending;  // P̂ of this sample (Euler)
          project(*run.law, y.segment(2 * nv, m));
        }
        out = loop.sample(tick, s, t, q, y.data(), volts.data(), fresh.data(), pending.data());
        queue[s % (delay + 1)] = fresh;
        if (s >= delay) volts = queue[(s - delay) % (delay + 1)];  // zero until then
      }
      loop.hold(tick, t, q, y.data(), k1.data(), volts.data(), &x);
    }
    Eigen::Map<Vec>(run.rec_q + k * nq, nq) = q;
    Eigen::Map<Vec>(run.rec_qdot + k * nv, nv) = y.head(nv);
    Eigen::Map<Vec>(run.rec_current + k * nv, nv) = y.segment(nv, nv);
    if (m) Eigen::Map<Vec>(run.rec_state + k * m, m) = y.segment(2 * nv, m);
    Eigen::Map<Vec>(run.rec_voltage + k * nv, nv) = volts;
    Eigen::Map<Eigen::Vector3d>(run.rec_x + 3 * k) = x;
    run.rec_bound[k] = out.bound;
    run.rec_robust[k] = out.robust_voltage;
    run.rec_near_singular[k] = out.near_singular;
    if (k == steps) break;
    auto rates = [&](int stage_tick, double stage_t, const Vec &qq, const Vec &yy, Vec &dy) {
      if (loop.continuous())
        loop.stage(stage_tick, k, stage_t, qq, yy.data(), dy.data(), scratch.data(), nullptr);
      else
        loop.hold(stage_tick, stage_t, qq, yy.data(), dy.data(), volts.data(), nullptr);
    };
    ys = k1 * half + y;
    pin::integrate(model, q, y.head(nv) * half, qs);
    rates(tick + 1, t + half, qs, ys, k2);
    qdot2 = ys.head(nv);
    ys = k2 * half + y;
    pin::integrate(model, q, qdot2 * half, qs);
    rates(tick + 1, t + half, qs, ys, k3);
    qdot3 = ys.head(nv);
    ys = k3 * dt + y;
    pin::integrate(model, q, qdot3 * dt, qs);
    rates(tick + 2, t + dt, qs, ys, k4);
    step = (y.head(nv) + 2.0 * (qdot2 + qdot3) + ys.head(nv)) * sixth;
    pin::integrate(model, q, step, q_next);
    q = q_next;
    k2 += k3;
    k2 *= 2.0;
    k2 += k1;
    k2 += k4;
    k2 *= sixth;
    y += k2;
    if (m && loop.continuous()) project(*run.law, y.segment(2 * nv, m));
    if (k % check_every == 0 || k == steps - 1) {
      const double t_next = t0 + dt * (k + 1);
      int bad = 0;
      if (!q.allFinite()) bad |= 1;
      if (!y.head(nv).allFinite()) bad |= 2;
      if (!y.segment(nv, nv).allFinite()) bad |= 4;
      if (m && !y.segment(2 * nv, m).allFinite()) bad |= 8;
      if (ny > base && !y.tail(ny - base).allFinite()) bad |= 16;
      if (bad) {
        run.fail_kind = 1;
        run.fail_index = bad;
        run.fail_time = t_next;
        break;
      }
      for (int j = 0; j < nq; ++j) {
        if (q[j] < run.lo[j] || q[j] > run.hi[j]) {
          run.fail_kind = 2;
          run.fail_index = j;
          run.fail_value = q[j];
          run.fail_time = t_next;
          break;
        }
      }
      if (run.fail_kind) break;
    }
  }
  run.samples = k + 1;
}

// The sensing of a run from its optional "sensing" entry (sensing.py: Sensing.engine_spec);
// `rows` samples are recorded and need noise.
void read_sensing(Run &run, const py::dict &spec, int td, int nq, int nv, int steps) {
  Sensing &sensing = run.sensing;
  const int sizes[3] = {td, nq, nv};
  for (int k = 0; k < 3; ++k) {
    Chain &chain = sensing.chain[k];
    chain.size = sizes[k];
    chain.bias = Vec::Zero(sizes[k]);
    chain.resolution = Vec::Zero(sizes[k]);
    chain.range = Vec::Constant(sizes[k], std::numeric_limits<double>::infinity());
  }
  if (!spec.contains("sensing") || spec["sensing"].is_none()) return;
  const py::dict s = spec["sensing"].cast<py::dict>();
  sensing.estimator = s["estimator"].cast<int>();
  sensing.tau = s["tau"].cast<double>();
  sensing.sample_every = s["sample_every"].cast<int>();
  sensing.delay = s["delay"].cast<int>();
  if (sensing.estimator < kIdeal || sensing.estimator > kDifference)
    throw std::invalid_argument("engine: unknown estimator");
  if (sensing.sample_every < 0 || sensing.delay < 0)
    throw std::invalid_argument("engine: sample_every and delay must be ≥ 0");
  if (sensing.estimator == kDifference && sensing.sample_every == 0)
    throw std::invalid_argument("engine: a finite difference needs a controller rate");
  if (sensing.estimator == kDirty && !(sensing.tau > 0.0))
    throw std::invalid_argument("engine: a dirty derivative needs tau > 0");
  const py::ssize_t rows =
      sensing.sample_every ? steps / sensing.sample_every + 1 : static_cast<py::ssize_t>(steps) + 1;
  const py::list chains = s["chains"].cast<py::list>();
  if (chains.size() != 3) throw std::invalid_argument("engine: three sensor chains expected");
  for (int k = 0; k < 3; ++k) {
    Chain &chain = sensing.chain[k];
    const py::dict c = chains[k].cast<py::dict>();
    const int n = chain.size;
    chain.bias = Eigen::Map<const Vec>(data_of(field(c, "bias", n)), n);
    chain.resolution = Eigen::Map<const Vec>(data_of(field(c, "resolution", n)), n);
    chain.range = Eigen::Map<const Vec>(data_of(field(c, "range", n)), n);
    chain.bandwidth = c["bandwidth"].cast<double>();
    chain.noise = c["noise"].is_none() ? nullptr : buffer<double>(c, "noise", rows * n);
    chain.rows = rows;
    chain.exact = chain.noise == nullptr && chain.bias.isZero(0.0) &&
                  chain.resolution.isZero(0.0) && std::isinf(chain.range.minCoeff());
  }
  static const char *names[6] = {"measured_x", "measured_q", "measured_x_dot",
                                 "measured_q_dot", "measured_i", "measured_di"};
  const int signal_sizes[6] = {td, nq, td, nv, nv, nv};
  if (s["record"].cast<bool>())
    for (int k = 0; k < 6; ++k) sensing.record[k] = buffer<double>(s, names[k], rows * signal_sizes[k]);
}

Run make_run(const std::shared_ptr<Plant> &plant, const std::shared_ptr<Law> &law,
             const py::dict &spec, int steps) {
  Run run;
  run.plant = plant;
  run.law = law;
  run.owner = spec;
  const int nq = plant->nq, nv = plant->nv, m = law->state_size;
  const int td = static_cast<int>(law->rows.size());
  const py::ssize_t ticks = 2 * static_cast<py::ssize_t>(steps) + 1, n = steps + 1;
  if (law->nv != nv || law->nq != nq)
    throw std::invalid_argument("engine: the law and the plant have different sizes");
  if (law->kind == kSeries && law->xi.rows() < ticks)
    throw std::invalid_argument("engine: the xi table is shorter than the run");
  run.xd = buffer<double>(spec, "xd", ticks * td);
  run.xd_dot = buffer<double>(spec, "xd_dot", ticks * td);
  run.phi = spec["phi"].is_none() ? nullptr : buffer<double>(spec, "phi", ticks * nv);
  run.lo = buffer<double>(spec, "lo", nq);
  run.hi = buffer<double>(spec, "hi", nq);
  run.q0 = Eigen::Map<const Vec>(buffer<double>(spec, "q0", nq), nq);
  run.y0 = Eigen::Map<const Vec>(buffer<double>(spec, "y0", 2 * nv + m), 2 * nv + m);
  run.rec_q = buffer<double>(spec, "q", n * nq);
  run.rec_qdot = buffer<double>(spec, "q_dot", n * nv);
  run.rec_current = buffer<double>(spec, "current", n * nv);
  run.rec_state = m ? buffer<double>(spec, "coefficients", n * m) : nullptr;
  run.rec_voltage = buffer<double>(spec, "voltage_command", n * nv);
  run.rec_x = buffer<double>(spec, "x", n * 3);
  run.rec_bound = buffer<double>(spec, "bound", n);
  run.rec_robust = buffer<double>(spec, "robust_voltage", n);
  run.rec_near_singular = buffer<bool>(spec, "near_singular", n);
  read_sensing(run, spec, td, nq, nv, steps);
  return run;
}

// Advance every run of the batch from t0 for `steps` steps of dt; runs are independent, so
// `threads` workers take them in turn. Returns per run (samples, fail_kind, fail_index,
// fail_time, fail_value).
py::list run_batch(const std::vector<std::shared_ptr<Plant>> &plants,
                   const std::vector<std::shared_ptr<Law>> &laws, const py::list &specs,
                   double t0, double dt, int steps, int threads, int check_every) {
  const size_t count = plants.size();
  if (laws.size() != count || specs.size() != count)
    throw std::invalid_argument("engine: as many plants, laws and runs are needed");
  std::vector<Run> runs;
  runs.reserve(count);
  bool python_law = false;
  for (size_t b = 0; b < count; ++b) {
    runs.push_back(make_run(plants[b], laws[b], specs[b].cast<py::dict>(), steps));
    python_law = python_law || laws[b]->kind == kPython;
  }
  // A plant or law given to two runs holds one workspace: those runs share a thread.
  std::vector<const void *> owners;
  for (size_t b = 0; b < count; ++b) {
    owners.push_back(plants[b].get());
    owners.push_back(laws[b].get());
  }
  std::sort(owners.begin(), owners.end());
  const bool shared = std::adjacent_find(owners.begin(), owners.end()) != owners.end();
  std::exception_ptr failure;
  std::mutex failure_lock;
  {
    py::gil_scoped_release release;
    const int workers = python_law || shared ? 1 : std::max(1, std::min<int>(threads, count));
    auto work = [&](int first) {
      try {
        for (size_t b = first; b < count; b += workers) integrate_run(runs[b], t0, dt, steps,
                                                                        check_every);
      } catch (...) {
        std::lock_guard<std::mutex> guard(failure_lock);
        failure = std::current_exception();
      }
    };
    if (workers == 1) {
      work(0);
    } else {
      std::vector<std::thread> pool;
      for (int w = 0; w < workers; ++w) pool.emplace_back(work, w);
      for (auto &thread : pool) thread.join();
    }
  }
  if (failure) std::rethrow_exception(failure);
  py::list outcome;
  for (const Run &run : runs)
    outcome.append(py::make_tuple(run.samples, run.fail_kind, run.fail_index, run.fail_time,
                                  run.fail_value));
  return outcome;
}

Vec to_vec(const RowArray &a) { return Eigen::Map<const Vec>(a.data(), a.size()); }

}  // namespace

PYBIND11_MODULE(_engine, m) {
  m.doc() = "Compiled closed loop of lcp-control (plant, laws, RK4); see lcp_control/engine.py.";

  py::class_<Plant, std::shared_ptr<Plant>>(m, "Plant")
      .def(py::init<const py::dict &>())
      .def(
          "rates",
          [](Plant &p, const RowArray &q, const RowArray &qdot, const RowArray &current,
             const RowArray &volts, py::object phi, double t) {
            if (q.size() != p.nq || qdot.size() != p.nv || current.size() != p.nv ||
                volts.size() != p.nv)
              throw std::invalid_argument("Plant.rates: wrong sizes");
            Vec qddot(p.nv), di(p.nv);
            RowArray phi_arr;
            if (!phi.is_none()) {
              phi_arr = RowArray::ensure(phi);
              if (!phi_arr || phi_arr.size() != p.nv)
                throw std::invalid_argument("Plant.rates: phi must hold one voltage per motor");
            }
            p.rates(t, to_vec(q), qdot.data(), current.data(), volts.data(),
                    phi.is_none() ? nullptr : phi_arr.data(), qddot.data(), di.data());
            return py::make_tuple(qddot, di);
          },
          py::arg("q"), py::arg("qdot"), py::arg("current"), py::arg("voltage"),
          py::arg("phi") = py::none(), py::arg("t") = 0.0)
      .def("tip_position", [](Plant &p, const RowArray &q) {
        return Vec(p.body.tip_position(to_vec(q)));
      })
      .def_property_readonly("nq", [](const Plant &p) { return p.nq; })
      .def_property_readonly("nv", [](const Plant &p) { return p.nv; });

  py::class_<Law, std::shared_ptr<Law>>(m, "Law")
      .def(py::init<const py::dict &>())
      .def(
          "evaluate",
          [](Law &law, int tick, double t, const RowArray &xd, const RowArray &xd_dot,
             py::object x, py::object q, py::object x_dot, py::object q_dot, py::object i,
             py::object di, const RowArray &state) {
            const int td = static_cast<int>(law.rows.size());
            if (xd.size() != td || xd_dot.size() != td || state.size() != law.state_size)
              throw std::invalid_argument("Law.evaluate: wrong sizes");
            Signals s;
            auto get = [](const py::object &o, int size) {
              if (o.is_none()) return Vec(Vec::Constant(size, kNaN));
              RowArray a = RowArray::ensure(o);
              if (!a || a.size() != size) throw std::invalid_argument("Law.evaluate: signal size");
              return to_vec(a);
            };
            s.x = get(x, td);
            s.q = get(q, law.nq);
            s.x_dot = get(x_dot, td);
            s.q_dot = get(q_dot, law.nv);
            s.i = get(i, law.nv);
            s.di = get(di, law.nv);
            if (law.kind != kPython && law.kind == kSeries && tick >= law.xi.rows())
              throw std::invalid_argument("Law.evaluate: tick beyond the xi table");
            Vec volts(law.nv), rate = Vec::Zero(law.state_size);
            const LawOutput out = evaluate_law(law, law.nominal->model, tick, t, xd.data(),
                                               xd_dot.data(), s, nullptr, state.data(),
                                               rate.data(), volts.data());
            return py::make_tuple(volts, rate, out.bound, out.robust_voltage, out.near_singular);
          },
          py::arg("tick"), py::arg("t"), py::arg("xd"), py::arg("xd_dot"), py::arg("x"),
          py::arg("q"), py::arg("x_dot"), py::arg("q_dot"), py::arg("i"), py::arg("di"),
          py::arg("state"));

  m.def(
      "differentiate",
      [](int kind, double tau, double period, const Mat &samples) {
        if (kind != kDirty && kind != kDifference)
          throw std::invalid_argument("differentiate: kind 1 (dirty) or 2 (difference)");
        Differentiator d(kind, tau, period, static_cast<int>(samples.cols()));
        Mat out(samples.rows(), samples.cols());
        for (Eigen::Index k = 0; k < samples.rows(); ++k)
          out.row(k) = d.update(samples.row(k).transpose()).transpose();
        return out;
      },
      py::arg("kind"), py::arg("tau"), py::arg("period"), py::arg("samples"),
      "The sampled rate estimator of the loop on rows of samples (one per sample period).");

  m.def("run_batch", &run_batch, py::arg("plants"), py::arg("laws"), py::arg("runs"),
        py::arg("t0"), py::arg("dt"), py::arg("steps"), py::arg("threads") = 1,
        py::arg("check_every") = 64);

  m.def(
      "damped_solve",
      [](const Mat &jac, const Vec &w, double damping, double threshold) {
        if (w.size() != jac.rows()) throw std::invalid_argument("damped_solve: sizes differ");
        bool near_singular = false;
        Eigen::PartialPivLU<Mat> lu;
        Vec x(jac.cols());
        damped_solve(jac, w, damping, threshold, lu, x, near_singular);
        return py::make_tuple(x, near_singular);
      },
      py::arg("jacobian"), py::arg("w"), py::arg("damping"), py::arg("singular_threshold"),
      "x with J x ≈ w: exact for a well-conditioned square J, else Jᵀ(JJᵀ + δ²I)⁻¹w; and "
      "whether σ_min(J) < singular_threshold.");
}
