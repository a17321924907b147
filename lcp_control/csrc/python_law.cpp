#include "python_law.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <string>

#include "codes.hpp"

namespace py = pybind11;

namespace lcp {
namespace {

using RowArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

void copy_checked(const py::handle &value, const char *what, int size, double *out) {
  RowArray a = RowArray::ensure(value);
  if (!a || a.size() != size)
    throw SpecError(std::string("the Python law returned ") + what + " of size " +
                    (a ? std::to_string(a.size()) : std::string("(not an array)")) +
                    ", expected " + std::to_string(size));
  std::copy(a.data(), a.data() + size, out);
}

}  // namespace

PythonLaw::PythonLaw(LawShape shape, py::object callback)
    : Law(std::move(shape)), callback_(std::move(callback)) {}

PythonLaw::~PythonLaw() {
  py::gil_scoped_acquire gil;  // the callback is a Python object
  callback_ = py::object();
}

int PythonLaw::kind() const { return kPython; }

std::unique_ptr<LawWorkspace> PythonLaw::make_workspace() const {
  return std::make_unique<LawWorkspace>();
}

LawOutput PythonLaw::evaluate(const LawInputs &in, LawWorkspace &, double *state_rate,
                              double *volts) const {
  py::gil_scoped_acquire gil;
  const LawShape &shape = this->shape();
  const unsigned f = shape.feedback;
  const Signals &s = *in.signals;
  auto wrap = [f](const Vec &v, unsigned bit) -> py::object {
    if (!(f & bit)) return py::none();
    return py::array_t<double>(v.size(), v.data());
  };
  const int td = shape.task_dim();
  py::tuple r = callback_(in.tick, in.t, py::array_t<double>(td, in.xd),
                          py::array_t<double>(td, in.xd_dot), wrap(s.x, kX), wrap(s.q, kQ),
                          wrap(s.x_dot, kXDot), wrap(s.q_dot, kQDot), wrap(s.i, kI),
                          wrap(s.di, kDI), py::array_t<double>(shape.state_size, in.state));
  copy_checked(r[0], "voltages", shape.nv, volts);
  if (shape.state_size) copy_checked(r[1], "a state rate", shape.state_size, state_rate);
  LawOutput out;
  out.bound = r[2].cast<double>();
  out.robust_voltage = r[3].cast<double>();
  out.near_singular = r[4].cast<bool>();
  return out;
}

}  // namespace lcp
