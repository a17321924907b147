// The Pinocchio model type of the engine: the joints a serial arm's URDF gives Pinocchio, and
// no others. Pinocchio's default collection holds 25 joint kinds (free-flyer, spherical,
// composite, mimic, ...); every algorithm is compiled for each of them, so a collection of the
// 12 kinds the engine rebuilds (codes.hpp: JointCode) compiles in much less time and computes
// the same numbers (each joint's own code is unchanged).
//
// Pinocchio's Model::addJoint asks boost::get whether a joint is a mimic joint, a kind this
// collection does not hold; BOOST_VARIANT_USE_RELAXED_GET_BY_DEFAULT (setup.py) makes that
// question answer "no" instead of failing to compile.
#pragma once

#include <pinocchio/multibody.hpp>

namespace lcp {

// A variant of joint data types, one per joint model type of a variant of models.
template <typename Models>
struct DataVariant;
template <typename... Models>
struct DataVariant<boost::variant<Models...>> {
  typedef boost::variant<typename Models::JointDataDerived...> type;
};

template <typename S, int O>
struct SerialJoints {
  typedef S Scalar;
  static constexpr int Options = O;
  // in the order of codes.hpp's JointCode (the order does not matter to Pinocchio)
  typedef boost::variant<
      pinocchio::JointModelRevoluteTpl<S, O, 0>, pinocchio::JointModelRevoluteTpl<S, O, 1>,
      pinocchio::JointModelRevoluteTpl<S, O, 2>, pinocchio::JointModelPrismaticTpl<S, O, 0>,
      pinocchio::JointModelPrismaticTpl<S, O, 1>, pinocchio::JointModelPrismaticTpl<S, O, 2>,
      pinocchio::JointModelRevoluteUnalignedTpl<S, O>,
      pinocchio::JointModelPrismaticUnalignedTpl<S, O>,
      pinocchio::JointModelRevoluteUnboundedTpl<S, O, 0>,
      pinocchio::JointModelRevoluteUnboundedTpl<S, O, 1>,
      pinocchio::JointModelRevoluteUnboundedTpl<S, O, 2>,
      pinocchio::JointModelRevoluteUnboundedUnalignedTpl<S, O>>
      JointModelVariant;
  typedef typename DataVariant<JointModelVariant>::type JointDataVariant;
};

using Model = pinocchio::ModelTpl<double, 0, SerialJoints>;
using Data = pinocchio::DataTpl<double, 0, SerialJoints>;

}  // namespace lcp
