#include "python/spec.hpp"

#include <string>
#include <vector>

#include "core/codes.hpp"
#include "core/conventional_robust_law.hpp"
#include "core/legendre_robust_law.hpp"
#include "core/task_space_law.hpp"
#include "python/fields.hpp"
#include "python/python_law.hpp"

namespace py = pybind11;

namespace lcp {
namespace {

LawShape read_shape(const py::dict &spec) {
  LawShape shape;
  shape.feedback = value<unsigned>(spec, "law", "feedback");
  shape.nq = value<int>(spec, "law", "nq");
  shape.nv = value<int>(spec, "law", "nv");
  shape.state_size = value<int>(spec, "law", "state_size");
  shape.rows = value<std::vector<int>>(spec, "law", "rows");
  if (shape.feedback > 63)
    throw SpecError("engine: law['feedback'] has bits beyond the six signals");
  if (shape.nq < 1 || shape.nv < 1 || shape.state_size < 0)
    throw SpecError("engine: law sizes nq = " + std::to_string(shape.nq) +
                    ", nv = " + std::to_string(shape.nv) + ", state_size = " +
                    std::to_string(shape.state_size) + ": expected nq, nv ≥ 1 and state_size ≥ 0");
  if (shape.rows.empty() || shape.rows.size() > 3)
    throw SpecError("engine: law['rows'] has " + std::to_string(shape.rows.size()) +
                    " task axes, expected 1 to 3");
  for (int r : shape.rows)
    if (r < 0 || r > 2)
      throw SpecError("engine: law['rows'] holds " + std::to_string(r) +
                      ", expected task axes 0 (x), 1 (y), 2 (z)");
  return shape;
}

TaskSpaceParameters read_task_space(const py::dict &spec, const LawShape &shape) {
  TaskSpaceParameters p;
  p.nominal = std::make_shared<const RigidBody>(
      read_body(entry(spec, "law", "nominal").cast<py::dict>(), "law['nominal']"));
  if (p.nominal->nq() != shape.nq || p.nominal->nv() != shape.nv)
    throw SpecError("engine: the law's nominal model has nq = " + std::to_string(p.nominal->nq()) +
                    ", nv = " + std::to_string(p.nominal->nv()) + ", expected the law's nq = " +
                    std::to_string(shape.nq) + ", nv = " + std::to_string(shape.nv));
  p.shares_plant_kinematics = value<bool>(spec, "law", "shares_plant_kinematics");
  p.jacobian_scale = value<double>(spec, "law", "jacobian_scale");
  p.damping = value<double>(spec, "law", "damping");
  p.singular_threshold = value<double>(spec, "law", "singular_threshold");
  const int td = shape.task_dim();
  p.kp = matrix(spec, "law", "kp", td, td);
  p.k_r_hat = vector(spec, "law", "k_r_hat", shape.nv);
  p.posture_gain = value<double>(spec, "law", "posture_gain");
  p.posture = vector(spec, "law", "posture", shape.nq);
  return p;
}

}  // namespace

std::shared_ptr<Law> read_law(const py::dict &spec) {
  const int kind = value<int>(spec, "law", "kind");
  LawShape shape = read_shape(spec);
  if (kind == kPython) {
    const unsigned provided = value<unsigned>(spec, "law", "provided");
    if (provided >= (1u << kProvidedNames.size()))
      throw SpecError("engine: law['provided'] has bits beyond the engine's inputs");
    std::unique_ptr<TaskSpaceLaw> terms;
    if (provided) terms = std::make_unique<TaskSpaceLaw>(shape, read_task_space(spec, shape));
    return std::make_shared<PythonLaw>(shape, provided, std::move(terms),
                                       entry(spec, "law", "callback"),
                                       value<bool>(spec, "law", "batched"),
                                       spec.contains("tag") ? value<long>(spec, "law", "tag") : -1);
  }
  if (kind != kNoRobust && kind != kLegendreRobust && kind != kConventionalRobust)
    throw SpecError("engine: law['kind'] = " + std::to_string(kind) +
                    ", expected one of lcp_control._engine.LAW_KINDS");
  TaskSpaceParameters task = read_task_space(spec, shape);
  if (kind == kNoRobust) return std::make_shared<TaskSpaceLaw>(shape, std::move(task));
  if (kind == kLegendreRobust) {
    LegendreRobustParameters s;
    s.gamma = value<double>(spec, "law", "gamma");
    s.lam = value<double>(spec, "law", "lam");
    s.beta = value<double>(spec, "law", "beta");
    s.xi = matrix(spec, "law", "xi", -1, shape.state_size);
    if (spec.contains("leakage")) {
      s.leakage = value<int>(spec, "law", "leakage");
      s.leakage_gain = value<double>(spec, "law", "leakage_gain");
      s.projection_bound = value<double>(spec, "law", "projection_bound");
    }
    return std::make_shared<LegendreRobustLaw>(shape, std::move(task), std::move(s));
  }
  ConventionalRobustParameters c;
  c.lam = value<double>(spec, "law", "lam");
  c.beta = value<double>(spec, "law", "beta");
  c.r_norm = value<double>(spec, "law", "r_norm");
  c.l_norm = value<double>(spec, "law", "l_norm");
  c.disturbance_bound = value<double>(spec, "law", "disturbance_bound");
  c.jacobian_ratio = value<double>(spec, "law", "jacobian_ratio");
  c.k_r_true = vector(spec, "law", "k_r_true", shape.nv);
  if (spec.contains("spectral_norm")) c.spectral_norm = value<bool>(spec, "law", "spectral_norm");
  if (spec.contains("true_body") && !spec["true_body"].is_none()) {
    c.truth = std::make_shared<const RigidBody>(
        read_body(spec["true_body"].cast<py::dict>(), "law['true_body']"));
    if (c.truth->nv() != shape.nv || c.truth->nq() != shape.nq)
      throw SpecError("engine: law['true_body'] has other sizes than the law");
  }
  return std::make_shared<ConventionalRobustLaw>(shape, std::move(task), std::move(c));
}

}  // namespace lcp
