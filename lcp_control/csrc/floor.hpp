#pragma once

#include "rigid_body.hpp"

namespace lcp {

// Wall time [s] of 4 stages of (tip J + X + ABA) at every row of q, v, tau.
double floor_seconds(const RigidBody &body, const Mat &q, const Mat &v, const Mat &tau);

}  // namespace lcp
