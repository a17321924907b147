// Building the engine's Pinocchio model from the arrays of model_spec.py.
#include "pinocchio_model.hpp"

#include <string>

#include "codes.hpp"

namespace lcp {
namespace {

pinocchio::SE3 placement(const RowMat4 &h) {
  return pinocchio::SE3(h.topLeftCorner<3, 3>(), h.topRightCorner<3, 1>());
}

pinocchio::JointIndex add_joint(Model &model, int code, pinocchio::JointIndex parent,
                                const Vec3 &axis, const pinocchio::SE3 &where,
                                const std::string &name) {
  namespace pin = pinocchio;
  switch (code) {
    case kRX:
      return model.addJoint(parent, pin::JointModelRX(), where, name);
    case kRY:
      return model.addJoint(parent, pin::JointModelRY(), where, name);
    case kRZ:
      return model.addJoint(parent, pin::JointModelRZ(), where, name);
    case kPX:
      return model.addJoint(parent, pin::JointModelPX(), where, name);
    case kPY:
      return model.addJoint(parent, pin::JointModelPY(), where, name);
    case kPZ:
      return model.addJoint(parent, pin::JointModelPZ(), where, name);
    case kRevoluteUnaligned:
      return model.addJoint(parent, pin::JointModelRevoluteUnaligned(axis), where, name);
    case kPrismaticUnaligned:
      return model.addJoint(parent, pin::JointModelPrismaticUnaligned(axis), where, name);
    case kRUBX:
      return model.addJoint(parent, pin::JointModelRUBX(), where, name);
    case kRUBY:
      return model.addJoint(parent, pin::JointModelRUBY(), where, name);
    case kRUBZ:
      return model.addJoint(parent, pin::JointModelRUBZ(), where, name);
    case kRevoluteUnboundedUnaligned:
      return model.addJoint(parent, pin::JointModelRevoluteUnboundedUnaligned(axis), where, name);
    default:
      throw SpecError("engine: joint_types holds code " + std::to_string(code) +
                      ", expected one of 0–11 (lcp_control._engine.JOINT_CODES)");
  }
}

}  // namespace

RigidBody::RigidBody(const BodyArrays &arrays) : body_(std::make_unique<BodyModel>()) {
  Model &model_ = body_->model;
  const size_t n = arrays.joint_types.size();
  for (size_t j = 0; j < n; ++j) {
    const int parent = arrays.parents[j];
    if (parent < 0 || parent > static_cast<int>(j))
      throw SpecError("engine: parents[" + std::to_string(j) + "] = " + std::to_string(parent) +
                      ", expected a joint index in 0.." + std::to_string(j));
    const auto id =
        add_joint(model_, arrays.joint_types[j], static_cast<pinocchio::JointIndex>(parent),
                  arrays.axes[j], placement(arrays.placements[j]), "j" + std::to_string(j + 1));
    const auto &in = arrays.inertias[j];  // mass, lever (3), inertia (3×3, row-major)
    Eigen::Matrix3d rotational;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) rotational(r, c) = in[4 + 3 * r + c];
    model_.appendBodyToJoint(id, pinocchio::Inertia(in[0], Vec3(in[1], in[2], in[3]), rotational),
                             pinocchio::SE3::Identity());
  }
  if (arrays.armature.size() != model_.nv)
    throw SpecError("engine: armature has " + std::to_string(arrays.armature.size()) +
                    " entries, expected nv = " + std::to_string(model_.nv));
  model_.armature = arrays.armature;
  model_.gravity.linear(arrays.gravity);
  if (arrays.tip_parent < 0 || arrays.tip_parent >= model_.njoints)
    throw SpecError("engine: tip_parent = " + std::to_string(arrays.tip_parent) +
                    ", expected a joint index in 0.." + std::to_string(model_.njoints - 1));
  body_->tip =
      model_.addFrame(pinocchio::Frame("tip", static_cast<pinocchio::JointIndex>(arrays.tip_parent),
                                       placement(arrays.tip_placement), pinocchio::OP_FRAME));
  nq_ = model_.nq;
  nv_ = model_.nv;
}

RigidBody::~RigidBody() = default;

BodyDataPtr RigidBody::make_data() const { return BodyDataPtr(new BodyData(body_->model)); }

void BodyDataDeleter::operator()(BodyData *data) const { delete data; }

}  // namespace lcp
