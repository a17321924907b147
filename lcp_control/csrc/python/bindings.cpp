// lcp_control._engine: the compiled closed loop (see lcp_control/engine.py). Python builds
// every object from dicts of arrays (spec.hpp); the code tables are exported from codes.hpp.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "core/batch.hpp"
#include "core/codes.hpp"
#include "core/linalg.hpp"
#include "core/sensing.hpp"
#include "python/spec.hpp"

namespace py = pybind11;
using namespace lcp;

namespace {

using RowArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

template <typename Table>
py::dict table(const Table &entries) {
  py::dict out;
  for (const auto &[name, code] : entries) out[name] = code;
  return out;
}

py::object parameter_error(const std::string &message) {
  return py::module_::import("lcp_control.exceptions").attr("ParameterError")(message);
}

// A Python exception object for a run's failure: the Python law's own exception, a
// ParameterError for a malformed input, a RuntimeError for anything else.
py::object python_error(const std::exception_ptr &failure) {
  try {
    std::rethrow_exception(failure);
  } catch (py::error_already_set &e) {
    return e.value();
  } catch (const SpecError &e) {
    return parameter_error(e.what());
  } catch (const std::exception &e) {
    return py::module_::import("builtins").attr("RuntimeError")(std::string("engine: ") + e.what());
  }
}

Vec checked_vector(const RowArray &a, const char *what, py::ssize_t size) {
  if (a.size() != size)
    throw SpecError(std::string(what) + " has " + std::to_string(a.size()) + " entries, expected " +
                    std::to_string(size));
  return Eigen::Map<const Vec>(a.data(), size);
}

// Signals given by name for one standalone evaluation; None: not declared (NaN).
Vec signal(const py::object &value, const char *name, int size) {
  if (value.is_none()) return Vec::Constant(size, kNaN);
  RowArray a = RowArray::ensure(value);
  if (!a)
    throw SpecError(std::string("CompiledLaw.evaluate: ") + name + " is not an array of numbers");
  return checked_vector(a, (std::string("CompiledLaw.evaluate: ") + name).c_str(), size);
}

py::tuple plant_rates(const Plant &plant, const RowArray &q, const RowArray &qdot,
                      const RowArray &current, const RowArray &volts, const py::object &phi,
                      double t, const py::object &drive_state) {
  const int nq = plant.nq(), nv = plant.nv();
  const Vec qv = checked_vector(q, "Plant.rates: q", nq);
  const Vec v = checked_vector(qdot, "Plant.rates: qdot", nv);
  const Vec i = checked_vector(current, "Plant.rates: current", nv);
  const Vec u = checked_vector(volts, "Plant.rates: voltage", nv);
  Vec phi_v;
  if (!phi.is_none()) phi_v = checked_vector(RowArray::ensure(phi), "Plant.rates: phi", nv);
  const int ne = plant.drive_state_size();
  Vec drive, drive_rate(ne);
  if (ne) {
    if (drive_state.is_none())
      throw SpecError("Plant.rates: this plant has " + std::to_string(ne) +
                      " drive states (θ, θ̇, z, energies): pass drive_state=");
    drive = checked_vector(RowArray::ensure(drive_state), "Plant.rates: drive_state", ne);
  }
  PlantData data = plant.make_data();
  Vec qddot(nv), di(nv);
  plant.rates(t, qv, v.data(), i.data(), u.data(), phi.is_none() ? nullptr : phi_v.data(), data,
              qddot.data(), di.data(), ne ? drive.data() : nullptr,
              ne ? drive_rate.data() : nullptr);
  if (ne) return py::make_tuple(qddot, di, drive_rate);
  return py::make_tuple(qddot, di);
}

py::tuple law_evaluate(const Law &law, int tick, double t, const RowArray &xd,
                       const RowArray &xd_dot, const py::object &x, const py::object &q,
                       const py::object &x_dot, const py::object &q_dot, const py::object &i,
                       const py::object &di, const RowArray &state) {
  const LawShape &shape = law.shape();
  const int td = shape.task_dim();
  const Vec xd_v = checked_vector(xd, "CompiledLaw.evaluate: xd", td);
  const Vec xd_dot_v = checked_vector(xd_dot, "CompiledLaw.evaluate: xd_dot", td);
  const Vec state_v = checked_vector(state, "CompiledLaw.evaluate: state", shape.state_size);
  Signals s;
  s.x = signal(x, "x", td);
  s.q = signal(q, "q", shape.nq);
  s.x_dot = signal(x_dot, "x_dot", td);
  s.q_dot = signal(q_dot, "q_dot", shape.nv);
  s.i = signal(i, "i", shape.nv);
  s.di = signal(di, "di", shape.nv);
  if (law.covered_ticks() >= 0 && (tick < 0 || tick >= law.covered_ticks()))
    throw SpecError("CompiledLaw.evaluate: tick " + std::to_string(tick) +
                    " is outside the xi table (" + std::to_string(law.covered_ticks()) + " rows)");
  LawInputs in;
  in.t = t;
  in.tick = tick;
  in.tick_time = t;  // one evaluation: its time is its tick's
  in.xd = xd_v.data();
  in.xd_dot = xd_dot_v.data();
  in.signals = &s;
  in.state = state_v.data();
  auto workspace = law.make_workspace();
  Vec volts(shape.nv), rate = Vec::Zero(shape.state_size);
  const LawDiagnostics diagnostics = law.evaluate(in, *workspace, rate.data(), volts.data());
  return py::make_tuple(volts, rate, diagnostics.bound, diagnostics.robust_voltage,
                        diagnostics.near_singular);
}

// The named parts of a plant's drive state, name → (offset, size); the energy part by term.
py::dict drive_state_parts(const Plant &plant) {
  const Drive &drive = plant.drive();
  py::dict out;
  for (int p = 0; p < 4; ++p) {
    const Span &span = drive.part(static_cast<Drive::Part>(p));
    if (!span.size) continue;
    if (p != Drive::kEnergy) {
      out[Drive::kPartNames[p]] = py::make_tuple(span.offset, span.size);
      continue;
    }
    for (const auto &[name, term] : kEnergyTermNames)
      out[name] = py::make_tuple(span.offset + term, 1);
  }
  return out;
}

// The runs of a batch, advanced chunk by chunk (integrator.hpp): the first call to `advance`
// starts them, each call brings the chunk's laws and run dicts (tables and buffers).
class Batch {
 public:
  Batch(std::vector<std::shared_ptr<Plant>> plants, double t0, double dt, int steps, int threads,
        int check_every)
      : plants_(std::move(plants)),
        t0_(t0),
        dt_(dt),
        steps_(steps),
        threads_(threads),
        check_every_(check_every) {
    if (steps < 1 || threads < 1 || check_every < 1)
      throw SpecError("engine: steps, threads and check_every must be ≥ 1");
  }

  py::list advance(const std::vector<std::shared_ptr<Law>> &laws, const py::list &specs, int end) {
    const size_t count = plants_.size();
    if (laws.size() != count || specs.size() != count)
      throw SpecError("engine: " + std::to_string(count) + " plants, " +
                      std::to_string(laws.size()) + " laws and " + std::to_string(specs.size()) +
                      " runs given; expected one of each per run");
    const int begin = next_;
    if (end <= begin || end > steps_)
      throw SpecError("engine: a chunk must end after step " + std::to_string(begin) +
                      " and at most at step " + std::to_string(steps_) + ", not at " +
                      std::to_string(end));
    const bool first = runs_.empty();
    if (first) runs_.resize(count);
    for (size_t b = 0; b < count; ++b) {
      const py::dict spec = specs[b].cast<py::dict>();
      if (first)
        runs_[b] = std::make_unique<Integration>(
            read_batch_run(plants_[b], laws[b], spec, steps_, end - begin), t0_, dt_, steps_,
            check_every_);
      else if (runs_[b] && !runs_[b]->stopped())
        read_chunk(runs_[b]->run(), laws[b], spec, end - begin);
    }
    std::vector<std::exception_ptr> failures;
    std::vector<int> rows;
    {
      py::gil_scoped_release release;
      failures = advance_batch(runs_, end, threads_, rows);
    }
    next_ = end;
    py::list outcome;
    for (size_t b = 0; b < count; ++b) {
      if (failures[b]) {
        outcome.append(py::make_tuple(rows[b], 0, -1, 0.0, 0.0, python_error(failures[b])));
        runs_[b].reset();  // a run that threw is over
        continue;
      }
      if (!runs_[b]) {
        outcome.append(py::make_tuple(0, 0, -1, 0.0, 0.0, py::none()));
        continue;
      }
      const Outcome &o = runs_[b]->run().outcome;
      outcome.append(py::make_tuple(rows[b], o.failure, o.index, o.time, o.value, py::none()));
    }
    return outcome;
  }

 private:
  std::vector<std::shared_ptr<Plant>> plants_;
  double t0_, dt_;
  int steps_, threads_, check_every_, next_ = 0;
  std::vector<std::unique_ptr<Integration>> runs_;
};

}  // namespace

PYBIND11_MODULE(_engine, m) {
  m.doc() = "Compiled closed loop of lcp-control (plant, laws, RK4); see lcp_control/engine.py.";

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SpecError &e) {
      py::object error = parameter_error(e.what());
      PyErr_SetObject(reinterpret_cast<PyObject *>(Py_TYPE(error.ptr())), error.ptr());
    }
  });

  m.attr("SIGNALS") = table(kSignalNames);
  m.attr("JOINT_CODES") = table(kJointNames);
  m.attr("LAW_KINDS") = table(kLawNames);
  m.attr("PROVIDED") = table(kProvidedNames);
  m.attr("LEAKAGES") = table(kLeakageNames);
  m.attr("ESTIMATORS") = table(kEstimatorNames);
  m.attr("NON_FINITE") = table(kNonFiniteNames);
  m.attr("ENERGY_TERMS") = table(kEnergyTermNames);
  m.attr("FAILURE_NON_FINITE") = static_cast<int>(kNonFinite);
  m.attr("FAILURE_OUTSIDE_LIMITS") = static_cast<int>(kOutsideLimits);

  py::class_<Plant, std::shared_ptr<Plant>>(m, "Plant")
      .def(py::init(&read_plant), py::arg("spec"))
      .def("rates", &plant_rates, py::arg("q"), py::arg("qdot"), py::arg("current"),
           py::arg("voltage"), py::arg("phi") = py::none(), py::arg("t") = 0.0,
           py::arg("drive_state") = py::none(),
           "(q̈, İ_a) of eq. (2) and (4) at one state and commanded voltage [V]; with drive "
           "states (drive.hpp), (q̈, İ_a, the drive state's rate).")
      .def_property_readonly("nq", &Plant::nq)
      .def_property_readonly("nv", &Plant::nv)
      .def_property_readonly("drive_state_size", &Plant::drive_state_size)
      .def_property_readonly("drive_state_parts", &drive_state_parts,
                             "Each named part of the drive state: theta, theta_dot (flexible), "
                             "bristle (LuGre), and each energy term (ENERGY_TERMS), as (offset, "
                             "size); absent parts left out.");

  py::class_<Law, std::shared_ptr<Law>>(
      m, "CompiledLaw",
      "A voltage law as the engine evaluates it, built from a law's dict of arrays; a "
      "Python law builds one per run.")
      .def(py::init(&read_law), py::arg("spec"))
      .def("evaluate", &law_evaluate, py::arg("tick"), py::arg("t"), py::arg("xd"),
           py::arg("xd_dot"), py::arg("x"), py::arg("q"), py::arg("x_dot"), py::arg("q_dot"),
           py::arg("i"), py::arg("di"), py::arg("state"),
           "(voltages, state rate, bound, ‖u_r‖, near_singular) at one evaluation.");

  m.def(
      "differentiate",
      [](int estimator, double tau, double period, const Mat &samples) {
        if (estimator != kDirty && estimator != kDifference)
          throw SpecError("differentiate: estimator 1 (dirty) or 2 (difference)");
        Differentiator d(estimator, tau, period, static_cast<int>(samples.cols()));
        Mat out(samples.rows(), samples.cols());
        for (Eigen::Index k = 0; k < samples.rows(); ++k)
          out.row(k) = d.update(samples.row(k).transpose()).transpose();
        return out;
      },
      py::arg("estimator"), py::arg("tau"), py::arg("period"), py::arg("samples"),
      "The sampled rate estimator of the loop on rows of samples (one per sample period).");

  py::class_<Batch>(m, "Batch")
      .def(py::init<std::vector<std::shared_ptr<Plant>>, double, double, int, int, int>(),
           py::arg("plants"), py::arg("t0"), py::arg("dt"), py::arg("steps"),
           py::arg("threads") = 1, py::arg("check_every") = 64)
      .def("advance", &Batch::advance, py::arg("laws"), py::arg("runs"), py::arg("end"),
           "Advance every run to step `end` with this chunk's laws and run dicts; per run "
           "(rows recorded, failure, index, time, value, error).");

  m.def(
      "damped_solve",
      [](const Mat &jac, const Vec &w, double damping, double threshold) {
        if (w.size() != jac.rows())
          throw SpecError("damped_solve: w has " + std::to_string(w.size()) +
                          " entries, expected one per row of the Jacobian (" +
                          std::to_string(jac.rows()) + ")");
        SolveWorkspace workspace;
        Vec x(jac.cols());
        const bool near_singular = damped_solve(jac, w, damping, threshold, workspace, x);
        return py::make_tuple(x, near_singular);
      },
      py::arg("jacobian"), py::arg("w"), py::arg("damping"), py::arg("singular_threshold"),
      "x with J x ≈ w: exact for a well-conditioned square J, else Jᵀ(JJᵀ + δ²I)⁻¹w; and "
      "whether σ_min(J) < singular_threshold.");
}
