// The Pinocchio model type of the engine: the joints a serial arm's URDF gives Pinocchio, and
// no others. Pinocchio's default collection holds 25 joint kinds (free-flyer, spherical,
// composite, mimic, ...); every algorithm visits each of them, so a collection of the 12 kinds
// the engine rebuilds (codes.hpp: JointCode) compiles in a third of the time and computes the
// same numbers (each joint's own code is unchanged).
//
// Pinocchio's Model::addJoint asks boost::get whether a joint is a mimic joint, a kind this
// collection does not hold; BOOST_VARIANT_USE_RELAXED_GET_BY_DEFAULT (setup.py) makes that
// question answer "no" instead of failing to compile.
#pragma once

#include <pinocchio/multibody.hpp>

namespace lcp {

template <typename S, int O>
struct SerialJoints {
  typedef S Scalar;
  static constexpr int Options = O;

  typedef pinocchio::JointModelRevoluteTpl<S, O, 0> JointModelRX;
  typedef pinocchio::JointModelRevoluteTpl<S, O, 1> JointModelRY;
  typedef pinocchio::JointModelRevoluteTpl<S, O, 2> JointModelRZ;
  typedef pinocchio::JointModelPrismaticTpl<S, O, 0> JointModelPX;
  typedef pinocchio::JointModelPrismaticTpl<S, O, 1> JointModelPY;
  typedef pinocchio::JointModelPrismaticTpl<S, O, 2> JointModelPZ;
  typedef pinocchio::JointModelRevoluteUnalignedTpl<S, O> JointModelRevoluteUnaligned;
  typedef pinocchio::JointModelPrismaticUnalignedTpl<S, O> JointModelPrismaticUnaligned;
  typedef pinocchio::JointModelRevoluteUnboundedTpl<S, O, 0> JointModelRUBX;
  typedef pinocchio::JointModelRevoluteUnboundedTpl<S, O, 1> JointModelRUBY;
  typedef pinocchio::JointModelRevoluteUnboundedTpl<S, O, 2> JointModelRUBZ;
  typedef pinocchio::JointModelRevoluteUnboundedUnalignedTpl<S, O>
      JointModelRevoluteUnboundedUnaligned;
  typedef boost::variant<JointModelRX, JointModelRY, JointModelRZ, JointModelPX, JointModelPY,
                         JointModelPZ, JointModelRevoluteUnaligned, JointModelPrismaticUnaligned,
                         JointModelRUBX, JointModelRUBY, JointModelRUBZ,
                         JointModelRevoluteUnboundedUnaligned>
      JointModelVariant;

  typedef pinocchio::JointDataRevoluteTpl<S, O, 0> JointDataRX;
  typedef pinocchio::JointDataRevoluteTpl<S, O, 1> JointDataRY;
  typedef pinocchio::JointDataRevoluteTpl<S, O, 2> JointDataRZ;
  typedef pinocchio::JointDataPrismaticTpl<S, O, 0> JointDataPX;
  typedef pinocchio::JointDataPrismaticTpl<S, O, 1> JointDataPY;
  typedef pinocchio::JointDataPrismaticTpl<S, O, 2> JointDataPZ;
  typedef pinocchio::JointDataRevoluteUnalignedTpl<S, O> JointDataRevoluteUnaligned;
  typedef pinocchio::JointDataPrismaticUnalignedTpl<S, O> JointDataPrismaticUnaligned;
  typedef pinocchio::JointDataRevoluteUnboundedTpl<S, O, 0> JointDataRUBX;
  typedef pinocchio::JointDataRevoluteUnboundedTpl<S, O, 1> JointDataRUBY;
  typedef pinocchio::JointDataRevoluteUnboundedTpl<S, O, 2> JointDataRUBZ;
  typedef pinocchio::JointDataRevoluteUnboundedUnalignedTpl<S, O>
      JointDataRevoluteUnboundedUnaligned;
  typedef boost::variant<JointDataRX, JointDataRY, JointDataRZ, JointDataPX, JointDataPY,
                         JointDataPZ, JointDataRevoluteUnaligned, JointDataPrismaticUnaligned,
                         JointDataRUBX, JointDataRUBY, JointDataRUBZ,
                         JointDataRevoluteUnboundedUnaligned>
      JointDataVariant;
};

using Model = pinocchio::ModelTpl<double, 0, SerialJoints>;
using Data = pinocchio::DataTpl<double, 0, SerialJoints>;

}  // namespace lcp
