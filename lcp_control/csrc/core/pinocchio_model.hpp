// What RigidBody hides: Pinocchio's Model (of the engine's joint collection) with the tip
// frame, and its Data. Included by the four units that call Pinocchio, and no others.
#pragma once

#include "rigid_body.hpp"
#include "serial_model.hpp"

namespace lcp {

struct BodyModel {
  Model model;
  pinocchio::FrameIndex tip = 0;
};

struct BodyData {
  explicit BodyData(const Model &model) : data(model) {}
  Data data;
};

}  // namespace lcp
