#include "python/python_law.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/codes.hpp"

namespace py = pybind11;

namespace lcp {
namespace {

using Array = py::array_t<double, py::array::c_style>;
using Flags = py::array_t<bool, py::array::c_style>;
using Tags = py::array_t<long, py::array::c_style>;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// One run's own part of the law: its task-space terms and their workspace, its tag, and the
// buffers of its one-run evaluations.
struct PythonWorkspace : LawWorkspace {
  const TaskSpaceLaw *terms = nullptr;
  std::unique_ptr<LawWorkspace> terms_workspace;
  long tag = -1;
  std::unique_ptr<BatchWorkspace> own;
};

PythonWorkspace &python_workspace(const LawCall &call) {
  return static_cast<PythonWorkspace &>(*call.workspace);
}

// Writes one run's row of an input from its call (and its task-space terms, when provided).
using Writer = std::function<void(const LawCall &, const TaskSpaceWorkspace *, double *)>;

// One named input: the array the caller reads (capacity × its shape per run) and its writer.
struct Input {
  Array array;
  double *data = nullptr;
  int width = 0;  // doubles per run
  Writer write;
};

struct PythonBuffers : BatchWorkspace {
  std::vector<Input> inputs;
  Flags near_singular;
  bool *near_singular_data = nullptr;
  Tags tags;
  long *tag_data = nullptr;
  py::object caller;
  int capacity = 0;
  ~PythonBuffers() override {
    // the arrays and the caller are Python objects: let go of them here, with the GIL, and
    // leave the members empty (a default array_t would be a new array, freed without it)
    py::gil_scoped_acquire gil;
    inputs.clear();
    near_singular.release().dec_ref();
    tags.release().dec_ref();
    caller.release().dec_ref();
  }
};

template <typename Table>
const char *name_of(const Table &table, unsigned code) {
  for (const auto &[name, value] : table)
    if (static_cast<unsigned>(value) == code) return name;
  throw std::logic_error("engine: no name for code " + std::to_string(code));
}

void add_input(PythonBuffers &b, py::dict &arrays, const char *name, int capacity,
               const std::vector<py::ssize_t> &shape, Writer write) {
  Input in;
  std::vector<py::ssize_t> full{capacity};
  in.width = 1;
  for (py::ssize_t n : shape) {
    full.push_back(n);
    in.width *= static_cast<int>(n);
  }
  in.array = Array(full);
  in.data = in.array.mutable_data();
  in.write = std::move(write);
  arrays[name] = in.array;
  b.inputs.push_back(std::move(in));
}

Writer copy_of(const Vec Signals::*signal) {
  return [signal](const LawCall &call, const TaskSpaceWorkspace *, double *row) {
    const Vec &v = (*call.in->signals).*signal;
    std::copy(v.data(), v.data() + v.size(), row);
  };
}

Writer copy_of(const Vec TaskSpaceWorkspace::*term) {
  return [term](const LawCall &, const TaskSpaceWorkspace *ws, double *row) {
    const Vec &v = ws->*term;
    std::copy(v.data(), v.data() + v.size(), row);
  };
}

// Output `name` of the caller's dict as a C-contiguous float64 array of n × width entries.
Array output(const py::dict &result, const char *name, int n, int width) {
  if (!result.contains(name)) {
    std::string given;
    for (const auto &item : result)
      given += (given.empty() ? "" : ", ") + py::str(item.first).cast<std::string>();
    throw SpecError(std::string("engine: the Python law's outputs have no '") + name +
                    "' (given: " + (given.empty() ? "none" : given) +
                    "; expected voltage, state_rate, bound, robust_voltage)");
  }
  const py::handle value = result[name];
  Array a =
      py::isinstance<Array>(value) ? py::reinterpret_borrow<Array>(value) : Array::ensure(value);
  if (!a || a.size() != static_cast<py::ssize_t>(n) * width)
    throw SpecError(std::string("engine: the Python law returned ") + name + " with " +
                    (a ? std::to_string(a.size()) : std::string("no array of")) +
                    " entries, expected " + std::to_string(n * width));
  return a;
}

std::string seconds(double t) {
  std::ostringstream out;
  out.precision(17);
  out << t;
  return out.str();
}

}  // namespace

PythonLaw::PythonLaw(LawShape shape, unsigned provided, std::unique_ptr<TaskSpaceLaw> terms,
                     py::object callback, bool batched, long tag)
    : Law(std::move(shape)),
      provided_(provided),
      terms_(std::move(terms)),
      callback_(std::move(callback)),
      batched_(batched),
      tag_(tag) {
  if (provided_ && !terms_) throw SpecError("engine: a Python law's inputs need its nominal model");
}

PythonLaw::~PythonLaw() {
  py::gil_scoped_acquire gil;  // the callback is a Python object
  callback_ = py::object();
}

bool PythonLaw::shares_plant_kinematics() const {
  return terms_ && terms_->shares_plant_kinematics();
}

std::unique_ptr<LawWorkspace> PythonLaw::make_workspace() const {
  auto ws = std::make_unique<PythonWorkspace>();
  ws->terms = terms_.get();
  if (terms_) ws->terms_workspace = terms_->make_workspace();
  ws->tag = tag_;
  return ws;
}

std::unique_ptr<BatchWorkspace> PythonLaw::make_batch_workspace(int capacity) const {
  py::gil_scoped_acquire gil;
  auto b = std::make_unique<PythonBuffers>();
  const LawShape &sh = shape();
  const py::ssize_t td = sh.task_dim(), nq = sh.nq, nv = sh.nv;
  py::dict arrays;
  // the declared feedback, by its names (codes.hpp)
  const std::vector<std::tuple<unsigned, py::ssize_t, const Vec Signals::*>> signals{
      {kX, td, &Signals::x},        {kQ, nq, &Signals::q}, {kXDot, td, &Signals::x_dot},
      {kQDot, nv, &Signals::q_dot}, {kI, nv, &Signals::i}, {kDI, nv, &Signals::di}};
  for (const auto &[bit, size, member] : signals)
    if (sh.feedback & bit)
      add_input(*b, arrays, name_of(kSignalNames, bit), capacity, {size}, copy_of(member));
  add_input(*b, arrays, "xd", capacity, {td},
            [td](const LawCall &c, auto, double *row) { std::copy(c.in->xd, c.in->xd + td, row); });
  add_input(*b, arrays, "xd_dot", capacity, {td}, [td](const LawCall &c, auto, double *row) {
    std::copy(c.in->xd_dot, c.in->xd_dot + td, row);
  });
  const py::ssize_t m = sh.state_size;
  add_input(*b, arrays, "state", capacity, {m}, [m](const LawCall &c, auto, double *row) {
    std::copy(c.in->state, c.in->state + m, row);
  });
  // the provided inputs, by their names (codes.hpp)
  const std::vector<std::tuple<unsigned, std::vector<py::ssize_t>, Writer>> provided{
      {kJacobian,
       {td, nv},
       [](const LawCall &, const TaskSpaceWorkspace *ws, double *row) {  // Ĵ row-major
         Eigen::Map<RowMajor>(row, ws->jac.rows(), ws->jac.cols()) = ws->jac;
       }},
      {kError, {td}, copy_of(&TaskSpaceWorkspace::error)},
      {kMu, {nv}, copy_of(&TaskSpaceWorkspace::mu)},
      {kRateCommand, {nv}, copy_of(&TaskSpaceWorkspace::qdot_cmd)}};
  for (const auto &[bit, shape, write] : provided)
    if (provided_ & bit)
      add_input(*b, arrays, name_of(kProvidedNames, bit), capacity, shape, write);
  if (provided_) {
    b->near_singular = Flags(capacity);
    b->near_singular_data = b->near_singular.mutable_data();
    arrays["near_singular"] = b->near_singular;
  }
  if (tag_ >= 0) {
    b->tags = Tags(capacity);
    b->tag_data = b->tags.mutable_data();
    arrays["tag"] = b->tags;
  }
  b->caller = callback_(arrays);
  b->capacity = capacity;
  return b;
}

LawDiagnostics PythonLaw::evaluate(const LawInputs &in, LawWorkspace &workspace, double *state_rate,
                                   double *volts) const {
  auto &ws = static_cast<PythonWorkspace &>(workspace);
  if (!ws.own) ws.own = make_batch_workspace(1);
  LawCall call;
  call.law = this;
  call.in = &in;
  call.workspace = &workspace;
  call.volts = volts;
  call.state_rate = state_rate;
  LawCall *calls[1] = {&call};
  evaluate_many(calls, 1, *ws.own);
  return call.diagnostics;
}

void PythonLaw::evaluate_many(LawCall *const *calls, int n, BatchWorkspace &workspace) const {
  auto &b = static_cast<PythonBuffers &>(workspace);
  const LawShape &sh = shape();
  const int nv = sh.nv, m = sh.state_size;
  if (n > b.capacity) throw SpecError("engine: more runs than the Python law's buffers hold");
  const double t = calls[0]->in->tick_time;
  for (int r = 0; r < n; ++r) {  // the inputs, without the GIL
    LawCall &call = *calls[r];
    if (call.in->tick_time != t)
      throw std::runtime_error(
          "engine: the runs of one lock-step call of a Python law are at "
          "different times: t = " +
          seconds(t) + " s in row 0, " + seconds(call.in->tick_time) + " s in row " +
          std::to_string(r));
    PythonWorkspace &own = python_workspace(call);
    call.diagnostics = LawDiagnostics();
    const TaskSpaceWorkspace *terms = nullptr;
    if (provided_) {
      auto &ws = static_cast<TaskSpaceWorkspace &>(*own.terms_workspace);
      call.diagnostics.near_singular = b.near_singular_data[r] =
          own.terms->terms(*call.in, ws, (provided_ & kMu) != 0);
      terms = &ws;
    }
    for (const Input &input : b.inputs)
      input.write(call, terms, input.data + static_cast<long>(r) * input.width);
    if (b.tag_data) b.tag_data[r] = own.tag;
  }
  py::gil_scoped_acquire gil;
  const py::object returned = b.caller(t, n);
  if (!py::isinstance<py::dict>(returned))
    throw SpecError("engine: the Python law's caller returned a " +
                    py::str(py::type::of(returned).attr("__name__")).cast<std::string>() +
                    ", expected a dict of voltage, state_rate, bound, robust_voltage");
  const py::dict result = py::reinterpret_borrow<py::dict>(returned);
  const Array volts_array = output(result, "voltage", n, nv);
  const Array rates_array = m ? output(result, "state_rate", n, m) : Array();
  const Array bounds_array = output(result, "bound", n, 1);
  const Array robust_array = output(result, "robust_voltage", n, 1);
  const double *volts = volts_array.data(), *rates = m ? rates_array.data() : nullptr;
  const double *bounds = bounds_array.data(), *robust = robust_array.data();
  for (int r = 0; r < n; ++r) {
    LawCall &call = *calls[r];
    std::copy(volts + r * nv, volts + (r + 1) * nv, call.volts);
    if (m) std::copy(rates + r * m, rates + (r + 1) * m, call.state_rate);
    call.diagnostics.bound = bounds[r];
    call.diagnostics.robust_voltage = robust[r];
    call.diagnostics.non_finite = !Eigen::Map<const Vec>(call.volts, nv).allFinite();
  }
}

}  // namespace lcp
