#include "python/fields.hpp"

#include <sstream>

namespace py = pybind11;

namespace lcp {
namespace {

std::string shape_text(const std::vector<py::ssize_t> &shape) {
  std::ostringstream out;
  out << "(";
  for (size_t k = 0; k < shape.size(); ++k) {
    out << (k ? ", " : "");
    if (shape[k] < 0)
      out << "any";
    else
      out << shape[k];
  }
  out << (shape.size() == 1 ? ",)" : ")");
  return out.str();
}

}  // namespace

py::object entry(const py::dict &spec, const char *where, const char *name) {
  if (!spec.contains(name))
    throw SpecError(std::string("engine: ") + where + " has no field '" + name + "'");
  return spec[name];
}

RowArray array(const py::dict &spec, const char *where, const char *name,
               const std::vector<py::ssize_t> &shape) {
  RowArray a = RowArray::ensure(entry(spec, where, name));
  if (!a)
    throw SpecError(std::string("engine: ") + where + "['" + name +
                    "'] is not an array of numbers");
  std::vector<py::ssize_t> actual(a.shape(), a.shape() + a.ndim());
  bool ok = actual.size() == shape.size();
  for (size_t k = 0; ok && k < shape.size(); ++k) ok = shape[k] < 0 || actual[k] == shape[k];
  if (!ok)
    throw SpecError(std::string("engine: ") + where + "['" + name + "'] has shape " +
                    shape_text(actual) + ", expected " + shape_text(shape));
  return a;
}

Vec vector(const py::dict &spec, const char *where, const char *name, py::ssize_t size) {
  RowArray a = array(spec, where, name, {size});
  return Eigen::Map<const Vec>(a.data(), size);
}

Mat matrix(const py::dict &spec, const char *where, const char *name, py::ssize_t rows,
           py::ssize_t cols) {
  RowArray a = array(spec, where, name, {rows, cols});
  return Eigen::Map<const RowMajor>(a.data(), a.shape(0), a.shape(1));
}

}  // namespace lcp
