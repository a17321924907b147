// Typed reading of the dicts Python builds: a field by name, as a number, an array of a given
// shape, or a buffer the engine writes in place. A missing or malformed field raises SpecError
// (ParameterError in Python) naming the dict, the field, the expected and the actual shape.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <type_traits>
#include <vector>

#include "core/types.hpp"

namespace lcp {

using RowArray = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The field `name` of `spec` (the dict `where`).
pybind11::object entry(const pybind11::dict &spec, const char *where, const char *name);

template <typename T>
T value(const pybind11::dict &spec, const char *where, const char *name) {
  try {
    return entry(spec, where, name).cast<T>();
  } catch (const pybind11::cast_error &) {
    throw SpecError(std::string("engine: ") + where + "['" + name + "'] is not a " +
                    (std::is_same_v<T, bool> ? "bool"
                     : std::is_integral_v<T> ? "whole number"
                                             : "number"));
  }
}

// A float array of the given shape (a negative length: any length on that axis).
RowArray array(const pybind11::dict &spec, const char *where, const char *name,
               const std::vector<pybind11::ssize_t> &shape);
Vec vector(const pybind11::dict &spec, const char *where, const char *name, pybind11::ssize_t size);
Mat matrix(const pybind11::dict &spec, const char *where, const char *name, pybind11::ssize_t rows,
           pybind11::ssize_t cols);

// A buffer the engine reads or writes in place: the caller's own C-contiguous array of the
// exact type and size, never a converted temporary.
template <typename T>
T *buffer(const pybind11::dict &run, const char *name, pybind11::ssize_t size) {
  namespace py = pybind11;
  py::object obj = entry(run, "run", name);
  if (!py::isinstance<py::array_t<T, py::array::c_style>>(obj))
    throw SpecError(std::string("engine: run buffer '") + name + "' must be a C-contiguous " +
                    (std::is_same_v<T, bool> ? "bool" : "float64") + " array");
  auto a = obj.cast<py::array_t<T, py::array::c_style>>();
  if (a.size() != size || !(a.flags() & py::array::c_style))
    throw SpecError(std::string("engine: run buffer '") + name + "' has " +
                    std::to_string(a.size()) + " entries, expected " + std::to_string(size));
  return a.mutable_data();
}

}  // namespace lcp
