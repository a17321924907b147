// Eigen types of the engine, and the error it raises for a malformed input (ParameterError on
// the Python side: the message names the field and what was expected).
#pragma once

#include <Eigen/Core>

#include <limits>
#include <stdexcept>
#include <string>

namespace lcp {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
using Mat6x = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Vec3 = Eigen::Vector3d;

// Where a named part of a state vector lies: its first entry and its length.
struct Span {
  int offset = 0, size = 0;
};

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct SpecError : std::invalid_argument {
  explicit SpecError(const std::string &what) : std::invalid_argument(what) {}
};

}  // namespace lcp
